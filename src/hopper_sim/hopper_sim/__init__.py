"""hopper_sim: the simulated monopod hopper and the tools around it.

ROS-free: :mod:`.physics` (dynamics, the two-mass plant Eq. 11-12, the ball Eq. 1-10),
:mod:`.closed_loop` (the offline loop), :mod:`.config` (the run's parameter set), :mod:`.analysis`
(metrics, drop landings, bags as runs), :mod:`.bag` (rosbag2 I/O), :mod:`.report`
(docs/reproduction.md and every figure), :mod:`.system` (the node table, processes, sessions).
ROS 2 nodes live in :mod:`.nodes`; the ``hopper`` command in :mod:`.cli` (imported by nothing else).
"""
