"""genmat.dist on a real Dask cluster: a LocalCluster of two worker
processes. The audit equals the one-process verification (itself the CLI's
`genmat verify --json`, tested in test_files), also when a worker process
is killed in the middle; the search keeps the seed the solver's own runs
rank best."""

from __future__ import annotations

import os
import signal
import time

import pytest

import genmat
from genmat import dist

distributed = pytest.importorskip("distributed")

SPEC = """
m = 10
dims = 4

[[net]]
dims = [0, 1]
"""


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_the_audit_equals_the_one_process_verification(client):
    net = genmat.sobol(70, m=16)
    one = net.verify(3, prefixes=True, worst=500, profile=True)
    for shards in (1, 3, 8):
        got = dist.audit(net, 3, prefixes=True, worst=500, profile=True, shards=shards, client=client)
        assert got.data == one.data, shards
    # Without a client (and none by default in this thread's context it
    # would use the running one): the in-process path is the same.
    here = dist.audit(net, 3, prefixes=True, worst=500, profile=True, shards=4, client=None)
    assert here.data == one.data


def test_a_worker_killed_in_the_middle_changes_nothing(client):
    net = genmat.sobol(1500, m=32)
    one = net.verify(2, worst=1000, profile=True)
    before = client.run(os.getpid)
    killed = []

    def progress(done: int, total: int) -> None:
        # After the first shard, while both workers are busy with others.
        if done == 1 and not killed:
            pid = sorted(before.values())[0]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    got = dist.audit(net, 2, worst=1000, profile=True, shards=12, client=client, progress=progress)
    assert killed
    assert got.data == one.data
    # The nanny brought a new worker process up in place of the killed one.
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        now = client.run(os.getpid)
        if len(now) == 2 and killed[0] not in now.values():
            break
        time.sleep(0.2)
    assert killed[0] not in client.run(os.getpid).values()


def test_the_audit_shows_its_progress(client, capsys):
    seen = []
    dist.audit(genmat.sobol(20, m=10), 2, shards=3, client=client, progress=lambda d, t: seen.append((d, t)))
    assert seen == [(0, 3), (1, 3), (2, 3), (3, 3)]
    dist.audit(genmat.sobol(20, m=10), 2, shards=2, client=client, progress=True)
    err = capsys.readouterr().err
    assert "audit [" in err and "2/2" in err and "left" in err


def test_the_search_keeps_the_best_seed(client):
    seeds = [1, 2, 3, 4]
    got = dist.search(SPEC, seeds, client=client)
    # Each seed as genmat.solve gives it in this process, ranked by the
    # verifier's merit in its report.
    runs = {s: genmat.solve(SPEC, seed=s) for s in seeds}
    merit = {s: (n.metadata["verified"]["merit"]["primary"], n.metadata["verified"]["merit"]["secondary"]) for s, n in runs.items()}
    best = min(seeds, key=lambda s: (merit[s], s))
    assert got.seed == best
    assert (got.net.matrices == runs[best].matrices).all()
    assert [tuple(r["merit"]) for r in got.seeds] == [merit[s] for s in seeds]


def test_shards_merge_through_the_package_as_through_the_cli(cli, tmp_path):
    net = genmat.sobol(40, m=12)
    parts = [net.verify(2, worst=100, shard=(i, 3)) for i in (1, 2, 3)]
    merged = genmat.merge(parts[::-1])
    assert merged.data == net.verify(2, worst=100).data
    for i, p in enumerate(parts, 1):
        (tmp_path / ("s%d.json" % i)).write_text(__import__("json").dumps(p.data))
    out = cli("merge", *(tmp_path / ("s%d.json" % i) for i in (1, 2, 3)))
    assert __import__("json").loads(out.stdout) == merged.data
    with pytest.raises(genmat.InputError, match="missing 3/3"):
        genmat.merge(parts[:2])


DIRECTIONS = """
construction = "sobol"
m = 12
dims = 40
seed = 3
merit = false

[sobol]
candidates = 16
passes = 2
"""


def test_the_direction_search_on_the_cluster_is_the_one_process_search(client):
    one = genmat.solve(DIRECTIONS)
    seen = []
    got = dist.directions(DIRECTIONS, client=client, tasks=3, progress=lambda d, t: seen.append((d, t)))
    assert got.to_string("joe-kuo") == one.to_string("joe-kuo")
    assert (got.matrices == one.matrices).all()
    assert got.metadata["verified"] == one.metadata["verified"]
    assert seen[0] == (0, 78) and seen[-1] == (78, 78)
    # The search changed Joe–Kuo's numbers somewhere (else equality says
    # little), and another seed gives another table.
    jk = genmat.sobol(40, m=12, rows=one.rows)
    assert got.to_string("joe-kuo") != jk.to_string("joe-kuo")
    assert dist.directions(DIRECTIONS, seed=4, client=client).to_string("joe-kuo") == genmat.solve(DIRECTIONS, seed=4).to_string("joe-kuo")
    # In this process, without a client, the same.
    assert dist.directions(DIRECTIONS, client=None, tasks=2).to_string("joe-kuo") == one.to_string("joe-kuo")
    # On Joe and Kuo's D^(6) (the workers are told the criterion): the
    # one-process table again, and not the t sums' table.
    d6 = DIRECTIONS.replace("passes = 2", 'passes = 2\ncriterion = "d6"')
    on_d6 = genmat.solve(d6)
    assert dist.directions(d6, client=client, tasks=3).to_string("joe-kuo") == on_d6.to_string("joe-kuo")
    assert on_d6.to_string("joe-kuo") != one.to_string("joe-kuo")


def test_the_direction_search_stops_starting_dimensions_at_its_time_limit():
    # A limit that has passed before the first dimension: nothing is
    # searched, so every dimension keeps Joe–Kuo's numbers.
    jk = genmat.sobol(40, m=12, rows=genmat.solve(DIRECTIONS).rows)
    seen = []
    cut = dist.directions(DIRECTIONS, client=None, time_limit=1e-9, progress=lambda d, t: seen.append((d, t)))
    assert (cut.matrices == jk.matrices).all()
    assert seen == [(0, 78)]
    # A limit that is not reached changes nothing.
    assert dist.directions(DIRECTIONS, client=None, time_limit=600).to_string("joe-kuo") == genmat.solve(DIRECTIONS).to_string("joe-kuo")
    for bad in (0, -1, float("nan"), 1e9):
        with pytest.raises(genmat.InputError, match="time limit"):
            dist.directions(DIRECTIONS, client=None, time_limit=bad)


def test_the_direction_search_refuses_what_it_does_not_drive():
    with pytest.raises(genmat.InputError, match="construction"):
        dist.directions(SPEC, client=None)
    with pytest.raises(genmat.InputError, match="scratch"):
        dist.directions(DIRECTIONS.replace("passes = 2", 'start = "scratch"'), client=None)
