"""The QoS profiles every node uses, as REP-2003 recommends (one place).

- :data:`SENSOR_PUB`: publishers of sensor data and estimates (``tether/state``, ``uav/imu``,
  ``ugv/odom``, ``uav/pose``, ground truth, ...) use the system default profile (reliable,
  volatile, keep last 10), so any subscriber connects, a default (reliable) one included;
- :data:`SENSOR_SUB`: our own consumers of those streams subscribe with the sensor-data profile
  (best effort, volatile, keep last): a best-effort subscriber matches a reliable publisher, and a
  late sample is dropped rather than waited for; ``depth`` 20 so a sim faster than real time does
  not overflow it;
- :data:`RELIABLE`: paths, goals, commands and ``/diagnostics`` (reliable, depth 10);
- :data:`LATCHED`: data a late joiner needs (the reel mount, ``sim/pause``): reliable, transient
  local, depth 1;
- :data:`PLANS`: planned paths, reliable transient local depth 5 (a late follower gets the last plan).
"""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

__all__ = ["SENSOR_PUB", "SENSOR_SUB", "RELIABLE", "LATCHED", "PLANS"]

SENSOR_PUB = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE,
                        durability=DurabilityPolicy.VOLATILE)
SENSOR_SUB = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=20, reliability=ReliabilityPolicy.BEST_EFFORT,
                        durability=DurabilityPolicy.VOLATILE)
RELIABLE = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
PLANS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5, reliability=ReliabilityPolicy.RELIABLE,
                   durability=DurabilityPolicy.TRANSIENT_LOCAL)
