"""`Net.points` holds the values of `genmat points`, bit for bit, for
every randomization, value type and order, on any dimensions, from any
start, in bases 2 and 3; and it writes into a given array."""

from __future__ import annotations

import numpy as np
import pytest

import genmat

RANDOMIZATIONS = ["none", "shift", "owen", "owen-exact", "lms", "rotation"]
DTYPES = [np.float64, np.float32, np.uint32, np.uint64]


@pytest.mark.parametrize("randomize", RANDOMIZATIONS)
@pytest.mark.parametrize("dtype", DTYPES)
@pytest.mark.parametrize("order", ["natural", "gray"])
def test_sobol_points_equal_the_command_line(cli_points, randomize, dtype, order):
    n = 1000  # not a power of 2: the CLI takes m = 10 columns
    net = genmat.sobol([0, 1, 2, 5, 7], m=10)
    got = net.points(n, order=order, randomize=randomize, seed=11, dtype=dtype)
    want = cli_points(
        ["--sobol", "--dims", "0,1,2,5,7", "--order", order, "--randomize", randomize, "--seed", "11"],
        n,
        5,
        dtype,
    )
    assert got.dtype == np.dtype(dtype) and got.shape == (n, 5)
    np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("randomize", RANDOMIZATIONS)
def test_64_digit_points_equal_the_command_line(cli_points, randomize):
    # 64 rows: every randomization keeps 64 digits in float64.
    net = genmat.sobol(3, m=12, rows=64)
    got = net.points(4096, randomize=randomize, seed=3)
    want = cli_points(["--sobol", "--dims", "0-2", "--m", "12", "--rows", "64", "--randomize", randomize, "--seed", "3"], 4096, 3, np.float64)
    np.testing.assert_array_equal(got, want)


@pytest.fixture(scope="module")
def base3_file(tmp_path_factory):
    net = genmat.solve({"base": 3, "m": 6, "dims": 4, "seed": 2, "net": [{"dims": [0, 1]}]})
    path = tmp_path_factory.mktemp("b3") / "base3.json"
    net.save(path)
    return path


@pytest.mark.parametrize("randomize", RANDOMIZATIONS)
@pytest.mark.parametrize("order", ["natural", "gray"])
def test_base_3_points_equal_the_command_line(cli_points, base3_file, randomize, order):
    net = genmat.load(base3_file)
    assert net.base == 3 and net.matrices.shape == (4, 6, 6)
    got = net.points(3**6, order=order, randomize=randomize, seed=4)
    want = cli_points([base3_file, "--order", order, "--randomize", randomize, "--seed", "4"], 3**6, 4, np.float64)
    np.testing.assert_array_equal(got, want)


def test_dims_and_skip_select_what_the_command_line_selects(cli_points):
    net = genmat.sobol(8, m=16)
    want = cli_points(["--sobol", "--dims", "6,2,3", "--m", "16", "--randomize", "owen", "--seed", "9"], 5000, 3, np.float32)
    got = net.points(5000, dims=[6, 2, 3], randomize="owen", seed=9, dtype=np.float32)
    np.testing.assert_array_equal(got, want)
    # A selected net keys its dimensions by their numbers in the table.
    sub = net.select([6, 2, 3])
    assert sub.numbers == [6, 2, 3]
    np.testing.assert_array_equal(sub.points(5000, randomize="owen", seed=9, dtype=np.float32), want)
    # Points from any start are the tail of the stream from 0.
    for skip in (1, 17, 4096, 4999):
        for order in ("natural", "gray"):
            full = net.points(5000, dims=[6, 2, 3], order=order, randomize="lms", seed=2)
            part = net.points(5000 - skip, dims=[6, 2, 3], order=order, randomize="lms", seed=2, skip=skip)
            np.testing.assert_array_equal(part, full[skip:])
    # An int is the first dimensions.
    np.testing.assert_array_equal(net.points(8, dims=2), net.points(8, dims=[0, 1]))


def test_points_fill_a_given_array_and_refuse_a_wrong_one():
    net = genmat.sobol(4, m=12)
    out = np.full((4096, 4), -1.0)
    got = net.points(4096, out=out)
    assert got is out
    np.testing.assert_array_equal(out, net.points(4096))
    for bad in (np.zeros((4096, 3)), np.zeros((4096, 4), dtype=np.float32), np.zeros((4, 4096)).T):
        with pytest.raises(genmat.InputError):
            net.points(4096, out=bad)
    with pytest.raises(genmat.InputError, match="4097"):
        net.points(1, skip=4096)
    with pytest.raises(genmat.InputError, match="dtype"):
        net.points(4, dtype=np.int8)
    with pytest.raises(genmat.InputError, match="randomize"):
        net.points(4, randomize="scramble")
    assert net.points(0).shape == (0, 4)


def test_points_do_not_depend_on_the_threads(cli):
    # The fill is parallel in parts; a single-threaded command line run
    # (RAYON_NUM_THREADS=1) gives the same bytes.
    import os
    import subprocess

    net = genmat.sobol(6, m=18, rows=64)
    got = net.points(1 << 18, randomize="owen", seed=5)
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    from conftest import _cli

    out = subprocess.run(
        [str(_cli()), "points", "--sobol", "--dims", "0-5", "--m", "18", "--rows", "64", "-n", str(1 << 18),
         "--randomize", "owen", "--seed", "5", "--format", "f64le"],
        capture_output=True, env=env, check=True,
    ).stdout
    np.testing.assert_array_equal(got, np.frombuffer(out, dtype="<f8").reshape(-1, 6))


def test_unseeded_randomizations_differ_and_seeded_ones_repeat():
    net = genmat.sobol(2, m=8)
    a, b = net.points(256, randomize="owen"), net.points(256, randomize="owen")
    assert not np.array_equal(a, b)
    np.testing.assert_array_equal(net.points(256, randomize="owen", seed=1), net.points(256, randomize="owen", seed=1))
