"""The discrete plan being lifted: consistent runs of the agents' WTSs, read from a plan and checked.

Public interface (stable; `mitlkit.control.simulate` builds on it)::

    runs = read_plan(data, source="plan.json")               # PlannedRuns in the file's agent order
    runs = match_scenario(runs, scenario, ncell, initial)    # scenario's agent order; InputError if it differs
    validate_transitions(abstraction, runs)                  # every move a product-WTS transition
    runs.cell(i, k)                                          # l_i(k) for every k ≥ 0 (the lasso unrolled)

A plan is a lasso of the product WTS T_p (Def. product_TS). `plan.json` records it as

    "loop": {"kind": "wts-cycle" | "wts-self-loop" | "horizon-closure",
             "start": k0, "length": c, "period": c·δt (exact text)},
    "agents": [{"name": ..., "formula": ..., "cells": l_i(0 .. k0+c−1), "times": [...], "word": {...}}, ...]

each agent's cells being the prefix and one cycle: l_i(k0 + c + j) = l_i(k0 + j). For the cycle kinds
("wts-cycle", "wts-self-loop") every move, including the wrap-around l(k0+c−1) → l(k0), must be a
transition. A "horizon-closure" plan is a horizon-bounded prefix l(0..H) whose word repeats its last
letter every δt: only its listed moves are transitions. Plans without "start"/"length" take the
lasso's split from the agents' words (prefix = positions before the loop).
"""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Mapping, Sequence

import numpy as np

from ..errors import InputError, MitlSyntaxError
from ..logic.parser import parse
from ..logic.words import LassoWord, to_fraction
from ..scenario import Scenario

CYCLE_KINDS = ("wts-cycle", "wts-self-loop")
LOOP_KINDS = CYCLE_KINDS + ("horizon-closure",)


@dataclass(frozen=True)
class PlannedRuns:
    """Consistent runs: `cells[i]` = l_i(0 .. P−1), a lasso with cycle positions loop_start .. P−1.

    For the cycle kinds, l_i(k) for k ≥ P repeats the cycle (`cell(i, k)`) and P = loop_start +
    loop_length. For "horizon-closure" the runs end at P−1 (their words repeat the last letter).
    `words[i]` is the planned word (None when the plan has none), `keys[i]` agent i's key path in
    the plan file (for error messages).
    """

    agents: tuple[str, ...]
    cells: tuple[tuple[int, ...], ...]
    words: tuple[LassoWord | None, ...]
    formulas: tuple[str, ...]
    dt: Fraction
    loop_kind: str
    loop_start: int
    loop_length: int
    source: str = "plan"
    keys: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not self.keys:
            object.__setattr__(self, "keys", tuple(f"agents[{k}]" for k in range(len(self.agents))))
        if self.loop_kind not in LOOP_KINDS:
            raise ValueError(f"unknown loop kind {self.loop_kind!r}")
        if self.is_cycle and self.loop_start + self.loop_length != self.positions:
            raise ValueError("a cycle plan's cells are the prefix and one cycle")

    @property
    def N(self) -> int:
        return len(self.agents)

    @property
    def positions(self) -> int:
        """P: the positions the plan lists (prefix and one cycle, or l(0..H))."""
        return len(self.cells[0])

    @property
    def is_cycle(self) -> bool:
        """Whether the plan claims a cycle of T_p (its wrap-around is a transition)."""
        return self.loop_kind in CYCLE_KINDS

    @property
    def period(self) -> Fraction:
        return self.loop_length * self.dt

    def moves(self) -> list[tuple[int, int]]:
        """The planned moves (k, k'): k → k+1 along the list, then for cycles the wrap-around P−1 → loop_start."""
        out = [(k, k + 1) for k in range(self.positions - 1)]
        if self.is_cycle:
            out.append((self.positions - 1, self.loop_start))
        return out

    def index(self, k: int) -> int:
        """The listed position holding l(k): k itself, or (cycles) its place in the cycle."""
        if k < self.positions:
            return k
        if not self.is_cycle:
            raise IndexError(f"position {k} is beyond a horizon-closure plan's {self.positions} positions")
        return self.loop_start + (k - self.loop_start) % self.loop_length

    def cell(self, i: int, k: int) -> int:
        return self.cells[i][self.index(k)]

    def joint(self, k: int) -> tuple[int, ...]:
        """The joint configuration (l_1, ..., l_N) at position k."""
        return tuple(self.cell(i, k) for i in range(self.N))


