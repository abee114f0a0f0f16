"""ROS 2 nodes of hopper_sim (thin rclpy wrappers around the core): ``plant``."""
