"""Shared fixtures: the repository's paths and the `genmat` command line,
the reference every test of points and files is checked against."""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def _cli() -> Path:
    given = os.environ.get("GENMAT_BIN")
    if given:
        return Path(given)
    exe = ROOT / "target" / "release" / "genmat"
    if not exe.exists():
        # A fresh clone: build the command line the package is checked against.
        subprocess.run(
            ["cargo", "build", "--release", "--bin", "genmat"], cwd=ROOT, check=True
        )
    return exe


@pytest.fixture(scope="session")
def cli():
    """Run `genmat ARGS...`; returns the CompletedProcess (stdout bytes)."""
    exe = _cli()

    def run(*args: str, check: bool = True) -> subprocess.CompletedProcess:
        out = subprocess.run([str(exe), *map(str, args)], capture_output=True)
        if check and out.returncode != 0:
            raise AssertionError(
                "genmat %s: exit %d: %s" % (" ".join(map(str, args)), out.returncode, out.stderr.decode())
            )
        return out

    return run


@pytest.fixture(scope="session")
def cli_points(cli):
    """`genmat points ... --format F` read back as an (n, s) array."""

    def points(args, n: int, s: int, dtype) -> np.ndarray:
        dt = np.dtype(dtype)
        fmt = {"float64": "f64le", "float32": "f32le", "uint32": "u32", "uint64": "u64"}[dt.name]
        out = cli("points", *args, "-n", n, "--format", fmt).stdout
        if fmt in ("f64le", "f32le"):
            return np.frombuffer(out, dtype=dt.newbyteorder("<")).reshape(n, s)
        return np.array(out.split(), dtype=np.uint64).astype(dt).reshape(n, s)

    return points


@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    return tmp_path


def pytest_configure(config):
    # scipy's generic engine tests mark some cases for pytest-run-parallel.
    config.addinivalue_line("markers", "thread_unsafe: scipy's mark for pytest-run-parallel")
