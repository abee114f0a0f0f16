"""ament_python layout: package.xml format 3, executables declared in setup.py have installed shims."""

from __future__ import annotations

import ast
import configparser
import importlib
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("hopper_msgs", "hopper_hardware", "hopper_controller", "hopper_sim")


def _setup_constant(pkg: str, name: str):
    """A module-level constant of src/<pkg>/setup.py, read without running setup()."""
    tree = ast.parse((ROOT / "src" / pkg / "setup.py").read_text())
    for node in tree.body:
        targets = [node.target] if isinstance(node, ast.AnnAssign) else getattr(node, "targets", [])
        if any(isinstance(t, ast.Name) and t.id == name for t in targets):
            return ast.literal_eval(node.value)
    raise AssertionError(f"{name} not found in src/{pkg}/setup.py")


@pytest.mark.parametrize("pkg", PACKAGES)
def test_package_xml_is_format_3_with_the_right_name(pkg):
    root = ET.parse(ROOT / "src" / pkg / "package.xml").getroot()
    assert root.tag == "package"
    assert root.get("format") == "3"
    assert root.findtext("name") == pkg
    assert root.find("export/build_type").text == "ament_python"
    assert (ROOT / "src" / pkg / "resource" / pkg).is_file()
    assert _setup_constant(pkg, "PACKAGE") == pkg


@pytest.mark.parametrize("pkg", PACKAGES)
def test_setup_cfg_installs_the_executables_to_lib_package_as_ament_python_does(pkg):
    """colcon build then puts ``plant``, ``player``, ... in lib/<pkg> (``ros2 run``), not on PATH."""
    cfg = configparser.ConfigParser(interpolation=None)
    cfg.read(ROOT / "src" / pkg / "setup.cfg")
    assert cfg["develop"]["script_dir"] == f"$base/lib/{pkg}"
    assert cfg["install"]["install_scripts"] == f"$base/lib/{pkg}"
    for name, target in _setup_constant(pkg, "EXECUTABLES").items():
        module, func = target.split(":")
        assert callable(getattr(importlib.import_module(module), func)), name
    assert not (ROOT / "src" / pkg / "scripts").exists()  # console scripts carry the building interpreter


def test_the_venv_keeps_its_executables_in_bin():
    """``make venv`` overrides the packages' setup.cfg (DIST_EXTRA_CONFIG) so ``.venv/bin/hopper`` exists."""
    cfg = configparser.ConfigParser(interpolation=None)
    cfg.read(ROOT / "venv-scripts.cfg")
    assert cfg["install"]["install_scripts"] == cfg["develop"]["script_dir"] == "$base/bin"
    assert "DIST_EXTRA_CONFIG=$(CURDIR)/venv-scripts.cfg" in (ROOT / "Makefile").read_text()
    for name in ("hopper", "plant", "impedance_controller", "reference", "recorder", "player"):
        assert (Path(sys.executable).parent / name).is_file(), name


@pytest.mark.parametrize("pkg", (*PACKAGES, "hopper_example_driver"))
def test_every_installed_console_script_resolves(pkg):
    """Each console script and robot interface of the installed distribution loads (a name missing from
    ``executables.py`` installs a script that dies with AttributeError)."""
    from importlib.metadata import distribution

    points = [ep for ep in distribution(pkg).entry_points if ep.group in ("console_scripts", "hopper.robot_interfaces")]
    assert points or pkg == "hopper_msgs"
    for ep in points:
        assert callable(ep.load()), ep.name
    scripts = [ep for ep in points if ep.group == "console_scripts"]
    declared = _setup_constant(pkg, "EXECUTABLES") if pkg in PACKAGES else {}
    assert set(declared) <= {ep.name for ep in scripts}
