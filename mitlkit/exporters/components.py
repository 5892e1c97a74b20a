"""Exports of a network of compiled components (`mitlkit.automata.network.Network`).

Encoding (TChecker and UPPAAL, built once as a `ta.TANetwork`): as for a TBA alone
(`networks.build_tba`), a letter process `Env` chooses each position's letter along a chain of
committed locations, one proposition per step; here it also chooses each *obligation bit* (a
global boolean per bit). It then hands the position over on `read`, which every component takes
together (TChecker: one `sync` of all processes; UPPAAL: a broadcast channel, each component
counting itself in `moved`, and `Env` going on only when all of them moved). So every component
takes exactly one edge per position, all reading the same letter and the same bits, which are
guessed freely: the network's semantics (`Network`'s docstring). Büchi checks get the position
marker and the time-divergence gadget of `liveness.py`; the header names the exact check.

`dot` draws one cluster per component; `json` lists the components (each a TBA document of
`json.dump_tba`), the bits, their owners and the propositions.
"""
from __future__ import annotations

import json as _json

from mitlkit.automata.network import Network

from . import dot as dotfmt
from . import tchecker as _tchecker
from . import uppaal as _uppaal
from .json import dump_tba
from .liveness import mark_positions
from .networks import NO_BUCHI, _Builder, _loc_query
from .ta import (
    BoolVar, ClockAtom, EdgeTA, Increment, IntAtom, IntVar, Location, Query, Reset, SetBool, SetInt, Sync, TANetwork,
)

__all__ = ["FORMATS", "build_components", "dump", "export"]

FORMATS = ("tchecker", "uppaal", "dot", "json")


def build_components(net: Network, divergence: bool = True, name: str | None = None) -> TANetwork:
    """The network as a tool-neutral timed-automata network (see the module docstring)."""
    constants = [c.bound for comp in net.components for e in comp.edges for c in e.constraints]
    b = _Builder(name or net.name, constants)
    props = b.props(net.ap)
    bit_text = dict(net.bits)
    for bit in sorted(bit_text):
        props[bit] = b.names(bit, "prop")
        b.net.variables.append(BoolVar(props[bit], False, f"obligation bit: {bit_text[bit]} is raised at this position"))
    moved = b.names("moved", "var")
    n = len(net.components)
    b.net.variables.append(IntVar(moved, 0, n, 0, "components that took the current position"))
    read = b.names("read", "event")
    env, loc = b.process("Env")
    env.comment = "letter process: sets the letter and the obligation bits, then hands them to every component on read"
    t = b.clock(env, "t")
    order = sorted(net.ap) + sorted(bit_text)
    chain = [loc(f"set{k}") for k in range(len(order) + 1)]
    counted, wait = loc("counted"), loc("wait")
    env.initial = chain[0]
    for k, c in enumerate(chain):
        env.add(Location(c, committed=True, grid=(0, k),
                         comment=f"choosing {order[k]}" if k < len(order) else "letter and bits set: read now"))
    env.add(Location(counted, committed=True, comment="every component took the position", grid=(1, len(order))))
    env.add(Location(wait, comment="time passes between positions", grid=(2, len(order))))
    for k, p in enumerate(order):
        for v in (False, True):
            env.edges.append(EdgeTA(chain[k], chain[k + 1], [], None, [SetBool(props[p], v)]))
    env.edges.append(EdgeTA(chain[-1], counted, [], read, [Reset(t)]))
    env.edges.append(EdgeTA(counted, wait, [IntAtom(moved, "==", n)], None, [SetInt(moved, 0)],
                            "all components moved"))
    env.edges.append(EdgeTA(wait, chain[0], [ClockAtom(t, ">", 0)], None, [], "positions strictly later in time"))
    b.net.processes.append(env)
    procs = []
    buchi = []
    for comp in net.components:
        prefix = f"accepting_{comp.name}"
        proc, locs = b.tba(comp, props, read, prefix, name=comp.name)
        for e in proc.edges:
            e.updates.append(Increment(moved))
        procs.append(proc.name)
        if comp.acceptance:
            buchi.append((proc, comp, locs))
    b.net.syncs.append(Sync(read, (env.name, *procs), all_of=True))
    mark_positions(b.net, env, [chain[-1]], read)
    if divergence:
        b.divergence()
    b.net.notes.append(f"Network of {n} components for {net.formula}: every component takes one edge per position "
                       f"(the {read} synchronisation), reading the same propositions and obligation bits; the bits "
                       "are chosen freely by Env. Runs of the network project to runs of the flat automaton and back.")
    b.net.queries.extend(_queries(buchi, env.name, wait))
    return b.net


def _queries(buchi, env: str, wait: str) -> list[Query]:
    if not buchi:
        return [Query("E[] not deadlock",
                      "Safety components only. Necessary condition only. No: every run dead-ends after finitely many "
                      "positions, so no timed word is accepted. Yes: some run reads infinitely many positions, but its "
                      "time may converge (UPPAAL does not demand time divergence). " + NO_BUCHI)]
    out = []
    for proc, comp, locs in buchi:
        for i, acc in enumerate(comp.acceptance):
            out.append(Query(f"E<> ({_loc_query(proc.name, [locs[q] for q in acc])}) && {env}.{wait}",
                             f"Necessary condition only, for acceptance set {i} of component {comp.name}. No: no run "
                             "reaches the set, so no timed word is accepted. Yes: proves nothing more. " + NO_BUCHI))
    return out


def _dot_text(net: Network) -> str:
    body = []
    for comp in net.components:
        body.append(f"  subgraph {dotfmt.q('cluster_' + comp.name)} {{")
        body.append(f"  label={dotfmt.q(comp.name + ': ' + dict(comp.meta).get('component', _owned(net, comp.name)))};")
        body += ["  " + line for line in dotfmt._tba_lines(comp, f"{comp.name}/")]
        body.append("  }")
    header = (f"network of {len(net.components)} components for {net.formula}, exported by mitlkit; every component "
              "takes one edge per position, reading the same letter and obligation bits ("
              + ", ".join(f"{b}: {t}" for b, t in net.bits) + ")")
    return dotfmt._graph(net.name, body, header)


def _owned(net: Network, name: str) -> str:
    for bit, owner in net.owner:
        if owner == name:
            return f"checks {dict(net.bits)[bit]} (bit {bit})"
    return "position 0" if name == "P0" else "checks its subformula from position 0"


def dump(net: Network) -> dict:
    """A JSON-ready document of the network."""
    return {
        "kind": "tba_network",
        "name": net.name,
        "formula": str(net.formula),
        "ap": sorted(net.ap),
        "bits": [{"bit": b, "formula": t, "owner": dict(net.owner)[b]} for b, t in net.bits],
        "synchronisation": "every component takes one edge per position, all reading the same letter and bits; "
                           "the bits are existentially chosen per position",
        "components": [dump_tba(c) for c in net.components],
    }


def export(net: Network, fmt: str, name: str | None = None) -> str:
    """`net` in `fmt` (one of `FORMATS`) as text; TChecker and UPPAAL headers give the check."""
    if fmt == "tchecker":
        return _tchecker.render(build_components(net, divergence=True, name=name))
    if fmt == "uppaal":
        return _uppaal.render(build_components(net, divergence=False, name=name))
    if fmt == "dot":
        return _dot_text(net)
    if fmt == "json":
        return _json.dumps(dump(net), indent=1) + "\n"
    raise ValueError(f"unknown format {fmt!r}")

