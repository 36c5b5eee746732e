"""genmat beyond one process: audits, solver restarts and direction-number
searches as Dask tasks.

Each task calls the Rust core on one share of the work (the GIL released
while it runs) and returns JSON text; the client gathers the shares and
merges them with the same exact merge as ``genmat merge``, so a result
does not depend on the cluster, the number of shards or which worker ran
what. A worker lost in the middle (killed, out of memory) costs only its
tasks, which Dask runs again elsewhere; every task is deterministic, so
the result is the same.

Needs ``dask.distributed`` (``pip install "genmat[dist]"``). With
``client=None`` the default client is used (``distributed.get_client()``),
and without one the work runs in this process, one share after another.
"""

from __future__ import annotations

import json
import sys
import time
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence, Tuple, Union

from . import Net, Verification, loads, merge, solve
from ._spec import SpecLike, spec_text
from .errors import Infeasible, TimeLimit

__all__ = ["audit", "search", "SearchResult", "directions"]

Progress = Union[None, bool, Callable[[int, int], None]]


def _client(client: Any) -> Any:
    if client is not None:
        return client
    try:
        from distributed import get_client

        return get_client()
    except (ImportError, ValueError):
        return None


def _reporter(progress: Progress, what: str) -> Optional[Callable[[int, int], None]]:
    """``progress`` as a callable given (done, total); True: a bar on
    standard error with the time left."""
    if progress is None or progress is False:
        return None
    if callable(progress):
        return progress
    start = time.monotonic()

    def bar(done: int, total: int) -> None:
        elapsed = time.monotonic() - start
        width = 30
        fill = width * done // max(total, 1)
        left = "%.0f s left" % (elapsed * (total - done) / done) if done else "-"
        sys.stderr.write(
            "\r\x1b[K%s [%s%s] %d/%d, %.0f s elapsed, %s" % (what, "=" * fill, " " * (width - fill), done, total, elapsed, left)
        )
        if done == total:
            sys.stderr.write("\n")
        sys.stderr.flush()

    return bar


def _run(client: Any, task: Callable[..., Any], args: Sequence[Tuple[Any, ...]], progress: Optional[Callable[[int, int], None]]) -> List[Any]:
    """``task(*a)`` for every ``a``, in order of ``args``: on the cluster
    when there is a client, here otherwise."""
    total = len(args)
    if progress:
        progress(0, total)
    if client is None:
        out = []
        for i, a in enumerate(args):
            out.append(task(*a))
            if progress:
                progress(i + 1, total)
        return out
    from distributed import as_completed

    # pure=False: a task is run, not looked up by its arguments' hash.
    futures = [client.submit(task, *a, pure=False, retries=2) for a in args]
    done = 0
    for _ in as_completed(futures):
        done += 1
        if progress:
            progress(done, total)
    return client.gather(futures)


def _audit_shard(text: str, max_order: int, prefixes: bool, profile: bool, worst: int, index: int, count: int, threads: Optional[int]) -> str:
    import json

    net = loads(text, "json")
    v = net.verify(max_order, prefixes, worst=worst, threads=threads, profile=profile, shard=(index, count))
    return json.dumps(v.data)


def audit(
    net: Net,
    max_order: int = 2,
    prefixes: bool = False,
    *,
    profile: bool = False,
    worst: int = 1000,
    shards: Optional[int] = None,
    threads: Optional[int] = 1,
    client: Any = None,
    progress: Progress = None,
) -> Verification:
    """:meth:`Net.verify` split into ``shards`` tasks (default: four per
    worker thread of the cluster, 1 without one) and merged exactly: the
    same :class:`Verification` as ``net.verify(max_order, prefixes,
    worst=worst, profile=profile)`` in one process. ``threads``: the
    Rust threads of each task (1: Dask's workers are the parallelism).
    ``progress``: a callable given (done, total) shards, or True for a
    bar with the time left on standard error."""
    client = _client(client)
    if shards is None:
        shards = 1 if client is None else max(1, 4 * sum(client.nthreads().values()))
    text = net.to_string("json")
    args = [(text, int(max_order), bool(prefixes), bool(profile), int(worst), i, int(shards), threads) for i in range(1, int(shards) + 1)]
    docs = _run(client, _audit_shard, args, _reporter(progress, "audit"))
    return merge(docs)


class SearchResult:
    """What :func:`search` found: the best net, its seed, and per seed its
    merit (``(primary, secondary)``, lower is better) or why it has none."""

    def __init__(self, net: Optional[Net], seed: Optional[int], seeds: List[Dict[str, Any]]) -> None:
        self.net = net
        self.seed = seed
        self.seeds = seeds

    def __repr__(self) -> str:
        return "SearchResult(seed=%r, %d seeds)" % (self.seed, len(self.seeds))


