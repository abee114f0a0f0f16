"""The layout's import rules, read from the code itself (``ast``), and a check that they can fail.

* The ROS-free core (physics, the offline loop, analysis, bags, the report, the system table, the
  controller laws, the contract's plain modules) imports no rclpy and no message package, not even
  through another module of the project.
* Nodes never import the CLI, the report or the analysis.
* Nothing outside ``hopper_sim.cli`` imports ``hopper_sim.cli``.
* Bag I/O imports, of the project, only the contract package and itself.
"""

from __future__ import annotations

import ast
from collections.abc import Iterable, Mapping
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGES = ("hopper_msgs", "hopper_hardware", "hopper_controller", "hopper_sim")
ROS_MODULES = (
    "rclpy",
    "rcl_interfaces",
    "builtin_interfaces",
    "std_msgs",
    "geometry_msgs",
    "rosgraph_msgs",
    "lifecycle_msgs",
    "diagnostic_msgs",
    "launch",
    "launch_ros",
    "ament_index_python",
)
ROS_FREE = (
    "hopper_msgs.contract",
    "hopper_msgs.params",
    "hopper_msgs.types",
    "hopper_controller.alpha",
    "hopper_controller.admittance",
    "hopper_controller.controller",
    "hopper_controller.force_limit",
    "hopper_controller.impedance",
    "hopper_controller.params",
    "hopper_controller.reference",
    "hopper_sim.physics",
    "hopper_sim.bondgraph",
    "hopper_sim.sweep",
    "hopper_sim.analysis",
    "hopper_sim.bag",
    "hopper_sim.report",
    "hopper_sim.system",
    "hopper_sim.closed_loop",
    "hopper_sim.config",
    "hopper_hardware",
    "hopper_sim.emulator",
)
NODES = ("hopper_sim.nodes", "hopper_controller.nodes")
NOT_FROM_NODES = ("hopper_sim.cli", "hopper_sim.report", "hopper_sim.analysis")


def module_name(path: Path) -> str:
    rel = path.relative_to(path.parents[len(path.relative_to(SRC).parts) - 2]).with_suffix("")
    parts = list(rel.parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(path: Path, name: str) -> set[str]:
    """Every module ``path`` imports, lazy (function-level) imports included, relative ones resolved."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join([*base, node.module] if node.module else base)
            else:
                mod = node.module or ""
            found.add(mod)
            found.update(f"{mod}.{alias.name}" for alias in node.names)  # `from pkg import module`
    return found


def project_graph() -> dict[str, set[str]]:
    graph = {}
    for package in PACKAGES:
        for path in sorted((SRC / package / package).rglob("*.py")):
            name = module_name(path)
            graph[name] = imports_of(path, name)
    return graph


def _within(name: str, prefixes: Iterable[str]) -> bool:
    return any(name == p or name.startswith(p + ".") for p in prefixes)


def violations(graph: Mapping[str, set[str]]) -> list[str]:
    """Every broken rule of the module docstring, as ``module -> import (rule)``."""
    out = []
    for mod, deps in graph.items():
        if _within(mod, ROS_FREE):
            for chain in _ros_chains(graph, mod):
                out.append(f"{' -> '.join(chain)} (the ROS-free core imports ROS)")
        if _within(mod, NODES):
            out += [f"{mod} -> {d} (nodes import no cli/report/analysis)" for d in deps if _within(d, NOT_FROM_NODES)]
        if not _within(mod, ("hopper_sim.cli",)):
            out += [f"{mod} -> {d} (nothing imports the CLI)" for d in deps if _within(d, ("hopper_sim.cli",))]
        if _within(mod, ("hopper_sim.bag",)):
            out += [
                f"{mod} -> {d} (bag I/O imports only the contract)"
                for d in deps
                if _within(d, ("hopper_sim", "hopper_controller")) and not _within(d, ("hopper_sim.bag",))
            ]
    return sorted(set(out))


def _ros_chains(graph: Mapping[str, set[str]], start: str) -> list[list[str]]:
    """Import chains from ``start`` through project modules to a ROS module (one per ROS module reached)."""
    chains, seen, stack = [], {start}, [[start]]
    while stack:
        chain = stack.pop()
        for dep in sorted(graph.get(chain[-1], ())):
            if _within(dep, ROS_MODULES) or _within(dep, ("hopper_msgs.ros", *NODES)):
                chains.append([*chain, dep])
            elif dep in graph and dep not in seen:
                seen.add(dep)
                stack.append([*chain, dep])
    return chains


def test_the_code_keeps_the_import_rules():
    graph = project_graph()
    assert {"hopper_sim.physics.plant", "hopper_sim.nodes.plant", "hopper_msgs.ros.params"} <= set(graph)
    assert violations(graph) == []


@pytest.mark.parametrize(
    ("module", "bad_import", "rule"),
    [
        ("hopper_sim.physics.plant", "rclpy.node", "ROS-free"),
        ("hopper_sim.analysis.metrics", "hopper_msgs.ros.conversions", "ROS-free"),
        ("hopper_sim.nodes.plant", "hopper_sim.report.figures", "nodes import"),
        ("hopper_sim.system.session", "hopper_sim.cli.launch", "CLI"),
        ("hopper_sim.bag.reader", "hopper_sim.config", "bag I/O"),
    ],
)
def test_a_deliberate_violation_is_reported(module, bad_import, rule):
    graph = project_graph()
    graph[module] = {*graph[module], bad_import}
    found = violations(graph)
    assert any(v.startswith(module) and rule in v for v in found), found


def test_a_violation_through_another_module_is_reported():
    graph = project_graph()
    graph["hopper_sim.physics.params"] = {*graph["hopper_sim.physics.params"], "hopper_sim.nodes.recorder"}
    found = violations(graph)
    assert any("hopper_sim.physics.plant -> hopper_sim.physics.params -> hopper_sim.nodes.recorder" in v for v in found)
