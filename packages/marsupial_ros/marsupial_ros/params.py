"""ROS parameters the way users expect them, written once for every node.

A node lists its parameters as a small table of :class:`Spec` rows (name, default, description
with units, range or choices, whether it may change at run time) and calls :func:`declare`:

- every parameter gets a ``ParameterDescriptor``: the description (units included), a
  ``FloatingPointRange`` / ``IntegerRange`` when it has bounds, the choices in
  ``additional_constraints``, and ``read_only`` when the node cannot apply a change at run time
  (``ros2 param describe`` shows all of it);
- integers are accepted for doubles (``-p uav_weight:=6``, ``[0, 0, 1]`` for a float list), at start-up
  and at run time;
- every bad value is one clear line naming the parameter (``parameter uav_weight: expected a
  number in (0, 1000] [N], got 0.0``): a ``ValueError`` at start-up (``run_node`` prints it and exits
  2, never a traceback), a refused ``SetParametersResult`` with that reason at run time;
- a run-time change of a parameter that is not read-only is validated, then handed to the node's
  ``apply(changes)``; ``apply`` raising ``ValueError`` refuses the change with its message (the
  node builds the new state first and assigns it last, so a refused change changes nothing).

The checks (:func:`check`) are pure and testable without ``rclpy.init()``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult
from rclpy.parameter import Parameter

__all__ = ["Spec", "ParamError", "check", "descriptor", "declare", "FRAME_PREFIX", "diagnostics_period"]

KINDS = ("bool", "int", "float", "str", "floats", "strings")


class ParamError(ValueError):
    """A parameter value that cannot be used; the message names the parameter."""


@dataclass(frozen=True)
class Spec:
    """One parameter of a node.

    Attributes:
        name: parameter name.
        default: default value (its type gives the kind unless ``kind`` says otherwise).
        description: what it is, with units (shown by ``ros2 param describe``).
        low, high: inclusive bounds of a number (each element of a float list); None = unbounded.
        low_open: the value must be strictly above ``low`` (``> 0`` for a weight).
        choices: the allowed strings.
        lengths: the allowed lengths of a list (empty = any).
        nan_ok: NaN is a valid value (it means "not set"; e.g. ``floor_z``).
        dynamic: may change at run time (else the descriptor is ``read_only``).
        kind: ``bool``, ``int``, ``float``, ``str``, ``floats`` or ``strings``; "" = from the default.
    """

    name: str
    default: Any
    description: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    choices: tuple[str, ...] = ()
    lengths: tuple[int, ...] = ()
    nan_ok: bool = False
    dynamic: bool = False
    kind: str = ""

    @property
    def unit(self) -> str:
        """The unit: the last ``[...]`` of the description (``""`` when none)."""
        i, j = self.description.rfind("["), self.description.rfind("]")
        return self.description[i:j + 1] if 0 <= i < j else ""

    @property
    def type(self) -> str:
        """The kind of value (see ``kind``)."""
        if self.kind:
            return self.kind
        d = self.default
        if isinstance(d, bool):
            return "bool"
        if isinstance(d, int):
            return "int"
        if isinstance(d, float):
            return "float"
        if isinstance(d, str):
            return "str"
        if isinstance(d, (list, tuple)) and d and all(isinstance(v, str) for v in d):
            return "strings"
        return "floats"

    def range_text(self) -> str:
        """The bounds as text: ``(0, 1000]``, ``>= 0``, ``one of [...]``; "" when unbounded."""
        if self.choices:
            return f"one of {list(self.choices)}"
        if self.low is None and self.high is None:
            return ""
        if self.high is None:
            return f"{'>' if self.low_open else '>='} {self.low:g}"
        if self.low is None:
            return f"<= {self.high:g}"
        return f"{'(' if self.low_open else '['}{self.low:g}, {self.high:g}]"


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _check_number(spec: Spec, v: Any, where: str, integer: bool) -> float | int:
    rng = spec.range_text()
    want = ("an integer" if integer else "a number") + (f" in {rng}" if rng else "") + (
        f" {spec.unit}" if spec.unit else "")
    if integer:
        if isinstance(v, bool) or not isinstance(v, int):
            raise ParamError(f"{where}: expected {want}, got {v!r}")
    elif not _is_number(v):
        raise ParamError(f"{where}: expected {want}, got {v!r}")
    x = float(v)
    if math.isnan(x) and spec.nan_ok:
        return math.nan
    if not math.isfinite(x):
        raise ParamError(f"{where}: expected {want} (finite), got {v!r}")
    if spec.low is not None and (x < spec.low or (spec.low_open and x <= spec.low)):
        raise ParamError(f"{where}: expected {want}, got {v!r}")
    if spec.high is not None and x > spec.high:
        raise ParamError(f"{where}: expected {want}, got {v!r}")
    return int(v) if integer else x


def check(spec: Spec, value: Any) -> Any:
    """The clean value of ``spec`` for ``value`` (an int becomes a float for a double), or
    :class:`ParamError` with one line naming the parameter and the expected value."""
    where = f"parameter {spec.name}"
    kind = spec.type
    if kind == "bool":
        if not isinstance(value, bool):
            raise ParamError(f"{where}: expected true or false, got {value!r}")
        return value
    if kind in ("int", "float"):
        return _check_number(spec, value, where, kind == "int")
    if kind == "str":
        if not isinstance(value, str):
            raise ParamError(f"{where}: expected a string, got {value!r}")
        if spec.choices and value not in spec.choices:
            raise ParamError(f"{where}: expected one of {list(spec.choices)}, got {value!r}")
        return value
    if not isinstance(value, (list, tuple)):
        raise ParamError(f"{where}: expected a list, got {value!r}")
    if spec.lengths and len(value) not in spec.lengths:
        n = " or ".join(str(n) for n in spec.lengths)
        raise ParamError(f"{where}: expected a list of {n} {'strings' if kind == 'strings' else 'numbers'}, "
                         f"got {len(value)}: {list(value)!r}")
    if kind == "strings":
        if not all(isinstance(v, str) for v in value):
            raise ParamError(f"{where}: expected a list of strings, got {list(value)!r}")
        return [str(v) for v in value]
    return [_check_number(spec, v, f"{where}[{i}]", False) for i, v in enumerate(value)]


def descriptor(spec: Spec) -> ParameterDescriptor:
    """The ``ParameterDescriptor`` of ``spec`` (description, range, choices, read-only)."""
    d = ParameterDescriptor(name=spec.name, description=spec.description, read_only=not spec.dynamic)
    notes = []
    rng = spec.range_text()
    kind = spec.type
    bounded = spec.low is not None and spec.high is not None and not spec.nan_ok
    if kind == "float" and bounded:
        d.floating_point_range = [FloatingPointRange(from_value=float(spec.low), to_value=float(spec.high),
                                                     step=0.0)]
    elif kind == "int" and bounded:
        d.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high), step=1)]
    if rng and kind in ("float", "int", "str"):
        notes.append(rng if kind == "str" else f"value {rng}")
    elif rng:
        notes.append(f"each element {rng}")
    if spec.low_open:
        notes.append(f"must be > {spec.low:g}")
    if spec.lengths:
        notes.append(f"length {' or '.join(str(n) for n in spec.lengths)}")
    if spec.nan_ok:
        notes.append("NaN = not set")
    if kind == "float" or kind == "floats":
        notes.append("integers accepted")
    d.additional_constraints = "; ".join(notes)
    return d


def _param(spec: Spec, value: Any) -> Parameter:
    kind = spec.type
    if kind == "float":
        return Parameter(spec.name, Parameter.Type.DOUBLE, float(value))
    if kind == "floats":
        return Parameter(spec.name, Parameter.Type.DOUBLE_ARRAY, [float(v) for v in value])
    if kind == "strings":
        return Parameter(spec.name, Parameter.Type.STRING_ARRAY, [str(v) for v in value])
    return Parameter(spec.name, value=value)


def _coerce(spec: Spec, p: Parameter) -> Parameter:
    """An INTEGER (array) parameter given for a DOUBLE (array) one, as a DOUBLE (array)."""
    kind = spec.type
    if kind == "float" and p.type_ == Parameter.Type.INTEGER:
        return Parameter(p.name, Parameter.Type.DOUBLE, float(p.value))
    if kind == "floats" and p.type_ == Parameter.Type.INTEGER_ARRAY:
        return Parameter(p.name, Parameter.Type.DOUBLE_ARRAY, [float(v) for v in p.value])
    return p


def declare(node: Any, specs: Iterable[Spec],
            apply: Callable[[dict[str, Any]], None] | None = None) -> dict[str, Any]:
    """Declare ``specs`` on ``node`` and return their clean values (name -> value).

    Start-up values (``-p``, parameter files) are checked first: a bad one raises
    :class:`ParamError` (a ``ValueError``) naming it. At run time, an integer for a double is
    converted, the value checked, and ``apply({name: value})`` called for a change of dynamic
    parameters (read-only ones are refused by rclpy with "read-only"); ``apply`` raising
    ``ValueError`` refuses the change with that message.
    """
    specs = list(specs)
    table = {s.name: s for s in specs}
    overrides = getattr(node, "_parameter_overrides", {})   # rclpy's start-up values (-p, files)
    values: dict[str, Any] = {}
    for s in specs:
        check(s, s.default)  # a wrong default is a programming error: fail loudly in tests
        if s.name in overrides:
            v = check(s, overrides[s.name].value)
            overrides[s.name] = _param(s, v)   # e.g. the INTEGER 6 given for a DOUBLE
        else:
            v = check(s, s.default)
        values[s.name] = v
    node.declare_parameters("", [(s.name, _param(s, s.default).value, descriptor(s)) for s in specs])

    def pre_set(params: list[Parameter]) -> list[Parameter]:
        return [_coerce(table[p.name], p) if p.name in table else p for p in params]

    def on_set(params: list[Parameter]) -> SetParametersResult:
        changes: dict[str, Any] = {}
        try:
            for p in params:
                s = table.get(p.name)
                if s is None:
                    continue
                if not s.dynamic:
                    return SetParametersResult(successful=False,
                                               reason=f"parameter {s.name} is read-only: set it at start-up")
                changes[s.name] = check(s, p.value)
            if changes:
                if apply is None:
                    names = sorted(changes)
                    return SetParametersResult(successful=False, reason=f"parameters {names} cannot change at run time")
                apply(changes)
        except ValueError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        values.update(changes)
        return SetParametersResult(successful=True)

    node.add_pre_set_parameters_callback(pre_set)
    node.add_on_set_parameters_callback(on_set)
    return values


# ------------------------------------------------------------------ rows every node shares
#: ``frame_prefix`` (as robot_state_publisher has): prefixes every frame id the node stamps
FRAME_PREFIX = Spec("frame_prefix", "",
                    "prefix of every frame id this node stamps ('team1/' gives 'team1/odom'; 'team1' the "
                    "same); 'map' is shared and never prefixed; empty = no prefix")


def diagnostics_period(default: float = 1.0) -> Spec:
    """``diagnostics_period`` [s]: bounded (0.05 .. 60 s), never 0 (a 0 period would spin a core)."""
    return Spec("diagnostics_period", float(default), "period of /diagnostics [s]", low=0.05, high=60.0)


def spec_table(specs: Sequence[Spec]) -> str:
    """A Markdown table of ``specs`` (name, default, range, run-time change, description)."""
    rows = ["| parameter | default | range | run time | description |", "|---|---|---|---|---|"]
    for s in specs:
        rows.append(f"| `{s.name}` | `{s.default!r}` | {s.range_text() or '-'} | "
                    f"{'yes' if s.dynamic else 'read-only'} | {s.description} |")
    return "\n".join(rows)


def values_of(specs: Sequence[Spec], values: Mapping[str, Any]) -> dict[str, Any]:
    """``values`` restricted to ``specs`` (for logging the effective configuration)."""
    return {s.name: values[s.name] for s in specs if s.name in values}


def health_specs(warn_age: float = 1.0, error_age: float = 3.0, min_rate: float = 0.0,
                 max_drop_fraction: float = 0.5) -> list[Spec]:
    """The output-health thresholds of :class:`marsupial_ros.health.HealthThresholds` as
    parameters (changeable at run time): ``health_warn_age`` / ``health_error_age`` [s],
    ``health_min_rate`` [Hz], ``health_max_drop_fraction`` [-]."""
    return [Spec("health_warn_age", float(warn_age), "no output for this long -> WARN [s]", low=0.01, high=3600.0,
                 dynamic=True),
            Spec("health_error_age", float(error_age), "no output for this long -> ERROR [s] (>= health_warn_age)",
                 low=0.01, high=3600.0, dynamic=True),
            Spec("health_min_rate", float(min_rate), "output rate below this -> WARN [Hz]; 0 = not checked",
                 low=0.0, high=100000.0, dynamic=True),
            Spec("health_max_drop_fraction", float(max_drop_fraction),
                 "dropped / received inputs above this -> WARN [-]", low=0.0, high=1.0, dynamic=True)]


def thresholds_of(values: Mapping[str, Any], window: float = 5.0):
    """:class:`~marsupial_ros.health.HealthThresholds` from the values of :func:`health_specs`
    (ValueError naming the threshold when they do not fit together)."""
    from marsupial_ros.health import HealthThresholds

    return HealthThresholds(warn_age=float(values["health_warn_age"]), error_age=float(values["health_error_age"]),
                            min_rate=float(values["health_min_rate"]),
                            max_drop_fraction=float(values["health_max_drop_fraction"]), window=window)
