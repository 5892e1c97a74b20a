"""Team checks of a closed-loop simulation: separation, obstacle clearance and the team formula.

Between two points of the dense integration grid every agent moves on a straight segment (its
velocity is constant on a step, docs/control.md §1), so the distances are exact on the whole
trajectory, not only at the grid points: the smallest distance between two agents moving along
their segments on the same clock, and between an agent's segment and an obstacle box, are the
moving-box distances of `abstraction/tubes.py` with degenerate boxes (points).

* `separation` (per sample and pair): the smallest pairwise distance ≥ the team's separation D
  (relative tolerance 1e-9).
* `obstacle` (per sample, agent and obstacle): obstacles are closed boxes, so the trajectory must
  stay strictly off it: the clearance, the smallest distance of a segment to the box, must be > 0
  (touching, clearance 0, fails); inside, the clearance is minus the depth of the deepest grid point
  in the box (`mitlkit.scenario.in_region`, the one membership test).
* `team-formula` (per sample): the sampled team word (`a.r` where agent a's state at kδt lies in
  region r) satisfies φ_team, by the reference semantics.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..abstraction.tubes import tube_distances
from ..logic.semantics import evaluate
from ..logic.words import LassoWord
from ..scenario import Scenario, in_region
from .report import Check


@dataclass(frozen=True)
class Closest:
    """The closest approach of two agents in a sample: time, agents (indices) and their positions."""

    sample: int
    time: float
    agents: tuple[int, int]
    points: tuple[tuple[float, ...], tuple[float, ...]]
    distance: float


def _segments(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(starts, ends) of the dense trajectory's segments of one sample and agent, x: (T, n)."""
    return x[:-1], x[1:]


def _min_pair(xi: np.ndarray, xj: np.ndarray) -> tuple[float, int]:
    """Smallest distance between two agents moving along their segments together, and the segment index."""
    a0, a1 = _segments(xi)
    b0, b1 = _segments(xj)
    d = tube_distances((a0, a0), (a1, a1), (b0, b0), (b1, b1))
    k = int(np.argmin(d))
    return float(d[k]), k


def _clearance(x: np.ndarray, lo, hi) -> float:
    """The clearance of one agent's dense trajectory x (T, n) from one closed box (module docstring)."""
    a0, a1 = _segments(x)
    lo_a, hi_a = np.asarray(lo, float), np.asarray(hi, float)
    box = (lo_a[None], hi_a[None])
    d = float(tube_distances((a0, a0), (a1, a1), box, box).min())
    if d > 0:
        return d
    inside = in_region(x, lo, hi)
    depth = np.minimum(x - lo_a, hi_a - x).min(axis=1)
    return -float(depth[inside].max()) if inside.any() else 0.0


def check_team(scenario: Scenario, names: tuple[str, ...], t: np.ndarray, x: np.ndarray, x_k: np.ndarray,
               team_word: Callable[[np.ndarray], LassoWord] | None
               ) -> tuple[list[Check], float | None, float | None, Closest | None, tuple[LassoWord, ...]]:
    """The team checks of every sample; (checks, min separation, min obstacle clearance, closest
    approach, sampled team words). x: (S, T, N, n) dense states; x_k: (S, K+1, N, n)."""
    checks: list[Check] = []
    S, _, N, _ = x.shape
    team = scenario.team
    D = team.separation if team is not None else 0.0
    min_sep: float | None = None
    closest: Closest | None = None
    if N > 1:
        for s in range(S):
            for i in range(N):
                for j in range(i + 1, N):
                    d, k = _min_pair(x[s, :, i], x[s, :, j])
                    if min_sep is None or d < min_sep:
                        min_sep = d
                        closest = Closest(s, float(t[k]), (i, j), (tuple(x[s, k, i]), tuple(x[s, k, j])), d)
                    if D > 0:
                        ok = d >= D * (1 - 1e-9)
                        checks.append(Check(s, f"{names[i]},{names[j]}", 0, "separation", ok, d - D, "" if ok else
                                            f"agents {names[i]} and {names[j]} come {d:.6g} apart near t = "
                                            f"{float(t[k]):.4g}, closer than the separation {D:g}"))
    min_clear: float | None = None
    for ob in scenario.obstacles:
        for s in range(S):
            for i in range(N):
                c = _clearance(x[s, :, i], ob.lower, ob.upper)
                min_clear = c if min_clear is None else min(min_clear, c)
                checks.append(Check(s, names[i], 0, "obstacle", c > 0, c, "" if c > 0 else
                                    (f"the trajectory enters obstacle {ob.name!r} (depth {-c:.3g})" if c < 0 else
                                     f"the trajectory meets obstacle {ob.name!r} (clearance 0: obstacles are "
                                     "closed boxes, touching is not allowed)")))
    words: tuple[LassoWord, ...] = ()
    if team is not None and team.formula is not None and team_word is not None:
        words = tuple(team_word(x_k[s]) for s in range(S))
        for s, w in enumerate(words):
            ok = evaluate(team.formula, w)
            checks.append(Check(s, "team", 0, "team-formula", ok, None, "" if ok else
                                f"the sampled team word does not satisfy {team.formula_text}"))
    return checks, min_sep, min_clear, closest, words
