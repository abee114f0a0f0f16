"""ament_python package hopper_example_driver: a robot-interface backend registered by entry point."""

from setuptools import find_packages, setup

PACKAGE = "hopper_example_driver"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["hopper_msgs"],
    zip_safe=True,
    maintainer="hopper maintainers",
    maintainer_email="hopper@example.org",
    description="Minimal example driver for the hopper plant node",
    license="Apache-2.0",
    # the plant node finds backends here; run it with: --ros-args -p node.backend:=fake
    entry_points={"hopper.robot_interfaces": ["fake = hopper_example_driver.driver:FakeRobot"]},
)
