"""Analysis of runs (ROS-free): metrics of the sampled signals, drop landings, recorded runs.

* :mod:`.metrics`: landings, peaks, alpha, tracking, apex, limiter hits (the table of ``hopper sim``).
* :mod:`.landings`: the drop landing's closed forms and the force-limiting check.
* :mod:`.bag_run`: a bag's samples as a :class:`~hopper_sim.closed_loop.RunLog` and its parameters.
"""
