"""genmat: design, verify and sample generator matrices of digital nets
(Sobol'-like quasi-Monte Carlo point sets), from numpy.

The package is a thin layer over the genmat Rust library: the same
solver, verifier, readers, writers and point fills as the ``genmat``
command line, and the same values bit for bit.

>>> import genmat
>>> net = genmat.sobol(4, m=10)
>>> x = net.points(1024, randomize="owen", seed=7)
>>> x.shape
(1024, 4)
"""

from __future__ import annotations

import json
import os
import secrets
import sys
import time
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _genmat
from ._spec import SpecLike, read_text, spec_text, spec_to_toml
from .errors import (
    CheckFailed,
    FileError,
    GenmatError,
    InputError,
    Infeasible,
    InternalError,
    SpecError,
    TimeLimit,
)

__version__: str = _genmat.__version__

__all__ = [
    "Net",
    "Verification",
    "Comparison",
    "Explanation",
    "solve",
    "sobol",
    "load",
    "loads",
    "from_matrices",
    "compare",
    "merge",
    "explain",
    "check_spec",
    "spec_to_toml",
    "qmcpy_name",
    "GenmatError",
    "InputError",
    "SpecError",
    "Infeasible",
    "TimeLimit",
    "CheckFailed",
    "FileError",
    "InternalError",
]

#: The randomizations of ``Net.points`` (those of ``genmat points --randomize``).
RANDOMIZATIONS = ("none", "shift", "owen", "owen-exact", "lms", "rotation")

_DTYPES = {
    np.dtype(np.float64): "f64le",
    np.dtype(np.float32): "f32le",
    np.dtype(np.uint32): "u32",
    np.dtype(np.uint64): "u64",
}

# File name endings ``Net.save`` reads a format from.
_EXTENSIONS = {
    ".json": "json",
    ".dnet": "dnet",
    ".txt": "dnet",
    ".c": "c",
    ".h": "c",
    ".rs": "rust",
}


def _seed64(seed: Optional[int]) -> int:
    if seed is None:
        return secrets.randbits(64)
    seed = int(seed)
    if not 0 <= seed < 2**64:
        raise InputError("seed = %d: expected 0 to 2^64 - 1" % seed)
    return seed


