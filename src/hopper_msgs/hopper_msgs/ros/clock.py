"""Which clock a node follows: the plant's ``/clock`` when the robot is simulated, else the system clock.

A simulated robot owns time and publishes ``/clock``; a hardware backend runs on the system clock and
publishes none. The controller, the reference and the recorder therefore follow ``/clock`` by
themselves as soon as one arrives (``use_sim_time`` switched on at run time), in every timing mode, so
``ros2 run`` needs no ``use_sim_time`` from the user. An explicit ``use_sim_time`` (params file or
``-p``) is respected and disables the automatic switch.
"""

from __future__ import annotations

from rclpy.node import Node
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock as ClockMsg

from .. import contract as c
from . import qos
from .overrides import start_overrides

USE_SIM_TIME = "use_sim_time"


def follow_plant_clock(node: Node, always: bool = False) -> None:
    """Switch ``node`` to simulated time when the first ``/clock`` arrives (``always``: at once).

    ``always`` is for lockstep, where only a simulated plant can run and the node must never stamp
    with the system clock.
    """
    if USE_SIM_TIME in start_overrides(node):
        return  # the user chose
    if always:
        node.set_parameters([Parameter(USE_SIM_TIME, value=True)])
        return
    holder: dict = {}

    def on_clock(_msg: ClockMsg) -> None:
        sub = holder.pop("sub", None)
        if sub is None:
            return
        node.destroy_subscription(sub)
        node.set_parameters([Parameter(USE_SIM_TIME, value=True)])
        node.get_logger().info("the plant publishes /clock: following its simulated time")

    holder["sub"] = node.create_subscription(ClockMsg, c.CLOCK, on_clock, qos.CLOCK)
