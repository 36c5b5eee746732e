#!/usr/bin/env python3
"""Time two genmat binaries on the same specs, in turns, in one run.

    python3 benches/peers/solver_turns.py OLD_BINARY NEW_BINARY [--turns 3]

Each spec is solved by OLD, then NEW, then OLD again ... (--turns rounds),
on 2 threads, with the spec's own seed; the median wall time of each binary
is printed per spec, with whether the two wrote the same net (byte for
byte). Then `general.toml` under `--time-limit 10` on seeds 1-3 for both,
with the max and sum of t over its pairs and triples at the full size
(`genmat compare` against Joe-Kuo Sobol'). Used for BENCHMARKS.md,
"The solver in parts": build the old commit in a second worktree
(`git worktree add /tmp/old REV && cargo build --release` there).
"""
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def run(binary, spec, out, extra=()):
    t0 = time.perf_counter()
    r = subprocess.run([binary, "solve", str(spec), "-o", out, "--quiet", "--threads", "2", *extra],
                       capture_output=True)
    return time.perf_counter() - t0, r.returncode


def merit(binary, net):
    r = subprocess.run([binary, "compare", net, "sobol", "--max-order", "3", "--json"],
                       capture_output=True, text=True)
    rows = json.loads(r.stdout)["rows"]
    m = max(row["k"] for row in rows)
    return {row["order"]: (row["net_max"], row["net_sum"]) for row in rows if row["k"] == m}


def main():
    old, new = sys.argv[1], sys.argv[2]
    turns = int(sys.argv[sys.argv.index("--turns") + 1]) if "--turns" in sys.argv else 3
    specs = sorted((ROOT / "constraints").glob("*.toml")) + sorted((ROOT / "constraints/matbuilder").glob("*.txt"))
    tmp = Path(tempfile.mkdtemp())
    print("| spec | old (median) | new (median) | same net |")
    print("|---|---|---|---|")
    for spec in specs:
        times = {old: [], new: []}
        for _ in range(turns):
            for b in (old, new):
                t, rc = run(b, spec, str(tmp / f"{b == new}.json"))
                times[b].append(t)
        same = (tmp / "True.json").exists() and (tmp / "False.json").exists() and \
            (tmp / "True.json").read_bytes() == (tmp / "False.json").read_bytes()
        if rc == 3:
            same = "both exit 3"
        print(f"| {spec.name} | {statistics.median(times[old]) * 1e3:.0f} ms | "
              f"{statistics.median(times[new]) * 1e3:.0f} ms | {same} |")
        for f in tmp.glob("*.json"):
            f.unlink()
    print()
    print("| general.toml, --time-limit 10 | seed | pairs max / sum | triples max / sum |")
    print("|---|---|---|---|")
    for seed in (1, 2, 3):
        for name, b in (("old", old), ("new", new)):
            out = str(tmp / f"g{seed}{name}.json")
            run(b, ROOT / "constraints/general.toml", out, ("--time-limit", "10", "--seed", str(seed)))
            m = merit(new, out)
            print(f"| {name} | {seed} | {m[2][0]} / {m[2][1]} | {m[3][0]} / {m[3][1]} |")


if __name__ == "__main__":
    main()