class Net:
    """A digital net: one generator matrix per dimension over GF(b).

    ``base`` b, ``m`` columns (b^m points), ``rows`` digits per
    coordinate, ``s`` dimensions, ``dim_names`` (the spec's or the file's
    names, else ``"0"``, ``"1"``, ...). Build one with :func:`solve`,
    :func:`sobol` or :func:`load`.
    """

    __slots__ = ("_raw", "report")

    def __init__(self, raw: Any, report: Optional[Dict[str, Any]] = None) -> None:
        self._raw = raw
        #: For a solved net: the conditions, merit, warnings and statistics
        #: of the solve (``genmat solve --report-json``); else ``None``.
        self.report = report

    # -- shape -------------------------------------------------------------

    @property
    def base(self) -> int:
        """The prime base b."""
        return self._raw.base

    @property
    def m(self) -> int:
        """Columns of each matrix: the net has b^m points."""
        return self._raw.m

    @property
    def rows(self) -> int:
        """Rows of each matrix: digits per coordinate."""
        return self._raw.rows

    @property
    def s(self) -> int:
        """Dimensions."""
        return self._raw.s

    @property
    def dim_names(self) -> List[str]:
        """A name per dimension: the spec's or file's, else its index."""
        names = self._raw.names
        return list(names) if names is not None else [str(i) for i in range(self.s)]

    @property
    def numbers(self) -> List[int]:
        """The number of each dimension in the table or file it came from
        (``sobol([2, 5])`` has numbers 2 and 5): randomizations are keyed
        by it, as ``genmat points`` keys them."""
        return list(self._raw.numbers)

    @property
    def matrices(self) -> np.ndarray:
        """The generator matrices. Base 2: an (s, m) uint64 array of
        columns, left-aligned (bit 63 is row 0, the 1/2 digit; column c
        multiplies digit c of the point index). Other bases: an
        (s, rows, m) uint32 array of digits, ``[j, k, c]`` = row k,
        column c of dimension j."""
        if self.base == 2:
            return self._raw.columns_msb()
        return self._raw.digits()

    @property
    def metadata(self) -> Dict[str, Any]:
        """Provenance written with the net (seed, spec hash, source, the
        verified summary)."""
        return json.loads(self._raw.meta_json)

    def __repr__(self) -> str:
        return "Net(base=%d, m=%d, rows=%d, s=%d)" % (self.base, self.m, self.rows, self.s)

    def __len__(self) -> int:
        return self.base**self.m

    # -- selection -----------------------------------------------------------

    def _dims(self, dims: Union[None, int, Sequence[int]]) -> List[int]:
        if dims is None:
            return list(range(self.s))
        if isinstance(dims, (int, np.integer)):
            k = int(dims)
            if not 0 <= k <= self.s:
                raise InputError("dims = %d: the net has %d dimensions" % (k, self.s))
            return list(range(k))
        out = [int(d) for d in dims]
        for d in out:
            if not 0 <= d < self.s:
                raise InputError(
                    "dimension %d: the net has %d (0 to %d)" % (d, self.s, self.s - 1)
                )
        return out

    def select(self, dims: Union[int, Sequence[int]]) -> "Net":
        """The net on ``dims`` (a list of indices, or a count: the first
        ones), keyed and named as in this one."""
        return Net(self._raw.select(self._dims(dims)))

    def truncated(self, m: Optional[int] = None, rows: Optional[int] = None) -> "Net":
        """The first ``m`` columns (the first b^m points) and ``rows`` rows."""
        return Net(
            self._raw.truncated(self.m if m is None else m, self.rows if rows is None else rows),
            self.report,
        )

    # -- points --------------------------------------------------------------

    def points(
        self,
        n: int,
        *,
        dims: Union[None, int, Sequence[int]] = None,
        order: str = "natural",
        randomize: str = "none",
        seed: Optional[int] = None,
        dtype: Any = np.float64,
        skip: int = 0,
        out: Optional[np.ndarray] = None,
    ) -> np.ndarray:
        """Points ``skip .. skip + n`` of the net, shape (n, len(dims)).

        ``order``: ``"natural"`` (point i is the net's point of index i) or
        ``"gray"`` (scipy's order). ``randomize``: none, shift (digital
        shift), owen (nested uniform scrambling, hash based in base 2),
        owen-exact, lms (linear matrix scrambling + shift) or rotation
        (Cranley–Patterson); each dimension keyed by its number
        (:attr:`numbers`) and ``seed`` — ``seed=None`` draws a fresh one.
        ``dtype``: float64, float32 (values below 1, never rounded up),
        uint32 or uint64 (``floor(x * 2^32)`` / ``floor(x * 2^64)``).

        The values are those of ``genmat points --format f64le`` (f32le,
        u32, u64) with the same ``--order``, ``--randomize`` and ``--seed``,
        bit for bit. They are written straight into ``out`` when given (a
        C-contiguous, writeable array of that shape and dtype), with the
        GIL released, in parallel on the library's threads.
        """
        dt = np.dtype(dtype)
        if dt not in _DTYPES:
            raise InputError(
                "dtype %s: expected float64, float32, uint32 or uint64" % dt
            )
        if order not in ("natural", "gray"):
            raise InputError("order %r: expected 'natural' or 'gray'" % (order,))
        if randomize not in RANDOMIZATIONS:
            raise InputError(
                "randomize %r: expected one of %s" % (randomize, ", ".join(RANDOMIZATIONS))
            )
        n = int(n)
        skip = int(skip)
        if n < 0 or skip < 0:
            raise InputError("n = %d, skip = %d: expected counts of 0 or more" % (n, skip))
        chosen = self._dims(dims)
        shape = (n, len(chosen))
        if out is None:
            out = np.empty(shape, dtype=dt)
        else:
            if not isinstance(out, np.ndarray):
                raise InputError("out: expected a numpy array")
            if out.shape != shape or out.dtype != dt:
                raise InputError(
                    "out: expected shape %s and dtype %s, got %s and %s"
                    % (shape, dt, out.shape, out.dtype)
                )
            if not out.flags.c_contiguous or not out.flags.writeable:
                raise InputError("out: expected a C-contiguous, writeable array")
        if n == 0 or not chosen:
            if skip + n > len(self):
                raise InputError(
                    "points %d to %d requested, but the net has %d" % (skip, skip + n, len(self))
                )
            return out
        self._raw.fill(out, chosen, skip, order, randomize, _seed64(seed))
        return out

    # -- files ---------------------------------------------------------------

    def to_string(self, format: str = "json", *, symbol: Optional[str] = None) -> str:
        """The net as ``genmat export --to FORMAT`` writes it: json, dnet,
        matbuilder, latnet-explicit, joe-kuo (Sobol' matrices), c or rust (``symbol``: the C/Rust
        prefix)."""
        return self._raw.to_string(format, symbol)

    def save(
        self,
        path: Union[str, "os.PathLike[str]"],
        format: Optional[str] = None,
        *,
        symbol: Optional[str] = None,
    ) -> None:
        """Write the net to ``path`` (complete or not at all: a temporary
        file is renamed over it). ``format`` defaults from the name:
        ``.json``, ``.dnet`` or ``.txt`` (dnet, the name QMCPy needs),
        ``.c`` / ``.h``, ``.rs``."""
        path = os.fspath(path)
        if format is None:
            ext = os.path.splitext(path)[1].lower()
            if ext not in _EXTENSIONS:
                raise InputError(
                    "%s: cannot tell the format from the name: pass format= "
                    "(json, dnet, matbuilder, latnet-explicit, joe-kuo, c or rust)" % path
                )
            format = _EXTENSIONS[ext]
        self._raw.save(path, format, symbol)

    # -- quality -------------------------------------------------------------

    def verify(
        self,
        max_order: int = 3,
        prefixes: bool = False,
        spec: Optional[SpecLike] = None,
        *,
        worst: int = 10,
        threads: Optional[int] = None,
        profile: bool = False,
        shard: Optional[Tuple[int, int]] = None,
    ) -> "Verification":
        """Exact t-values: of the whole net, of every projection up to
        ``max_order`` (max and sum per order, the ``worst`` ones listed),
        of every prefix with ``prefixes``, and each condition of ``spec``
        (``genmat verify --json``). ``profile``: per order, max and sum of
        t at every prefix size, the count per t and the worst t of each
        dimension (``--profile``). ``shard=(i, n)``: shard i of n only (i
        from 1), for :func:`merge` (``--shard I/N``)."""
        given = spec_text(spec) if spec is not None else None
        if shard is not None:
            shard = (int(shard[0]), int(shard[1]))
        data = json.loads(
            self._raw.verify(int(max_order), bool(prefixes), int(worst), threads, given, bool(profile), shard)
        )
        return Verification(data)

    # -- other libraries -----------------------------------------------------

    def to_qmcpy(self, randomize: str = "none", *, order: str = "natural", seed: Optional[int] = None) -> Any:
        """A ``qmcpy.DigitalNetB2`` over the same matrices (base 2): its
        unrandomized points equal :meth:`points` bit for bit in natural
        (``"RADICAL INVERSE"``) and Gray order. ``randomize``: none, shift,
        lms (QMCPy's ``"LMS DS"``), owen (``"NUS"``), or a QMCPy name.
        QMCPy draws its own randomizations, so randomized points differ
        from genmat's."""
        import qmcpy

        if self.base != 2:
            raise InputError("to_qmcpy: QMCPy's DigitalNetB2 is base 2; this net is base %d" % self.base)
        names = {"none": "FALSE", "shift": "DS", "lms": "LMS DS", "owen": "NUS"}
        qr = names.get(randomize, randomize)
        qorder = {"natural": "RADICAL INVERSE", "gray": "GRAY"}.get(order)
        if qorder is None:
            raise InputError("order %r: expected 'natural' or 'gray'" % (order,))
        r = min(self.rows, 63)
        cols = self.matrices >> np.uint64(64 - r)
        if int(cols.max()) < 2 ** (r - 1):
            raise InputError(
                "to_qmcpy: no column sets row 0, so QMCPy would read the matrices with fewer "
                "digits than they have; save as dnet and load that file instead"
            )
        return qmcpy.DigitalNetB2(
            dimension=self.s,
            generating_matrices=np.ascontiguousarray(cols, dtype=np.uint64),
            msb=True,
            randomize=qr,
            order=qorder,
            t=r,
            seed=seed,
        )


