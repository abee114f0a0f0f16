"""ros2 launch hopper_sim hopper.launch.py [mode:=lockstep|realtime] [params_file:=...] [namespace:=hopper]

The three nodes of the suite with the package's config/hopper.yaml (the paper's defaults). For real
ROS 2 installs (colcon workspace); in the venv, ``hopper launch`` does the same.
"""

from pathlib import Path

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

NODES = (
    ("hopper_sim", "plant", False),
    ("hopper_controller", "reference", True),
    ("hopper_controller", "impedance_controller", True),
)
"""(package, executable, uses simulated time)."""


def generate_launch_description() -> LaunchDescription:
    config = str(Path(get_package_share_directory("hopper_sim")) / "config" / "hopper.yaml")
    mode = LaunchConfiguration("mode")
    params = LaunchConfiguration("params_file")
    namespace = LaunchConfiguration("namespace")
    actions = [
        DeclareLaunchArgument("mode", default_value="lockstep", description="node.mode: lockstep | realtime"),
        DeclareLaunchArgument("params_file", default_value=config, description="ROS 2 params file"),
        DeclareLaunchArgument("namespace", default_value="hopper", description="namespace of the topics"),
    ]
    for package, executable, sim_time in NODES:
        overrides = {"node.mode": mode}
        if sim_time:
            overrides["use_sim_time"] = True
        actions.append(
            Node(
                package=package,
                executable=executable,
                namespace=namespace,
                parameters=[params, overrides],
                output="screen",
                emulate_tty=True,
            )
        )
    return LaunchDescription(actions)
