"""The exceptions genmat raises: each carries the command line's message
and its fields as attributes, and the exit code ``genmat`` gives it."""

from __future__ import annotations

from typing import List, Optional


class GenmatError(Exception):
    """Every error genmat raises. ``exit_code`` is the command line's."""

    exit_code = 1

    def __init__(self, message: str, **fields: object) -> None:
        super().__init__(message)
        self.message = message
        for key, value in fields.items():
            setattr(self, key, value)


class InputError(GenmatError, ValueError):
    """Bad input: an argument, a file or a spec that is not valid (exit 2).

    ``file``, ``line`` and ``column`` (1-based) say where, when known;
    ``detail`` is the message without them.
    """

    exit_code = 2
    file: Optional[str]
    line: Optional[int]
    column: Optional[int]
    detail: str

    def __init__(
        self,
        message: str,
        file: Optional[str] = None,
        line: Optional[int] = None,
        column: Optional[int] = None,
        detail: Optional[str] = None,
    ) -> None:
        super().__init__(
            message, file=file, line=line, column=column, detail=detail or message
        )


class SpecError(InputError):
    """Bad input in a file or a spec: ``file`` names it (a path,
    ``<string>`` for TOML text, ``<dict>`` for a dict), ``line`` and
    ``column`` point into it where known (for a dict, into the TOML text
    it was written as: ``genmat.spec_to_toml`` shows it)."""


class Infeasible(GenmatError):
    """The request is impossible (exit 3): ``reason`` says why (the
    theorem, or the exhaustive search and its prefix size), ``conditions``
    lists the conflicting conditions as ``name (line L)``, and ``column``
    is the 0-based column where an exhaustive search ran out, if it did."""

    exit_code = 3
    reason: str
    column: Optional[int]
    conditions: List[str]

    def __init__(
        self,
        message: str,
        reason: str = "",
        column: Optional[int] = None,
        conditions: Optional[List[str]] = None,
    ) -> None:
        super().__init__(
            message, reason=reason, column=column, conditions=list(conditions or [])
        )


class TimeLimit(GenmatError):
    """The time limit ended the search before every hard condition was met
    (exit 4): ``reason``, the ``restarts`` made, and the condition that
    ``blocking`` the search most, when one did."""

    exit_code = 4
    reason: str
    restarts: int
    blocking: Optional[str]

    def __init__(
        self,
        message: str,
        reason: str = "",
        restarts: int = 0,
        blocking: Optional[str] = None,
    ) -> None:
        super().__init__(message, reason=reason, restarts=restarts, blocking=blocking)


class CheckFailed(GenmatError):
    """A check that was asked for failed (exit 5)."""

    exit_code = 5


class FileError(GenmatError, OSError):
    """Reading or writing a file failed (exit 1)."""


class InternalError(GenmatError, RuntimeError):
    """A bug in genmat, a Rust panic among them: the interpreter goes on
    (exit 1)."""
