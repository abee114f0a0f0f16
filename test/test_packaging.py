"""ament_python layout: package.xml format 3, executables declared in setup.py have installed shims."""

from __future__ import annotations

import ast
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("hopper_msgs", "hopper_controller", "hopper_sim")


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
def test_every_executable_has_an_executable_shim_calling_its_target(pkg):
    executables = _setup_constant(pkg, "EXECUTABLES")
    scripts = ROOT / "src" / pkg / "scripts"
    for name, target in executables.items():
        shim = scripts / name
        assert shim.is_file(), f"src/{pkg}/scripts/{name} missing"
        assert os.access(shim, os.X_OK), f"src/{pkg}/scripts/{name} is not executable"
        module, func = target.split(":")
        text = shim.read_text()
        assert text.startswith("#!/usr/bin/env python3")
        assert f"from {module} import {func}" in text
    if scripts.is_dir():
        extra = {p.name for p in scripts.iterdir()} - set(executables)
        assert not extra, f"shims without an EXECUTABLES entry: {extra}"
