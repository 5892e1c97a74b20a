"""Team constraints in the joint search: separation between agents and the team formula's automaton.

A scenario's [team] table adds two joint constraints to T_p ⊗ A_1 ⊗ … ⊗ A_N (docs/synthesis.md):

* **separation D**: a joint move is kept only if every two agents' tubes (`abstraction/tubes.py`:
  every trajectory of the law over [0, δt] from any point of the source cells) stay ≥ D apart at
  every instant of the step. `separated_moves` builds the joint successors agent by agent,
  rejecting an agent's target as soon as it comes too close to a target already chosen.
* **team formula φ_team** over agent-qualified propositions `a.r` ("agent a is in region r"): its
  automaton A_team reads the letter of the joint configuration (`team_letter`) and joins the
  product as one more automaton: `TeamProduct` is the Büchi WTS `J ⊗ A_team` where J is the joint
  product itself seen as a transition system (`JointTS`), its acceptance the agents' sets and
  A_team's.

Obstacles are not here: they remove moves from T_p itself (`Abstraction.blocked`), per agent.
"""
from __future__ import annotations

import itertools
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


def separated_cells(ab: Abstraction, cells: Sequence[int], targets: Sequence[Sequence[int]]) -> np.ndarray:
    """Rows (one index into `targets[i]` per agent) of the joint moves keeping every pair ≥ D apart.

    Agent by agent: the partial rows of agents 0..k−1 are extended by every target of agent k and
    the extensions coming too close to an earlier agent's choice are dropped at once (one boolean
    matrix per pair, `Abstraction.separated`), so rejected prefixes are never extended.
    """
    N = len(targets)
    rows = np.arange(len(targets[0]), dtype=np.int64)[:, None]
    for k in range(1, N):
        if not len(rows):
            break
        m = len(targets[k])
        cand = np.concatenate([np.repeat(rows, m, axis=0), np.tile(np.arange(m, dtype=np.int64), len(rows))[:, None]],
                              axis=1)
        ok = np.ones(len(cand), dtype=bool)
        for j in range(k):
            pair = ab.separated(cells[j], targets[j], cells[k], targets[k])
            ok &= pair[cand[:, j], cand[:, k]]
        rows = cand[ok]
    return rows.reshape(-1, N)


class SeparatedChoices:
    """The separated joint successors as a lazy, sized product: per allowed row of target cells, every
    combination of the agents' options in those cells."""

    __slots__ = ("rows", "groups", "n")

    def __init__(self, rows: np.ndarray, groups: Sequence[Sequence[Sequence[int]]]):
        self.rows = rows.tolist()
        self.groups = groups
        sizes = [np.array([len(g) for g in gs], dtype=np.int64) for gs in groups]
        self.n = int(np.prod(np.stack([sizes[i][rows[:, i]] for i in range(len(groups))]), axis=0).sum()) if len(rows) else 0

    def __len__(self) -> int:
        return self.n

    def __iter__(self):
        groups = self.groups
        for row in self.rows:
            yield from itertools.product(*(groups[i][u] for i, u in enumerate(row)))


def separated_moves(ab: Abstraction, cells: Sequence[int], options: Sequence[Sequence[int]],
                    cell_of: Sequence[Callable[[int], int]], cache: dict | None = None) -> SeparatedChoices:
    """The joint successors (one option per agent, an option's target cell `cell_of[i](option)`) whose
    moves keep every pair ≥ D apart; the rows of target cells are cached in `cache` by the joint
    cells and the agents' target cells (many joint states share them: only automaton states differ)."""
    targets: list[list[int]] = []
    groups: list[list[list[int]]] = []
    for f, opts in zip(cell_of, options):
        by: dict[int, list[int]] = {}
        for o in opts:
            by.setdefault(f(o), []).append(o)
        targets.append(list(by))
        groups.append(list(by.values()))
    key = (tuple(cells), tuple(tuple(t) for t in targets))
    rows = None if cache is None else cache.get(key)
    if rows is None:
        rows = separated_cells(ab, cells, targets)
        if cache is not None:
            cache[key] = rows
    return SeparatedChoices(rows, groups)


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
