"""ROS 2 nodes of hopper_controller (thin rclpy wrappers around the core): ``impedance_controller``, ``reference``."""
