"""rosbag2 bags of hopper runs (ROS-free, via the ``rosbags`` library): write, repair, info, read.

The run's full parameter set travels in the bag's ``metadata.yaml`` ``custom_data`` under
:data:`~hopper_sim.bag.writer.PARAMS_KEY` (JSON of ``RunConfig.as_dict()``), so ``hopper analyze
--compare-offline`` can rebuild the run offline.
"""