class _Result:
    """A report: its JSON object as ``data``, and keys as attributes."""

    def __init__(self, data: Dict[str, Any]) -> None:
        self.data = data

    def __getitem__(self, key: str) -> Any:
        return self.data[key]

    def __repr__(self) -> str:
        return "%s(%s)" % (type(self).__name__, ", ".join(sorted(self.data)))


def _by_order(d: Optional[Dict[str, Any]]) -> Dict[int, int]:
    return {int(k): int(v) for k, v in (d or {}).items()}


class Verification(_Result):
    """What :meth:`Net.verify` found (``genmat verify --json``)."""

    @property
    def t(self) -> Optional[int]:
        """The t-value of the whole net (None when skipped for size)."""
        return self.data.get("t")

    @property
    def max_t(self) -> Dict[int, int]:
        """Largest t per projection order."""
        return _by_order(self.data.get("max_t_by_order"))

    @property
    def sum_t(self) -> Dict[int, int]:
        """Sum of t per projection order."""
        return _by_order(self.data.get("sum_t_by_order"))

    @property
    def worst(self) -> List[Tuple[Tuple[int, ...], int]]:
        """The worst projections, ``((dims...), t)``, worst first."""
        ps = [(tuple(p["dims"]), int(p["t"])) for p in self.data.get("projections", [])]
        return sorted(ps, key=lambda p: (-p[1], len(p[0]), p[0]))

    @property
    def prefixes(self) -> Optional[List[Tuple[int, Optional[int]]]]:
        """With ``prefixes=True``: ``(k, t)`` for the first b^k points."""
        p = self.data.get("prefixes")
        return None if p is None else [(int(x["m"]), x["t"]) for x in p]

    @property
    def conditions(self) -> List[Dict[str, Any]]:
        """With a spec: every condition, whether it holds and its t."""
        return list(self.data.get("constraints", []))

    @property
    def ok(self) -> bool:
        """With a spec: every hard condition holds and every fixed matrix is
        kept. Without one: True."""
        return bool(self.data.get("hard_ok", True))


    @property
    def profile(self) -> Optional[Dict[int, Dict[str, List[int]]]]:
        """With ``profile=True``: per order, ``max_t`` and ``sum_t`` at every
        prefix size k = 1..m (index k - 1), ``histogram`` (projections per
        t at m) and ``worst_by_dim``."""
        p = self.data.get("profile")
        return None if p is None else {int(q): v for q, v in p.items()}


