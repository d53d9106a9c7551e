"""Check a config value (from YAML) against a dataclass field's type hint."""

from __future__ import annotations

import math
import types
import typing
from typing import Any


def _describe(hint: Any) -> str:
    return getattr(hint, "__name__", None) or str(hint).replace("typing.", "")


def type_error(value: Any, hint: Any) -> str:
    """Why ``value`` does not fit ``hint`` ('' if it does).

    Supported hints: bool, int, float (finite; ints accepted), str, ``X | None`` and
    ``tuple[X, ...]`` (a YAML list); anything else is not settable from a config.
    """
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(hint)
        if value is None and type(None) in args:
            return ""
        errors = [type_error(value, a) for a in args if a is not type(None)]
        return "" if "" in errors else f"must be {_describe(hint)}, got {value!r}"
    if origin is tuple:
        args = typing.get_args(hint)
        if len(args) != 2 or args[1] is not Ellipsis:
            return "not settable from a config"
        if not isinstance(value, list | tuple) or not value:
            return f"must be a non-empty list, got {value!r}"
        for i, x in enumerate(value):
            why = type_error(x, args[0])
            if why:
                return f"[{i}]: {why}"
        return ""
    if hint is bool:
        return "" if isinstance(value, bool) else f"must be true or false, got {value!r}"
    if hint is int:
        ok = isinstance(value, int) and not isinstance(value, bool)
        return "" if ok else f"must be an integer, got {value!r}"
    if hint is float:
        ok = isinstance(value, int | float) and not isinstance(value, bool)
        if not ok and isinstance(value, str) and _numeric(value):
            return (
                f"must be a number, got the text {value!r} (YAML reads an exponent without "
                f"a dot as text: write {float(value)!r})"
            )
        return "" if ok and math.isfinite(value) else f"must be a finite number, got {value!r}"
    if hint is str:
        return "" if isinstance(value, str) else f"must be a string, got {value!r}"
    return "not settable from a config"


def _numeric(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
