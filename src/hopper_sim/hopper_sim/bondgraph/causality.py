"""Sequential causality assignment procedure (SCAP), Section 2 ("the notion of causality").

The causal stroke of a bond sits at the end that receives effort (and returns flow). Steps:

1. sources: Se/MSe impose effort (stroke at the far end), Sf/MSf impose flow (stroke at the source);
   propagate through the junctions;
2. storage elements, in file order, get integral causality if still free (I receives effort, C
   imposes it); propagate. A storage element whose bond was already fixed the other way is in
   derivative causality;
3. R elements still free get resistance causality (R receives flow); propagate;
4. bonds between junctions still free (zero-order loops) get an arbitrary stroke; propagate.

Junction rules: a 0-junction has exactly one bond with its stroke at the junction (the bond that sets
the common effort), a 1-junction exactly one bond with its stroke away from it (the bond that sets the
common flow). Violations are reported as conflicts, by element name.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from .model import Element, Graph, Junction


@dataclass(frozen=True)
class Causality:
    """``receiver[bond id]``: the node at the stroke end of the bond (it receives the effort)."""

    receiver: dict[str, str]
    derivative: tuple[str, ...]
    """Storage elements in derivative causality."""
    conflicts: tuple[str, ...]
    """Causal conflicts (a source forced against its kind, a junction with two strong bonds)."""
    arbitrary: tuple[str, ...]
    """Elements and bonds whose causality was chosen (step 3 and 4), not implied."""

    def element_causality(self, graph: Graph, element: Element) -> str:
        """'integral' / 'derivative' (I, C), 'resistance' / 'conductance' (R), 'effort' / 'flow' (sources)."""
        bond = graph.bonds_of(element.name)[0]
        receives_effort = self.receiver[bond.id] == element.name
        if element.type == "I":
            return "integral" if receives_effort else "derivative"
        if element.type == "C":
            return "derivative" if receives_effort else "integral"
        if element.type == "R":
            return "conductance" if receives_effort else "resistance"
        return "flow" if receives_effort else "effort"

    def strong_bond(self, graph: Graph, junction: Junction) -> str:
        """The bond that sets the junction's common variable (effort of a 0, flow of a 1)."""
        for b in graph.bonds_of(junction.name):
            at_junction = self.receiver[b.id] == junction.name
            if at_junction == (junction.type == "0"):
                return b.id
        raise ValueError(f"junction {junction.name!r} has no strong bond")


class _Assigner:
    def __init__(self, graph: Graph):
        self.g = graph
        self.receiver: dict[str, str] = {}
        self.conflicts: list[str] = []
        self.junctions = {j.name: j for j in graph.junctions}

    def set(self, bond_id: str, receiver: str, who: str) -> bool:
        """Fix a stroke; returns False (and records a conflict) if it was fixed the other way."""
        old = self.receiver.get(bond_id)
        if old is not None:
            if old != receiver:
                self.conflicts.append(f"{who}: bond {bond_id} already has its stroke at {old!r}")
                return False
            return True
        self.receiver[bond_id] = receiver
        self._propagate(bond_id)
        return True

    def _propagate(self, bond_id: str) -> None:
        queue = deque(n for n in (self.g.bond(bond_id).tail, self.g.bond(bond_id).head) if n in self.junctions)
        while queue:
            j = self.junctions[queue.popleft()]
            for b in self._apply_rule(j):
                other = b.other(j.name)
                if other in self.junctions:
                    queue.append(other)

    def _apply_rule(self, j: Junction):
        """Junction rule for ``j``; yields the bonds it newly fixed."""
        bonds = self.g.bonds_of(j.name)
        # "strong" = the bond that sets the common variable: stroke at a 0, stroke away from a 1.
        strong = [b for b in bonds if b.id in self.receiver and self._is_strong(b, j)]
        free = [b for b in bonds if b.id not in self.receiver]
        if len(strong) > 1:
            msg = f"junction {j.name!r}: bonds {', '.join(b.id for b in strong)} all set its common " + (
                "effort" if j.type == "0" else "flow"
            )
            if msg not in self.conflicts:
                self.conflicts.append(msg)
            return
        if len(strong) == 1:
            for b in free:
                self.receiver[b.id] = b.other(j.name) if j.type == "0" else j.name
                yield b
        elif len(free) == 1:
            b = free[0]
            self.receiver[b.id] = j.name if j.type == "0" else b.other(j.name)
            yield b

    def _is_strong(self, b, j: Junction) -> bool:
        at_junction = self.receiver[b.id] == j.name
        return at_junction if j.type == "0" else not at_junction


def assign_causality(graph: Graph) -> Causality:
    """SCAP on ``graph``; never raises on conflicts (they are reported in the result)."""
    a = _Assigner(graph)
    derivative, arbitrary = [], []
    for e in graph.elements:  # 1. sources
        b = graph.bonds_of(e.name)[0]
        if e.type in ("Se", "MSe"):
            a.set(b.id, b.other(e.name), f"source {e.name!r}")
        elif e.type in ("Sf", "MSf"):
            a.set(b.id, e.name, f"source {e.name!r}")
    for e in graph.storage():  # 2. storage, integral preferred
        b = graph.bonds_of(e.name)[0]
        integral = e.name if e.type == "I" else b.other(e.name)
        if b.id in a.receiver:
            if a.receiver[b.id] != integral:
                derivative.append(e.name)
        else:
            a.set(b.id, integral, f"storage {e.name!r}")
    for e in graph.elements:  # 3. resistors
        if e.type == "R":
            b = graph.bonds_of(e.name)[0]
            if b.id not in a.receiver:
                arbitrary.append(e.name)
                a.set(b.id, b.other(e.name), f"resistor {e.name!r}")
    for b in graph.bonds:  # 4. what is left (zero-order causal loops)
        if b.id not in a.receiver:
            arbitrary.append(f"bond {b.id}")
            a.set(b.id, b.head, f"bond {b.id}")
    # Final audit of every junction (a conflict may be invisible to the incremental rules).
    for j in graph.junctions:
        bonds = graph.bonds_of(j.name)
        n_strong = sum((a.receiver[b.id] == j.name) == (j.type == "0") for b in bonds)
        if n_strong != 1:
            msg = f"junction {j.name!r}: {n_strong} bonds set its common {'effort' if j.type == '0' else 'flow'}"
            if not any(m.startswith(f"junction {j.name!r}") for m in a.conflicts):
                a.conflicts.append(msg)
    return Causality(dict(a.receiver), tuple(derivative), tuple(a.conflicts), tuple(arbitrary))
