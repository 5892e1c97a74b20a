"""The planner's values: a `Plan` (a lasso of the product WTS T_p projected onto every agent, which
step produced it, per-step statistics), its JSON form (`plan.json`, `Plan.to_json` and its one
reader `Plan.from_json`) and its human summary (`summary.txt`).

A found plan is a lasso of joint cell configurations: positions 0..k0-1 are the prefix, positions
k0..k0+c-1 the cycle, and position k0+c+j is position k0+j again (l_i(k0+c+j) = l_i(k0+j)), shifted
by the period c·δt. `Loop` says which kind of loop it is; every agent's `cells` lists the prefix and
one cycle (k0 + c cells) and its `word` is the lasso word of its cells' services (prefix k0
positions, loop c positions, shift c·δt). The schema is written out in docs/synthesis.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any, Mapping, Sequence

from ..datafiles import check_keys
from ..errors import InputError, MitlSyntaxError
from ..logic.numbers import fraction_text
from ..logic.words import LassoWord, fraction_to_json, to_fraction

PRODUCERS = {
    "selection": "Step 3: decentralized selection of individual accepting runs",
    "replanning": "Step 3b: replanning agents one at a time against their neighbours' runs",
    "centralized": "Step 4: centralized search of the product Büchi WTS",
}

LOOP_KINDS = {
    "wts-cycle": ("the cycle is a cycle of the product WTS: every move of the prefix and of the cycle, the "
                  "wrap-around included, is a real transition, so the plan holds forever"),
    "wts-self-loop": "after step H every agent stays in its last cell: a self-loop the product WTS has",
    "horizon-closure": ("after step H the word repeats the last letter every δt (horizon closure): the "
                        "product WTS beyond the horizon was not explored and the agents' last joint cell "
                        "has no self-loop, so the plan is physically a horizon-bounded prefix"),
}
REAL_LOOPS = ("wts-cycle", "wts-self-loop")  # kinds whose wrap-around is a transition of T_p
MODES = ("lasso", "horizon")

_PLAN_KEYS = {"scenario", "found", "mode", "horizon", "dt", "produced_by", "produced_by_text", "loop", "reason",
              "unmet_alone", "agents", "team", "steps", "timings", "reachable_product_states"}
_TEAM_KEYS = {"formula", "separation", "word", "holds"}
_AGENT_KEYS = {"name", "formula", "automaton", "cells", "times", "automaton_run", "word", "holds",
               "continuation_independent", "waypoints"}
_LOOP_KEYS = {"kind", "start", "length", "period", "explanation"}


@dataclass(frozen=True)
class Loop:
    """Where a plan's lasso closes: the cycle is positions `start`..`start + length − 1`, `kind` a key
    of LOOP_KINDS; the period (the word's shift) is `length`·δt."""

    kind: str
    start: int
    length: int

    def __post_init__(self) -> None:
        if self.kind not in LOOP_KINDS:
            raise InputError("loop.kind", f"unknown loop kind {self.kind!r} (one of {', '.join(LOOP_KINDS)})")
        for key, value, least in (("start", self.start, 0), ("length", self.length, 1)):
            if isinstance(value, bool) or not isinstance(value, int) or value < least:
                raise InputError(f"loop.{key}", f"expected an integer ≥ {least}, got {value!r}")

    @property
    def real(self) -> bool:
        """Whether the wrap-around is a transition of T_p (not the horizon closure)."""
        return self.kind in REAL_LOOPS

    @property
    def positions(self) -> int:
        """Positions the plan lists: the prefix and one cycle."""
        return self.start + self.length

    def canonical(self, j: int) -> int:
        """The listed position (0..start+length−1) that position j repeats."""
        return j if j < self.start else self.start + (j - self.start) % self.length

    def period(self, dt: Fraction) -> Fraction:
        return self.length * Fraction(dt)

    def to_json(self, dt: Fraction) -> dict:
        return {"kind": self.kind, "start": self.start, "length": self.length,
                "period": str(self.period(dt)), "explanation": LOOP_KINDS[self.kind]}


@dataclass(frozen=True)
class Position:
    """One position of an agent's accepting automaton lasso: time, cell, automaton location and clocks."""

    time: Fraction
    cell: int
    location: str
    clocks: tuple  # Fraction or math.inf ("∞" above the automaton's largest constant)


@dataclass(frozen=True)
class AgentPlan:
    """Agent i's part of a plan: its cells l_i(0..k0+c−1) (prefix and one cycle), its automaton's
    accepting lasso (`positions`, looping back to `loop_start`; it may go round the plan's cycle
    several times) and its timed lasso word."""

    name: str
    formula: str
    automaton: str
    cells: tuple[int, ...]
    positions: tuple[Position, ...]
    loop_start: int
    word: LassoWord
    holds: bool  # the reference semantics: word ⊨ φ_i
    continuation_independent: bool  # horizon closure: φ_i holds for every constant letter after step H

    def __post_init__(self) -> None:
        if not self.cells or any(isinstance(c, bool) or not isinstance(c, int) or c < 0 for c in self.cells):
            raise InputError("cells", "expected a non-empty list of cell ids (non-negative integers)")
        if not 0 <= self.loop_start < len(self.positions):
            raise InputError("automaton_run.loop_start",
                             f"expected a position 0..{len(self.positions) - 1}, got {self.loop_start}")

    def to_json(self, dt: Fraction) -> dict:
        return {
            "name": self.name,
            "formula": self.formula,
            "automaton": {"name": self.automaton},
            "cells": list(self.cells),
            "times": [_text(k * dt) for k in range(len(self.cells))],
            "automaton_run": {
                "loop_start": self.loop_start,
                "positions": [{"time": _text(p.time), "cell": p.cell, "location": p.location,
                               "clocks": ["inf" if v == math.inf else _text(v) for v in p.clocks]}
                              for p in self.positions],
            },
            "word": self.word.to_json(),
            "holds": self.holds,
            "continuation_independent": self.continuation_independent,
        }


@dataclass(frozen=True)
class TeamPlan:
    """The team's part of a plan: the separation kept and the team formula with its lasso word
    (letters: the agent-qualified propositions `a.r` holding at kδt)."""

    separation: float
    formula: str | None
    word: LassoWord
    holds: bool  # the reference semantics: word ⊨ φ_team (True without a formula)

    def to_json(self) -> dict:
        return {"formula": self.formula, "separation": self.separation, "word": self.word.to_json(),
                "holds": self.holds}


@dataclass(frozen=True)
class StepReport:
    """What one step of the procedure did: product states stored, transitions, seconds, outcome."""

    step: str  # "1", "2", "3", "3b", "4"
    title: str
    states: int = 0
    transitions: int = 0
    seconds: float = 0.0
    outcome: str = ""
    detail: dict = field(default_factory=dict, compare=False)

    def line(self) -> str:
        """One line: '<step> <title>: <states> states, <transitions> transitions, <seconds> s — <outcome>'."""
        stats = f"{self.states} states, {self.transitions} transitions, " if self.states or self.transitions else ""
        return f"{self.step} {self.title}: {stats}{self.seconds:.3f} s — {self.outcome}"

    def to_json(self) -> dict:
        return {"step": self.step, "title": self.title, "states": self.states, "transitions": self.transitions,
                "seconds": round(self.seconds, 6), "outcome": self.outcome, **self.detail}


@dataclass(frozen=True)
class Plan:
    """The result of `mitlkit.plan`: an accepting lasso of T_p ⊗ A_1 ⊗ … ⊗ A_N projected onto every
    agent, or the reason there is none.

    `mode` is "lasso" (a search of the time-invariant T_p, `horizon` an optional bound on prefix +
    cycle length, None: unbounded) or "horizon" (the paper's horizon-bounded procedure, `horizon` =
    H). Construction checks that a found plan's agents agree with its `loop` (cells, words, times).
    """

    scenario: str
    found: bool
    horizon: int | None
    dt: Fraction
    agents: tuple[AgentPlan, ...] = ()
    produced_by: str | None = None  # a key of PRODUCERS
    loop: Loop | None = None
    steps: tuple[StepReport, ...] = ()
    reason: str | None = None
    unmet_alone: tuple[str, ...] = ()  # agents whose formula cannot be met even alone
    abstraction_seconds: float = 0.0
    search_seconds: float = 0.0
    reachable: tuple[tuple[int, int, int], ...] = ()  # (step, |layer|, cumulative) of T_p
    mode: str = "horizon"
    source: Any = field(default=None, compare=False, repr=False)  # (Abstraction, automata) for exports
    team: TeamPlan | None = None

    def __post_init__(self) -> None:
        if self.mode not in MODES:
            raise InputError("mode", f"unknown plan mode {self.mode!r} (one of {', '.join(MODES)})")
        if not (isinstance(self.dt, Fraction) and self.dt > 0):
            raise InputError("dt", f"expected a positive rational step, got {self.dt!r}")
        if self.produced_by is not None and self.produced_by not in PRODUCERS:
            raise InputError("produced_by", f"unknown step {self.produced_by!r} (one of {', '.join(PRODUCERS)})")
        if not self.found:
            if self.agents or self.loop is not None:
                raise InputError("found", "a plan that was not found has no agents and no loop")
            return
        if self.loop is None or not self.agents or self.produced_by is None:
            raise InputError("loop" if self.loop is None else "agents" if not self.agents else "produced_by",
                             "missing: a found plan has a loop, agents and the step that produced it")
        names = [a.name for a in self.agents]
        if len(set(names)) != len(names):
            raise InputError("agents", f"duplicate agent names in {names}")
        loop, period = self.loop, self.loop.period(self.dt)
        if self.team is not None:
            self._check_word(self.team.word, "team.word")
        for n, a in enumerate(self.agents):
            where = f"agents[{n}]"
            if len(a.cells) != loop.positions:
                raise InputError(f"{where}.cells", f"has {len(a.cells)} cells, expected loop.start + loop.length "
                                 f"= {loop.positions} (the prefix and one cycle)")
            self._check_word(a.word, f"{where}.word")
            reps = len(a.positions) - a.loop_start
            if a.loop_start < loop.start or reps % loop.length:
                raise InputError(f"{where}.automaton_run", f"its loop (positions {a.loop_start}..{len(a.positions) - 1}) "
                                 f"must start in the plan's cycle and go round it a whole number of times")
            for j, p in enumerate(a.positions):
                if p.time != j * self.dt or p.cell != a.cells[loop.canonical(j)]:
                    raise InputError(f"{where}.automaton_run.positions[{j}]",
                                     f"expected time {_text(j * self.dt)} and cell {a.cells[loop.canonical(j)]} "
                                     "(the plan's lasso)")

    def _check_word(self, w: LassoWord, where: str) -> None:
        """A word of the plan follows its loop: prefix k0, loop c, shift c·δt, position k at kδt."""
        loop = self.loop
        assert loop is not None
        period = loop.period(self.dt)
        if (len(w.prefix), len(w.loop)) != (loop.start, loop.length) or w.shift != period:
            raise InputError(where, f"expected a prefix of {loop.start} and a loop of {loop.length} "
                             f"positions with shift {_text(period)} (the plan's loop), got "
                             f"{len(w.prefix)}, {len(w.loop)} and {_text(w.shift)}")
        for k in range(loop.positions):
            if w.time(k) != k * self.dt:
                raise InputError(where, f"position {k} is at time {_text(w.time(k))}, not {k}·δt")

    # -- views ---------------------------------------------------------------------------------------
    @property
    def loop_kind(self) -> str | None:
        return self.loop.kind if self.loop is not None else None

    @property
    def period(self) -> Fraction | None:
        """The cycle's duration c·δt (the words' shift), None without a plan."""
        return self.loop.period(self.dt) if self.loop is not None else None

    @property
    def total_seconds(self) -> float:
        return self.abstraction_seconds + self.search_seconds

    def agent(self, name: str) -> AgentPlan:
        return next(a for a in self.agents if a.name == name)

    @property
    def joint_cells(self) -> tuple[tuple[int, ...], ...]:
        """The product WTS lasso l(0..k0+c−1) the plan's runs are the projections of."""
        return tuple(zip(*(a.cells for a in self.agents)))

    def cells_at(self, k: int) -> tuple[int, ...]:
        """The joint configuration l(k) at any step k ≥ 0 (the lasso unrolled)."""
        j = self.loop.canonical(k)
        return tuple(a.cells[j] for a in self.agents)

    # -- JSON ----------------------------------------------------------------------------------------
    def to_json(self) -> dict:
        return {
            "scenario": self.scenario,
            "found": self.found,
            "mode": self.mode,
            "horizon": self.horizon,
            "dt": _text(self.dt),
            "produced_by": self.produced_by,
            "produced_by_text": PRODUCERS.get(self.produced_by) if self.produced_by else None,
            "loop": self.loop.to_json(self.dt) if self.loop is not None else None,
            "reason": self.reason,
            "unmet_alone": list(self.unmet_alone),
            "agents": [a.to_json(self.dt) for a in self.agents],
            "team": self.team.to_json() if self.team is not None else None,
            "steps": [s.to_json() for s in self.steps],
            "timings": {"abstraction_seconds": round(self.abstraction_seconds, 6),
                        "search_seconds": round(self.search_seconds, 6),
                        "total_seconds": round(self.total_seconds, 6)},
            "reachable_product_states": [{"step": k, "states": n, "cumulative": c} for k, n, c in self.reachable],
        }

    @classmethod
    def from_json(cls, obj: Any, source: str = "plan", *, scenario=None, ncell: int | None = None,
                  initial_cells: Sequence[int] | None = None) -> "Plan":
        """The `Plan` of a `plan.json` document (`to_json`'s layout, docs/synthesis.md), validated.

        With `scenario`, the plan must be for its agents (same names, order and formulas) and δt;
        with `ncell`, every cell id must be below it; with `initial_cells`, every agent's run must
        start there. A plan that records "no plan" is read as such (`found` False).

        Raises
        ------
        InputError
            ``"<source>: <key>"`` naming the first offending key (unknown or missing keys, wrong
            types, cells, times or words that do not follow the plan's loop, another scenario).

        Examples
        --------
        >>> import json, mitlkit
        >>> sc = mitlkit.load_scenario("examples/tiny.toml")
        >>> p = mitlkit.plan(sc)
        >>> Plan.from_json(json.loads(json.dumps(p.to_json())), "plan.json", scenario=sc).joint_cells == p.joint_cells
        True
        """
        try:
            plan = _read_plan(obj)
        except InputError as e:
            raise InputError(f"{source}: {e.where}", e.message) from None
        if scenario is not None or ncell is not None or initial_cells is not None:
            try:
                _match(plan, scenario, ncell, initial_cells)
            except InputError as e:
                raise InputError(f"{source}: {e.where}", e.message) from None
        return plan

    # -- text ----------------------------------------------------------------------------------------
    def summary(self) -> str:
        """A human summary: verdict, producing step, per-agent prefix and cycle, per-step statistics."""
        if self.mode == "lasso":
            bound = "unbounded" if self.horizon is None else f"prefix + cycle ≤ {self.horizon} steps"
            lines = [f"scenario {self.scenario}: lasso plans over the product WTS ({bound}), δt = {fraction_text(self.dt)}"]
        else:
            lines = [f"scenario {self.scenario}: horizon {self.horizon} steps of δt = {fraction_text(self.dt)}"]
        if self.found:
            lp = self.loop
            lines.append(f"plan found by {PRODUCERS[self.produced_by]}")
            lines.append(f"lasso: prefix of {lp.start} steps, cycle of {_count(lp.length, 'step')} "
                         f"(period {fraction_text(lp.period(self.dt))}), {lp.kind}: {LOOP_KINDS[lp.kind]}")
            for a in self.agents:
                verdict = "holds" if a.holds else "VIOLATED"
                extra = "" if a.continuation_independent else " (depends on the letters after the horizon)"
                lines.append(f"  {a.name}: {a.formula}  {verdict}{extra}")
                pre = " ".join(f"c{c}" for c in a.cells[:lp.start])
                cyc = " ".join(f"c{c}" for c in a.cells[lp.start:])
                lines.append(f"    cells: {pre + ' ' if pre else ''}( {cyc} )ω")
                hits = [f"{k} {{{','.join(sorted(a.word.letter(k)))}}}" for k in range(len(a.cells)) if a.word.letter(k)]
                if hits:
                    lines.append("    services at steps: " + ", ".join(hits))
            if self.team is not None:
                verdict = "holds" if self.team.holds else "VIOLATED"
                lines.append(f"  team: separation {self.team.separation:g}"
                             + (f", {self.team.formula}  {verdict}" if self.team.formula else ""))
                hits = [f"{k} {{{','.join(sorted(self.team.word.letter(k)))}}}" for k in range(len(self.agents[0].cells))
                        if self.team.word.letter(k)]
                if hits:
                    lines.append("    team propositions at steps: " + ", ".join(hits))
        else:
            lines.append(f"NO PLAN: {self.reason}")
        lines.append("steps:")
        lines += [f"  {s.step:>2}{s.line()[len(s.step):]}" for s in self.steps]
        lines.append(f"time: abstraction {self.abstraction_seconds:.2f} s, search {self.search_seconds:.2f} s, "
                     f"total {self.total_seconds:.2f} s")
        return "\n".join(lines) + "\n"


# -- the reader ------------------------------------------------------------------------------------
def _read_plan(obj: Any) -> Plan:
    """`Plan` from its JSON form; InputError(key path, message) on the first problem."""
    d = _table(obj, "plan", _PLAN_KEYS, required=("scenario", "found", "dt"))
    scenario = _typed(d["scenario"], str, "scenario")
    found = _typed(d["found"], bool, "found")
    mode = _typed(d.get("mode", "horizon"), str, "mode")
    horizon = d.get("horizon")
    if horizon is not None:
        horizon = _int(horizon, "horizon", 0)
    dt = to_fraction(d["dt"], "dt")
    if not dt > 0:
        raise InputError("dt", f"expected a positive step, got {d['dt']!r}")
    produced_by = d.get("produced_by")
    if produced_by is not None and _typed(produced_by, str, "produced_by") not in PRODUCERS:
        raise InputError("produced_by", f"unknown step {produced_by!r} (one of {', '.join(PRODUCERS)})")
    reason = d.get("reason")
    if reason is not None:
        _typed(reason, str, "reason")
    unmet = tuple(_typed(x, str, f"unmet_alone[{k}]") for k, x in enumerate(_list(d.get("unmet_alone", []), "unmet_alone")))
    loop = None
    if d.get("loop") is not None:
        ld = _table(d["loop"], "loop", _LOOP_KEYS, required=("kind", "start", "length", "period"))
        if _typed(ld["kind"], str, "loop.kind") not in LOOP_KINDS:
            raise InputError("loop.kind", f"unknown loop kind {ld['kind']!r} (one of {', '.join(LOOP_KINDS)})")
        loop = Loop(ld["kind"], _int(ld["start"], "loop.start", 0), _int(ld["length"], "loop.length", 1))
        period = to_fraction(ld["period"], "loop.period")
        if period != loop.period(dt):
            raise InputError("loop.period", f"{ld['period']!r} is not loop.length·δt = {_text(loop.period(dt))}")
    agents = tuple(_read_agent(a, f"agents[{n}]", dt, loop)
                   for n, a in enumerate(_list(d.get("agents", []), "agents")))
    team = _read_team(d["team"]) if d.get("team") is not None else None
    steps = tuple(_read_step(s, f"steps[{n}]") for n, s in enumerate(_list(d.get("steps", []), "steps")))
    timings = _table(d.get("timings", {}), "timings", {"abstraction_seconds", "search_seconds", "total_seconds"})
    seconds = {k: _seconds(timings.get(k, 0.0), f"timings.{k}") for k in ("abstraction_seconds", "search_seconds")}
    reachable = []
    for n, r in enumerate(_list(d.get("reachable_product_states", []), "reachable_product_states")):
        where = f"reachable_product_states[{n}]"
        r = _table(r, where, {"step", "states", "cumulative"}, required=("step", "states", "cumulative"))
        reachable.append(tuple(_int(r[k], f"{where}.{k}", 0) for k in ("step", "states", "cumulative")))
    return Plan(scenario, found, horizon, dt, agents, produced_by, loop, steps, reason, unmet,
                seconds["abstraction_seconds"], seconds["search_seconds"], tuple(reachable), mode, team=team)


def _read_team(obj: Any) -> TeamPlan:
    d = _table(obj, "team", _TEAM_KEYS, required=("separation", "word"))
    formula = d.get("formula")
    if formula is not None:
        _typed(formula, str, "team.formula")
    sep = d["separation"]
    if isinstance(sep, bool) or not isinstance(sep, (int, float)) or not math.isfinite(sep) or sep < 0:
        raise InputError("team.separation", f"expected a number >= 0, got {sep!r}")
    return TeamPlan(float(sep), formula, LassoWord.from_json(d["word"], where="team.word"),
                    _typed(d.get("holds", True), bool, "team.holds"))


def _read_agent(obj: Any, where: str, dt: Fraction, loop: Loop | None) -> AgentPlan:
    d = _table(obj, where, _AGENT_KEYS, required=("name", "formula", "cells", "automaton_run", "word"))
    name = _typed(d["name"], str, f"{where}.name")
    formula = _typed(d["formula"], str, f"{where}.formula")
    auto = _table(d.get("automaton", {"name": f"A_{name}"}), f"{where}.automaton", {"name"}, required=("name",))
    cells = tuple(_cell(c, f"{where}.cells[{k}]") for k, c in enumerate(_list(d["cells"], f"{where}.cells")))
    if not cells:
        raise InputError(f"{where}.cells", "expected a non-empty list of cell ids, one per step")
    if "times" in d:
        times = _list(d["times"], f"{where}.times")
        if len(times) != len(cells):
            raise InputError(f"{where}.times", f"expected {len(cells)} times, one per cell")
        for k, t in enumerate(times):
            if to_fraction(t, f"{where}.times[{k}]") != k * dt:
                raise InputError(f"{where}.times[{k}]", f"time {t} is not {k}·δt = {_text(k * dt)}")
    if "waypoints" in d:   # informational (`mitlkit.control.feedback.waypoints`): recomputed from the cells
        _list(d["waypoints"], f"{where}.waypoints")
    run = _table(d["automaton_run"], f"{where}.automaton_run", {"loop_start", "positions"},
                 required=("loop_start", "positions"))
    positions = []
    for j, p in enumerate(_list(run["positions"], f"{where}.automaton_run.positions")):
        pw = f"{where}.automaton_run.positions[{j}]"
        p = _table(p, pw, {"time", "cell", "location", "clocks"}, required=("time", "cell", "location", "clocks"))
        clocks = tuple(math.inf if v == "inf" else to_fraction(v, f"{pw}.clocks[{c}]")
                       for c, v in enumerate(_list(p["clocks"], f"{pw}.clocks")))
        positions.append(Position(to_fraction(p["time"], f"{pw}.time"), _cell(p["cell"], f"{pw}.cell"),
                                  _typed(p["location"], str, f"{pw}.location"), clocks))
    word = LassoWord.from_json(d["word"], where=f"{where}.word")
    try:
        return AgentPlan(name, formula, auto["name"], cells, tuple(positions),
                         _int(run["loop_start"], f"{where}.automaton_run.loop_start", 0), word,
                         _typed(d.get("holds", True), bool, f"{where}.holds"),
                         _typed(d.get("continuation_independent", True), bool, f"{where}.continuation_independent"))
    except InputError as e:
        if e.where.startswith(where):
            raise
        raise InputError(f"{where}.{e.where}", e.message) from None


def _read_step(obj: Any, where: str) -> StepReport:
    d = _table(obj, where, None, required=("step", "title"))
    detail = {k: v for k, v in d.items() if k not in ("step", "title", "states", "transitions", "seconds", "outcome")}
    return StepReport(_typed(d["step"], str, f"{where}.step"), _typed(d["title"], str, f"{where}.title"),
                      _int(d.get("states", 0), f"{where}.states", 0), _int(d.get("transitions", 0), f"{where}.transitions", 0),
                      _seconds(d.get("seconds", 0.0), f"{where}.seconds"),
                      _typed(d.get("outcome", ""), str, f"{where}.outcome"), detail)


def _match(plan: Plan, scenario, ncell: int | None, initial_cells: Sequence[int] | None) -> None:
    """InputError unless `plan` is a found plan for `scenario` within `ncell` cells from `initial_cells`."""
    if not plan.found:
        raise InputError("found", "the plan file records that no plan exists" + (f" ({plan.reason})" if plan.reason else ""))
    if scenario is not None:
        from ..logic.parser import parse

        if plan.dt != scenario.dt:
            raise InputError("dt", f"plan step {_text(plan.dt)} differs from the scenario's δt = {_text(scenario.dt)}")
        names = [a.name for a in scenario.agents]
        got = [a.name for a in plan.agents]
        if got != names:
            extra = [n for n in got if n not in names]
            missing = [n for n in names if n not in got]
            what = (f"agent {extra[0]!r} is not an agent of scenario {scenario.name!r}" if extra else
                    f"missing agent {missing[0]!r}: the plan has no run for it" if missing else
                    f"agents in order {got}, the scenario's are {names}")
            raise InputError("agents", f"{what} (agents: {', '.join(names)})")
        for n, (a, sa) in enumerate(zip(plan.agents, scenario.agents)):
            try:
                same = parse(a.formula) == sa.formula
            except MitlSyntaxError as err:
                raise InputError(f"agents[{n}].formula", err.one_line()) from None
            if not same:
                raise InputError(f"agents[{n}].formula", f"{a.formula!r} is not the scenario's formula "
                                 f"{sa.formula_text!r} for agent {a.name!r}")
        team = scenario.team
        if team is not None and team.formula is not None:
            got_f = plan.team.formula if plan.team is not None else None
            try:
                same = got_f is not None and parse(got_f) == team.formula
            except MitlSyntaxError as err:
                raise InputError("team.formula", err.one_line()) from None
            if not same:
                raise InputError("team.formula", f"{got_f!r} is not the scenario's team formula {team.formula_text!r}")
    for n, a in enumerate(plan.agents):
        if ncell is not None:
            for k, c in enumerate(a.cells):
                if c >= ncell:
                    raise InputError(f"agents[{n}].cells[{k}]", f"cell {c} is out of range (the abstraction has "
                                     f"cells 0..{ncell - 1})")
        if initial_cells is not None and a.cells[0] != initial_cells[n]:
            raise InputError(f"agents[{n}].cells[0]", f"cell {a.cells[0]} is not the agent's initial cell {initial_cells[n]}")


def _table(obj: Any, where: str, keys: set[str] | None, required: Sequence[str] = ()) -> Mapping:
    if not isinstance(obj, Mapping):
        raise InputError(where, f"expected an object, got {type(obj).__name__}")
    if keys is not None:
        check_keys(obj, keys, "" if where == "plan" else where)
    for k in required:
        if k not in obj:
            raise InputError(k if where == "plan" else f"{where}.{k}", "missing")
    return obj


def _list(obj: Any, where: str) -> list:
    if not isinstance(obj, list):
        raise InputError(where, f"expected a list, got {type(obj).__name__}")
    return obj


def _typed(obj: Any, kind: type, where: str):
    if not isinstance(obj, kind) or (kind is not bool and isinstance(obj, bool)):
        raise InputError(where, f"expected a {'boolean' if kind is bool else 'string' if kind is str else kind.__name__}, "
                         f"got {obj!r}")
    return obj


def _int(obj: Any, where: str, least: int) -> int:
    if isinstance(obj, bool) or not isinstance(obj, int) or obj < least:
        raise InputError(where, f"expected an integer ≥ {least}, got {obj!r}")
    return obj


def _cell(obj: Any, where: str) -> int:
    """A cell id from an int or a state name "c123" (the abstraction's `cell_name`)."""
    if isinstance(obj, str) and obj.startswith("c") and obj[1:].isdigit():
        obj = int(obj[1:])
    if isinstance(obj, bool) or not isinstance(obj, int) or obj < 0:
        raise InputError(where, f"expected a cell id (integer ≥ 0 or \"c<id>\"), got {obj!r}")
    return obj


def _seconds(obj: Any, where: str) -> float:
    if isinstance(obj, bool) or not isinstance(obj, (int, float)) or not obj >= 0:
        raise InputError(where, f"expected a non-negative number of seconds, got {obj!r}")
    return float(obj)


def _text(q: Fraction) -> int | str:
    return fraction_to_json(Fraction(q))



def _count(k: int, noun: str) -> str:
    return f"{k} {noun}" + ("" if k == 1 else "s")