def merge(shards: Sequence[Union["Verification", Dict[str, Any], str]]) -> Verification:
    """The shards of one sharded verification (``Net.verify(shard=...)``,
    ``genmat verify --shard I/N --json``), merged exactly into what the
    unsharded run gives (``genmat merge``)."""
    texts = []
    for s in shards:
        if isinstance(s, Verification):
            s = s.data
        texts.append(s if isinstance(s, str) else json.dumps(s))
    return Verification(json.loads(_genmat.merge(texts)))


class Comparison(_Result):
    """What :func:`compare` found (``genmat compare --json``)."""

    @property
    def rows(self) -> List[Dict[str, Any]]:
        """Per order and prefix k: the net's and the baseline's max and sum
        of t, and how many projections are better, equal, worse."""
        return list(self.data["rows"])

    @property
    def worse(self) -> bool:
        """Whether the net's max or sum is above the baseline's anywhere."""
        return bool(self.data["net_is_worse"])

    @property
    def regressions(self) -> List[Dict[str, Any]]:
        """The projections whose t exceeds the baseline's most."""
        return list(self.data["regressions"])


class Explanation(_Result):
    """What :func:`explain` found (``genmat explain --json``): the merit as
    written, and per hard condition (``asks``) what dropping it and
    loosening it change; ``summary`` is the closing sentence."""

    @property
    def asks(self) -> List[Dict[str, Any]]:
        return list(self.data["asks"])

    @property
    def summary(self) -> str:
        return str(self.data["summary"])


