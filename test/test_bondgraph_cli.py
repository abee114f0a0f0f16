"""``hopper bondgraph derive|check|simulate|draw``: output, exit codes, and an edited graph re-derived
and simulated (the user's loop). The simulated ball is compared with the core's exact ball
(hopper_sim.physics.ball.simulate_ball); solve_ivp with rtol 1e-10 is expected to agree to about 1e-6 m."""

from __future__ import annotations

import numpy as np
import pytest

from hopper_sim.bondgraph import graph_path
from hopper_sim.cli import main
from hopper_sim.physics.ball import simulate_ball
from hopper_sim.physics.params import BallParams


def test_derive_prints_strokes_causality_and_equations(capsys):
    assert main(["bondgraph", "derive", "fig8_impedance"]) == 0
    out = capsys.readouterr().out
    assert "19  |ctrl_1 -> m_c   stroke at ctrl_1" in out
    assert "m_c                    I   derivative" in out
    assert "derivative causality: m_c" in out
    assert "d/dt p_toe = " in out and "d/dt q_k_c = " in out


def test_derive_with_mode(capsys):
    assert main(["bondgraph", "derive", "fig3_ball", "--mode", "1"]) == 0
    out = capsys.readouterr().out
    assert "with every swi = 1:" in out
    assert "d/dt p_ball = -b*p_ball/m - g*m - k*q_ground" in out


def test_derive_reports_a_conflict_with_exit_1(tmp_path, capsys):
    text = graph_path("fig3_ball").read_text()
    sources = "  - {name: push, type: Sf, value: '1'}\n  - {name: pull, type: Sf, value: '2'}\n"
    text = text.replace("elements:\n", "elements:\n" + sources)
    text = text.replace("bonds:                 # positive power from -> to\n",
                        "bonds:\n  - {id: '5', from: push, to: v_ball}\n  - {id: '6', from: pull, to: v_ball}\n")
    path = tmp_path / "conflict.yaml"
    path.write_text(text)
    assert main(["bondgraph", "derive", str(path)]) == 1
    assert "conflicts: source 'pull': bond 6" in capsys.readouterr().out


def test_check_exit_0_and_verdicts(capsys):
    assert main(["bondgraph", "check"]) == 0
    out = capsys.readouterr().out
    assert out.count("PASS") == 3
    assert "verdict: all three checks pass" in out


def test_check_exit_1_on_disagreement(capsys):
    """The unilateral contact law of the core is not the graph's swi law: the hopper check says so (exit 1)."""
    assert main(["bondgraph", "check", "--set", "robot.contact_law=unilateral"]) == 1
    assert "DISAGREE  Fig. 6" in capsys.readouterr().out


def test_simulate_edited_ball_matches_the_core(tmp_path, capsys):
    """Edit the ball file (a twice stiffer, half as damped ground), re-derive, simulate; compare with the core
    ball with those parameters."""
    text = graph_path("fig3_ball").read_text()
    edited = text.replace('value: "k*swi(0, q_ground)"', 'value: "2*k*swi(0, q_ground)"').replace(
        'value: "b*swi(0, q_ground)"', 'value: "b/2*swi(0, q_ground)"')
    assert edited.count("2*k*swi") == 1 and edited.count("b/2*swi") == 1
    path = tmp_path / "ball.yaml"
    path.write_text(edited)
    out_csv = tmp_path / "ball.csv"
    args = ["bondgraph", "simulate", str(path), "--duration", "1.0", "--dt", "1e-3", "--out", str(out_csv)]
    assert main(args) == 0
    assert "mode switches" in capsys.readouterr().out
    data = np.genfromtxt(out_csv, delimiter=",", names=True)
    core = simulate_ball(BallParams(k=2e6, b=30.0), 9.81, 1.0, 1e-3)
    assert len(data) == len(core.t)
    assert np.abs(data["y_B"] - core.y).max() < 1e-6


def test_simulate_fig8_runs_and_reaches_the_ground(capsys):
    assert main(["bondgraph", "simulate", "fig8_impedance", "--duration", "0.3", "--every", "50"]) == 0
    out = capsys.readouterr().out
    assert "F_env" in out and "mode switches" in out


@pytest.mark.parametrize(
    "args",
    [
        ["simulate", "fig3_ball", "--input", "nope=1"],
        ["simulate", "fig3_ball", "--initial", "q_x=1"],
        ["simulate", "fig3_ball", "--duration", "-1"],
        ["simulate", "fig3_ball", "--set", "ball.m=-1"],
    ],
)
def test_simulate_bad_arguments_exit_2(args, capsys):
    assert main(["bondgraph", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("hopper bondgraph: error:") and err.count("\n") == 1


def test_draw_writes_a_small_png(tmp_path, capsys):
    out = tmp_path / "g.png"
    assert main(["bondgraph", "draw", "fig6_hopper", "--out", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out.stat().st_size < 200_000


def test_committed_figures_are_small_pngs():
    from hopper_sim.report import FIGURES

    for name in ("fig3_ball", "fig6_hopper", "fig8_impedance"):
        path = FIGURES / f"bondgraph_{name}.png"
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert path.stat().st_size < 200_000
