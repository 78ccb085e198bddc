import sys, random, math, collections, json
import numpy as np, petropath as pp
import oracle as O
rng = random.Random(int(sys.argv[1])); N = int(sys.argv[2])
st = collections.Counter(); bad = []
for i in range(N):
    W, H = rng.choice([(5, 8), (8, 5), (6, 6), (10, 10), (4, 12)])
    p = rng.choice([0.1, 0.2, 0.3, 0.4])
    b = [[rng.random() < p for _ in range(W)] for _ in range(H)]
    fc = [(x, y) for y in range(H) for x in range(W) if not b[y][x]]
    if len(fc) < 2: continue
    grid = pp.GridMap(np.array(b, bool)); m = O.Map(b)
    for q in range(3):
        s, g = rng.sample(fc, 2)
        oc, _ = O.solve(m, s, g)
        r = pp.plan(grid, s, g, "theta_star")
        if math.isinf(oc):
            st["nopath_ok" if str(r.status) == "no_path" else "FAIL_status"] += 1; continue
        if str(r.status) != "success": st["FAIL_status"] += 1; bad.append((b, s, g, str(r.status))); continue
        path = [tuple(map(int, p)) for p in r.path]
        ok = path[0] == s and path[-1] == g and all(O.seg_free(m, a, c) for a, c in zip(path[:-1], path[1:]))
        L = sum(math.hypot(c[0]-a[0], c[1]-a[1]) for a, c in zip(path[:-1], path[1:]))
        if not ok: st["FAIL_invalid"] += 1; bad.append((b, s, g, path)); continue
        if L > oc + 1e-9: st["FAIL_longer"] += 1; bad.append((b, s, g, L, oc)); continue
        if abs(L - r.length) > 1e-7 or abs(L - r.cost) > 1e-6: st["FAIL_len"] += 1; bad.append((b, s, g, L, r.length, r.cost)); continue
        st["ok"] += 1
        if r.extra.get("grid_fallback"): st["fallback_used"] += 1
print(dict(st)); print(json.dumps(bad[:3], default=str)[:2000])
