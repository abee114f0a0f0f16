"""ros2 launch hopper_sim hopper.launch.py [mode:=lockstep|realtime] [composition:=in_process|separate]
[params_file:=...] [namespace:=hopper]

The control loop of the suite (:func:`hopper_sim.system.node_table.control_loop`: plant and controller in
one ``control_loop`` process, or three processes with ``composition:=separate``) with the
package's config/hopper.yaml (the paper's defaults). For ROS 2 installs (colcon workspace); in the
venv, ``hopper launch`` does the same. When the plant exits (a lockstep run is complete, or it failed)
the whole launch shuts down, as ``hopper launch`` does. Controller and reference follow the plant's
``/clock`` by themselves (no ``use_sim_time`` needed).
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


def generate_launch_description() -> LaunchDescription:
    config = str(Path(get_package_share_directory("hopper_sim")) / "config" / "hopper.yaml")
    return LaunchDescription([
        DeclareLaunchArgument("mode", default_value="lockstep", description="node.mode: lockstep | realtime"),
        DeclareLaunchArgument(
            "composition", default_value="in_process", description="node.composition: in_process | separate"
        ),
        DeclareLaunchArgument("params_file", default_value=config, description="ROS 2 params file"),
        DeclareLaunchArgument("namespace", default_value="hopper", description="namespace of the topics"),
        OpaqueFunction(function=_nodes),
    ])


def _nodes(context) -> list:
    """The processes of the chosen composition; the launch ends when the plant's process exits."""
    mode = LaunchConfiguration("mode")
    params = LaunchConfiguration("params_file")
    namespace = LaunchConfiguration("namespace")
    composition = LaunchConfiguration("composition").perform(context)
    actions: list = []
    for spec in control_loop(composition):
        node = Node(
            package=spec.package,
            executable=spec.executable,
            namespace=namespace,
            parameters=[params, {"node.mode": mode, "node.composition": composition}],
            output="screen",
            emulate_tty=True,
        )
        actions.append(node)
        if spec in (PLANT, LOOP):
            reason = "the plant exited (lockstep run complete, or a failure): stopping the other nodes"
            shutdown = EmitEvent(event=Shutdown(reason=reason))
            actions.append(RegisterEventHandler(OnProcessExit(target_action=node, on_exit=[shutdown])))
    return actions
