"""The thin ROS 2 layer every marsupial node shares (imports rclpy; :mod:`marsupial_core` stays
rclpy-free): :mod:`marsupial_ros.node_main`, :mod:`marsupial_ros.diagnostics`,
:mod:`marsupial_ros.messages`, :mod:`marsupial_ros.params` (parameter tables: descriptors, ranges,
run-time changes), :mod:`marsupial_ros.qos` (the REP-2003 profiles), :mod:`marsupial_ros.health`
(health from outputs; pure)."""

__all__ = ["diagnostics", "health", "messages", "node_main", "params", "qos"]
