"""Time-invariant agent systems for lasso plans: the reachable cover R_i and agent i's cover WTS.

`reachable_cover(ab)` is the least family of cell sets (R_1, …, R_N) with l_i(0) ∈ R_i and
Post_i(l_i, (l_i, l_J)) ⊆ R_i for every l_i ∈ R_i and every l_j ∈ R_j (j ∈ N(i)): by induction on
the steps of a run, every joint configuration reachable in the product WTS T_p has l_i ∈ R_i for
every i, so R_i over-approximates where agent i can ever be. The ball centre c_i + δt Σ_j (c_j − c_i)
is linear in the centres, so the successors over *all* neighbour configurations drawn from sets
come from the Minkowski sum of the neighbours' centre sets, never from an enumeration of
configurations. The fixpoint rounds use its interval hull (cheap, an over-approximation, so the sets
may be larger than the least family); one final round computes each cell's successors from the
sum itself (`cover_successors`), which stay inside the sets.

`CoverAgentTS(ab, i, cover)` is agent i's WTS over the cells of R_i (no step index): cell → t for
every t in the cover of that cell, weight δt. Every move of agent i in a run of T_p is one of its
transitions, so the projection onto agent i of every run of T_p is a run of `CoverAgentTS`.

Soundness of the geometry: the sums are rounded to 1e-9 (absolute) to merge equal centres, and
the ball radius is enlarged by the rounding error plus 1e-9 relative, so rounding can only add
cells. The agent and joint input-bound checks are ignored here (they only remove transitions).
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..abstraction.abstraction import Abstraction
from ..errors import SearchBudgetExceeded

MAX_CENTRES = 4_000_000  # ball centres one round of the cover may query (memory: ~100 bytes each)
_ROUND = 9  # decimals kept in neighbour-centre sums


@dataclass(frozen=True)
class ReachableCover:
    """R_i per agent (`cells[i]`) and each cell's successor cover (`successors[i][cell]`), both
    sorted; `rounds` fixpoint rounds, `seconds` the time taken."""

    cells: tuple[tuple[int, ...], ...]
    successors: tuple[dict[int, tuple[int, ...]], ...]
    rounds: int
    seconds: float
    bounded: bool = False  # cut after `steps` rounds (successors beyond the sets dropped)

    def __post_init__(self) -> None:
        for i, (cs, succ) in enumerate(zip(self.cells, self.successors)):
            inside = set(cs)
            if set(succ) != inside or any(not set(t) <= inside for t in succ.values()):
                raise ValueError(f"agent {i}: the cover is not closed (successors outside R_{i})")

    @property
    def sizes(self) -> tuple[int, ...]:
        return tuple(len(c) for c in self.cells)


def neighbour_centre_sums(ab: Abstraction, sets) -> tuple[np.ndarray, float]:
    """The Minkowski sum {Σ_j c_j : l_j ∈ sets[j]} of the neighbours' centre sets (rows), rounded,
    and the largest rounding error per coordinate."""
    centres = ab.cells.centres
    n = centres.shape[1]
    S = np.zeros((1, n))
    err = 0.0
    for s in sets:
        C = centres[np.asarray(sorted(s), dtype=np.int64)]
        S = np.unique(np.round((S[:, None, :] + C[None, :, :]).reshape(-1, n), _ROUND), axis=0)
        err += 0.5 * 10.0 ** -_ROUND
    return S, err


def cover_successors(ab: Abstraction, i: int, own, neighbour_sets,
                     max_centres: int | None = None) -> dict[int, tuple[int, ...]]:
    """For every cell of `own`: the cells agent i can move to with neighbour j at any cell of
    `neighbour_sets[j]` (a superset of the union of `geometric_successors` over those
    configurations; module docstring)."""
    own = sorted(int(c) for c in own)
    nbrs = ab.neighbours(i)
    if len(neighbour_sets) != len(nbrs):
        raise ValueError(f"agent {i} has {len(nbrs)} neighbours, got {len(neighbour_sets)} cell sets")
    centres = ab.cells.centres
    dt = float(ab.dt)
    S, err = neighbour_centre_sums(ab, neighbour_sets)
    n = centres.shape[1]
    radius = ab.ball_radius * (1 + 1e-9) + dt * err * np.sqrt(n) + 1e-12
    C = centres[np.asarray(own, dtype=np.int64)]
    P = (1 - dt * len(nbrs)) * C[:, None, :] + dt * S[None, :, :]            # (own, sums, n)
    m = S.shape[0]
    if max_centres is not None and len(own) * m > max_centres:
        raise SearchBudgetExceeded(f"Step 2: the reachable cover of agent {ab.scenario.agents[i].name} needs "
                                   f"{len(own) * m} ball queries in one round (more than {max_centres}); "
                                   "bound the search with --horizon K, or use --mode horizon",
                                   {"cells": len(own), "neighbour_sums": m}, limit=max_centres)
    ids, counts = ab.cells.cells_meeting_balls(P.reshape(-1, n), radius)
    bounds = np.concatenate(([0], np.cumsum(counts.reshape(len(own), m).sum(axis=1))))  # ids grouped by own cell
    return {cell: tuple(np.unique(ids[bounds[k]:bounds[k + 1]]).tolist()) for k, cell in enumerate(own)}


def reachable_cover(ab: Abstraction, steps: int | None = None, max_centres: int = MAX_CENTRES) -> ReachableCover:
    """The least closed family of cell sets containing the initial cells (module docstring).

    With `steps = K` the fixpoint stops after K rounds: R_i then holds every cell agent i can
    occupy within K steps, and successors leaving the sets are dropped (`bounded` is True): the
    cover is then sound for runs of T_p that stay within K steps of the initial configuration.

    Raises:
        SearchBudgetExceeded: one round would query more than `max_centres` ball centres.
    """
    t0 = time.perf_counter()
    N = ab.N
    R = [{ab.initial_cell(i)} for i in range(N)]
    rounds = 0
    grown = True
    while grown and (steps is None or rounds < steps):  # rounds of the cheap interval-hull cover
        rounds += 1
        hull = [hull_cover(ab, i, R[i], [R[j] for j in ab.neighbours(i)]) for i in range(N)]
        grown = any(not h <= r for h, r in zip(hull, R))
        R = [r | h for r, h in zip(R, hull)]
    # one exact round over the (over-approximated) sets: per cell its successors, closed in R
    succ = [cover_successors(ab, i, R[i], [R[j] for j in ab.neighbours(i)], max_centres) for i in range(N)]
    cut = False
    for i in range(N):
        if any(not set(t) <= R[i] for t in succ[i].values()):
            if steps is None:  # pragma: no cover - the hull contains the exact successors
                raise ValueError("the interval-hull cover missed an exact successor")
            cut = True
            succ[i] = {c: tuple(t for t in ts if t in R[i]) for c, ts in succ[i].items()}
    return ReachableCover(tuple(tuple(sorted(r)) for r in R), tuple(succ), rounds, time.perf_counter() - t0, cut)


def hull_cover(ab: Abstraction, i: int, own, neighbour_sets) -> set[int]:
    """Every cell agent i may move to from a cell of `own` with neighbour j anywhere in
    `neighbour_sets[j]`, over-approximated by the interval hull: per own cell the ball centres lie
    in the box (1 − δt N_i) c_i + δt Σ_j hull(C_j), and every cell within the ball radius of that
    box is kept (a superset of the exact successors)."""
    cells = ab.cells
    C = cells.centres
    dt = float(ab.dt)
    lo = np.zeros(C.shape[1])
    hi = np.zeros(C.shape[1])
    for s in neighbour_sets:
        cs = C[np.asarray(sorted(s), dtype=np.int64)]
        lo, hi = lo + dt * cs.min(axis=0), hi + dt * cs.max(axis=0)
    base = (1 - dt * len(neighbour_sets)) * C[np.asarray(sorted(own), dtype=np.int64)]    # (own, n)
    blo, bhi = base + lo, base + hi
    r = ab.ball_radius * (1 + 1e-9) + 1e-12
    out: set[int] = set()
    for a, b in zip(blo, bhi):
        gap = np.maximum(np.maximum(cells.lower - b, a - cells.upper), 0.0)
        out.update(np.flatnonzero(np.sum(gap * gap, axis=1) < r * r).tolist())
    return out


class CoverAgentTS:
    """Agent i's time-invariant WTS over R_i: cell → every cell of its successor cover, weight δt."""

    def __init__(self, ab: Abstraction, i: int, cover: ReachableCover):
        self.ab = ab
        self.agent = i
        self.cover = cover
        self.dt: Fraction = ab.dt
        self.name = f"T_{ab.scenario.agents[i].name}"

    def initial_states(self) -> tuple[int, ...]:
        return (self.ab.initial_cell(self.agent),)

    def label(self, cell: int) -> frozenset[str]:
        return self.ab.label(self.agent, cell)

    def successors(self, cell: int):
        return tuple((None, t, self.dt) for t in self.cover.successors[self.agent][cell])

    def weights(self) -> tuple[Fraction, ...]:
        return (self.dt,)
