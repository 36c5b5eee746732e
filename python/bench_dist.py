"""The cost of the Dask engine: the pair audit of Joe–Kuo Sobol' (m = 32)
in one process on every core, and through genmat.dist on a LocalCluster of
two one-thread worker processes, in one run; both results compared. With
`directions`, the same for the improving direction-number search
(`construction = "sobol"`, 64 candidates, m = 32).

    python python/bench_dist.py [DIMS] [SHARDS]
    python python/bench_dist.py directions [DIMS]

Figures are in BENCHMARKS.md ("Beyond one machine").
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

# The installed package, not the source folder beside this script.
sys.path = [p for p in sys.path if Path(p or ".").resolve() != Path(__file__).resolve().parent]

import distributed  # noqa: E402

import genmat  # noqa: E402
from genmat import dist  # noqa: E402


DIRECTIONS = """construction = "sobol"
m = 32
dims = %d
seed = 1
merit = false
[sobol]
candidates = 64
"""


def directions(dims: int) -> None:
    spec = DIRECTIONS % dims
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = distributed.Client(cluster)
    try:
        dist.directions(DIRECTIONS % 20, client=client)
        t0 = time.perf_counter()
        one = genmat.solve(spec, threads=2)
        t1 = time.perf_counter()
        got = dist.directions(spec, client=client, tasks=2)
        t2 = time.perf_counter()
        print(
            "directions, %d dims: one process (2 threads) %.2f s; dask 2 workers %.2f s (%.2fx); identical: %s"
            % (dims, t1 - t0, t2 - t1, (t2 - t1) / (t1 - t0), got.to_string("joe-kuo") == one.to_string("joe-kuo"))
        )
    finally:
        client.close()
        cluster.close()


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "directions":
        directions(int(sys.argv[2]) if len(sys.argv) > 2 else 1000)
        return
    dims = int(sys.argv[1]) if len(sys.argv) > 1 else 2000
    shards = int(sys.argv[2]) if len(sys.argv) > 2 else 8
    net = genmat.sobol(dims, m=32)
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = distributed.Client(cluster)
    try:
        # Warm the workers (import, first call) outside the timing.
        dist.audit(genmat.sobol(10, m=8), 2, shards=2, client=client)
        for run in range(2):
            t0 = time.perf_counter()
            one = net.verify(2, worst=1000, profile=True, threads=2)
            t1 = time.perf_counter()
            got = dist.audit(net, 2, worst=1000, profile=True, shards=shards, client=client)
            t2 = time.perf_counter()
            print(
                "%d dims, %d pairs: one process (2 threads) %.2f s; dask 2 workers, %d shards %.2f s (%.2fx); identical: %s"
                % (dims, dims * (dims - 1) // 2, t1 - t0, shards, t2 - t1, (t2 - t1) / (t1 - t0), got.data == one.data)
            )
    finally:
        client.close()
        cluster.close()


if __name__ == "__main__":
    main()