def _search_seed(text: str, source: str, seed: int, time_limit: Optional[float], threads: Optional[int]) -> Dict[str, Any]:
    from . import _genmat

    try:
        raw, report = _genmat.solve(text, source, seed, threads, time_limit, 1.0, None)
    except (Infeasible, TimeLimit) as e:
        return {"seed": seed, "error": type(e).__name__, "message": str(e)}
    import json

    merit = json.loads(report).get("merit") or {}
    return {
        "seed": seed,
        "merit": [merit.get("primary", 0.0), merit.get("secondary", 0.0)],
        "net": Net(raw).to_string("json"),
    }


def _best(results: Iterable[Dict[str, Any]]) -> Optional[Dict[str, Any]]:
    """The lowest merit (primary, then secondary), ties to the lowest seed:
    the rule of ``genmat merge`` on nets."""
    ok = [r for r in results if "merit" in r]
    if not ok:
        return None
    return min(ok, key=lambda r: (r["merit"][0], r["merit"][1], r["seed"]))


def search(
    spec: SpecLike,
    seeds: Iterable[int],
    time_limit: Optional[float] = None,
    *,
    threads: Optional[int] = 1,
    client: Any = None,
    progress: Progress = None,
) -> SearchResult:
    """Independent solver restarts, one task per seed (``genmat solve
    --seed S``, each net the one that seed gives anywhere), and the best
    kept: the lowest merit by the verifier's max then sum, ties to the
    lowest seed. A seed that is infeasible or runs out of time is listed
    with its error; when every seed fails, the first seed's error is
    raised."""
    client = _client(client)
    text, source = spec_text(spec)
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ValueError("search: no seeds")
    args = [(text, source, s, time_limit, threads) for s in seeds]
    results = _run(client, _search_seed, args, _reporter(progress, "search"))
    best = _best(results)
    listed = [{k: v for k, v in r.items() if k != "net"} for r in results]
    if best is None:
        # Raise the first seed's error as genmat.solve would.
        solve(spec, seed=seeds[0], time_limit=time_limit, threads=threads)
        raise RuntimeError("search: no seed gave a net")  # pragma: no cover
    return SearchResult(loads(best["net"], "json"), best["seed"], listed)


def _judge_task(
    initials: List[List[int]], m: int, j: int, judge: Tuple[bytes, bytes, List[int], int], candidates: List[List[int]], threads: Optional[int]
) -> List[Optional[int]]:
    from . import _genmat

    old, without, bound, criterion = judge
    return list(_genmat.judge_directions(initials, m, j, old, without, bound, candidates, threads, criterion))


def directions(
    spec: SpecLike,
    *,
    seed: Optional[int] = None,
    tasks: Optional[int] = None,
    threads: Optional[int] = 1,
    client: Any = None,
    progress: Progress = None,
    time_limit: Optional[float] = None,
) -> Net:
    """``genmat.solve`` of a spec with ``construction = "sobol"`` and
    ``start = "joe-kuo"`` (the improving search of Joe–Kuo's table), its
    candidates judged on the cluster: per dimension, the candidates split
    into ``tasks`` tasks (default: one per worker thread of the cluster,
    1 without one), each judging its share against every dimension from
    the table's initial numbers and what the state says of that dimension
    (its pairs' t, the bounds: a few bytes per dimension); the state of
    the search (every pair's t) stays here and keeps the best as the
    one-process search does, so the net is the one
    ``genmat.solve(spec, seed=seed)`` gives. ``progress``: a callable
    given (done, total) dimensions, or True for a bar with the time
    left. The dimensions are visited in order, each once per pass. With
    ``time_limit`` (seconds, as ``genmat.solve`` takes it) no dimension
    starts once it has passed, counted from the call; the one under way
    finishes, and the dimensions not reached keep the numbers they had
    (Joe–Kuo's on the first pass). Within the limit the net is the one
    ``genmat.solve`` gives; past it, it depends on timing, as
    ``genmat.solve``'s does (which also stops inside a dimension)."""
    from . import _genmat

    client = _client(client)
    if tasks is None:
        tasks = 1 if client is None else max(1, sum(client.nthreads().values()))
    tasks = max(1, int(tasks))
    text, source = spec_text(spec)
    state = _genmat.DirectionImprover(
        text,
        source,
        None if seed is None else int(seed),
        threads,
        None if time_limit is None else float(time_limit),
    )
    n, m, passes = state.n_dims(), state.m(), state.passes()
    report = _reporter(progress, "directions")
    total = passes * (n - 1)
    done = 0
    if report:
        report(0, total)
    for _ in range(passes):
        for j in range(1, n):
            if state.expired():
                break
            cands = state.candidates(j)
            initials = state.initials()
            judge = state.judge_of(j)
            size = -(-len(cands) // tasks) if cands else 1
            chunks = [cands[i : i + size] for i in range(0, len(cands), size)]
            args = [(initials, m, j, judge, c, threads) for c in chunks]
            parts = _run(client, _judge_task, args, None)
            state.choose(j, [d for part in parts for d in part])
            done += 1
            if report:
                report(done, total)
    raw, summary = state.finish()
    return Net(raw, json.loads(summary))
