"""Everything that imports rclpy: the nodes, the interface, ROS parameters, bags, processes."""
