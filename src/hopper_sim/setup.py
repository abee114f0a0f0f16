"""ament_python package hopper_sim (also pip-installable: pip install -e src/hopper_sim)."""

from pathlib import Path

from setuptools import find_packages, setup

HERE = Path(__file__).resolve().parent
PACKAGE = "hopper_sim"
# ros2 run executables: name -> module:function, console scripts that setup.cfg installs to lib/<package>
# (colcon build; their shebang is the interpreter that built them). pip install -e puts them in the venv's bin/.
EXECUTABLES = {
    "plant": "hopper_sim.nodes.plant:main",
    "control_loop": "hopper_sim.nodes.control_loop:main",
    "recorder": "hopper_sim.nodes.recorder:main",
    "player": "hopper_sim.nodes.player:main",
    "device_emulator": "hopper_sim.emulator.main:main",
}
SCRIPTS = ["hopper = hopper_sim.executables:hopper"]  # the venv's own command for the same nodes

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={"hopper_sim.bondgraph": ["graphs/*.yaml"]},  # the paper's bond graphs (Fig. 3, 6, 8)
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        # config/ and launch/ are symlinks to the workspace-level folders.
        (f"share/{PACKAGE}/config", ["config/hopper.yaml"]),
        (f"share/{PACKAGE}/launch", [str(p.relative_to(HERE)) for p in sorted(HERE.glob("launch/*.py"))]),
    ],
    install_requires=[
        "hopper_msgs", "hopper_controller", "hopper_hardware",
        "numpy", "scipy", "matplotlib", "rosbags", "sympy", "tqdm",
    ],
    zip_safe=True,
    maintainer="hopper maintainers",
    maintainer_email="hopper@example.org",
    description="Simulated monopod hopper, offline closed loop, bags and analysis",
    license="Apache-2.0",
    entry_points={
        # the simulator is a robot-interface backend like any driver (hopper_msgs.robot_interface)
        "hopper.robot_interfaces": ["sim = hopper_sim.interface:SimulatedRobot"],
        # each executable through hopper_msgs.entry (a Ctrl-C during its imports is a quiet exit)
        "console_scripts": [f"{name} = {PACKAGE}.executables:{name}" for name in EXECUTABLES] + SCRIPTS,
    },
)
