"""docs/reproduction.md is current: its generated tables equal freshly computed ones, and the numbers
behind the verdicts agree with closed forms computed here independently of hopper_sim.report."""

from __future__ import annotations

import math

import pytest

from hopper_sim import report
from hopper_sim.cli import main
from hopper_sim.report.runs import base_config


@pytest.fixture(scope="module")
def blocks() -> dict[str, str]:
    return report.generate_blocks()


def test_document_tables_are_current(blocks):
    committed = report.read_blocks(report.DOC.read_text())
    assert set(committed) == set(blocks)
    stale = [name for name, body in blocks.items() if committed[name] != body]
    assert not stale, f"docs/reproduction.md is stale in {stale}: run 'hopper report'"


def test_update_document_replaces_only_the_blocks():
    text = (
        "intro\n<!-- generated: a -->\nold\n<!-- /generated: a -->\nmiddle\n"
        "<!-- generated: b -->\n<!-- /generated: b -->\n"
    )
    out = report.update_document(text, {"a": "| x |", "b": "new\nlines"})
    assert out == (
        "intro\n<!-- generated: a -->\n| x |\n<!-- /generated: a -->\nmiddle\n"
        "<!-- generated: b -->\nnew\nlines\n<!-- /generated: b -->\n"
    )
    assert report.read_blocks(out) == {"a": "| x |", "b": "new\nlines"}
    with pytest.raises(ValueError, match="c"):
        report.update_document(text, {"c": "x"})


def _rows(table: str) -> list[list[str]]:
    return [[c.strip() for c in line.strip("|").split("|")] for line in table.splitlines()[2:]]


def test_floor_column_is_r_g_times_touchdown_speed(blocks):
    cfg = base_config()
    for row in _rows(blocks["claim3"]):
        h = float(row[0])
        floor = cfg.robot.r_g * math.sqrt(2 * cfg.scenario.g * h)
        assert float(row[2]) == pytest.approx(floor, abs=0.05)
        assert all(float(x) >= floor - 0.05 for x in row[3:])


def test_literal_law_rows_state_what_the_metrics_give(blocks):
    """The literal-law drop rows: limiter hit, no rest, target missed; the force-limit rows: target met."""
    rows = _rows(blocks["force_limit"])
    assert len(rows) == 3 * 2 * 3
    for row in rows:
        met = row[-1] == "yes"
        assert met == (row[2] == "force_limit"), row


def test_feasibility_rows_follow_the_closed_forms(blocks):
    cfg = base_config()
    m = cfg.robot.m_b + cfg.robot.m_t
    v2 = 2 * cfg.scenario.g * 0.08
    for row in _rows(blocks["feasibility"]):
        f_lim = float(row[0])
        net = f_lim - m * cfg.scenario.g
        if net <= 0:
            assert row[2] == "-" and row[-1] == "no"
            continue
        stroke = m * m * v2 / (2 * cfg.robot.m_b * net)
        assert float(row[2]) == pytest.approx(stroke, abs=0.0005)
        if stroke > cfg.robot.l_b - cfg.robot.z_bls:
            assert row[-1] == "no" and row[10] == "yes"  # shortfall: the limiter hit is reported


def test_figures_exist_and_are_small():
    for name in ("drop_gif", "drop_body", "drop_state", "hop_gif"):
        path = report.FIGURES / f"{name}.png"
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert path.stat().st_size < 200_000


def test_report_check_verb_flags_a_stale_document(tmp_path, capsys):
    doc = tmp_path / "r.md"
    doc.write_text(report.DOC.read_text().replace("| paper @ 1 kHz |", "| paper @ 2 kHz |"))
    assert main(["report", "--check", "--doc", str(doc)]) == 1
    assert "claim1" in capsys.readouterr().out
    assert main(["report", "--doc", str(doc), "--no-figures"]) == 0
    assert main(["report", "--check", "--doc", str(doc)]) == 0
    assert main(["report", "--check", "--doc", str(tmp_path / "missing.md")]) == 2
