"""``hopper run`` / ``hopper launch``, the process manager and the ROS 2 launch file."""

from __future__ import annotations

import ast
import importlib.util
import os
import signal
import subprocess
import sys
import time
import types
from pathlib import Path

import pytest
from ros_helpers import REPO, ros_domain_fixture  # noqa: F401 (fixtures)

from hopper_sim.system.node_table import CONTROL_LOOP, IN_PROCESS_LOOP
from hopper_sim.system.processes import LaunchError, NodeSet, executable_target, node_command

HOPPER = [str(Path(sys.executable).with_name("hopper"))]
LAUNCH_FILE = REPO / "src" / "hopper_sim" / "launch" / "hopper.launch.py"


def declared_executables() -> dict[str, set[str]]:
    """``{package: executables}`` from the setup.py EXECUTABLES of every package (read as source)."""
    found: dict[str, set[str]] = {}
    for setup in (REPO / "src").glob("*/setup.py"):
        tree = ast.parse(setup.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Assign) and any(getattr(t, "id", "") == "EXECUTABLES" for t in node.targets):
                found[setup.parent.name] = set(ast.literal_eval(node.value))
    return found


class _Recorded:
    """A stand-in for a launch action: keeps its arguments."""

    def __init__(self, *args, **kwargs):
        self.args, self.kwargs = args, kwargs


def _stub_launch_modules(monkeypatch, share: Path) -> None:
    """Minimal ``launch``/``launch_ros``/``ament_index_python`` so the launch file runs without ROS 2 installed."""
    names = {
        "launch": ["LaunchDescription"],
        "launch.actions": ["DeclareLaunchArgument", "EmitEvent", "OpaqueFunction", "RegisterEventHandler"],
        "launch.event_handlers": ["OnProcessExit"],
        "launch.events": ["Shutdown"],
        "launch.substitutions": ["LaunchConfiguration"],
        "launch_ros.actions": ["Node"],
    }
    for module, classes in names.items():
        mod = types.ModuleType(module)
        for cls in classes:
            setattr(mod, cls, type(cls, (_Recorded,), {}))
        monkeypatch.setitem(sys.modules, module, mod)
    sys.modules["launch.substitutions"].LaunchConfiguration.perform = lambda self, context: context[self.args[0]]
    ament = types.ModuleType("ament_index_python.packages")
    ament.get_package_share_directory = lambda pkg: str(share / pkg)
    monkeypatch.setitem(sys.modules, "ament_index_python.packages", ament)


