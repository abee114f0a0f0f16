"""config/hopper.yaml against the parameter dataclasses: no drift, no missing key, errors name the key."""

from __future__ import annotations

import pytest
import yaml

from hopper_msgs.params import ParamError, read_params_file
from hopper_sim.config import DEFAULT_PARAMS_FILE, SCHEMA, RunConfig, load_config


def test_yaml_values_equal_the_dataclass_defaults():
    """Every value in config/hopper.yaml is the default of its dataclass field (one source of truth)."""
    from_file = read_params_file(DEFAULT_PARAMS_FILE)
    defaults = RunConfig().as_dict()
    drift = {k: (v, defaults.get(k)) for k, v in from_file.items() if k not in defaults or defaults[k] != v}
    assert not drift, f"config/hopper.yaml differs from the defaults: {drift}"


def test_every_schema_key_is_in_the_yaml():
    from_file = read_params_file(DEFAULT_PARAMS_FILE)
    missing = sorted(set(SCHEMA.names()) - set(from_file))
    assert not missing, f"missing from config/hopper.yaml: {missing}"


def test_yaml_is_a_ros2_params_file_for_every_node():
    doc = yaml.safe_load(DEFAULT_PARAMS_FILE.read_text())
    assert list(doc) == ["/**"]
    assert list(doc["/**"]) == ["ros__parameters"]


def test_assignments_override_and_are_validated():
    cfg = load_config(DEFAULT_PARAMS_FILE, ["alpha.f_lim=80", "robot.contact_law=unilateral"])
    assert cfg.alpha.f_lim == 80.0
    assert cfg.robot.contact_law == "unilateral"
    assert cfg.robot.m_b == RunConfig().robot.m_b
    for bad, key in [
        ("robot.m_b=-1", "robot.m_b"),
        ("timing.control_rate_hz=0", "timing.control_rate_hz"),
        ("robot.mass=1", "robot.mass"),
        ("robot.m_b=heavy", "robot.m_b"),
        ("robot.contact_law=sticky", "robot.contact_law"),
        ("sim.substeps=2.5", "sim.substeps"),
        ("robot.z_bls=2.0", "robot.z_bls"),
    ]:
        with pytest.raises(ParamError, match=key.replace(".", r"\.")):
            load_config(None, [bad])