# -- progress ---------------------------------------------------------------


def _fraction(p: Dict[str, Any], elapsed: float, time_limit: Optional[float]) -> Optional[float]:
    """How far a solve is, 0 to 1: by the time limit when there is one,
    else by blocks and the planned passes (construction counts as one
    pass); None when neither is known."""
    if time_limit:
        return min(1.0, elapsed / time_limit)
    planned = p.get("passes_planned")
    if planned is None:
        return None
    n_blocks = max(1, int(p["n_blocks"]))
    within = (int(p["block"]) + 1) / n_blocks
    if p["phase"] != "construct":
        done = 1 + int(p["pass"]) + within
    elif int(p.get("column") or 0) > 0:
        # The hard searches of every block come first ...
        done = 0.5 * within
    elif p.get("merit") is None:
        # ... (a direction search's dimensions are its whole construction)
        done = within
    else:
        # ... then each block is placed.
        done = 0.5 + 0.5 * within
    return min(1.0, done / (1 + int(planned)))


class _Bar:
    """A tqdm-style bar on a terminal's standard error: percentage, bar,
    where the solve is (block, pass of the planned ones), the time spent
    and left, the merit so far. It stays at 100% when the solve ends, and
    is cleared when it fails."""

    def __init__(self, time_limit: Optional[float]) -> None:
        self.time_limit = time_limit
        self.start = time.monotonic()
        self.last: Optional[Dict[str, Any]] = None
        self.high = 0.0

    def __call__(self, p: Dict[str, Any]) -> None:
        self.last = p
        elapsed = time.monotonic() - self.start
        frac = _fraction(p, elapsed, self.time_limit)
        if frac is not None:
            # A bar never goes back.
            frac = self.high = max(self.high, frac)
        self._draw(_bar_line(p, elapsed, frac))

    def _draw(self, line: str) -> None:
        sys.stderr.write("\r\x1b[K" + line)
        sys.stderr.flush()

    def close(self, ok: bool) -> None:
        if ok and self.last is not None:
            elapsed = time.monotonic() - self.start
            self._draw(_bar_line(self.last, elapsed, 1.0) + "\n")
        else:
            self._draw("")


def _bar(time_limit: Optional[float] = None) -> Optional[_Bar]:
    """The bar of ``progress=True``; None off a terminal."""
    if not sys.stderr.isatty():
        return None
    return _Bar(time_limit)


def _bar_line(p: Dict[str, Any], elapsed: float, frac: Optional[float], width: int = 24) -> str:
    """One line of the solve's bar (what :func:`_bar` draws)."""
    if p["phase"] == "construct":
        what = "block %d/%d" % (p["block"] + 1, p["n_blocks"])
    else:
        planned = p.get("passes_planned")
        of = "/%d" % planned if planned else ""
        what = "pass %d%s, block %d/%d" % (p["pass"] + 1, of, p["block"] + 1, p["n_blocks"])
    merit = p.get("merit")
    extra = ", merit %.1f / %.1f" % tuple(merit) if merit else ""
    if frac is None:
        return "solve %s, %.1f s%s" % (what, elapsed, extra)
    fill = int(round(width * frac))
    if frac >= 1:
        left = "done"
    elif frac > 0:
        left = "%.1f s left" % (elapsed * (1 - frac) / frac)
    else:
        left = "-"
    return "solve %3d%%|%s%s| %s, %.1f s, %s%s" % (100 * frac, "#" * fill, " " * (width - fill), what, elapsed, left, extra)


