"""The thin ROS 2 layer every marsupial node shares (imports rclpy; :mod:`marsupial_core` stays
rclpy-free): :mod:`marsupial_ros.node_main`, :mod:`marsupial_ros.diagnostics`,
:mod:`marsupial_ros.messages`."""

__all__ = ["diagnostics", "messages", "node_main"]
