"""The device emulator: the simulator's physics behind the hardware wire protocol (ROS-free).

It lives in hopper_sim because it needs the physics (:mod:`hopper_sim.physics`); it speaks the
protocol of :mod:`hopper_hardware.protocol` (hopper_sim depends on hopper_hardware for it, never
the other way round). :mod:`.device` is the board (sensor models, drive, watchdog, faults; no I/O),
:mod:`.link` the emulated link (pty or UDP, latency, drops, corruption), :mod:`.main` the process
(``device_emulator`` / ``hopper emulate``), :mod:`.process` starts it as a child process,
:mod:`.loop` is the ROS-free closed loop through the driver, :mod:`.truth` its ground truth as samples
for a bag.
"""
