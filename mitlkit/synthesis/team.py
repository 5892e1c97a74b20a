"""Team constraints in the joint search: separation between agents and the team formula's automaton.

A scenario's [team] table adds two joint constraints to T_p ⊗ A_1 ⊗ … ⊗ A_N (docs/synthesis.md):

* **separation D**: a joint move is kept only if every two agents' tubes (`abstraction/tubes.py`:
  every trajectory of the law over [0, δt] from any point of the source cells) stay ≥ D apart at
  every instant of the step. `separated_moves` enumerates the joint successors agent by agent,
  rejecting an agent's option as soon as it comes too close to an option already chosen.
* **team formula φ_team** over agent-qualified propositions `a.r` ("agent a is in region r"): its
  automaton A_team reads the letter of the joint configuration (`team_letter`) and joins the
  product as one more automaton: `TeamProduct` is the Büchi WTS `J ⊗ A_team` where J is the joint
  product itself seen as a transition system (`JointTS`), its acceptance the agents' sets and
  A_team's.

Obstacles are not here: they remove moves from T_p itself (`Abstraction.blocked`), per agent.
"""
from __future__ import annotations

from fractions import Fraction
from typing import Callable, Iterable, Sequence

import numpy as np

from ..abstraction.abstraction import Abstraction
from ..automata.network import Network
from ..automata.tba import TimedBuchiAutomaton
from ..logic.words import LassoWord
from ..systems.emptiness import build_run
from ..systems.product import BuchiWTS
from ..systems.run import Run, SearchStats

Joint = tuple


def team_active(ab: Abstraction) -> bool:
    """Whether the scenario has a joint constraint (a separation > 0 or a team formula)."""
    team = ab.scenario.team
    return team is not None and (team.separation > 0 or team.formula is not None)


def team_letter(ab: Abstraction, joint: Sequence[int]) -> frozenset[str]:
    """The team formula's propositions `a.r` that hold in joint configuration `joint` (agent a's cell in r)."""
    team = ab.scenario.team
    if team is None:
        return frozenset()
    return frozenset(p for p, k, region in team.propositions if region in ab.cells.labels(int(joint[k]), (region,)))


def team_word(ab: Abstraction, cells: Sequence[Sequence[int]], loop_start: int) -> LassoWord:
    """The team's lasso word of a joint lasso (positions 0..P−1 of `cells[i]`, looping to `loop_start`)."""
    P = len(cells[0])
    letters = [(k * ab.dt, team_letter(ab, [c[k] for c in cells])) for k in range(P)]
    return LassoWord(tuple(letters[:loop_start]), tuple(letters[loop_start:]), (P - loop_start) * ab.dt)


def separation_pairs(ab: Abstraction, joint: Sequence[int], nxt: Sequence[int]) -> list[tuple[int, int]]:
    """The pairs of agents (i < j) whose move joint → nxt brings them closer than the separation."""
    if ab.separation <= 0:
        return []
    return [(i, j) for i in range(ab.N) for j in range(i + 1, ab.N)
            if not ab.separated(int(joint[i]), [int(nxt[i])], int(joint[j]), [int(nxt[j])])[0, 0]]


def separated_moves(ab: Abstraction, cells: Sequence[int], options: Sequence[Sequence[int]],
                    cell_of: Sequence[Callable[[int], int]]) -> list[Joint]:
    """The joint successors (one option per agent) whose moves keep every pair ≥ D apart.

    Agent by agent: after choosing agent k's option, every later agent's options are narrowed to
    those compatible with it (a boolean matrix per pair, `Abstraction.separated`), so a choice
    that leaves some agent without options is abandoned at once.
    """
    N = len(options)
    targets = [[f(o) for o in opts] for f, opts in zip(cell_of, options)]
    pair = {(i, j): ab.separated(cells[i], targets[i], cells[j], targets[j]) for i in range(N) for j in range(i + 1, N)}
    out: list[Joint] = []
    chosen: list[int] = []

    def extend(k: int, allowed: list[np.ndarray]) -> None:
        if k == N:
            out.append(tuple(options[i][a] for i, a in enumerate(chosen)))
            return
        for a in np.flatnonzero(allowed[k]).tolist():
            narrowed = allowed[:k + 1] + [allowed[j] & pair[(k, j)][a] for j in range(k + 1, N)]
            if all(narrowed[j].any() for j in range(k + 1, N)):
                chosen.append(a)
                extend(k + 1, narrowed)
                chosen.pop()

    extend(0, [np.ones(len(o), dtype=bool) for o in options])
    return out


class JointTS:
    """The joint product (states: tuples of the agents' parts) as a transition system read by A_team."""

    def __init__(self, ab: Abstraction, initial: Sequence[Joint], successors: Callable[[Joint], Iterable[Joint]],
                 cells: Callable[[Joint], Sequence[int]]):
        self.ab = ab
        self._initial = tuple(initial)
        self._succ = successors
        self._cells = cells
        self.dt: Fraction = ab.dt

    def initial_states(self) -> tuple[Joint, ...]:
        return self._initial

    def label(self, js: Joint) -> frozenset[str]:
        return team_letter(self.ab, self._cells(js))

    def successors(self, js: Joint):
        return [(None, t, self.dt) for t in self._succ(js)]

    def weights(self) -> tuple[Fraction, ...]:
        return (self.dt,)


class TeamProduct:
    """J ⊗ A_team over integer codes: the search's initial states, successors and acceptance masks."""

    def __init__(self, ts: JointTS, automaton: Network | TimedBuchiAutomaton, joint_mask: Callable[[Joint], int],
                 joint_full: int):
        self.product = BuchiWTS(ts, automaton)
        self._joint_mask = joint_mask
        self._shift = joint_full.bit_length()
        self.full = joint_full | (self.product.full_mask << self._shift)
        self._succ: dict[int, list[int]] = {}

    def initial(self) -> list[int]:
        return self.product.initial_codes()

    def successors(self, code: int) -> list[int]:
        got = self._succ.get(code)
        if got is None:
            got = self._succ[code] = list(dict.fromkeys(self.product.successor_codes(code)))
        return got

    def mask(self, code: int) -> int:
        return self._joint_mask(self.product.wts_state(code)) | (self.product.acceptance_mask(code) << self._shift)

    def joint(self, code: int) -> Joint:
        return self.product.wts_state(code)

    def run(self, prefix: Sequence[int], cycle: Sequence[int], formula) -> Run:
        """A_team's run along the lasso, replayed with exact clocks and re-checked (`build_run`)."""
        return build_run(self.product, prefix, cycle, SearchStats(len(self._succ), 0), formulas=[formula])
