"""The Python package's benchmark (issue 31's targets), every figure
measured in one run beside its peer:

- Net.points(2^22, 16 dims, owen, float64) against the Rust library's
  fill of the same points (examples/fill_time.rs) and against
  scipy.stats.qmc.Sobol(16, scramble=True).random(2^22);
- unscrambled float32 points against numpy.empty(...).fill(0.5) of the
  same size (memory bandwidth);
- genmat.solve against `genmat solve` on constraints/default.toml;
- `import genmat` in a fresh interpreter.

Run from the repository's root, with the package installed:
    python python/bench.py
Each figure is the best of a few runs (wall time, seconds).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
# The installed package, not the source folder beside this script.
sys.path = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]


def best(f, runs=5):
    out = float("inf")
    for _ in range(runs):
        t = time.perf_counter()
        f()
        out = min(out, time.perf_counter() - t)
    return out


def cargo_example(*args: str) -> float:
    out = subprocess.run(
        ["cargo", "run", "--quiet", "--release", "--example", "fill_time", "--", *args],
        cwd=ROOT, capture_output=True, text=True, check=True,
    )
    return float(out.stdout.strip())


def main() -> None:
    import genmat
    from scipy.stats import qmc

    n, s = 2**22, 16
    net = genmat.sobol(s, m=32)
    print("machine: %d threads in genmat's pool" % genmat._genmat.threads())

    out64 = np.empty((n, s))
    out64.fill(0)  # pages mapped, as the Rust side's buffer
    py = best(lambda: net.points(n, randomize="owen", seed=1, out=out64))
    rust = cargo_example(str(s), "22", "owen", "f64")
    fresh = best(lambda: net.points(n, randomize="owen", seed=1))
    sp = best(lambda: qmc.Sobol(s, scramble=True, rng=1).random(n), runs=3)
    print("owen float64 2^22 x 16: genmat.points into out= %.3f s, the Rust fill %.3f s (%.2fx); "
          "into a new array %.3f s, scipy Sobol(scramble=True).random %.3f s (genmat %.2fx faster)"
          % (py, rust, py / rust, fresh, sp, sp / fresh))

    out32 = np.empty((n, s), dtype=np.float32)
    out32.fill(0)
    py32 = best(lambda: net.points(n, dtype=np.float32, out=out32))
    rust32 = cargo_example(str(s), "22", "none", "f32")
    fill = best(lambda: out32.fill(0.5))
    sp32 = best(lambda: qmc.Sobol(s, scramble=False).random(n), runs=3)
    print("unscrambled float32 2^22 x 16: genmat.points into out= %.3f s, the Rust fill %.3f s, "
          "numpy fill(0.5) of the same array %.3f s (genmat %.2fx its time); scipy Sobol(scramble=False).random "
          "(float64) %.3f s" % (py32, rust32, fill, py32 / fill, sp32))

    spec = str(ROOT / "constraints" / "default.toml")
    exe = os.environ.get("GENMAT_BIN", str(ROOT / "target" / "release" / "genmat"))
    # Alternated, 7 runs each, medians: the solve's own time varies more
    # from run to run than the 50 ms asked of the package.
    cli_t, py_t = [], []
    for _ in range(7):
        t = time.perf_counter()
        subprocess.run([exe, "solve", spec, "--quiet", "-o", os.devnull], check=True, capture_output=True)
        cli_t.append(time.perf_counter() - t)
        t = time.perf_counter()
        genmat.solve(spec)
        py_t.append(time.perf_counter() - t)
    cli, pys = float(np.median(cli_t)), float(np.median(py_t))
    print("solve default.toml (median of 7, alternated): genmat.solve %.3f s, genmat solve (CLI) %.3f s (%+.0f ms)"
          % (pys, cli, 1000 * (pys - cli)))

    imp = best(lambda: subprocess.run([sys.executable, "-c", "import genmat"], check=True), runs=5)
    base = best(lambda: subprocess.run([sys.executable, "-c", "pass"], check=True), runs=5)
    print("import genmat: %.3f s (an empty interpreter %.3f s: %.3f s for the import)" % (imp, base, imp - base))


if __name__ == "__main__":
    main()
