"""QMCPy: `Net.to_qmcpy` gives a `qmcpy.DigitalNetB2` over the same
matrices, whose unrandomized points equal `Net.points` bit for bit; a
dnet file genmat writes loads in QMCPy from a path."""

from __future__ import annotations

import os

import numpy as np
import pytest

qmcpy = pytest.importorskip("qmcpy")

import genmat  # noqa: E402


@pytest.fixture(scope="module")
def solved():
    return genmat.solve({"base": 2, "m": 12, "rows": 32, "dims": 5, "seed": 2, "net": [{"dims": [0, 1]}, {"dims": [2, 3, 4], "t": 1}]})


@pytest.mark.parametrize("order", ["natural", "gray"])
def test_qmcpy_gives_the_same_points(solved, order):
    dn = solved.to_qmcpy(order=order)
    assert isinstance(dn, qmcpy.DigitalNetB2)
    np.testing.assert_array_equal(dn.gen_samples(4096), solved.points(4096, order=order))
    # Sobol' too, at 32 digits.
    s = genmat.sobol(8, m=20)
    np.testing.assert_array_equal(s.to_qmcpy(order=order).gen_samples(1 << 14), s.points(1 << 14, order=order))


def test_qmcpy_randomizes_and_keeps_the_net(solved):
    for r in ("shift", "lms", "owen"):
        x = solved.to_qmcpy(randomize=r, seed=7).gen_samples(4096)
        assert x.shape == (4096, 5) and 0 <= x.min() and x.max() < 1
        # Digital shifts and scrambles keep each pair (0,2): 16 x 16 cells hold 16 each.
        cells = np.floor(x[:, 0] * 16) * 16 + np.floor(x[:, 1] * 16)
        assert np.all(np.bincount(cells.astype(int), minlength=256) == 16), r


def test_a_saved_dnet_file_loads_in_qmcpy_from_a_path(solved, in_tmp):
    solved.save("net.txt")  # QMCPy needs the .txt ending
    assert genmat.load("net.txt").matrices.tolist() == solved.matrices.tolist()
    dn = qmcpy.DigitalNetB2(dimension=5, generating_matrices="net.txt", randomize="FALSE", order="RADICAL INVERSE")
    np.testing.assert_array_equal(dn.gen_samples(4096), solved.points(4096))
    # Any path, through genmat.qmcpy_name (QMCPy cannot open an absolute one).
    os.mkdir("sub")
    absolute = os.path.abspath(os.path.join("sub", "other.txt"))
    solved.save(absolute, "dnet")
    os.chdir("sub")
    dn = qmcpy.DigitalNetB2(dimension=5, generating_matrices=genmat.qmcpy_name(absolute), randomize="FALSE", order="GRAY")
    np.testing.assert_array_equal(dn.gen_samples(4096), solved.points(4096, order="gray"))
    with pytest.raises(genmat.InputError):
        genmat.qmcpy_name("net.json")
