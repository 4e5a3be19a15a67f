"""ROS-free presentation of results: tables, figures, the run report."""
