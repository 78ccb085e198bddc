"""Mutation-fuzz every map loader for a while; print inputs tried and failures per format.

    python benchmarks/fuzz_loaders.py                   # 600 s over all targets
    python benchmarks/fuzz_loaders.py --seconds 30 --target png --target npy

A failure is any exception that is not a ``petropath.PlanningError``, or an input that takes
longer than ``--time-limit`` seconds. The cell limit is lowered to ``--max-cells`` for the run
(a mutated header may legitimately claim a map up to the limit, and the default 2**28 cells would
make each such input allocate hundreds of MB), and the address space is capped at
``--max-memory-gib`` so an unbounded allocation shows up as a MemoryError failure instead of
swapping. Distinct failures (target, exception, message) are printed with one example input
each and written to ``--out`` (one file per failure) when given. Exit status 1 if anything failed.
"""

from __future__ import annotations

import argparse
import os
import random
import resource
import sys
import tempfile
import time
import warnings
from collections import Counter
from pathlib import Path

from petropath.fuzzing import Failure, default_targets, mutate, run_input, write_seeds
from petropath.maps.limits import ENV_MAX_CELLS


def main() -> int:
    targets = default_targets()
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--seconds", type=float, default=600.0, help="total fuzzing time (default 600)")
    ap.add_argument("--target", action="append", choices=sorted(targets), help="fuzz only these (repeat)")
    ap.add_argument("--seed", type=int, default=0, help="random seed of the mutations (recorded)")
    ap.add_argument("--max-ops", type=int, default=4, help="mutations per input, 1..N (default 4)")
    ap.add_argument("--time-limit", type=float, default=5.0, help="seconds one input may take (default 5)")
    ap.add_argument("--max-cells", type=int, default=2**22, help="cell limit during the run (default 2**22)")
    ap.add_argument("--max-memory-gib", type=float, default=3.0, help="address-space cap, GiB (0: none)")
    ap.add_argument("--out", type=Path, default=None, help="write one example input per distinct failure here")
    args = ap.parse_args()

    os.environ[ENV_MAX_CELLS] = str(args.max_cells)
    if args.max_memory_gib > 0:
        cap = int(args.max_memory_gib * 2**30)
        resource.setrlimit(resource.RLIMIT_AS, (cap, resource.getrlimit(resource.RLIMIT_AS)[1]))
    warnings.simplefilter("ignore")  # e.g. Pillow's DecompressionBombWarning: not failures
    chosen = {name: targets[name] for name in (args.target or sorted(targets))}
    rng = random.Random(args.seed)
    tried: Counter[str] = Counter()
    failed: Counter[str] = Counter()
    slowest: dict[str, float] = dict.fromkeys(chosen, 0.0)
    examples: dict[tuple[str, str, str], Failure] = {}
    with tempfile.TemporaryDirectory(prefix="petropath-fuzz-") as tmp:
        folder = Path(tmp)
        seeds = write_seeds(chosen, folder)
        names = list(chosen)
        t_end = time.perf_counter() + args.seconds
        t_start = time.perf_counter()
        i = 0
        while time.perf_counter() < t_end:
            name = names[i % len(names)]
            i += 1
            data = mutate(rng.choice(seeds[name]), rng, rng.randint(1, args.max_ops))
            t0 = time.perf_counter()
            failure = run_input(name, chosen[name], data, folder / name, args.time_limit)
            slowest[name] = max(slowest[name], time.perf_counter() - t0)
            tried[name] += 1
            if failure is not None:
                failed[name] += 1
                examples.setdefault(failure.key, failure)
        elapsed = time.perf_counter() - t_start

    print(f"seed {args.seed}, {elapsed:.0f} s, cell limit {args.max_cells}, max {args.max_ops} mutations per input")
    print()
    print("| format | inputs tried | failures | distinct failures | slowest input ms |")
    print("|---|---:|---:|---:|---:|")
    for name in chosen:
        distinct = sum(1 for k in examples if k[0] == name)
        print(f"| {name} | {tried[name]} | {failed[name]} | {distinct} | {slowest[name] * 1e3:.1f} |")
    print(
        f"| **all** | {sum(tried.values())} | {sum(failed.values())} | {len(examples)} | "
        f"{max(slowest.values()) * 1e3:.1f} |"
    )
    for n, (key, f) in enumerate(sorted(examples.items())):
        print(f"\nFAILURE {n}: {key[0]}: {key[1]}: {key[2]}\n  input (first 200 bytes): {f.data[:200]!r}")
        if args.out:
            args.out.mkdir(parents=True, exist_ok=True)
            (args.out / f"failure-{n}-{f.target}").write_bytes(f.data)
    return 1 if examples else 0


if __name__ == "__main__":
    sys.exit(main())
