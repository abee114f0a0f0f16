"""ament_python package hopper_msgs (also pip-installable: pip install -e src/hopper_msgs)."""

from pathlib import Path

from setuptools import find_packages, setup

HERE = Path(__file__).resolve().parent
PACKAGE = "hopper_msgs"
# ros2 run executables: name -> module:function. Each has a shim in scripts/ installed to
# lib/hopper_msgs (where ros2 run looks in a colcon workspace); pip puts the console scripts in bin/.
EXECUTABLES: dict[str, str] = {}
SCRIPTS: list[str] = []

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"lib/{PACKAGE}", [str(p.relative_to(HERE)) for p in sorted(HERE.glob("scripts/*"))]),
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
