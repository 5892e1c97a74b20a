"""Parameters that satisfy the paper's conditions and keep transitions (`mitlkit abstract --suggest`).

The search follows the formulas of docs/abstraction.md §1 with the scenario's λ, graph and initial
positions, and R̄ at its default max(K2 v_max, ||x̃(0)||):

* (deltat) has a solution only for δt < (1−λ)/(√(max N_i) K2 L) = `dt_max_any_vmax`, whatever v_max;
  d_max/δt + M L δt ≤ (1−λ) v_max is easiest at δt = half that cap, where M L δt = (1−λ) v_max / 2
  for R̄ = K2 v_max, so the candidates are δt = the scenario's own δt if it is below the cap, and
  the largest two-significant-digit decimals at most 0.9 and 0.5 times the cap;
* for each δt and v_max (from the scenario's v_max up by factors of 5/4; agents' own v_max scaled
  alike), d_max is the largest
  value (dmax) and (deltat) allow (`Conditions.largest_dmax_for_dt`, capped by (dmax)), rounded
  down to two significant digits and never above the scenario's d_max;
* a candidate is kept when its grid has at most `SUGGEST_MAX_CELLS` cells and it is *verified*: the
  scenario rebuilt with it passes `Conditions.paper_conditions_hold`, the joint input-bound check at
  the initial configuration (`joint_vmax_needed` ≤ v_max) and has a non-empty first reachable layer.

The horizon is scaled to keep its duration (H δt). The first verified candidate in order of
increasing v_max (then δt as listed) is returned, with the checks it passed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from fractions import Fraction

import numpy as np

from ..errors import InputError
from ..scenario import MAX_HORIZON, MAX_TIME_SCALE, Scenario, time_scales
from .cells import GridDecomposition
from .dynamics import GraphConstants, conditions

#: suggestions keep the grid at most this large (the per-cell arrays and successor tables stay small)
SUGGEST_MAX_CELLS = 10**6
#: v_max is tried from the scenario's value up by this factor, at most `VMAX_TRIES` times
VMAX_FACTOR = 1.25
VMAX_TRIES = 120


@dataclass(frozen=True)
class Suggestion:
    """Verified parameters: the rebuilt scenario's values and what was checked on them."""

    v_max: float
    lam: float
    d_max: float
    dt: Fraction
    horizon: int
    cells: int
    joint_vmax_needed: float      # at the initial configuration (≤ v_max)
    first_layer_states: int       # reachable joint states after one step (> 0)
    candidates_tried: int
    agent_v_max: tuple[float | None, ...] = ()   # the agents' own v_max, scaled with v_max (None: default)

    def to_json(self) -> dict:
        return {"v_max": self.v_max, "agent_v_max": list(self.agent_v_max), "lambda": self.lam, "d_max": self.d_max, "dt": str(self.dt),
                "horizon": self.horizon, "cells": self.cells, "verified": {
                    "paper_conditions_hold": True, "initial_joint_check_vmax": self.joint_vmax_needed,
                    "first_layer_states": self.first_layer_states}, "candidates_tried": self.candidates_tried}

    def text(self) -> str:
        """The suggestion as scenario lines, and what was verified."""
        return (f"suggested parameters (verified: the paper's conditions hold, the joint input-bound check holds at "
                f"the start for v_max >= {self.joint_vmax_needed:.4g}, {self.first_layer_states} joint states after "
                f"one step; {self.cells} cells; {self.candidates_tried} candidate(s) tried):\n"
                f"v_max = {self.v_max:g}\nlambda = {self.lam:g}\nd_max = {self.d_max:g}\ndt = {float(self.dt):g}\n"
                f"horizon = {self.horizon}"
                + "".join(f"\n# agents[{k}]: v_max = {v:g}" for k, v in enumerate(self.agent_v_max) if v is not None))


def round_down(x: float, digits: int = 2) -> float:
    """`x` > 0 rounded down to `digits` significant digits (as a short decimal).

    >>> round_down(0.0036213), round_down(4.42)
    (0.0036, 4.4)
    """
    e = math.floor(math.log10(x)) - digits + 1
    return float(Fraction(math.floor(Fraction(x) / Fraction(10) ** e)) * Fraction(10) ** e)


def _time_scale_ok(sc: Scenario, dt: Fraction) -> bool:
    """Whether the scenario's formulas, the team's included, keep `dt`'s time scale within the loader's bound."""
    return all(scale <= MAX_TIME_SCALE for _, scale in time_scales(dt, sc.agents, sc.team))


def _cell_count(sc: Scenario, d_max: float) -> float:
    try:
        cells = GridDecomposition.build(sc.workspace_lower, sc.workspace_upper, d_max,
                                        [(r.name, r.lower, r.upper) for r in sc.regions])
    except InputError:
        return math.inf
    return float(len(cells))


def dt_candidates(sc: Scenario, cap: float) -> list[Fraction]:
    """δt values to try below the (deltat) cap: the scenario's own (if below it), ~0.9 and ~0.5 of the cap."""
    out = [sc.dt] if float(sc.dt) < cap else []
    for share in (0.9, 0.5):
        dt = Fraction(str(round_down(share * cap)))
        if dt > 0 and dt not in out and _time_scale_ok(sc, dt):
            out.append(dt)
    return out


def suggest(sc: Scenario) -> Suggestion | None:
    """The first verified parameter set (module docstring), or None when none fits `SUGGEST_MAX_CELLS`."""
    from .abstraction import Abstraction

    g = GraphConstants(sc.N, sc.edges)
    x0 = np.array([a.position for a in sc.agents], dtype=float)
    lam = sc.lam
    speeds = sc.speeds
    cap = conditions(g, max(speeds), lam, sc.d_max, float(sc.dt), x0, v_min=min(speeds)).dt_max_any_vmax
    dts = dt_candidates(sc, cap) if math.isfinite(cap) else [sc.dt]
    span = sc.horizon * sc.dt
    tried = 0
    v = sc.v_max
    for _ in range(VMAX_TRIES):
        # agents with their own v_max keep their ratio to the scenario's (docs/abstraction.md)
        own = tuple(None if a.v_max is None else round_down(a.v_max * v / sc.v_max, 3) for a in sc.agents)
        scaled = sc.with_v_max(v, own)
        for dt in dts:
            c = conditions(g, max(scaled.speeds), lam, sc.d_max, float(dt), x0, v_min=min(scaled.speeds))
            largest = c.largest_dmax_for_dt
            if largest is None:
                continue
            d_max = min(sc.d_max, round_down(min(largest, c.dmax_max)))
            if _cell_count(sc, d_max) > SUGGEST_MAX_CELLS:
                continue
            tried += 1
            horizon = min(MAX_HORIZON, max(1, math.ceil(span / dt)))
            cand = replace(scaled, d_max=d_max, dt=dt, horizon=horizon, R_bar=None)
            found = verify(Abstraction(cand))
            if found is not None:
                return Suggestion(v, lam, d_max, dt, horizon, found[0], found[1], found[2], tried, own)
        v = float(round_down(v * VMAX_FACTOR, 3)) if v * VMAX_FACTOR > v else v * 2
    return None


def verify(ab) -> tuple[int, float, int] | None:
    """(cells, joint v_max needed at the start, first-layer states) when `ab` passes every check, else None."""
    if not ab.conditions.paper_conditions_hold:
        return None
    need = float(ab.joint_vmax_needed(ab.initial_configuration()))
    if not need <= ab.v_max:
        return None
    first = ab.reachable_by_step(1).steps[0].states
    if first == 0:
        return None
    return len(ab.cells), need, first
