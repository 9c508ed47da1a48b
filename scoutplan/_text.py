"""Small text helpers for error messages: one-line messages and "did you mean" hints."""

from __future__ import annotations

import difflib
from collections.abc import Iterable

__all__ = ["did_you_mean", "one_line"]


def one_line(e: BaseException | str) -> str:
    """The message of ``e`` with all white space (newlines included) folded to single
    spaces; an exception with an empty message gives its class name.

    Examples
    --------
    >>> one_line(ValueError("bad\\n  value"))
    'bad value'
    >>> one_line(KeyError())
    'KeyError'
    """
    text = " ".join(str(e).split())
    if not text and isinstance(e, BaseException):
        return type(e).__name__
    return text


def did_you_mean(name: str, known: Iterable[str]) -> str:
    """``"; did you mean 'x'?"`` for the closest of ``known`` to ``name``, else ``""``.

    Examples
    --------
    >>> did_you_mean("path_awre", ["path_aware", "goal_aware"])
    "; did you mean 'path_aware'?"
    >>> did_you_mean("zzz", ["path_aware"])
    ''
    """
    close = closest(name, known)
    return f"; did you mean {close!r}?" if close is not None else ""


def closest(name: str, known: Iterable[str]) -> str | None:
    """The one of ``known`` that :func:`did_you_mean` would suggest for ``name``, or None."""
    close = difflib.get_close_matches(str(name), [str(k) for k in known], n=1)
    return close[0] if close else None
