"""Parameter group ``hardware``: the link to the motor-drive/sensor board, its calibration, the estimator."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from hopper_msgs.params import ParamError, ParamGroup, param

TRANSPORTS = ("serial", "udp")
SENSOR_MODES = ("estimated", "ideal")
GROUND_MODELS = ("compliant", "rigid")
STAMPS = ("host", "device")


@dataclass(frozen=True)
class HardwareParams(ParamGroup):
    """The ``hopper_hw`` robot interface (docs/protocol.md, README section 'Running on a real robot')."""

    PREFIX: ClassVar[str] = "hardware"
    # Link.
    transport: str = param("serial", "Link to the board: 'serial' (hardware.port) or 'udp' (hardware.address)",
                           choices=TRANSPORTS)
    port: str = param("/dev/ttyUSB0", "Serial port of the board (a pty of hopper emulate works the same)")
    baud: int = param(921600, "Serial baud rate (a 37-byte frame at 1 kHz needs >= 400000)", min=1200, max=12_000_000)
    address: str = param("127.0.0.1", "UDP: IP address of the board")
    udp_port: int = param(7400, "UDP: port of the board", min=1, max=65535)
    connect_timeout: float = param(1.0, "Seconds to wait for the board's first valid frame on configure/activate",
                                   min=0.0, min_exclusive=True, max=60.0)
    read_timeout: float = param(0.02, "No valid frame for this long (s): link lost, the backend raises",
                                min=0.0, min_exclusive=True, max=10.0)
    sample_wait: float = param(0.002, "read() waits at most this long (s) for a sample newer than the last one;"
                               " 0: return the newest at once", min=0.0, max=1.0)
    reconnect: bool = param(True, "After a link loss, reopen the link on the next read (the motor stays"
                            " disabled until activate); false: every read raises until close/configure")
    reconnect_period: float = param(0.2, "Seconds between reconnect attempts", min=0.0, min_exclusive=True, max=60.0)
    device_watchdog_timeout: float = param(0.05, "Device watchdog (s): the drive disables the motor when no"
                                           " valid command arrives for this long", min=0.001, max=60.0)
    stamp: str = param("host", "RobotState.t: 'host' (device time mapped onto the caller's clock) or 'device'"
                       " (the board's clock, s since its boot)", choices=STAMPS)
    # Calibration (the board reports counts).
    counts_per_m: float = param(100000.0, "Leg encoder counts per metre of leg length", min=0.0, min_exclusive=True)
    leg_offset: float = param(0.0, "Leg length at encoder count 0 (m)")
    loadcell_n_per_count: float = param(0.001, "Load-cell scale (N per ADC count)", min=0.0, min_exclusive=True)
    loadcell_bias: float = param(50000.0, "Load-cell ADC counts at zero load (tare)")
    imu_scale: float = param(0.001, "IMU vertical specific force per count (m/s^2)", min=0.0, min_exclusive=True)
    imu_bias: float = param(0.0, "IMU bias (m/s^2), subtracted after scaling")
    imu_dv_scale: float = param(1e-6, "IMU delta-velocity (the running integral of the specific force) per count"
                                " (m/s)", min=0.0, min_exclusive=True)
    gravity: float = param(9.81, "Local gravity (m/s^2) the IMU's specific force is corrected with", min=0.0)
    # State estimator.
    sensors: str = param("estimated", "'estimated': states from encoder, load cell and IMU; 'ideal': the device"
                         " reports the true states (the emulator only, for comparison)", choices=SENSOR_MODES)
    contact_on: float = param(5.0, "Load-cell force (N) above which the toe is on the ground", min=0.0)
    contact_off: float = param(2.0, "Load-cell force (N) below which the toe has left the ground (hysteresis)")
    ground_model: str = param("compliant", "Toe height in stance: 'compliant' (indentation from the load cell and"
                              " ground_k, ground_r) or 'rigid' (z_t = 0)", choices=GROUND_MODELS)
    ground_k: float = param(10000.0, "Ground stiffness of the compliant model (N/m)", min=0.0, min_exclusive=True)
    ground_r: float = param(40.0, "Ground damping of the compliant model (N s/m)", min=0.0, min_exclusive=True)
    leg_rate_tau: float = param(0.001, "Time constant (s) of the leg-rate low-pass (its latency)", min=0.0)
    velocity_blend_tau: float = param(0.02, "Stance: time constant (s) with which the IMU-integrated body velocity"
                                      " is pulled to the leg kinematics", min=0.0, min_exclusive=True)
    initial_toe_height: float = param(0.0, "Toe height (m) if the robot starts in the air (a drop rig); standing: 0")
    initial_velocity: float = param(0.0, "Body and toe velocity (m/s) at the first sample: 0 for a robot at rest;"
                                    " the paper's hop starts at its first impact, -4 pi A f")

    def check(self) -> None:
        if self.contact_off >= self.contact_on:
            raise ParamError(f"parameter '{self.key('contact_off')}': must be below hardware.contact_on"
                             f" ({self.contact_on:g} N), got {self.contact_off:g}")
