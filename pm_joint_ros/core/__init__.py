"""ROS-free core: plant, dead-zone, reference, control laws, simulation and metrics.

Nothing in this package imports rclpy; the ROS nodes only translate between messages and it.
"""
