"""The console scripts of this package: each runs its target through :func:`hopper_msgs.entry.launch`
(``setup.py`` ``EXECUTABLES``), so a Ctrl-C during the imports ends it quietly."""

from hopper_msgs.entry import launcher

plant = launcher("hopper_sim.nodes.plant:main")
control_loop = launcher("hopper_sim.nodes.control_loop:main")
recorder = launcher("hopper_sim.nodes.recorder:main")
player = launcher("hopper_sim.nodes.player:main")
device_emulator = launcher("hopper_sim.emulator.main:main")
hopper = launcher("hopper_sim.cli:main", stopped=130)  # the CLI's documented Ctrl-C code
