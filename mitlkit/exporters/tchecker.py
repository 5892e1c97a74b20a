"""TChecker input files (`tck-reach`, `tck-liveness`) for TBAs, WTSs, Büchi WTSs and networks.

Grammar followed (TChecker's documented file format): `system:id` first; `event:id`;
`clock:size:id`; `int:size:min:max:init:id`; `process:id`; `location:p:id{attributes}`;
`edge:p:source:target:event{attributes}`; `sync:p1@e1:p2@e2...`; every item declared before use;
`#` comments. Location attributes `initial:`, `committed:`, `labels: l1,l2`, `invariant: expr`;
edge attributes `provided: expr` (a conjunction `a&&b`), `do: stmt;stmt`. Attributes are
`key: value` pairs separated by ` : `; values contain no spaces, `:` or `@`.

Propositions are `int:1:0:1:0:p` (1 = true). Guards are conjunctions (mitlkit's edges have no
disjunctions), with no diagonal constraints. Büchi acceptance is the location label `accepting`
(generalized: `accepting_0`, `accepting_1`, ...; per agent `accepting_<agent>...`), the position
marker `position` and, for a TBA, the time-divergence label `nonzeno` (`liveness.py`). The
file's header gives the `tck-liveness` call and what each label means; it answers exactly "is some
infinite, time-divergent run with infinitely many positions accepted?". `non_zeno=True` adds the
time-divergence gadget also to WTS-driven exports, where time diverges without it.
"""
from __future__ import annotations

from .components import build_components
from .liveness import describe
from .model import as_buchi_graph, as_network
from .networks import build_buchi, build_network, build_tba, build_wts
from .ta import BoolAtom, BoolVar, ClockAtom, IntAtom, IntVar, Reset, SetBool, SetInt, TANetwork


def _atom(a) -> str:
    if isinstance(a, ClockAtom):
        return f"{a.clock}{a.op}{a.bound}"
    if isinstance(a, BoolAtom):
        return f"{a.var}=={1 if a.value else 0}"
    if isinstance(a, IntAtom):
        return f"{a.var}{a.op}{a.value}"
    raise TypeError(a)


def _update(u) -> str:
    if isinstance(u, Reset):
        return f"{u.clock}=0"
    if isinstance(u, SetBool):
        return f"{u.var}={1 if u.value else 0}"
    if isinstance(u, SetInt):
        return f"{u.var}={u.value}"
    raise TypeError(u)


def _attrs(pairs: list[tuple[str, str]]) -> str:
    return "{" + " : ".join(f"{k}: {v}" if v else f"{k}:" for k, v in pairs) + "}"


def _oneline(text: str) -> str:
    return " ".join(str(text).split())


def _shared_clocks(net: TANetwork) -> set[str]:
    """Clocks some process other than their owner reads or resets."""
    owner = {c: p.name for p in net.processes for c in p.clocks}
    out = set()
    for p in net.processes:
        atoms = [a for e in p.edges for a in e.guard] + [a for loc in p.locations for a in loc.invariant]
        used = {a.clock for a in atoms if isinstance(a, ClockAtom)}
        used |= {u.clock for e in p.edges for u in e.updates if isinstance(u, Reset)}
        out |= {c for c in used if owner.get(c, p.name) != p.name}
    return out


def render(net: TANetwork) -> str:
    """The network in TChecker's file format."""
    out = [f"# {net.name}: exported by mitlkit", f"# {net.scale_comment}"]
    if net.liveness_labels:
        out += [f"# {line}" for line in describe(net)]
    out += [f"# {_oneline(n)}" for n in net.notes]
    out.append(f"system:{net.name}")
    out.append("")
    out.append(f"event:{net.tau}")
    out += [f"event:{e}" for e in net.events()]
    for v in net.variables:
        if isinstance(v, BoolVar):
            out.append(f"int:1:0:1:{1 if v.init else 0}:{v.name}" + (f"  # {_oneline(v.comment)}" if v.comment else ""))
        elif isinstance(v, IntVar):
            out.append(f"int:1:{v.low}:{v.high}:{v.init}:{v.name}" + (f"  # {_oneline(v.comment)}" if v.comment else ""))
    shared = _shared_clocks(net)  # declared first: clocks are global, and a process may read another's
    out += [f"clock:1:{c}  # of {p.name}" for p in net.processes for c in p.clocks if c in shared]
    for p in net.processes:
        out.append("")
        if p.comment:
            out.append(f"# {_oneline(p.comment)}")
        out.append(f"process:{p.name}")
        out += [f"clock:1:{c}" for c in p.clocks if c not in shared]
        for loc in p.locations:
            attrs = []
            if loc.name == p.initial:
                attrs.append(("initial", ""))
            if loc.committed:
                attrs.append(("committed", ""))
            if loc.labels:
                attrs.append(("labels", ",".join(loc.labels)))
            if loc.invariant:
                attrs.append(("invariant", "&&".join(_atom(a) for a in loc.invariant)))
            comment = f"  # {_oneline(loc.comment)}" if loc.comment else ""
            out.append(f"location:{p.name}:{loc.name}{_attrs(attrs)}{comment}")
        for e in p.edges:
            attrs = []
            if e.guard:
                attrs.append(("provided", "&&".join(_atom(a) for a in e.guard)))
            if e.updates:
                attrs.append(("do", ";".join(_update(u) for u in e.updates)))
            event = e.event if e.event is not None else net.tau
            comment = f"  # {_oneline(e.comment)}" if e.comment else ""
            out.append(f"edge:{p.name}:{e.source}:{e.target}:{event}{_attrs(attrs)}{comment}")
    if net.syncs:
        out.append("")
    for s in net.syncs:
        out.append("sync:" + ":".join(f"{p}@{s.event}" for p in s.processes))
    return "\n".join(out) + "\n"


def export_tba(tba, non_zeno: bool = True, name: str | None = None) -> str:
    """A TBA with its free letter process; always with the time-divergence gadget (`non_zeno` is
    accepted for symmetry with the other kinds: a TBA's Büchi check is exact only with it)."""
    return render(build_tba(tba, divergence=True, name=name))


def export_wts(wts, non_zeno: bool = False, name: str | None = None) -> str:
    return render(build_wts(wts, divergence=non_zeno, name=name))


def export_buchi(obj, non_zeno: bool = False, name: str | None = None) -> str:
    return render(build_buchi(as_buchi_graph(obj), divergence=non_zeno, name=name))


def export_agent_network(obj, non_zeno: bool = False, name: str | None = None) -> str:
    return render(build_network(as_network(obj), divergence=non_zeno, name=name))


def export_components(net, non_zeno: bool = True, name: str | None = None) -> str:
    """A network of compiled components; always with the time-divergence gadget, as a TBA's."""
    return render(build_components(net, divergence=True, name=name))
