"""The running system: which nodes it has, how they are started, stopped and recorded (ROS-free).

* :mod:`.node_table`: the one table of the suite's nodes (read by ``hopper launch``, the ROS 2 launch
  file, the recording session and the tests) and the resolved params file every node reads.
* :mod:`.processes`: :class:`~.processes.NodeSet` (child processes with streamed logs), domain ids.
* :mod:`.protocol`: the log lines a node prints for a launcher to wait on.
* :mod:`.session`: one recorded lockstep run (``hopper demo``, tests).
"""
