"""A spec argument (a path, TOML text, or a dict) as the text and source
name the library parses."""

from __future__ import annotations

import math
import os
from typing import Any, List, Mapping, Tuple, Union

SpecLike = Union[str, "os.PathLike[str]", Mapping[str, Any]]


def _key(k: str) -> str:
    if k and all(c.isalnum() or c in "-_" for c in k):
        return k
    return _string(k)


def _string(s: str) -> str:
    out = []
    for c in s:
        if c == '"':
            out.append('\\"')
        elif c == "\\":
            out.append("\\\\")
        elif ord(c) < 0x20 or ord(c) == 0x7F:
            out.append("\\u%04x" % ord(c))
        else:
            out.append(c)
    return '"' + "".join(out) + '"'


def _value(v: Any, where: str) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, Mapping):
        items = ", ".join(
            "%s = %s" % (_key(str(k)), _value(x, "%s.%s" % (where, k)))
            for k, x in v.items()
        )
        return "{ " + items + " }" if items else "{}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x, where) for x in v) + "]"
    if hasattr(v, "tolist"):  # numpy scalars and arrays
        return _value(v.tolist(), where)
    raise TypeError(
        "spec %s: %r is not a TOML value (expected a bool, number, string, list or dict)"
        % (where, v)
    )


def _is_table_array(v: Any) -> bool:
    return (
        isinstance(v, (list, tuple))
        and len(v) > 0
        and all(isinstance(x, Mapping) for x in v)
    )


def _table(d: Mapping[str, Any], path: List[str], lines: List[str]) -> None:
    plain = [
        (k, v)
        for k, v in d.items()
        if not isinstance(v, Mapping) and not _is_table_array(v)
    ]
    for k, v in plain:
        if v is None:
            continue
        lines.append("%s = %s" % (_key(str(k)), _value(v, ".".join(path + [str(k)]))))
    for k, v in d.items():
        if isinstance(v, Mapping):
            sub = path + [str(k)]
            lines.append("")
            lines.append("[%s]" % ".".join(_key(p) for p in sub))
            _table(v, sub, lines)
        elif _is_table_array(v):
            sub = path + [str(k)]
            for item in v:
                lines.append("")
                lines.append("[[%s]]" % ".".join(_key(p) for p in sub))
                _table(item, sub, lines)


def spec_to_toml(spec: Mapping[str, Any]) -> str:
    """The TOML text of a spec given as a dict (keys in their order; a
    list of dicts becomes an array of tables, ``[[net]]``; ``None`` values
    are left out). Line numbers in a ``SpecError`` for a dict spec point
    into this text."""
    lines: List[str] = []
    _table(spec, [], lines)
    return "\n".join(lines).lstrip("\n") + "\n"


def read_text(path: str, hint: str = "") -> str:
    """The text of the file at ``path``: a missing or non-UTF-8 file is a
    ``SpecError`` naming it, another failure a ``FileError``."""
    from .errors import FileError, SpecError

    try:
        with open(path, "rb") as f:
            data = f.read()
    except FileNotFoundError:
        raise SpecError(
            "%s: cannot read: no such file%s" % (path, hint),
            file=path,
            detail="cannot read: no such file",
        ) from None
    except OSError as e:
        raise FileError("%s: cannot read: %s" % (path, e)) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise SpecError(
            "%s: not a text file (invalid UTF-8: byte %d)" % (path, e.start),
            file=path,
            detail="not a text file",
        ) from None


def spec_text(spec: SpecLike) -> Tuple[str, str]:
    """``(text, source)`` of a spec: a path (``str`` or ``os.PathLike``)
    is read; a ``str`` holding a newline or ``=`` is TOML text (or a
    MatBuilder profile); a dict is written as TOML."""
    if isinstance(spec, Mapping):
        return spec_to_toml(spec), "<dict>"
    if isinstance(spec, str) and ("\n" in spec or "=" in spec):
        return spec, "<string>"
    if isinstance(spec, (str, os.PathLike)):
        path = os.fspath(spec)
        return read_text(path, " (a spec is a path, TOML text or a dict)"), path
    raise TypeError(
        "spec: expected a path, TOML text or a dict, not %s" % type(spec).__name__
    )
