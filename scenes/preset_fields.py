"""The validators of a preset file's fields: each refusal is a :class:`PresetError` naming
the file and the field (``"exercise-8.1.toml: parts[0].expected[2]: unknown name 'y' ..."``).

Shared by :mod:`scenes.presets` (the file, its data and body) and :mod:`scenes.preset_parts`
(its parts). Numbers are TOML numbers or exact-expression strings, parsed only by
:func:`kinematics.expressions.parse_value` (a whitelist parser: no eval).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from kinematics.expressions import parse_value

__all__ = ["Ctx", "Exact", "PresetError", "check_keys", "choice", "describe", "missing",
           "number", "require", "string", "table", "triple", "vectors"]

Exact = Any  # a sympy expression


class PresetError(ValueError):
    """A preset file is malformed; the message starts with the file name and the field."""

    def __init__(self, message: str, file: str = "", field: str = "") -> None:
        self.file = file
        self.field = field
        self.reason = message
        prefix = ": ".join(x for x in (file, field) if x)
        super().__init__(f"{prefix}: {message}" if prefix else message)


class Ctx:
    """The file being read, so that every error names it."""

    def __init__(self, file: str) -> None:
        self.file = file

    def error(self, field: str, message: str) -> PresetError:
        return PresetError(message, self.file, field)


def require(ctx: Ctx, table: dict, key: str, where: str) -> Any:
    if key not in table:
        return missing(ctx, key, where)
    return table[key]


def missing(ctx: Ctx, key: str, where: str) -> Any:
    field = f"{where}.{key}" if where else key
    raise PresetError(f"missing field {field!r}", ctx.file)


def check_keys(ctx: Ctx, table: dict, allowed: tuple[str, ...], where: str) -> None:
    for key in table:
        if key not in allowed:
            field = f"{where}.{key}" if where else key
            raise ctx.error(field, f"unknown field (expected one of {', '.join(allowed)})")


def string(ctx: Ctx, value: Any, field: str, allow_empty: bool = False) -> str:
    if not isinstance(value, str):
        raise ctx.error(field, f"expected a string, got {describe(value)}")
    if not allow_empty and not value.strip():
        raise ctx.error(field, "must not be empty")
    return value


def table(ctx: Ctx, value: Any, field: str) -> dict:
    if not isinstance(value, dict):
        raise ctx.error(field, f"expected a table, got {describe(value)}")
    return value


def choice(ctx: Ctx, value: Any, options: tuple[str, ...], field: str) -> str:
    if not isinstance(value, str) or value not in options:
        raise ctx.error(field, f"expected one of {', '.join(options)}, got {value!r}")
    return value


def describe(value: Any) -> str:
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, (int, float)):
        return f"the number {value!r}"
    if isinstance(value, str):
        return f"the string {value!r}"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, dict):
        return "a table"
    return type(value).__name__


def number(ctx: Ctx, value: Any, field: str) -> tuple[float, Exact | None, str]:
    """One number (TOML number or exact string): (float, sympy or None, text as written)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise ctx.error(field, f"expected a number or an expression string, got {describe(value)}")
    if isinstance(value, float) and not math.isfinite(value):
        raise ctx.error(field, f"must be a finite number, got {value!r}")
    try:
        x, exact = parse_value(value, field)
    except ValueError as exc:
        msg = str(exc)
        if msg.startswith(field + ":"):
            msg = msg[len(field) + 1:].strip()
        raise ctx.error(field, msg) from exc
    x = float(x)
    if not math.isfinite(x):
        raise ctx.error(field, f"must be a finite number, got {value!r} = {x}")
    return x, exact, value if isinstance(value, str) else repr(value)


def triple(ctx: Ctx, value: Any, field: str) -> tuple[np.ndarray, tuple | None, tuple[str, ...]]:
    if not isinstance(value, list):
        raise ctx.error(field, f"expected a list of 3 numbers, got {describe(value)}")
    if len(value) != 3:
        raise ctx.error(field, f"expected 3 components, got {len(value)}")
    parsed = [number(ctx, v, f"{field}[{j}]") for j, v in enumerate(value)]
    arr = np.array([p[0] for p in parsed], dtype=float)
    exact = tuple(p[1] for p in parsed)
    return arr, (exact if all(e is not None for e in exact) else None), tuple(p[2] for p in parsed)


def vectors(ctx: Ctx, value: Any, field: str, count: int | None = None
             ) -> tuple[np.ndarray, tuple | None, tuple[tuple[str, ...], ...]]:
    """A list of 3-vectors → (n×3 float array, exact rows or None, texts)."""
    if not isinstance(value, list):
        raise ctx.error(field, f"expected a list of [x, y, z] rows, got {describe(value)}")
    if count is not None and len(value) != count:
        raise ctx.error(field, f"expected {count} rows (one per point), got {len(value)}")
    rows = [triple(ctx, row, f"{field}[{i}]") for i, row in enumerate(value)]
    arr = np.array([r[0] for r in rows], dtype=float).reshape(len(rows), 3)
    arr.setflags(write=False)
    exact_rows = [r[1] for r in rows]
    exact = tuple(exact_rows) if rows and all(e is not None for e in exact_rows) else None
    return arr, exact, tuple(r[2] for r in rows)
