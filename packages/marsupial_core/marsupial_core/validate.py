"""Field-named validators shared by the mission, world and sim-config files (pure Python).

Every function takes the value, ``where`` (the field's path, e.g. ``"demo.yaml: uav.targets[1]"``)
and the exception class to raise (``error``, a ``ValueError`` subclass such as ``MissionError``),
and either returns the clean value or raises with a message that names the field::

    uav.targets[1].position[2]: expected a finite number, got 'x'
    planner: unknown field(s) ['budget']; known: [...]

Booleans are never numbers (``True`` is not 1 here).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

__all__ = ["FieldError", "number", "integer", "vector", "mapping", "choice", "string", "boolean",
           "finite_number_or_none"]


class FieldError(ValueError):
    """A value that cannot be used; the message names the field."""


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def number(value: Any, where: str, *, positive: bool = False, nonneg: bool = False,
           error: type[Exception] = FieldError) -> float:
    """A finite number (``> 0`` with ``positive``, ``>= 0`` with ``nonneg``) as ``float``."""
    if not _is_number(value) or not math.isfinite(value):
        raise error(f"{where}: expected a finite number, got {value!r}")
    if positive and value <= 0:
        raise error(f"{where}: expected a number > 0, got {value!r}")
    if nonneg and value < 0:
        raise error(f"{where}: expected a number >= 0, got {value!r}")
    return float(value)


def finite_number_or_none(value: Any) -> float | None:
    """``float(value)`` when it is a finite number, else None (no error)."""
    return float(value) if _is_number(value) and math.isfinite(value) else None


def integer(value: Any, where: str, *, nonneg: bool = False, error: type[Exception] = FieldError) -> int:
    """An ``int`` (``>= 0`` with ``nonneg``)."""
    if isinstance(value, bool) or not isinstance(value, int) or (nonneg and value < 0):
        kind = "a non-negative integer" if nonneg else "an integer"
        raise error(f"{where}: expected {kind}, got {value!r}")
    return value


def vector(value: Any, where: str, n: int, *, positive: bool = False, error: type[Exception] = FieldError
           ) -> tuple[float, ...]:
    """A list of ``n`` finite numbers (each ``> 0`` with ``positive``) as a tuple of floats;
    element errors name the index (``where[2]``)."""
    if not isinstance(value, (list, tuple)) or len(value) != n:
        raise error(f"{where}: expected a list of {n} numbers, got {value!r}")
    return tuple(number(v, f"{where}[{i}]", positive=positive, error=error) for i, v in enumerate(value))


def mapping(value: Any, where: str, known: Iterable[str], required: Iterable[str] = (), *,
            error: type[Exception] = FieldError) -> dict:
    """A mapping (None = empty) whose keys are all ``known`` and that has every ``required`` key."""
    known = set(known)
    if value is None:
        value = {}
    if not isinstance(value, dict):
        raise error(f"{where}: expected a mapping, got {type(value).__name__}")
    unknown = sorted(str(k) for k in set(value) - known)
    if unknown:
        raise error(f"{where}: unknown field(s) {unknown}; known: {sorted(known)}")
    for key in sorted(required):
        if key not in value:
            raise error(f"{where}.{key}: required" if where else f"{key}: required")
    return value


def choice(value: Any, where: str, options: Iterable[str], *, error: type[Exception] = FieldError) -> str:
    """One of ``options``."""
    options = tuple(options)
    if value not in options:
        raise error(f"{where}: expected one of {list(options)}, got {value!r}")
    return str(value)


def string(value: Any, where: str, *, required: bool = True, error: type[Exception] = FieldError) -> str:
    """A string (non-empty after stripping when ``required``)."""
    if not isinstance(value, str) or (required and not value.strip()):
        raise error(f"{where}: required non-empty string" if required else f"{where}: expected a string")
    return value


def boolean(value: Any, where: str, *, error: type[Exception] = FieldError) -> bool:
    """``true`` or ``false`` (not 0/1)."""
    if not isinstance(value, bool):
        raise error(f"{where}: expected true or false, got {value!r}")
    return value
