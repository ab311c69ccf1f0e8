"""Field-named validators shared by the mission, world and sim-config files (pure Python).

Every function takes the value, ``where`` (the field's path, e.g. ``"demo.yaml: uav.targets[1]"``)
and the exception class to raise (``error``, a ``ValueError`` subclass such as ``MissionError``),
and either returns the clean value or raises with a message that names the field::

    uav.targets[1].position[2]: expected a finite number, got 'x'
    planner: unknown field(s) ['budget']; known: [...]

Booleans are never numbers (``True`` is not 1 here). :func:`bounded` adds a range
(``duration: expected a number in (0, 86400] s, got 1e+09``).

:func:`load_yaml` reads the text of such a file: strict UTF-8, a bounded size and nesting depth,
duplicate keys refused (PyYAML keeps the last one silently), and ``5e-1`` read as a number (YAML
1.1 wants ``5.0e-1``); every failure is one ``error`` message naming the file and the line.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

__all__ = ["FieldError", "number", "integer", "vector", "mapping", "choice", "string", "boolean",
           "finite_number_or_none", "bounded", "bounded_integer", "load_yaml", "MAX_YAML_BYTES",
           "MAX_YAML_DEPTH"]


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


def bounded(value: Any, where: str, low: float, high: float, *, low_open: bool = False,
            high_open: bool = False, unit: str = "", error: type[Exception] = FieldError) -> float:
    """A finite number in ``[low, high]`` (an end excluded with ``low_open`` / ``high_open``) as
    ``float``; the message states the interval and the unit."""
    interval = f"{'(' if low_open else '['}{low:g}, {high:g}{')' if high_open else ']'}"
    ok = _is_number(value) and math.isfinite(value)
    if ok:
        ok = (value > low if low_open else value >= low) and (value < high if high_open else value <= high)
    if not ok:
        raise error(f"{where}: expected a finite number in {interval}{' ' + unit if unit else ''}, got {value!r}")
    return float(value)


def bounded_integer(value: Any, where: str, low: int, high: int, *,
                    error: type[Exception] = FieldError) -> int:
    """An ``int`` in ``low..high``."""
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise error(f"{where}: expected an integer in {low}..{high}, got {value!r}")
    return value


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


# --------------------------------------------------------------------------- YAML files

#: a mission, world or config file larger than this is refused (they are a few kB)
MAX_YAML_BYTES = 4 * 1024 * 1024
#: nesting deeper than this is refused (the schemas nest three or four levels)
MAX_YAML_DEPTH = 32


def _strict_loader(source: str, error: type[Exception], max_depth: int):
    import re

    import yaml

    class StrictLoader(yaml.SafeLoader):
        """SafeLoader + depth bound + duplicate keys refused + ``5e-1`` as a float."""

        _depth = 0

        def compose_node(self, parent, index):
            self._depth += 1
            try:
                if self._depth > max_depth:
                    mark = self.peek_event().start_mark
                    raise error(f"{source}: line {mark.line + 1}: nested deeper than {max_depth} levels")
                return super().compose_node(parent, index)
            finally:
                self._depth -= 1

        def construct_mapping(self, node, deep=False):
            seen: dict = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    hash(key)
                except TypeError:
                    raise error(f"{source}: line {key_node.start_mark.line + 1}: a mapping key must be a "
                                f"plain value, got {type(key).__name__}") from None
                if key in seen:
                    raise error(f"{source}: line {key_node.start_mark.line + 1}: duplicate key {key!r} "
                                f"(first at line {seen[key] + 1})")
                seen[key] = key_node.start_mark.line
            return super().construct_mapping(node, deep=deep)

    StrictLoader.add_implicit_resolver(
        "tag:yaml.org,2002:float",
        re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"), list("-+0123456789"))
    return StrictLoader


def load_yaml(data: bytes | str, source: str, *, error: type[Exception] = FieldError,
              max_bytes: int = MAX_YAML_BYTES, max_depth: int = MAX_YAML_DEPTH) -> Any:
    """Parse the text of a YAML file strictly (see the module docstring).

    Args:
        data: the file's bytes (decoded as UTF-8, an optional BOM dropped) or its text.
        source: the file's name for the messages.

    Raises:
        error: not UTF-8, too large, not YAML, nested too deep, a duplicate key.
    """
    import yaml

    if isinstance(data, bytes):
        if len(data) > max_bytes:
            raise error(f"{source}: {len(data)} bytes; a file over {max_bytes} bytes is refused")
        try:
            text = data.decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            line = data[:exc.start].count(b"\n") + 1
            raise error(f"{source}: line {line}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset "
                        f"{exc.start})") from None
    else:
        text = data
        if len(text) > max_bytes:
            raise error(f"{source}: {len(text)} characters; a file over {max_bytes} bytes is refused")
    loader = _strict_loader(source, error, max_depth)
    try:
        return yaml.load(text, Loader=loader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        context = getattr(exc, "context", None)
        raise error(f"{source}: not valid YAML: {where}{problem}"
                    + (f" ({context})" if context else "")) from None
    except RecursionError:  # pragma: no cover - the depth bound comes first
        raise error(f"{source}: nested too deeply") from None
