"""Time-invariant agent systems for lasso plans: the reachable cover R_i and agent i's cover WTS.

`reachable_cover(ab)` is a family of cell sets (R_1, …, R_N) with l_i(0) ∈ R_i and
Post_i(l_i, (l_i, l_J)) ⊆ R_i for every l_i ∈ R_i and every l_j ∈ R_j (j ∈ N(i)): by induction on
the steps of a run, every joint configuration reachable in the product WTS T_p has l_i ∈ R_i for
every i, so R_i over-approximates where agent i can ever be. The ball centre c_i + δt Σ_j (c_j − c_i)
is linear in the centres, so the successors over *all* neighbour configurations drawn from sets
come from the Minkowski sum of the neighbours' centre sets, never from an enumeration of
configurations (`Abstraction.reachable_cover` and `Abstraction.successor_cover`, abstraction/successors/cover.py;
the sums may over-approximate by a rounding bound, so the sets may be larger than the least family).

`CoverAgentTS(ab, i, cover)` is agent i's WTS over the cells of R_i (no step index): cell → t for
every t in the cover of that cell, weight δt. Every move of agent i in a run of T_p is one of its
transitions, so the projection onto agent i of every run of T_p is a run of `CoverAgentTS`.

The agent and joint input-bound checks are ignored here (they only remove transitions).
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from fractions import Fraction


from ..abstraction.abstraction import Abstraction


@dataclass(frozen=True)
class ReachableCover:
    """R_i per agent (`cells[i]`) and each cell's successor cover (`successors[i][cell]`), both
    sorted; `rounds` fixpoint rounds, `seconds` the time taken."""

    cells: tuple[tuple[int, ...], ...]
    successors: tuple[dict[int, tuple[int, ...]], ...]
    rounds: int  # steps of the bounded cover (0: the fixpoint)
    seconds: float
    bounded: bool = False  # cut after `steps` steps (successors beyond the sets dropped)

    def __post_init__(self) -> None:
        for i, (cs, succ) in enumerate(zip(self.cells, self.successors)):
            inside = set(cs)
            if set(succ) != inside or any(not set(t) <= inside for t in succ.values()):
                raise ValueError(f"agent {i}: the cover is not closed (successors outside R_{i})")

    @property
    def sizes(self) -> tuple[int, ...]:
        return tuple(len(c) for c in self.cells)


def reachable_cover(ab: Abstraction, steps: int | None = None) -> ReachableCover:
    """The cell sets R_i and each cell's successors inside them (module docstring).

    The sets are `Abstraction.reachable_cover` (a fixpoint of successor covers), closed under the
    per-cell covers; with
    `steps = K` the union of `Abstraction.reachable_cells_by_step(K)` instead: every cell agent i
    can occupy within K steps, successors leaving the sets dropped (`bounded`): the cover is then
    sound for runs of T_p that stay within K steps of the initial configuration. Each cell's
    successors are `Abstraction.successor_cover(i, cell, (R_j)_j)` (exact Minkowski sums).
    """
    t0 = time.perf_counter()
    N = ab.N
    if steps is None:
        R = [set(x) for x in ab.reachable_cover()]
        rounds = 0
    else:
        layers = ab.reachable_cells_by_step(steps)
        R = [set().union(*(layer[i] for layer in layers)) for i in range(N)]
        rounds = steps
    cut = False
    while True:  # per-cell covers may exceed the sets' own cover by rounding: close the sets under them
        succ: list[dict[int, tuple[int, ...]]] = []
        grown = False
        for i in range(N):
            sets = [sorted(R[j]) for j in ab.neighbours(i)]
            row = {c: tuple(int(t) for t in ab.successor_cover(i, [c], sets)) for c in sorted(R[i])}
            out = set().union(*row.values()) - R[i]
            if out and steps is None:
                R[i] |= out
                grown = True
            elif out:
                cut = True
                row = {c: tuple(t for t in ts if t in R[i]) for c, ts in row.items()}
            succ.append(row)
        if not grown:
            break
    return ReachableCover(tuple(tuple(sorted(r)) for r in R), tuple(succ), rounds, time.perf_counter() - t0, cut)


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
