#!/usr/bin/env python3
"""Time scipy's unscrambled Sobol' beside `cargo bench --bench points`.

    python3 benches/peers/scipy_sobol.py   (needs scipy)

Prints ns per coordinate for Sobol(d=16, scramble=False).random_base2(20),
best of 5, as float64 (scipy's only output type).
"""
import time

from scipy.stats import qmc

D, M = 16, 20
best = float("inf")
for _ in range(5):
    eng = qmc.Sobol(d=D, scramble=False)
    t = time.perf_counter()
    eng.random_base2(M)
    best = min(best, time.perf_counter() - t)
print(f"scipy Sobol(d={D}).random_base2({M}): {best * 1e3:.2f} ms, {best * 1e9 / (D * 2**M):.2f} ns per coordinate")
