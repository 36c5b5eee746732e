"""``genmat.qmc.Engine``: a ``scipy.stats.qmc.QMCEngine`` over a genmat
net, or over Joe–Kuo Sobol' (any d up to 21201) when none is given."""

from __future__ import annotations

import os
from typing import Any, Optional, Union

import numpy as np
from scipy.stats import qmc as _qmc

from . import InputError, Net, load, sobol


class Engine(_qmc.QMCEngine):
    """A scipy QMC engine drawing the points of a digital net.

    ``net``: a :class:`genmat.Net`, a matrix file, or None for Joe–Kuo
    Sobol' with ``d`` dimensions (m = 32, the first 2^32 points). With a
    net, ``d`` must be at most its dimensions (the first ``d`` are used).
    ``scramble``: Owen scrambling (hash based), seeded by one 64-bit draw
    from ``seed`` (anything ``numpy.random.default_rng`` takes, as in
    scipy); ``reset`` keeps it. ``order``: ``"gray"`` (scipy's order, the
    default) or ``"natural"``. ``optimization``: scipy's ``"random-cd"``
    or ``"lloyd"``.

    With ``net=None`` and ``scramble=False`` the points equal
    ``scipy.stats.qmc.Sobol(d, scramble=False)``'s.
    """

    def __init__(
        self,
        d: int,
        *,
        net: Union[None, Net, str, "os.PathLike[str]"] = None,
        scramble: bool = True,
        seed: Any = None,
        optimization: Optional[str] = None,
        order: str = "gray",
    ) -> None:
        if not np.issubdtype(type(d), np.integer) or d < 0:
            raise ValueError("d must be a non-negative integer value")
        if hasattr(_qmc.QMCEngine, "_initialize"):
            super()._initialize(int(d), optimization=optimization, rng=seed)
        else:
            # scipy before 1.15 (the last for CPython 3.9 is 1.13) sets
            # its state in ``__init__``, with ``seed``.
            super().__init__(int(d), optimization=optimization, seed=seed)
        if net is None:
            self._net: Optional[Net] = sobol(int(d), m=32) if d > 0 else None
        else:
            full = net if isinstance(net, Net) else load(net)
            if d > full.s:
                raise InputError("d = %d: the net has %d dimensions" % (d, full.s))
            self._net = full.select(int(d)) if d > 0 else None
        if order not in ("gray", "natural"):
            raise InputError("order %r: expected 'gray' or 'natural'" % (order,))
        self._order = order
        self.scramble = bool(scramble)
        self._seed = int(self.rng.integers(0, 2**64, dtype=np.uint64)) if scramble else 0
        self._init_quad = {"d": d, "net": net, "scramble": True, "order": order}

    @property
    def net(self) -> Optional[Net]:
        """The net the points come from (None when d = 0)."""
        return self._net

    def _random(self, n: int = 1, *, workers: int = 1) -> np.ndarray:
        if self._net is None or n == 0:
            return np.empty((n, self.d))
        return self._net.points(
            n,
            skip=self.num_generated,
            order=self._order,
            randomize="owen" if self.scramble else "none",
            seed=self._seed,
        )

    @property
    def base(self) -> int:
        """The net's base (2 for Sobol')."""
        return 2 if self._net is None else self._net.base

    def random_base(self, m: int) -> np.ndarray:
        """Draw b^m points, where b is the net's base: the net property
        holds for the first b^k points of a net, and for each run of b^k
        after them, so ``num_generated + b^m`` must be a power of b."""
        b = self.base
        n = b ** int(m)
        total = self.num_generated + n
        p = 1
        while p < total:
            p *= b
        if p != total:
            raise ValueError(
                "The net property of the points needs a power of the base %d: "
                "%d points were drawn before, and %d + %d^%d = %d is not one. "
                "Engine.random() draws any number." % (b, self.num_generated, self.num_generated, b, m, total)
            )
        return self.random(n)

    def random_base2(self, m: int) -> np.ndarray:
        """Draw 2^m points (base-2 nets), as ``scipy.stats.qmc.Sobol``:
        ``num_generated + 2^m`` must be a power of 2."""
        if self.base != 2:
            raise ValueError("random_base2: the net is base %d; use random_base(m)" % self.base)
        return self.random_base(m)

    def reset(self) -> "Engine":
        super().reset()
        return self

    def fast_forward(self, n: int) -> "Engine":
        self.num_generated += int(n)
        return self
