"""``hopper emulate``: the device emulator (the simulated robot behind the hardware wire protocol)."""

from __future__ import annotations

import argparse

from ..emulator.main import serve
from .common import add_param_args, add_param_option, config_from_args


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "emulate",
        help="serve the simulated robot as a motor-drive/sensor board on a pty or UDP (for node.backend hopper_hw)",
        description="Prints 'device_emulator serial /dev/pts/N' (or 'udp 127.0.0.1:PORT'); point the driver there"
        " with --set hardware.port=/dev/pts/N. SIGUSR1 presses the e-stop; Ctrl-C stops it.",
    )
    add_param_option(p, "--transport", "emulator.transport")
    add_param_option(p, "--udp-port", "emulator.udp_port", metavar="PORT")
    add_param_option(p, "--clock", "emulator.clock")
    add_param_option(p, "--scenario", "scenario.name", help="scenario.name: hop, drop or ball")
    add_param_option(p, "--truth", "emulator.truth", metavar="NPZ")
    add_param_args(p)
    p.set_defaults(func=lambda args: serve(config_from_args(args)))
