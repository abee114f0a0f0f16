"""ament_python package hopper_msgs (also pip-installable: pip install -e src/hopper_msgs)."""

from setuptools import find_packages, setup

PACKAGE = "hopper_msgs"
# ros2 run executables: name -> module:function, console scripts that setup.cfg installs to lib/<package>
# (colcon build; their shebang is the interpreter that built them). pip install -e puts them in the venv's bin/.
EXECUTABLES: dict[str, str] = {}
SCRIPTS: list[str] = []

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    package_data={"hopper_msgs.ros": ["fastdds_profile.xml"]},  # Fast DDS timings (hopper_msgs.ros.delivery)
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["pyyaml"],
    zip_safe=True,
    maintainer="hopper maintainers",
    maintainer_email="hopper@example.org",
    description="Topic contract of the hopper suite",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [f"{name} = {target}" for name, target in EXECUTABLES.items()] + SCRIPTS,
    },
)
