import json, sys, glob, os
def strip(d):
    if isinstance(d, dict): return {k: strip(v) for k, v in d.items() if not any(t in k for t in ("time_s","elapsed","wall","_ms","path","file","out","created","version"))}
    if isinstance(d, list): return [strip(x) for x in d]
    if isinstance(d, float): return round(d, 6)
    return d
def diff(a, b, p=""):
    if type(a) != type(b): print(p, "TYPE", repr(a)[:100], "|", repr(b)[:100]); return
    if isinstance(a, dict):
        for k in set(a) | set(b):
            if k not in a or k not in b: print(p + "/" + k, "MISSING in", "old" if k not in a else "new")
            else: diff(a[k], b[k], p + "/" + k)
    elif isinstance(a, list):
        if len(a) != len(b): print(p, "LEN", len(a), len(b)); return
        for i, (x, y) in enumerate(zip(a, b)): diff(x, y, f"{p}[{i}]")
    elif a != b: print(p, repr(a)[:100], "|", repr(b)[:100])
for f in sorted(glob.glob("cli_new/**/*.json", recursive=True)):
    g = f.replace("cli_new", "cli_old", 1)
    print("==", f)
    diff(strip(json.load(open(g))), strip(json.load(open(f))))
