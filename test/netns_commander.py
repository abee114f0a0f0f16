"""A foreign node that publishes motor commands (run in a third host's namespace by test/test_two_hosts.py).

It follows the plant's state (``toe/force``) and publishes ``--force`` newtons on ``motor/force_command``
stamped with the newest state it saw, ``--rate`` times a second for ``--duration`` wall seconds: a
well-formed, timely command that only the plant's check of *who* sent it can refuse. Prints
``published N (M with a state stamp)`` at the end.

Usage: python netns_commander.py [--name intruder] [--force 4321] [--rate 250] [--duration 6]
"""

from __future__ import annotations

import argparse
import signal
import sys
import time

import rclpy
from geometry_msgs.msg import WrenchStamped
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from hopper_msgs import contract as c
from hopper_msgs.ros import qos
from hopper_msgs.ros.conversions import stamp_ns, wrench


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--name", default="intruder")
    ap.add_argument("--force", type=float, default=4321.0)
    ap.add_argument("--rate", type=float, default=250.0)
    ap.add_argument("--duration", type=float, default=6.0)
    args = ap.parse_args(argv)
    # Its own SIGINT/SIGTERM handling, as the hopper nodes do (hopper_msgs.ros.runtime): rclpy's handler
    # shuts the context down under a running spin_once, which then fails taking a message ("RuntimeError:
    # Unable to convert call argument '0' to Python object": a two-host test saw it, 1 run in 10)
    stop = {"flag": False}
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop.__setitem__("flag", True))
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = Node(args.name, namespace=c.NAMESPACE)
    newest = [0]
    node.create_subscription(
        WrenchStamped, c.TOE_FORCE, lambda m: newest.__setitem__(0, max(newest[0], stamp_ns(m.header.stamp))),
        qos.LATEST,
    )
    pub = node.create_publisher(WrenchStamped, c.MOTOR_COMMAND, qos.COMMAND)
    sent = stamped = 0
    end = time.monotonic() + args.duration
    try:
        while time.monotonic() < end and not stop["flag"]:
            pub.publish(wrench(newest[0] * 1e-9, args.force))
            sent += 1
            stamped += newest[0] > 0
            rclpy.spin_once(node, timeout_sec=1.0 / args.rate)
    except KeyboardInterrupt:
        pass
    finally:
        print(f"published {sent} ({stamped} with a state stamp)", flush=True)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
