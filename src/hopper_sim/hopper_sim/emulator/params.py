"""Parameter group ``emulator``: what the device emulator emulates (sensors, link, clock)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from hopper_msgs.params import ParamGroup, param

CLOCKS = ("free", "sync")
RELEASES = ("on_enable", "at_start")


@dataclass(frozen=True)
class EmulatorParams(ParamGroup):
    """``hopper emulate`` / ``device_emulator``: the board the hopper_hw driver talks to, emulated."""

    PREFIX: ClassVar[str] = "emulator"
    transport: str = param("serial", "'serial': a pty pair (prints the slave path to open); 'udp': 127.0.0.1",
                           choices=("serial", "udp"))
    udp_port: int = param(0, "UDP port to bind on 127.0.0.1 (0: any free port, printed)", min=0, max=65535)
    clock: str = param("free", "'free': physics steps on the emulator's own clock at timing.control_rate_hz;"
                       " 'sync': one period per valid COMMAND frame (host-paced, deterministic tests)",
                       choices=CLOCKS)
    release: str = param("on_enable", "When the physics starts: 'on_enable' (the robot is held until the motor"
                         " is first enabled) or 'at_start'", choices=RELEASES)
    encoder_counts_per_m: float = param(100000.0, "Leg encoder resolution (counts per metre)", min=0.0,
                                        min_exclusive=True)
    loadcell_n_per_count: float = param(0.001, "Load-cell ADC scale (N per count)", min=0.0, min_exclusive=True)
    loadcell_bias: float = param(50000.0, "Load-cell ADC counts at zero load")
    loadcell_noise: float = param(0.2, "Load-cell noise, standard deviation (N)", min=0.0)
    imu_scale: float = param(0.001, "IMU scale (m/s^2 per count)", min=0.0, min_exclusive=True)
    imu_noise: float = param(0.05, "IMU noise, standard deviation (m/s^2)", min=0.0)
    imu_bias: float = param(0.0, "IMU bias (m/s^2)")
    imu_dv_scale: float = param(1e-6, "IMU delta-velocity per count (m/s; the running integral of the reported"
                                " specific force)", min=0.0, min_exclusive=True)
    latency: float = param(0.0, "One-way link latency (s), both directions", min=0.0, max=1.0)
    drop_rate: float = param(0.001, "Probability that a frame is lost, each direction", min=0.0, max=1.0)
    corrupt_rate: float = param(0.001, "Probability that a frame has one bit flipped, each direction",
                                min=0.0, max=1.0)
    seed: int = param(1, "Seed of the noise, loss and corruption random numbers", min=0)
    truth: str = param("", "Write the ground truth (npz) here at exit; '': not written. Never sent on the link")
