"""hopper_hardware: the driver of a real monopod hopper (ROS-free, depends on hopper_msgs only).

:mod:`.protocol` is the wire protocol of docs/protocol.md (frames, CRC-16/CCITT, a streaming parser
that resyncs and counts errors); :mod:`.transport` the serial (pyserial) and UDP links; :mod:`.estimator`
the state estimator (leg encoder, load cell, IMU -> :class:`hopper_msgs.types.RobotState`); :mod:`.driver`
the :class:`hopper_msgs.robot_interface.RobotInterface` backend ``hopper_hw``; :mod:`.params` its
parameter group ``hardware``.
"""
