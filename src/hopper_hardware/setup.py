"""ament_python package hopper_hardware (also pip-installable: pip install -e src/hopper_hardware)."""

from setuptools import find_packages, setup

PACKAGE = "hopper_hardware"
# ros2 run executables: name -> module:function (none: the driver is a backend the plant node loads).
EXECUTABLES: dict[str, str] = {}
SCRIPTS: list[str] = []
# Robot interfaces this package provides to the plant node (node.backend: hopper_hw).
ROBOT_INTERFACES = {"hopper_hw": "hopper_hardware.driver:HardwareRobot"}

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["hopper_msgs", "pyserial"],
    zip_safe=True,
    maintainer="hopper maintainers",
    maintainer_email="hopper@example.org",
    description="Hardware driver of the monopod hopper: wire protocol, serial/UDP link, state estimator",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [f"{name} = {target}" for name, target in EXECUTABLES.items()] + SCRIPTS,
        "hopper.robot_interfaces": [f"{name} = {target}" for name, target in ROBOT_INTERFACES.items()],
    },
)
