"""The rclpy side of the contract: QoS profiles, message conversions, ROS parameters, node ``main()``.

Everything that imports rclpy or a message package lives here; the rest of :mod:`hopper_msgs`
(:mod:`~hopper_msgs.contract`, :mod:`~hopper_msgs.params`, :mod:`~hopper_msgs.types`) is ROS-free.
"""
