"""hopper_msgs: the topic contract of the hopper suite and the types shared by every package.

Standard ROS 2 messages only (std_msgs, geometry_msgs, rosgraph_msgs). The ROS-free modules
(:mod:`hopper_msgs.types`, :mod:`hopper_msgs.params`) import no rclpy and are used by the offline core.
"""
