"""Bond graph files: YAML reader/writer, validation of bad input, SCAP causality, packaging.

The causality expectations are worked out by hand from the junction rules (Section 2), not read
from the code: in Fig. 3 and 6 every storage element can take integral causality; in Fig. 8 the
controller 1-junction's flow is set through the 0-junction by three flow sources (Sf f_ref, MSf on
bonds 3 and 22), so I: M_c on that junction must take derivative causality.
"""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from hopper_sim.bondgraph import GRAPHS_DIR, SHIPPED, graph_path
from hopper_sim.bondgraph.causality import assign_causality
from hopper_sim.bondgraph.model import Bond, Element, GraphError
from hopper_sim.bondgraph.yamlio import dumps, loads, read_graph

ROOT = Path(__file__).resolve().parents[1]
CLI = "import sys; from hopper_sim.cli import main; sys.exit(main(sys.argv[1:]))"


@pytest.mark.parametrize("name", SHIPPED)
def test_yaml_round_trip(name):
    g = read_graph(graph_path(name))
    assert loads(dumps(g)) == g


def test_shipped_graphs_are_package_data():
    assert {p.stem for p in GRAPHS_DIR.glob("*.yaml")} == set(SHIPPED)
    setup = (ROOT / "src" / "hopper_sim" / "setup.py").read_text()
    assert '"hopper_sim.bondgraph": ["graphs/*.yaml"]' in setup


def _ball_text() -> str:
    return graph_path("fig3_ball").read_text()


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda t: t.replace("type: Se, value: -m*g", "type: Spring, value: -m*g"), "unknown type 'Spring'"),
        (lambda t: t.replace("{id: '4', from: v_ball, to: damper}", "{id: '4', from: v_ball, to: floor}"),
         "missing node 'floor'"),
        (lambda t: t.replace("  - {id: '4', from: v_ball, to: damper}\n", ""), "element 'damper' has 0 bonds"),
        (lambda t: t.replace("value: m, initial", "value: mass, initial"), "unknown name(s) mass"),
        (lambda t: t.replace("value: -m*g", "value: __import__('os')"), "only names, numbers"),
        (lambda t: t.replace("elements:", "elements: [\n"), "not valid YAML"),
        (lambda t: t.replace("{id: '2', from: v_ball, to: ball}", "{id: '1', from: v_ball, to: ball}"),
         "duplicate bond id"),
    ],
)
def test_bad_graphs_are_rejected_with_one_line(edit, message):
    text = edit(_ball_text())
    with pytest.raises(GraphError) as info:
        loads(text)
    assert message in str(info.value)
    assert "\n" not in str(info.value)


def test_cli_bad_input_is_one_line_and_exit_2(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(_ball_text().replace("type: I,", "type: Q,"))
    for args in (["derive", str(bad)], ["derive", str(tmp_path / "missing.yaml")], ["simulate", str(bad)]):
        proc = subprocess.run([sys.executable, "-c", CLI, "bondgraph", *args], capture_output=True, text=True,
                              check=False)
        assert proc.returncode == 2, proc.stderr
        assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
        assert proc.stderr.startswith("hopper bondgraph: error:")


def test_scap_fig3_and_fig6_all_integral():
    for name in ("fig3_ball", "fig6_hopper"):
        g = read_graph(graph_path(name))
        c = assign_causality(g)
        assert c.derivative == () and c.conflicts == ()
        for e in g.storage():
            assert c.element_causality(g, e) == "integral"


def test_scap_fig3_strokes_by_hand():
    """One 1-junction, the ball I sets its flow: I receives effort, C and R receive flow, Se gives effort."""
    g = read_graph(graph_path("fig3_ball"))
    c = assign_causality(g)
    assert c.receiver == {"1": "v_ball", "2": "ball", "3": "v_ball", "4": "v_ball"}
    assert c.strong_bond(g, g.node("v_ball")) == "2"


def test_scap_fig8_controller_inertia_in_derivative_causality():
    g = read_graph(graph_path("fig8_impedance"))
    c = assign_causality(g)
    assert c.derivative == ("m_c",)
    assert c.conflicts == ()
    assert c.element_causality(g, g.element("r_c")) == "resistance"
    assert c.element_causality(g, g.element("k_c")) == "integral"
    # The 0-junction's effort comes from the controller 1-junction (bond 1), as e1 = e19 + e20 + e21 implies.
    assert c.strong_bond(g, g.node("ctrl_0")) == "1"


def test_scap_reports_a_second_inertia_on_a_junction_as_derivative():
    """Edit Fig. 3: a second mass on the ball's junction (rigidly attached) cannot have integral causality."""
    g = read_graph(graph_path("fig3_ball"))
    g2 = replace(g, elements=(*g.elements, Element("rider", "I", "m")), bonds=(*g.bonds, Bond("5", "v_ball", "rider")))
    c = assign_causality(g2.validate())
    assert c.derivative == ("rider",)


def test_scap_reports_conflicting_sources_by_name():
    """Edit Fig. 3: two flow sources on the ball's 1-junction: both would set its flow (a conflict)."""
    g = read_graph(graph_path("fig3_ball"))
    extra = (Element("push", "Sf", "0"), Element("pull", "Sf", "0"))
    bonds = (Bond("5", "push", "v_ball"), Bond("6", "pull", "v_ball"))
    c = assign_causality(replace(g, elements=(*g.elements, *extra), bonds=(*g.bonds, *bonds)).validate())
    assert c.conflicts
    assert any("v_ball" in m or "pull" in m for m in c.conflicts)
    with pytest.raises(GraphError, match="causal conflict"):
        from hopper_sim.bondgraph.equations import derive

        derive(replace(g, elements=(*g.elements, *extra), bonds=(*g.bonds, *bonds)))


def test_bondgraph_core_does_not_import_rclpy():
    code = (
        "import sys; import hopper_sim.bondgraph.checks, hopper_sim.bondgraph.integrate, "
        "hopper_sim.bondgraph.transfer; sys.exit('rclpy' in sys.modules)"
    )
    assert subprocess.run([sys.executable, "-c", code], check=False).returncode == 0
