"""ament_python package hopper_controller (also pip-installable: pip install -e src/hopper_controller)."""

from setuptools import find_packages, setup

PACKAGE = "hopper_controller"
# ros2 run executables: name -> module:function, console scripts that setup.cfg installs to lib/<package>
# (colcon build; their shebang is the interpreter that built them). pip install -e puts them in the venv's bin/.
EXECUTABLES = {
    "impedance_controller": "hopper_controller.nodes.impedance_controller:main",
    "reference": "hopper_controller.nodes.reference:main",
}
SCRIPTS: list[str] = []

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["hopper_msgs", "numpy"],
    zip_safe=True,
    maintainer="hopper maintainers",
    maintainer_email="hopper@example.org",
    description="Impedance controller and toe reference for a monopod hopper",
    license="Apache-2.0",
    entry_points={
        # each executable through hopper_msgs.entry (a Ctrl-C during its imports is a quiet exit)
        "console_scripts": [f"{name} = {PACKAGE}.executables:{name}" for name in EXECUTABLES] + SCRIPTS,
    },
)