# -- functions --------------------------------------------------------------


def solve(
    spec: SpecLike,
    *,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    time_limit: Optional[float] = None,
    effort: Optional[float] = None,
    progress: Union[None, bool, Callable[[Dict[str, Any]], None]] = None,
) -> Net:
    """Design a net for ``spec`` (a path, TOML text or a dict), as
    ``genmat solve``: the same net for the same seed, whatever the
    threads. ``progress``: a callable given a dict (phase, block,
    n_blocks, pass, passes_planned, column, restarts, candidates, merit)
    at most every 0.1 s from the solver, or ``True`` for a tqdm-style bar
    on a terminal's standard error (percentage by the planned passes, or
    by the time limit; time spent and left).

    Without ``time_limit`` the planned passes run, within the command
    line's cap (600 s). Ctrl-C is seen when the solve returns.

    Raises :class:`SpecError` (file, line), :class:`Infeasible` (reason,
    conditions), :class:`TimeLimit`.
    """
    text, source = spec_text(spec)
    callback: Optional[Callable[[Dict[str, Any]], None]]
    bar: Optional[_Bar] = None
    if progress is True:
        callback = bar = _bar(None if time_limit is None else float(time_limit))
    elif progress is None or progress is False:
        callback = None
    elif callable(progress):
        callback = progress
    else:
        raise InputError("progress: expected None, True or a callable")
    ok = False
    try:
        raw, report = _genmat.solve(
            text,
            source,
            None if seed is None else int(seed),
            threads,
            None if time_limit is None else float(time_limit),
            1.0 if effort is None else float(effort),
            callback,
        )
        ok = True
    finally:
        if bar is not None:
            bar.close(ok)
    return Net(raw, json.loads(report))


def sobol(dims: Union[int, Sequence[int]], m: int = 32, rows: Optional[int] = None) -> Net:
    """Joe–Kuo Sobol' (new-joe-kuo-6.21201, 21201 dimensions): ``dims`` a
    count (the first ones) or a list of 0-based dimensions; ``m``
    columns; ``rows`` digits (default max(m, 32))."""
    if isinstance(dims, (int, np.integer)):
        chosen = list(range(int(dims)))
    else:
        chosen = [int(d) for d in dims]
    if rows is None:
        rows = min(max(int(m), 32), 64)
    return Net(_genmat.sobol(chosen, int(m), int(rows)))


def from_matrices(matrices: Any, base: int = 2, *, rows: Optional[int] = None) -> Net:
    """A net from generator matrices given as arrays, in the layout of
    :attr:`Net.matrices`: base 2, an (s, m) array of left-aligned uint64
    columns (bit 63 is row 0), with ``rows`` rows (default: down to the
    lowest set bit, at least m); another base, an (s, rows, m) array of
    digits. ``genmat.from_matrices(net.matrices, rows=net.rows)`` is
    ``net`` again; anyone's matrices can then be verified, compared,
    sampled and saved."""
    base = int(base)
    if base == 2:
        cols = np.asarray(matrices)
        if cols.ndim != 2:
            raise InputError("matrices: expected an (s, m) array of base-2 columns, got shape %s" % (cols.shape,))
        if cols.dtype.kind not in "ui" or (cols.dtype.kind == "i" and cols.size and cols.min() < 0):
            raise InputError("matrices: expected unsigned integer columns, got %s" % cols.dtype)
        cols = cols.astype(np.uint64)
        if rows is None:
            nonzero = cols[cols != 0]
            low = int(min((int(c) & -int(c)).bit_length() for c in nonzero.tolist())) if nonzero.size else 64
            rows = max(cols.shape[1], 65 - low)
        return Net(_genmat.from_columns_msb(cols.tolist(), int(rows)))
    digits = np.asarray(matrices)
    if digits.ndim != 3:
        raise InputError("matrices: expected an (s, rows, m) array of digits in base %d, got shape %s" % (base, digits.shape))
    if digits.size and (digits.min() < 0 or digits.max() >= base):
        raise InputError("matrices: every digit must be 0 to %d" % (base - 1))
    return Net(_genmat.from_digits(digits.astype(np.uint32).tolist(), base))


