"""The planner's values: a `Plan` (per-agent runs and timed words, which step produced it, per-step
statistics), its JSON form (`plan.json`) and its human summary (`summary.txt`)."""
from __future__ import annotations

from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from ..logic.numbers import fraction_text
from ..logic.words import LassoWord, fraction_to_json

PRODUCERS = {
    "selection": "Step 3: decentralized selection of individual accepting runs",
    "replanning": "Step 3b: replanning agents one at a time against their neighbours' runs",
    "centralized": "Step 4: centralized search of the product Büchi WTS",
}

LOOP_KINDS = {
    "wts-self-loop": "after step H every agent stays in its last cell: a self-loop the product WTS has",
    "horizon-closure": ("after step H the word repeats the last letter every δt (horizon closure): the "
                        "product WTS beyond the horizon was not explored and the agents' last joint cell "
                        "has no self-loop, so the plan is physically a horizon-bounded prefix"),
}


@dataclass(frozen=True)
class Position:
    """One position of an agent's accepting lasso: time, cell, automaton location and clocks."""

    time: Fraction
    cell: int
    location: str
    clocks: tuple  # Fraction or math.inf ("∞" above the automaton's largest constant)


@dataclass(frozen=True)
class AgentPlan:
    """Agent i's part of a plan: its consistent run of T_i, its automaton run and its timed word."""

    name: str
    formula: str
    automaton: str
    cells: tuple[int, ...]  # l_i(k) for k = 0..H
    positions: tuple[Position, ...]  # the lasso: prefix then loop (loop_start on)
    loop_start: int
    word: LassoWord
    holds: bool  # the reference semantics: word ⊨ φ_i
    continuation_independent: bool  # φ_i holds for every constant letter after the horizon

    def to_json(self, dt: Fraction) -> dict:
        def clock(v):
            return "inf" if v == float("inf") else fraction_to_json(v)

        return {
            "name": self.name,
            "formula": self.formula,
            "automaton": {"name": self.automaton},
            "cells": list(self.cells),
            "times": [fraction_to_json(k * dt) for k in range(len(self.cells))],
            "automaton_run": {
                "loop_start": self.loop_start,
                "positions": [{"time": fraction_to_json(p.time), "cell": p.cell, "location": p.location,
                               "clocks": [clock(v) for v in p.clocks]} for p in self.positions],
            },
            "word": self.word.to_json(),
            "holds": self.holds,
            "continuation_independent": self.continuation_independent,
        }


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

    def to_json(self) -> dict:
        return {"step": self.step, "title": self.title, "states": self.states, "transitions": self.transitions,
                "seconds": round(self.seconds, 6), "outcome": self.outcome, **self.detail}


@dataclass(frozen=True)
class Plan:
    """The result of `mitlkit.plan`: consistent runs for every agent, or the reason there are none."""

    scenario: str
    found: bool
    horizon: int
    dt: Fraction
    agents: tuple[AgentPlan, ...] = ()
    produced_by: str | None = None  # a key of PRODUCERS
    loop_kind: str | None = None  # a key of LOOP_KINDS
    steps: tuple[StepReport, ...] = ()
    reason: str | None = None
    unmet_alone: tuple[str, ...] = ()  # agents whose formula cannot be met alone within the horizon
    abstraction_seconds: float = 0.0
    search_seconds: float = 0.0
    reachable: tuple[tuple[int, int, int], ...] = ()  # (step, |layer|, cumulative) of T_p
    source: Any = field(default=None, compare=False, repr=False)  # (Abstraction, automata) for exports

    @property
    def total_seconds(self) -> float:
        return self.abstraction_seconds + self.search_seconds

    def agent(self, name: str) -> AgentPlan:
        return next(a for a in self.agents if a.name == name)

    def joint_cells(self) -> tuple[tuple[int, ...], ...]:
        """The product WTS run l(0..H) the plan's runs are the projections of."""
        return tuple(zip(*(a.cells for a in self.agents)))

    def to_json(self) -> dict:
        return {
            "scenario": self.scenario,
            "found": self.found,
            "horizon": self.horizon,
            "dt": fraction_to_json(self.dt),
            "produced_by": self.produced_by,
            "produced_by_text": PRODUCERS.get(self.produced_by) if self.produced_by else None,
            "loop": ({"kind": self.loop_kind, "explanation": LOOP_KINDS[self.loop_kind]} if self.loop_kind else None),
            "reason": self.reason,
            "unmet_alone": list(self.unmet_alone),
            "agents": [a.to_json(self.dt) for a in self.agents],
            "steps": [s.to_json() for s in self.steps],
            "timings": {"abstraction_seconds": round(self.abstraction_seconds, 6),
                        "search_seconds": round(self.search_seconds, 6),
                        "total_seconds": round(self.total_seconds, 6)},
            "reachable_product_states": [{"step": k, "states": n, "cumulative": c} for k, n, c in self.reachable],
        }

    def summary(self) -> str:
        """A human summary: verdict, producing step, per-agent cells and satisfaction, per-step statistics."""
        lines = [f"scenario {self.scenario}: horizon {self.horizon} steps of δt = {fraction_text(self.dt)}"]
        if self.found:
            lines.append(f"plan found by {PRODUCERS[self.produced_by]}")
            lines.append(f"after the horizon: {LOOP_KINDS[self.loop_kind]}")
            for a in self.agents:
                verdict = "holds" if a.holds else "VIOLATED"
                extra = "" if a.continuation_independent else " (depends on the letters after the horizon)"
                lines.append(f"  {a.name}: {a.formula}  {verdict}{extra}")
                lines.append(f"    cells: {' '.join(f'c{c}' for c in a.cells)}")
                hits = [f"{k} {{{','.join(sorted(a.word.letter(k)))}}}" for k in range(len(a.cells)) if a.word.letter(k)]
                if hits:
                    lines.append("    services at steps: " + ", ".join(hits))
        else:
            lines.append(f"NO PLAN: {self.reason}")
        lines.append("steps:")
        for s in self.steps:
            stats = f"{s.states} states, {s.transitions} transitions, " if s.states or s.transitions else ""
            lines.append(f"  {s.step:>2} {s.title}: {stats}{s.seconds:.3f} s — {s.outcome}")
        lines.append(f"time: abstraction {self.abstraction_seconds:.2f} s, search {self.search_seconds:.2f} s, "
                     f"total {self.total_seconds:.2f} s")
        return "\n".join(lines) + "\n"

