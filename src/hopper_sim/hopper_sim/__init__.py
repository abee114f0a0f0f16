"""hopper_sim: the simulated monopod hopper and the tools around it.

Core (no rclpy): :mod:`.dynamics` (exact spring-damper contacts), :mod:`.plant` (Eq. 11-12),
:mod:`.ball` (Section 3), :mod:`.closed_loop` (offline loop), :mod:`.metrics`, :mod:`.figures`.
ROS 2 nodes live in ``hopper_sim.nodes``; the ``hopper`` command in ``hopper_sim.cli``.
"""
