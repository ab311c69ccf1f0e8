"""``/diagnostics`` in one shape for every node: int levels, dict values, one status per call."""

from __future__ import annotations

from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

__all__ = ["OK", "WARN", "ERROR", "STALE", "status", "diagnostic_array", "level_of", "qualified"]

OK, WARN, ERROR, STALE = 0, 1, 2, 3


def status(name: str, level: int, message: str, values: dict[str, Any] | None = None,
           hardware_id: str = "") -> DiagnosticStatus:
    """A DiagnosticStatus with ``level`` 0..3 (OK, WARN, ERROR, STALE) and ``values`` as strings."""
    st = DiagnosticStatus(level=bytes([int(level)]), name=name, message=message, hardware_id=hardware_id)
    st.values = [KeyValue(key=str(k), value=str(v)) for k, v in (values or {}).items()]
    return st


def diagnostic_array(stamp, *statuses: DiagnosticStatus) -> DiagnosticArray:
    """A DiagnosticArray stamped ``stamp`` (a ``builtin_interfaces/Time``) holding ``statuses``."""
    arr = DiagnosticArray(status=list(statuses))
    arr.header.stamp = stamp
    return arr


def level_of(st) -> int:
    """The level of a received DiagnosticStatus as an int (rclpy gives ``bytes``)."""
    lv = st.level
    return lv[0] if isinstance(lv, (bytes, bytearray)) else int(lv)


def qualified(name: str, namespace: str = "/") -> str:
    """A status name that says which team it is from: ``name`` in the root namespace (as today),
    ``team1/name`` in ``/team1`` (every team's nodes share the global ``/diagnostics``)."""
    ns = (namespace or "/").strip("/")
    return f"{ns}/{name}" if ns else name
