"""Graphviz DOT for TBAs, WTSs, Büchi WTSs and networks (rational constants written exactly).

Locations and states are nodes (accepting ones `doublecircle`; with several acceptance sets the
node also lists its sets F0, F1, ...), initial ones get an arrow from an invisible point. TBA edges
show `letter guard; clock guard / resets`, WTS edges `weight [action]`.
"""
from __future__ import annotations

from mitlkit.automata.tba import TimedBuchiAutomaton
from mitlkit.systems.wts import WTS

from mitlkit.logic.numbers import fraction_text as frac_text
from .model import as_buchi_graph, as_network


def q(text: object) -> str:
    """A DOT double-quoted string."""
    return '"' + str(text).replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def tba_lines(a: TimedBuchiAutomaton, prefix: str = "") -> list[str]:
    """The node and edge lines of a TBA (names prefixed by `prefix`: several graphs in one file)."""
    lines = []
    for k, loc in enumerate(sorted(a.initial)):
        lines.append(f"  {q(prefix + '__init' + str(k))} [shape=point, label=\"\"];")
    for loc in a.locations:
        sets = [i for i, acc in enumerate(a.acceptance) if loc in acc]
        label = loc + ("\n" + ",".join(f"F{i}" for i in sets) if len(a.acceptance) > 1 and sets else "")
        inv = " && ".join(str(c) for c in a.invariant(loc))
        if inv:
            label += "\n" + inv
        shape = "doublecircle" if sets or not a.acceptance else "circle"  # no set: safety, all accept
        lines.append(f"  {q(prefix + loc)} [shape={shape}, label={q(label)}];")
    for k, loc in enumerate(sorted(a.initial)):
        lines.append(f"  {q(prefix + '__init' + str(k))} -> {q(prefix + loc)};")
    for e in a.edges:
        parts = [e.letter_guard_text()]
        if e.constraints:
            parts.append(" && ".join(str(c) for c in e.constraints))
        label = "; ".join(parts)
        if e.resets:
            label += " / " + ", ".join(f"{c} := 0" for c in sorted(e.resets))
        lines.append(f"  {q(prefix + e.source)} -> {q(prefix + e.target)} [label={q(label)}];")
    return lines


def _states_lines(states, initial, label_of, edges, accepting_sets, prefix: str = "") -> list[str]:
    lines = []
    init = sorted(initial, key=str)
    for k, s in enumerate(init):
        lines.append(f"  {q(prefix + '__init' + str(k))} [shape=point, label=\"\"];")
    for s in states:
        props = sorted(label_of(s))
        sets = [i for i, acc in enumerate(accepting_sets) if s in acc]
        label = str(s) + "\n{" + ", ".join(props) + "}"
        if len(accepting_sets) > 1 and sets:
            label += "\n" + ",".join(f"F{i}" for i in sets)
        shape = "doublecircle" if sets else "circle"
        lines.append(f"  {q(prefix + str(s))} [shape={shape}, label={q(label)}];")
    for k, s in enumerate(init):
        lines.append(f"  {q(prefix + '__init' + str(k))} -> {q(prefix + str(s))};")
    for s, t, w, action in edges:
        label = frac_text(w) + (f" [{action}]" if action is not None else "")
        lines.append(f"  {q(prefix + str(s))} -> {q(prefix + str(t))} [label={q(label)}];")
    return lines


def _wts_lines(t: WTS, prefix: str = "") -> list[str]:
    return _states_lines(t.states, t.initial, t.label, [(x.source, x.target, x.weight, x.action) for x in t.transitions], (), prefix)


def digraph(name: str, body: list[str], comment: str) -> str:
    """A whole DOT document: the comment line, then the digraph of the body lines."""
    return "\n".join([f"// {comment}", f"digraph {q(name)} {{", "  rankdir=LR;", *body, "}"]) + "\n"


def export_tba(a: TimedBuchiAutomaton, **options) -> str:
    return digraph(a.name, tba_lines(a), f"TBA {a.name}: {len(a.locations)} locations, {len(a.clocks)} clock(s), exported by mitlkit")


def export_wts(t: WTS, **options) -> str:
    return digraph(t.name, _wts_lines(t), f"WTS {t.name}: {len(t.states)} states, exported by mitlkit")


def export_buchi(obj, **options) -> str:
    g = as_buchi_graph(obj)
    acc = g.acceptance if g.acceptance else (frozenset(g.states),)
    body = _states_lines(g.states, g.initial, g.label, g.edges, acc)
    return digraph(g.name, body, f"Büchi WTS {g.name}: {len(g.states)} states, exported by mitlkit")


def export_agent_network(obj, **options) -> str:
    net = as_network(obj)
    body = []
    for i, a in enumerate(net.agents):
        body.append(f"  subgraph {q('cluster_' + a.name + '_wts')} {{")
        body.append(f"  label={q('WTS of ' + a.name + (' (neighbours: ' + ', '.join(a.neighbours) + ')' if a.neighbours else ''))};")
        body += ["  " + line for line in _wts_lines(a.wts, f"{a.name}/T/")]
        body.append("  }")
        if a.tba is not None:
            body.append(f"  subgraph {q('cluster_' + a.name + '_tba')} {{")
            body.append(f"  label={q('TBA of ' + a.name)};")
            body += ["  " + line for line in tba_lines(a.tba, f"{a.name}/A/")]
            body.append("  }")
    if net.team is not None:
        where = "; ".join(f"{p}: {a} in {', '.join(sorted(s)) or 'no state'}" for p, a, s in net.team.holds)
        body.append(f"  subgraph {q('cluster_team_tba')} {{")
        body.append(f"  label={q('team automaton (' + where + ')')};")
        body += ["  " + line for line in tba_lines(net.team.tba, "team/A/")]
        body.append("  }")
    return digraph(net.name, body, f"network {net.name}: {len(net.agents)} agents, exported by mitlkit")


def _components_text(net) -> str:
    """One cluster per component, labelled with what it checks."""
    body = []
    for comp in net.components:
        body.append(f"  subgraph {q('cluster_' + comp.name)} {{")
        body.append(f"  label={q(comp.name + ': ' + dict(comp.meta).get('component', _owned(net, comp.name)))};")
        body += ["  " + line for line in tba_lines(comp, f"{comp.name}/")]
        body.append("  }")
    header = (f"network of {len(net.components)} components for {net.formula}, exported by mitlkit; every component "
              "takes one edge per position, reading the same letter and obligation bits ("
              + ", ".join(f"{b}: {t}" for b, t in net.bits) + ")")
    return digraph(net.name, body, header)


def _owned(net, name: str) -> str:
    for bit, owner in net.owner:
        if owner == name:
            return f"checks {dict(net.bits)[bit]} (bit {bit})"
    return "position 0" if name == "P0" else "checks its subformula from position 0"


def export_components(net, **options) -> str:
    """A network of compiled components: one cluster per component."""
    return _components_text(net)
