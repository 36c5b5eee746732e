"""`genmat.qmc.Engine` passes scipy's own generic engine tests
(`QMCEngineTests` from scipy's test suite), equals scipy's unscrambled
Sobol' in scipy's order, and works with scipy's tools."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("scipy")
from scipy.stats import qmc  # noqa: E402
from scipy.stats.tests.test_qmc import QMCEngineTests  # noqa: E402

import genmat  # noqa: E402
from genmat.qmc import Engine  # noqa: E402

# QMCEngineTests seeds engines with this integer.
SCIPY_SEED = 170382760648021597650530316304495310428


class TestGenmatEngine(QMCEngineTests):
    qmce = Engine
    can_scramble = True
    # Sobol' in Gray order (Joe–Kuo 2010), as scipy's own test has it.
    unscramble_nd = np.array(
        [[0.0, 0.0], [0.5, 0.5], [0.75, 0.25], [0.25, 0.75],
         [0.375, 0.375], [0.875, 0.875], [0.625, 0.125], [0.125, 0.625]]
    )
    # `genmat points --sobol --dims 0-1 -n 8 --order gray --randomize owen
    # --seed 12984206012623677298`: the seed is the first 64-bit draw of
    # numpy.random.default_rng(SCIPY_SEED) (test_scramble_reference
    # checks both).
    scramble_nd = np.array(
        [[0.6980375558821201, 0.07301230946169347],
         [0.4585877626155108, 0.7383340404636637],
         [0.044069811784422055, 0.3837435706901961],
         [0.9171395766603467, 0.8665972186618675],
         [0.7520699981424821, 0.36404347508945734],
         [0.16302324739946447, 0.9018886058413643],
         [0.28064702831720184, 0.20945090098450786],
         [0.6047397136259463, 0.5946827745389653]]
    )


def test_scramble_reference(cli_points):
    seed = int(np.random.default_rng(SCIPY_SEED).integers(0, 2**64, dtype=np.uint64))
    assert seed == 12984206012623677298
    want = cli_points(["--sobol", "--dims", "0-1", "--order", "gray", "--randomize", "owen", "--seed", str(seed)], 8, 2, np.float64)
    np.testing.assert_array_equal(TestGenmatEngine.scramble_nd, want)
    np.testing.assert_array_equal(Engine(2, seed=SCIPY_SEED).random(8), want)


@pytest.mark.parametrize("d", [1, 2, 7, 40, 1111])
def test_unscrambled_joe_kuo_equals_scipy_s_sobol(d):
    n = 4096 if d < 1000 else 256
    ours = Engine(d, scramble=False)
    theirs = qmc.Sobol(d, scramble=False)
    np.testing.assert_array_equal(ours.random(n), theirs.random(n))
    # And after fast-forwarding both.
    ours.fast_forward(1000)
    theirs.fast_forward(1000)
    np.testing.assert_array_equal(ours.random(64), theirs.random(64))


def test_the_last_joe_kuo_dimension_is_there():
    e = Engine(21201, scramble=False)
    x = e.random_base2(3)
    assert x.shape == (8, 21201)
    # Each coordinate of the first 2^k Sobol' points is the 2^k midpoints.
    np.testing.assert_array_equal(np.sort(x[:, -1]), np.arange(8) / 8)


def test_a_designed_net_is_an_engine_with_scipy_s_tools():
    net = genmat.solve({"base": 2, "m": 12, "dims": 4, "seed": 1, "net": [{"dims": [0, 1]}, {"dims": [2, 3]}]})
    e = Engine(4, net=net, scramble=False)
    x = e.random_base2(12)
    np.testing.assert_array_equal(x, net.points(4096, order="gray"))
    # A (0,2)-sequence pair: every dyadic 2^a x 2^(k-a) box holds one point.
    for k in range(1, 13):
        for a in range(k + 1):
            cells = (np.floor(x[: 2**k, 0] * 2**a) * 2 ** (k - a) + np.floor(x[: 2**k, 1] * 2 ** (k - a))).astype(int)
            assert len(set(cells)) == 2**k, (k, a)
    assert qmc.discrepancy(x) < qmc.discrepancy(np.random.default_rng(0).random((4096, 4)))
    box = qmc.scale(Engine(4, net=net, seed=3).random(16), [-2] * 4, [3] * 4)
    assert box.min() >= -2 and box.max() < 3
    ints = Engine(4, net=net, seed=3).integers([0] * 4, u_bounds=[10] * 4, n=64)
    assert ints.shape == (64, 4) and ints.min() >= 0 and ints.max() < 10
    with pytest.raises(genmat.InputError):
        Engine(5, net=net)


def test_scrambled_engines_match_points_from_the_same_seed():
    e = Engine(3, seed=np.random.default_rng(5))
    a = e.random(100)
    b = e.random(28)
    full = genmat.sobol(3, m=32).points(128, order="gray", randomize="owen", seed=e._seed)
    np.testing.assert_array_equal(np.vstack([a, b]), full)
    assert e.num_generated == 128
