"""`genmat.solve` and the exceptions: the command line's nets for the same
spec and seed, whatever the threads; its messages, with file and line;
conflicts as a set; a panic as an exception."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import genmat

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
DEFAULT = os.path.join(ROOT, "constraints", "default.toml")


def test_the_net_is_the_command_line_s_whatever_the_threads(cli, tmp_path):
    out = tmp_path / "cli.json"
    cli("solve", DEFAULT, "--seed", "4", "--threads", "1", "--quiet", "-o", out)
    want = genmat.load(out)
    for threads in (1, 2):
        net = genmat.solve(DEFAULT, seed=4, threads=threads)
        np.testing.assert_array_equal(net.matrices, want.matrices)
    assert net.dim_names == want.dim_names
    assert net.metadata["seed"] == 4 and net.metadata["spec_hash"] == json.loads(out.read_text())["spec_hash"]
    # The report: every hard condition met, checked by the verifier.
    assert all(c["ok"] for c in net.report["conditions"] if c["hard"])
    v = net.verify(max_order=2, spec=DEFAULT)
    assert v.ok and len(v.conditions) == len(net.report["conditions"])


def test_a_spec_is_a_path_text_or_a_dict_alike():
    text = 'base = 2\nm = 8\ndims = ["a", "b", "c"]\nseed = 5\n\n[[net]]\ndims = ["a", "b"]\n'
    d = {"base": 2, "m": 8, "dims": ["a", "b", "c"], "seed": 5, "net": [{"dims": ["a", "b"]}]}
    assert genmat.spec_to_toml(d) == text
    a, b = genmat.solve(text), genmat.solve(d)
    np.testing.assert_array_equal(a.matrices, b.matrices)
    assert a.dim_names == ["a", "b", "c"]
    assert genmat.check_spec(d) == {"base": 2, "m": 8, "dims": ["a", "b", "c"]}


def test_progress_reaches_a_callable_and_its_exception_is_raised():
    seen = []
    genmat.solve(DEFAULT, effort=0.5, progress=seen.append)
    assert seen and {"phase", "block", "n_blocks", "candidates"} <= set(seen[0])

    def stop(p):
        raise KeyError("stop here")

    with pytest.raises(KeyError, match="stop here"):
        genmat.solve(DEFAULT, effort=0.5, progress=stop)


def test_a_progress_line_only_on_a_terminal(capfd):
    # Off a terminal (here) `progress=True` draws nothing, as the command
    # line's bar; the net is the same.
    a = genmat.solve(DEFAULT, effort=0, progress=True)
    b = genmat.solve(DEFAULT, effort=0)
    np.testing.assert_array_equal(a.matrices, b.matrices)
    assert capfd.readouterr().err == ""
    with pytest.raises(genmat.InputError, match="progress"):
        genmat.solve(DEFAULT, effort=0, progress="yes")


@pytest.mark.parametrize(
    "text, line, expected",
    [
        ('base = 2\nm = 8\ndims = 3\ncolour = 3\n', 4, "colour"),
        ('base = 2\nm = 8\ndims = 3\n[[net]]\ndims = [0, 7]\n', 4, "7"),
        ('base = 2\nm = 99\ndims = 3\n', 2, "99"),
        ('base = 2\nm = 8\ndims = 3\n[merit]\npower = "x"\n', 5, "power"),
    ],
)
def test_bad_specs_raise_spec_error_with_file_and_line(cli, tmp_path, text, line, expected):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(genmat.SpecError) as e:
        genmat.solve(path)
    err = e.value
    assert (err.file, err.line, err.exit_code) == (str(path), line, 2), err
    assert expected in err.detail and isinstance(err, ValueError)
    # The command line's message and exit code, word for word.
    out = cli("solve", path, "--quiet", "-o", tmp_path / "o.json", check=False)
    assert out.returncode == 2
    assert str(err) in out.stderr.decode()
    with pytest.raises(genmat.SpecError) as e:
        genmat.solve(text)
    assert (e.value.file, e.value.line) == ("<string>", line)


def test_a_conflict_is_named_as_a_set():
    # Three (0,2)-pairs over three dimensions: any two hold, not all three.
    spec = {"base": 2, "m": 8, "dims": ["a", "b", "c"],
            "net": [{"dims": ["a", "b"]}, {"dims": ["b", "c"]}, {"dims": ["a", "c"]}]}
    with pytest.raises(genmat.Infeasible) as e:
        genmat.solve(spec)
    assert e.value.exit_code == 3 and len(e.value.conditions) == 3, e.value
    assert all("line" in c for c in e.value.conditions)
    assert e.value.reason
    for drop in range(3):
        rest = dict(spec, net=[c for i, c in enumerate(spec["net"]) if i != drop])
        genmat.solve(rest, effort=0)


def test_a_time_limit_raises_time_limit():
    spec = {"m": 12, "dims": list("abcdefgh"), "net": [{"name": "triples", "dims": "all-triples", "t": 2}]}
    with pytest.raises(genmat.TimeLimit) as e:
        genmat.solve(spec, time_limit=0.5)
    assert e.value.exit_code == 4 and "triples" in (e.value.blocking or ""), e.value


def test_bad_options_are_input_errors():
    for kw in ({"threads": 0}, {"effort": -1}, {"time_limit": 0}, {"seed": -1}):
        with pytest.raises((genmat.InputError, OverflowError)):
            genmat.solve(DEFAULT, **kw)


def test_a_panic_is_an_exception_and_the_interpreter_goes_on():
    code = (
        "import genmat, genmat._genmat as g\n"
        "try:\n    g._panic_for_test()\nexcept genmat.InternalError as e:\n    print('caught', e)\n"
        "print(genmat.sobol(2, m=4).points(4).shape)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "caught internal error: genmat panicked: a deliberate panic" in out.stdout and "(4, 2)" in out.stdout


def test_compare_and_explain_answer_as_the_command_line(cli, tmp_path):
    net = genmat.solve(DEFAULT, effort=0)
    net.save(tmp_path / "n.json")
    c = genmat.compare(net, "sobol", max_order=3, prefixes=True)
    want = json.loads(cli("compare", tmp_path / "n.json", "sobol", "--max-order", "3", "--prefixes", "--json").stdout)
    assert c.rows == want["rows"] and c.worse == want["net_is_worse"]
    assert c.regressions == want["regressions"]
    # Against itself: nowhere worse.
    assert not genmat.compare(net, net).worse
    ex = genmat.explain({"base": 2, "m": 10, "dims": 3, "net": [{"dims": [0, 1]}]}, effort=0.3)
    assert len(ex.asks) == 1 and ex.summary


def test_the_progress_line_on_a_terminal():
    # A child whose standard error is a terminal (a pty) sees the line.
    import pty

    code = "import genmat; genmat.solve(%r, effort=2, progress=True)" % DEFAULT
    pid, fd = pty.fork()
    if pid == 0:  # the child
        os.execv(sys.executable, [sys.executable, "-c", code])
    chunks = []
    while True:
        try:
            data = os.read(fd, 4096)
        except OSError:
            break
        if not data:
            break
        chunks.append(data)
    _, status = os.waitpid(pid, 0)
    text = b"".join(chunks).decode(errors="replace")
    assert os.WEXITSTATUS(status) == 0, text
    # tqdm-style: percentage, bar, the pass of the planned ones (effort 2
    # plans 4), the time left.
    assert "block" in text and "%|" in text and "/4, block" in text and "s left" in text, text
    # It stays at 100% when the solve ends.
    assert "100%|" + "#" * 24 + "|" in text and "done" in text, text


def test_the_bar_counts_blocks_and_planned_passes():
    from genmat import _bar_line, _fraction

    seen = []
    genmat.solve(DEFAULT, effort=1, progress=seen.append)
    assert {p["passes_planned"] for p in seen} == {2}
    # The order the solver reports in: every block's hard search, then
    # every block placed, then the passes; a search late in the
    # construction never reads as more than a placement.
    n = seen[0]["n_blocks"]
    search = [dict(seen[0], phase="construct", block=b, column=3, merit=None) for b in range(n)]
    placed = [dict(seen[0], phase="construct", block=b, column=0, merit=(1.0, 2.0)) for b in range(n)]
    order = [_fraction(p, 1.0, None) for p in search + placed]
    assert order == sorted(order) and order[-1] == 1 / 3, order
    fracs = [_fraction(p, 1.0, None) for p in seen]
    assert all(0 < f <= 1 for f in fracs) and fracs == sorted(fracs), fracs
    # The last block of the last planned pass is the whole run.
    last = dict(seen[-1], phase="improve", block=seen[-1]["n_blocks"] - 1, **{"pass": 1})
    assert _fraction(last, 1.0, None) == 1.0
    # Under a time limit the passes are not planned: the bar goes by time.
    timed = []
    genmat.solve(DEFAULT, time_limit=0.5, progress=timed.append)
    assert {p["passes_planned"] for p in timed} == {None}
    assert _fraction(timed[-1], 0.25, 0.5) == 0.5
    line = _bar_line(seen[len(seen) // 2], 2.0, 0.5)
    assert line.startswith("solve  50%|" + "#" * 12 + " " * 12 + "|") and "2.0 s left" in line, line
    assert _bar_line(seen[0], 1.0, None).startswith("solve block 1/")
