"""Shared, ROS-agnostic plumbing of satsim: parameter schemas, the topic/QoS contract, sim time
in integer nanoseconds and seeded random streams. Only `node_support` imports rclpy."""
