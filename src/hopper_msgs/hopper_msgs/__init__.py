"""hopper_msgs: the topic contract of the hopper suite and the types shared by every package.

Standard ROS 2 messages only (std_msgs, geometry_msgs, rosgraph_msgs). The top-level modules
(:mod:`.contract`, :mod:`.params`, :mod:`.types`) import no rclpy and are used by the offline core;
everything that needs rclpy is in :mod:`hopper_msgs.ros`.
"""