@pytest.mark.parametrize(("composition", "expected"), [("separate", CONTROL_LOOP), ("in_process", IN_PROCESS_LOOP)])
def test_launch_file_runs_the_node_table_and_shuts_down_when_the_plant_exits(
    monkeypatch, tmp_path, composition, expected
):
    _stub_launch_modules(monkeypatch, tmp_path)
    spec = importlib.util.spec_from_file_location("hopper_launch_file", LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    declared = module.generate_launch_description().args[0]
    arguments = {a.args[0]: a for a in declared if type(a).__name__ == "DeclareLaunchArgument"}
    assert arguments["composition"].kwargs["default_value"] == "in_process"
    opaque = [a for a in declared if type(a).__name__ == "OpaqueFunction"]
    actions = opaque[0].kwargs["function"]({"composition": composition, "emulate": "false"})
    nodes = [a for a in actions if type(a).__name__ == "Node"]
    assert [(n.kwargs["package"], n.kwargs["executable"]) for n in nodes] == [
        (s.package, s.executable) for s in expected
    ]
    for n in nodes:  # no use_sim_time from the launch file: the nodes follow the plant's /clock themselves
        assert not any("use_sim_time" in p for p in n.kwargs["parameters"] if isinstance(p, dict))
        assert {"node.composition": composition}.items() <= n.kwargs["parameters"][1].items()
    plant = next(n for n, s in zip(nodes, expected, strict=True) if s.name in ("plant", "loop"))
    handlers = [a.args[0] for a in actions if type(a).__name__ == "RegisterEventHandler"]
    assert len(handlers) == 1 and handlers[0].kwargs["target_action"] is plant
    assert type(handlers[0].kwargs["on_exit"][0].kwargs["event"]).__name__ == "Shutdown"
    config = arguments["params_file"]
    assert config.kwargs["default_value"] == str(tmp_path / "hopper_sim" / "config" / "hopper.yaml")
    executables = declared_executables()
    for s in expected:
        assert s.executable in executables[s.package]
        assert executable_target(s.package, s.executable) == f"{s.package}.executables:{s.executable}"
    assert (REPO / "src" / "hopper_sim" / "config" / "hopper.yaml").exists()  # what setup.py installs to share/


def test_launch_file_emulate_starts_the_emulator_and_points_the_loop_at_it(monkeypatch, tmp_path):
    """emulate:=true: the emulator runs (a real process) before the loop's node is described, the loop gets its
    port, hopper_hw and realtime, and the plant's exit stops the emulator (after the motor's 0 N)."""
    _stub_launch_modules(monkeypatch, tmp_path)
    spec = importlib.util.spec_from_file_location("hopper_launch_file_emulate", LAUNCH_FILE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    declared = module.generate_launch_description().args[0]
    opaque = [a for a in declared if type(a).__name__ == "OpaqueFunction"]
    config = str(REPO / "config" / "hopper.yaml")
    try:
        actions = opaque[0].kwargs["function"]({"composition": "in_process", "emulate": "true", "params_file": config})
        assert len(module.EMULATORS) == 1 and module.EMULATORS[0].alive()
        emu = module.EMULATORS[0]
        (loop,) = [a for a in actions if type(a).__name__ == "Node"]
        overrides = loop.kwargs["parameters"][1]
        assert overrides["node.backend"] == "hopper_hw" and overrides["node.mode"] == "realtime"
        assert overrides["hardware.transport"] == "serial" and overrides["hardware.port"] == emu.where
        assert overrides["hardware.port"].startswith("/dev/pts/")
        (handler,) = [a.args[0] for a in actions if type(a).__name__ == "RegisterEventHandler"]
        shutdown, stop = handler.kwargs["on_exit"]
        assert type(shutdown).__name__ == "EmitEvent"
        stop.kwargs["function"](None)  # what the launch runs when the plant's process has exited
        assert not emu.alive()
    finally:
        for emu in module.EMULATORS:
            emu.stop()


def run_hopper(args: list[str], env: dict | None = None, timeout: float = 120.0) -> subprocess.CompletedProcess:
    return subprocess.run([*HOPPER, *args], capture_output=True, text=True, timeout=timeout, env=env, cwd=REPO)


def test_hopper_run_unknown_executable_is_a_one_line_error():
    res = run_hopper(["run", "hopper_sim", "no_such_node"])
    assert res.returncode == 2
    assert "no executable 'no_such_node' in package 'hopper_sim'" in res.stderr and "Traceback" not in res.stderr
    with pytest.raises(LaunchError):
        node_command("hopper_controller", "plant")  # plant belongs to hopper_sim


@pytest.mark.parametrize(
    ("package", "executable", "override", "key"),
    [
        ("hopper_controller", "impedance_controller", "alpha.f_lim:=-1.0", "alpha.f_lim"),
        ("hopper_sim", "plant", "node.mode:=fast", "node.mode"),
        ("hopper_controller", "reference", "reference.amplitude:=5.0", "reference.amplitude"),
    ],
)
def test_nodes_refuse_bad_start_parameters_with_one_line_and_exit_2(ros_domain, package, executable, override, key):
    env = {**os.environ, "ROS_DOMAIN_ID": str(ros_domain)}
    res = run_hopper(["run", package, executable, "--ros-args", "-p", override], env=env)
    assert res.returncode == 2, res.stderr
    out = res.stdout + res.stderr
    assert f"parameter '{key}'" in out and "Traceback" not in out
    assert len([line for line in out.splitlines() if line.strip()]) == 1


@pytest.mark.parametrize(
    ("composition", "prefixes"), [("in_process", ("[loop]",)), ("separate", ("[plant]", "[controller]", "[reference]"))]
)
def test_hopper_launch_lockstep_runs_to_the_end_and_exits_zero(ros_domain, composition, prefixes):
    env = {**os.environ, "ROS_DOMAIN_ID": str(ros_domain)}
    env.pop("ROS_AUTOMATIC_DISCOVERY_RANGE", None)  # hopper launch sets LOCALHOST itself
    res = run_hopper(["launch", "--duration", "0.2", "--set", f"node.composition={composition}"], env=env)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "lockstep run complete: 200 samples" in res.stdout
    assert all(prefix in res.stdout for prefix in prefixes), res.stdout
    assert "[hopper.impedance_controller]" in res.stdout and "[hopper.reference]" in res.stdout
    assert "Traceback" not in res.stdout + res.stderr


def test_hopper_launch_refuses_bad_parameters_before_starting_nodes():
    res = run_hopper(["launch", "--set", "alpha.f_lim=-3"])
    assert res.returncode == 2
    assert "alpha.f_lim" in res.stderr and "[plant]" not in res.stdout


def python(code: str) -> list[str]:
    return [sys.executable, "-c", code]


def wait_ready(nodes: NodeSet, *names: str, timeout: float = 30.0) -> None:
    """Wait until each child printed 'ready' (its signal handling is in place)."""
    deadline = time.monotonic() + timeout
    for name in names:
        while "ready" not in nodes.children[name].lines:
            assert time.monotonic() < deadline, f"{name} never got ready"
            nodes.wait(name, 0.05)


def test_node_set_reports_exit_codes_and_escalates_to_sigterm():
    with NodeSet(out=None) as nodes:
        nodes.start("fails", python("import sys; print('bye'); sys.exit(3)"))
        nodes.start("stubborn", python("import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); "
                                       "print('ready', flush=True); time.sleep(60)"))
        nodes.start("clean", python("import time\ntry:\n    print('ready', flush=True)\n    time.sleep(60)\n"
                                    "except KeyboardInterrupt:\n    pass"))
        died = nodes.wait_any(30.0)
        assert died is not None and died.name == "fails" and died.returncode == 3
        wait_ready(nodes, "stubborn", "clean")  # a SIGINT during Python's start-up would not reach the handler
        codes = nodes.stop_all(timeout=0.5)
    assert codes == {"fails": 3, "stubborn": -signal.SIGTERM, "clean": 0}
    assert nodes.failed(codes) == {"fails": 3, "stubborn": -signal.SIGTERM}
    assert nodes.children["fails"].lines == ["bye"]


def test_node_set_stops_its_children_when_the_body_raises():
    nodes = NodeSet(out=None)
    with pytest.raises(RuntimeError), nodes:
        nodes.start("sleeper", python("import time; print('ready', flush=True); time.sleep(60)"))
        wait_ready(nodes, "sleeper")
        raise RuntimeError("test failure")
    assert nodes.children["sleeper"].returncode == -signal.SIGINT  # stopped (by its PID) on the way out


def test_run_ids_stay_strings_through_the_params_file(tmp_path):
    """Hex ids such as 66242e18 or 12345678 would be read back as numbers by YAML and ROS."""
    import yaml

    from hopper_sim.config import RunConfig
    from hopper_sim.system.node_table import new_run_id, write_params_file

    for _ in range(200):
        rid = new_run_id()
        path = write_params_file(RunConfig().with_values({"node.run_id": rid}), tmp_path / "p.yaml")
        loaded = yaml.safe_load(path.read_text())["/**"]["ros__parameters"]["node"]["run_id"]
        assert loaded == rid and isinstance(loaded, str)
        assert not rid.replace("-", "").isdigit()
