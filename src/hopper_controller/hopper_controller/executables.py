"""The console scripts of this package: each runs its target through :func:`hopper_msgs.entry.launch`
(``setup.py`` ``EXECUTABLES``), so a Ctrl-C during the imports ends it quietly."""

from hopper_msgs.entry import launcher

impedance_controller = launcher("hopper_controller.nodes.impedance_controller:main")
reference = launcher("hopper_controller.nodes.reference:main")