def loads(text: str, format: Optional[str] = None, *, base: Optional[int] = None, source: str = "<string>") -> Net:
    """A net from a matrix table's text (json, dnet, matbuilder, latnet,
    latnet-explicit, joe-kuo or cmx; detected from the content)."""
    return Net(_genmat.loads(text, source, format, base))


def load(path: Union[str, "os.PathLike[str]"], format: Optional[str] = None, *, base: Optional[int] = None) -> Net:
    """A net from a matrix file (any format ``genmat verify`` reads,
    detected from the content unless ``format`` is given; ``base`` for
    MatBuilder files without a header). Joe–Kuo direction numbers give
    m = 32 (or the file's) columns and every dimension."""
    path = os.fspath(path)
    return Net(_genmat.loads(read_text(path), path, format, base))


def compare(
    net: Net,
    baseline: Union[str, Net] = "sobol",
    max_order: int = 3,
    prefixes: bool = False,
    *,
    threads: Optional[int] = None,
) -> Comparison:
    """``net`` against ``baseline`` (``"sobol"``: Joe–Kuo Sobol' with as
    many dimensions, columns and rows; or a :class:`Net`, or a path):
    max and sum of t per order (2 to ``max_order``), at the final size or
    at every prefix."""
    if isinstance(baseline, str) and baseline == "sobol":
        base_raw = None
    elif isinstance(baseline, Net):
        base_raw = baseline._raw
    elif isinstance(baseline, (str, os.PathLike)):
        base_raw = load(baseline)._raw
    else:
        raise InputError("baseline: expected 'sobol', a Net or a path")
    return Comparison(json.loads(_genmat.compare(net._raw, base_raw, int(max_order), bool(prefixes), threads)))


def explain(
    spec: SpecLike,
    *,
    seed: Optional[int] = None,
    threads: Optional[int] = None,
    time_limit: Optional[float] = None,
    effort: Optional[float] = None,
    study: Optional[str] = None,
    quick: bool = False,
) -> Explanation:
    """The price of every hard condition of ``spec`` (``genmat
    explain``): each dropped and loosened, solved and measured; with
    ``study`` (a study file, or ``"default"``) also the integration
    error against Owen-scrambled Sobol'."""
    text, source = spec_text(spec)
    data = _genmat.explain(
        text,
        source,
        None if seed is None else int(seed),
        threads,
        None if time_limit is None else float(time_limit),
        1.0 if effort is None else float(effort),
        None if study is None else os.fspath(study),
        bool(quick),
    )
    return Explanation(json.loads(data))


def qmcpy_name(path: Union[str, "os.PathLike[str]"]) -> str:
    """The name to give QMCPy's ``DigitalNetB2(generating_matrices=...)``
    for a dnet file genmat saved at ``path`` (it must end in ``.txt``):
    the path relative to the current folder. QMCPy 2.4 joins the name onto
    its own package folder first, which an absolute path does not survive."""
    path = os.fspath(path)
    if not path.endswith(".txt"):
        raise InputError("%s: QMCPy loads dnet files whose name ends in .txt" % path)
    return os.path.relpath(os.path.abspath(path))


def check_spec(spec: SpecLike) -> Dict[str, Any]:
    """Parse and validate ``spec`` without solving it: its base, m and
    dimension names. Raises :class:`SpecError` with file and line."""
    text, source = spec_text(spec)
    return dict(_genmat.check_spec(text, source))