def _cell_id(value: Any, where: str) -> int:
    """A cell id from an int or a state name "c123" (the abstraction's `cell_name`)."""
    if isinstance(value, str) and value.startswith("c") and value[1:].isdigit():
        value = int(value[1:])
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise InputError(where, f"expected a cell id (integer ≥ 0 or \"c<id>\"), got {value!r}")
    return int(value)


def _int(value: Any, where: str, least: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < least:
        raise InputError(where, f"expected an integer ≥ {least}, got {value!r}")
    return value


def _agents(plan: Mapping, source: str) -> list[Mapping]:
    raw = plan.get("agents")
    if not isinstance(raw, list) or not raw:
        raise InputError(f"{source}: agents", "expected a non-empty list of agent tables "
                         "({\"name\", \"cells\", ...}, one per agent)")
    seen = set()
    for k, e in enumerate(raw):
        if not isinstance(e, Mapping) or not isinstance(e.get("name"), str):
            raise InputError(f"{source}: agents[{k}]", "expected a table with a \"name\" and \"cells\"")
        if e["name"] in seen:
            raise InputError(f"{source}: agents[{k}].name", f"duplicate agent {e['name']!r}")
        seen.add(e["name"])
    return raw


def _loop(plan: Mapping, source: str) -> Mapping:
    loop = plan.get("loop")
    if not isinstance(loop, Mapping):
        raise InputError(f"{source}: loop", "expected a table {\"kind\", \"start\", \"length\", \"period\"} "
                         "saying how the runs continue")
    if loop.get("kind") not in LOOP_KINDS:
        raise InputError(f"{source}: loop.kind", f"expected one of {', '.join(LOOP_KINDS)}, got {loop.get('kind')!r}")
    return loop


def read_plan(plan: Any, source: str = "plan") -> PlannedRuns:
    """The runs of a plan JSON object (or of an object with `to_json()`, the planner's `Plan`).

    Raises
    ------
    InputError
        "<source>: <key>" for a plan that records no plan, a missing or malformed key, cells that
        are not cell ids, runs of different lengths, times other than kδt, words or a loop whose
        split, times or period do not fit the runs.
    """
    if hasattr(plan, "to_json") and not isinstance(plan, Mapping):
        plan = plan.to_json()
    if not isinstance(plan, Mapping):
        raise InputError(source, "expected a plan object (as written by `mitlkit plan`)")
    if plan.get("found") is False:
        raise InputError(f"{source}: found", "the plan file records that no plan exists"
                         + (f" ({plan['reason']})" if plan.get("reason") else ""))
    if "dt" not in plan:
        raise InputError(f"{source}: dt", "missing: the step δt of the plan")
    dt = to_fraction(plan["dt"], f"{source}: dt")
    if dt <= 0:
        raise InputError(f"{source}: dt", f"must be positive, got {dt}")
    entries = _agents(plan, source)
    loop = _loop(plan, source)
    keys = [f"agents[{k}]" for k in range(len(entries))]
    runs = []
    for key, e in zip(keys, entries):
        raw = e.get("cells")
        if not isinstance(raw, list) or not raw:
            raise InputError(f"{source}: {key}.cells", "expected a non-empty list of cell ids, one per step")
        runs.append(tuple(_cell_id(c, f"{source}: {key}.cells[{k}]") for k, c in enumerate(raw)))
    lengths = [len(r) for r in runs]
    P = max(set(lengths), key=lambda n: (lengths.count(n), n))      # the odd one out is named
    for key, run in zip(keys, runs):
        if len(run) != P:
            raise InputError(f"{source}: {key}.cells", f"has {len(run)} positions, the other agents' runs {P}: "
                             "consistent runs have one cell per agent at every step")
    words = []
    for key, e, run in zip(keys, entries, runs):
        where = f"{source}: {key}"
        times = e.get("times")
        if times is not None:
            if not isinstance(times, list) or len(times) != P:
                raise InputError(f"{where}.times", f"expected {P} times, one per cell")
            for k, t in enumerate(times):
                if to_fraction(t, f"{where}.times[{k}]") != k * dt:
                    raise InputError(f"{where}.times[{k}]", f"time {t} is not {k}·δt = {k * dt}")
        words.append(LassoWord.from_json(e["word"], where=f"{where}.word") if e.get("word") is not None else None)
        if not isinstance(e.get("formula"), str):
            raise InputError(f"{where}.formula", "expected the agent's formula (a string)")
    kind = loop["kind"]
    first = next((w for w in words if w is not None), None)
    if "start" in loop or "length" in loop or first is None:
        start = _int(loop.get("start"), f"{source}: loop.start", 0)
        length = _int(loop.get("length"), f"{source}: loop.length", 1)
    else:                                 # the lasso's split from the words
        start, length = len(first.prefix), len(first.loop)
    if kind in CYCLE_KINDS:
        if start + length != P:
            raise InputError(f"{source}: loop.length", f"start {start} + length {length} must equal the {P} "
                             "cells of each agent: the runs list the prefix and one cycle")
    elif start >= P:
        raise InputError(f"{source}: loop.start", f"{start} is beyond the runs' {P} positions")
    if "period" in loop and to_fraction(loop["period"], f"{source}: loop.period") != length * dt:
        raise InputError(f"{source}: loop.period", f"{loop['period']} is not the cycle's {length} step(s) × δt "
                         f"= {length * dt}")
    for key, w in zip(keys, words):
        if w is not None:
            _check_word(w, start, length, dt, P if kind in CYCLE_KINDS else None, f"{source}: {key}.word")
    return PlannedRuns(tuple(e["name"] for e in entries), tuple(runs), tuple(words),
                       tuple(e["formula"] for e in entries), dt, kind, start, length, source, tuple(keys))


def _check_word(w: LassoWord, start: int, length: int, dt: Fraction, positions: int | None, where: str) -> None:
    """The word's split, times and shift must be the runs' lasso (prefix `start`, loop `length`)."""
    npos = len(w.prefix) + len(w.loop)
    if positions is not None and npos != positions:
        raise InputError(where, f"the word has {npos} positions (prefix and one loop iteration), the runs {positions}")
    if len(w.prefix) != start or len(w.loop) != length:
        raise InputError(where, f"the word's loop starts at position {len(w.prefix)} and has {len(w.loop)} "
                         f"position(s), the plan's loop starts at {start} with {length}")
    for k in range(npos):
        if w.time(k) != k * dt:
            raise InputError(where, f"position {k} is at time {w.time(k)}, not {k}·δt")
    if w.shift != length * dt:
        raise InputError(f"{where}.shift", f"the loop of {length} position(s) must repeat every {length * dt}, "
                         f"not {w.shift}")


def match_scenario(runs: PlannedRuns, scenario: Scenario, ncell: int,
                   initial_cells: Sequence[int] | None = None) -> PlannedRuns:
    """The runs in the scenario's agent order, checked against it (InputError naming the key).

    Checks: the agents are the scenario's, the step is its δt, cells are in range, each run starts
    in the agent's initial cell, each formula is the scenario's.
    """
    src = runs.source
    names = [a.name for a in scenario.agents]
    for name, key in zip(runs.agents, runs.keys):
        if name not in names:
            raise InputError(f"{src}: {key}.name", f"agent {name!r} is not an agent of scenario "
                             f"{scenario.name!r} (agents: {', '.join(names)})")
    for name in names:
        if name not in runs.agents:
            raise InputError(f"{src}: agents", f"missing agent {name!r}: the plan has no run for it")
    if runs.dt != scenario.dt:
        raise InputError(f"{src}: dt", f"plan step {runs.dt} differs from the scenario's δt = {scenario.dt}")
    order = [runs.agents.index(n) for n in names]
    for i, j in enumerate(order):
        where = f"{src}: {runs.keys[j]}"
        for k, c in enumerate(runs.cells[j]):
            if c >= ncell:
                raise InputError(f"{where}.cells[{k}]", f"cell {c} is out of range (the abstraction has cells "
                                 f"0..{ncell - 1})")
        if initial_cells is not None and runs.cells[j][0] != initial_cells[i]:
            raise InputError(f"{where}.cells[0]", f"cell {runs.cells[j][0]} is not the agent's initial cell "
                             f"{initial_cells[i]} (position {list(scenario.agents[i].position)})")
        try:
            same = parse(runs.formulas[j]) == scenario.agents[i].formula
        except MitlSyntaxError as err:
            raise InputError(f"{where}.formula", err.one_line()) from None
        if not same:
            raise InputError(f"{where}.formula", f"{runs.formulas[j]!r} is not the scenario's formula "
                             f"{scenario.agents[i].formula_text!r} for agent {names[i]!r}")

    def pick(t: tuple) -> tuple:
        return tuple(t[j] for j in order)

    return PlannedRuns(tuple(names), pick(runs.cells), pick(runs.words), pick(runs.formulas), runs.dt,
                       runs.loop_kind, runs.loop_start, runs.loop_length, src, pick(runs.keys))


def transition_error(ab, runs: PlannedRuns, k: int, k_next: int) -> InputError | None:
    """Why the joint move from position k to k_next is not a product-WTS transition, or None."""
    joint = runs.joint(k)
    wrap = "" if k_next == k + 1 else f" (the cycle's wrap-around from position {k} back to {k_next})"
    if ab.well_posedness == "joint":
        m = ab.joint_input_bound_margins(joint)
        if np.any(m < 0):
            a = int(np.argmin(m))
            return InputError(f"{runs.source}: {runs.keys[a]}.cells[{k}]",
                              f"joint configuration {list(joint)} at step {k} fails the joint input-bound check "
                              f"(margin {float(m[a]):.4g}); in 'joint' mode it has no successors{wrap}")
    for i in range(runs.N):
        cell, nbs = ab.configuration(i, joint)
        nxt = runs.cell(i, k_next)
        succ = ab.successors_under(i, cell, nbs)
        if nxt not in succ:
            p, r = ab.ball(cell, nbs)
            return InputError(f"{runs.source}: {runs.keys[i]}.cells[{k_next}]",
                              f"cell {nxt} is not a successor of agent {runs.agents[i]!r} in configuration "
                              f"{[cell, *nbs]} at step {k}{wrap}: it does not meet the reachable ball "
                              f"B({np.round(p, 6).tolist()}, {r:.6g})"
                              + ("" if succ else " (the configuration has no successors)"))
    return None


def validate_transitions(ab, runs: PlannedRuns) -> None:
    """Every planned move must be a transition of the product WTS (Def. product_TS); else InputError.

    Agent i's move k → k' needs l_i(k') ∈ Post_i(l_i(k), pr_i(l(k))); in the abstraction's "joint"
    mode a joint configuration failing the joint input-bound check has no successors. For cycle
    plans the wrap-around l(P−1) → l(loop_start) is a move too; a horizon closure's is not.
    """
    for k, k_next in runs.moves():
        err = transition_error(ab, runs, k, k_next)
        if err is not None:
            raise err
