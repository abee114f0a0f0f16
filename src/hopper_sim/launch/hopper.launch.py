"""ros2 launch hopper_sim hopper.launch.py [mode:=lockstep|realtime] [composition:=in_process|separate]
[params_file:=...] [namespace:=hopper] [emulate:=true]

The control loop of the suite (:func:`hopper_sim.system.node_table.control_loop`: plant and controller in
one ``control_loop`` process, or three processes with ``composition:=separate``) with the
package's config/hopper.yaml (the paper's defaults). For ROS 2 installs (colcon workspace); in the
venv, ``hopper launch`` does the same. When the plant exits (a lockstep run is complete, or it failed)
the whole launch shuts down, as ``hopper launch`` does. Controller and reference follow the plant's
``/clock`` by themselves (no ``use_sim_time`` needed).

``emulate:=true`` (``hopper launch --backend hopper_hw --emulate``): the device emulator is started first
(from the same params file; the launch waits for the port it prints), the loop runs realtime (whatever
``mode:=`` says: the hardware backend has no simulated time) with ``node.backend: hopper_hw`` pointed at
it (:mod:`hopper_sim.system.emulated`), and the emulator is stopped by its PID when the plant's process
has exited (so the motor is at 0 N first). No recorder: run ``ros2 run hopper_sim recorder`` beside it
(its bag then has no ground truth: ``hopper launch --emulate --record`` adds it).
"""

from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from hopper_sim.system.node_table import LOOP, PLANT, control_loop

EMULATORS: list = []
"""The device emulators this launch file started (``emulate:=true``), for whoever has to clean up."""


def generate_launch_description() -> LaunchDescription:
    config = str(Path(get_package_share_directory("hopper_sim")) / "config" / "hopper.yaml")
    return LaunchDescription([
        DeclareLaunchArgument("mode", default_value="lockstep", description="node.mode: lockstep | realtime"),
        DeclareLaunchArgument(
            "composition", default_value="in_process", description="node.composition: in_process | separate"
        ),
        DeclareLaunchArgument("params_file", default_value=config, description="ROS 2 params file"),
        DeclareLaunchArgument("namespace", default_value="hopper", description="namespace of the topics"),
        DeclareLaunchArgument(
            "emulate", default_value="false",
            description="true: start the device emulator, run the loop realtime on node.backend hopper_hw against it",
        ),
        OpaqueFunction(function=_nodes),
    ])


def _nodes(context) -> list:
    """The processes of the chosen composition; the launch ends when the plant's process exits."""
    mode = LaunchConfiguration("mode")
    params = LaunchConfiguration("params_file")
    namespace = LaunchConfiguration("namespace")
    composition = LaunchConfiguration("composition").perform(context)
    overrides = {"node.mode": mode, "node.composition": composition}
    on_plant_exit: list = []
    if LaunchConfiguration("emulate").perform(context).strip().lower() in ("true", "1", "yes"):
        values, stop = _emulator(LaunchConfiguration("params_file").perform(context))
        overrides |= values
        on_plant_exit.append(OpaqueFunction(function=stop))
    actions: list = []
    for spec in control_loop(composition):
        node = Node(
            package=spec.package,
            executable=spec.executable,
            namespace=namespace,
            parameters=[params, overrides],
            output="screen",
            emulate_tty=True,
        )
        actions.append(node)
        if spec in (PLANT, LOOP):
            reason = "the plant exited (lockstep run complete, or a failure): stopping the other nodes"
            shutdown = EmitEvent(event=Shutdown(reason=reason))
            actions.append(RegisterEventHandler(OnProcessExit(target_action=node, on_exit=[shutdown, *on_plant_exit])))
    return actions


def _emulator(params_file: str):
    """Start the device emulator of ``params_file``; the parameter overrides that point the loop at it, and the
    function (for an OpaqueFunction) that stops it. A combination that cannot work raises one line."""
    from hopper_sim.config import load_config
    from hopper_sim.emulator.process import start_emulator
    from hopper_sim.system.emulated import check_emulated, driver_values

    forced = {"node.mode": "realtime", "node.backend": "hopper_hw"}
    cfg = load_config(params_file, values=forced)
    check_emulated(cfg)
    emu = start_emulator(params_file=params_file)
    EMULATORS.append(emu)

    def stop(context) -> None:
        emu.stop()

    return {**forced, **driver_values(cfg, emu.hardware_values())}, stop
