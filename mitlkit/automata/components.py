"""Per-operator components of the compositional MITL → TBA construction (docs/compiler.md).

A component watches one temporal subformula ψ of the NNF formula (`X_I φ`, `φ1 U_I φ2`,
`φ1 R_I φ2`). At every position the product tells it whether an obligation "ψ holds here" is
*raised*; the component answers with its options for that position. An option is

* `demands`: arguments of ψ (φ1, φ2 or φ) that must hold at this position,
* `constraints`: clock constraints on the current clock values (checked before any reset),
* `resets`: clocks reset after the constraints are checked,
* `target`: the component's next state.

The options are monotone in the demands (asking for less is never required), so the product
simply *chooses* which arguments to demand. Soundness of each component: along any sequence of
options whose demands and constraints hold, every raised obligation holds. Completeness: when every
raised obligation holds, a sequence of options exists whose demands are all true (the canonical
runs of docs/compiler.md). Each module-level function below states the bound it relies on.

States are small hashable tuples. Groups of obligations sit in *slots*, each slot owning its clocks;
the list of pending groups, oldest first, always occupies consecutive slots `start, start+1, ...`
(mod the number of slots), so a state is `(start, n, ...)`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Hashable, Sequence

from ..logic.ast import FALSE, Formula, Interval, Next, Release, Until

Constraint = tuple[str, str, int]  # (clock, operator, bound in units of 1/scale)
ZERO = 0


@dataclass(frozen=True)
class Ends:
    """An interval with its ends multiplied by the construction's scale (integers; hi None = ∞)."""

    lo: int
    lo_closed: bool
    hi: int | None
    hi_closed: bool

    @classmethod
    def scaled(cls, iv: Interval, scale: int) -> "Ends":
        def conv(q: Fraction) -> int:
            v = q * scale
            assert v.denominator == 1, "the scale is a multiple of every denominator"
            return int(v)

        return cls(conv(iv.lo), iv.lo_closed, None if iv.hi is None else conv(iv.hi), iv.hi_closed)

    def contains(self, d: int) -> bool:
        if d < self.lo or (d == self.lo and not self.lo_closed):
            return False
        return self.hi is None or d < self.hi or (d == self.hi and self.hi_closed)

    @property
    def finite_hi(self) -> int:
        """`hi`, where a construction only meets bounded intervals (u < ∞)."""
        assert self.hi is not None, "a bounded interval"
        return self.hi


@dataclass(frozen=True)
class Option:
    demands: tuple[Formula, ...]
    constraints: tuple[Constraint, ...]
    resets: frozenset[str]
    target: Hashable


def until_groups(interval: Interval) -> int:
    """How many groups of pending obligations `φ1 U_I φ2` needs (docs/compiler.md, "U: the bound").

    l = 0: one group; u = ∞: two; otherwise 2⌈l/(u−l)⌉ + 1.
    """
    lo, hi = interval.lo, interval.hi
    if lo == 0:
        return 1
    if hi is None:
        return 2
    return 2 * math.ceil(lo / (hi - lo)) + 1


def release_groups(interval: Interval) -> int:
    """How many windows `φ1 R_I φ2` needs (docs/compiler.md, "R: the bound"): ⌈u/(u−l)⌉, 1 if u = ∞."""
    if interval.hi is None:
        return 1
    return math.ceil(interval.hi / (interval.hi - interval.lo))


class Component:
    """Base class: one temporal subformula `node`; `name` prefixes its clocks."""

    buchi = False  # whether the component contributes an acceptance set

    def __init__(self, node: Formula, name: str):
        self.node = node
        self.name = name

    def initial(self) -> Hashable:  # pragma: no cover - abstract
        raise NotImplementedError

    def pre_raised(self) -> Hashable:
        """The state in which an obligation raised at position 0 is already recorded, before position 0."""
        raise NotImplementedError  # pragma: no cover - abstract

    def options(self, state: Hashable, raised: bool) -> tuple[Option, ...]:  # pragma: no cover
        raise NotImplementedError

    def accepting(self, state: Hashable) -> bool:
        return True

    def describe(self, state: Hashable) -> str:  # pragma: no cover - abstract
        raise NotImplementedError

    def clock_roles(self) -> dict[str, str]:
        return {}


# -- helpers on interval ends ------------------------------------------------------------------------

def _ge_lo(clock: str, iv: Ends) -> Constraint:
    return (clock, ">=" if iv.lo_closed else ">", iv.lo)


def _lt_lo(clock: str, iv: Ends) -> Constraint:
    return (clock, "<" if iv.lo_closed else "<=", iv.lo)


def _le_hi(clock: str, iv: Ends) -> Constraint:
    return (clock, "<=" if iv.hi_closed else "<", iv.finite_hi)


def _gt_hi(clock: str, iv: Ends) -> Constraint:
    return (clock, ">" if iv.hi_closed else ">=", iv.finite_hi)


# -- X_I -------------------------------------------------------------------------------------------------

class NextComponent(Component):
    """`X_I φ`: an obligation raised at i needs φ at i+1 and τ(i+1) − τ(i) ∈ I.

    States: 0 idle, 1 pending (check at this position), 2 raised at position 0 (before reading it).
    All X components share one clock, reset whenever some X obligation is raised: an X obligation
    checked at position j was raised at j−1, where that clock was reset.
    """

    def __init__(self, node: Next, name: str, clock: str, scale: int = 1):
        super().__init__(node, name)
        self.clock = clock
        iv = Ends.scaled(node.interval, scale)
        cons = []
        if iv.lo > 0:
            cons.append(_ge_lo(clock, iv))
        if iv.hi is not None:
            cons.append(_le_hi(clock, iv))
        self.checks = tuple(cons)  # (0, ...) needs no check: distinct positions differ by > 0
        self.uses_clock = bool(cons)

    def initial(self):
        return 0

    def pre_raised(self):
        return 2

    def options(self, state, raised):
        raised = raised or state == 2
        demands = (self.node.arg,) if state == 1 else ()
        checks = self.checks if state == 1 else ()
        resets = frozenset({self.clock}) if raised and self.uses_clock else frozenset()
        return (Option(demands, checks, resets, 1 if raised else 0),)

    def describe(self, state):
        return {0: "idle", 1: "pending", 2: "raised at 0"}[state]


# -- groups in slots (U and R) ---------------------------------------------------------------------------

class _SlotComponent(Component):
    """Pending obligations in groups, each in a slot owning the clocks `f` (since the group's first
    member, if `need_first`) and `l` (since its last member, if `need_last`)."""

    need_first = False
    need_last = False
    group_word = "group"
    K = 1

    def f(self, slot: int) -> str:
        return f"{self.name}f{slot}"

    def l(self, slot: int) -> str:  # noqa: E743 - "l" is the clock since the last member
        return f"{self.name}l{slot}"

    def clock_roles(self):
        roles = {}
        for s in range(self.K):
            if self.need_first:
                roles[self.f(s)] = f"{self.node}: time since the first obligation of {self.group_word} slot {s}"
            if self.need_last:
                roles[self.l(s)] = f"{self.node}: time since the last obligation of {self.group_word} slot {s}"
        return roles

    def _open_resets(self, slot: int) -> frozenset[str]:
        """Opening a group in `slot` starts its clocks."""
        r = set()
        if self.need_first:
            r.add(self.f(slot))
        if self.need_last:
            r.add(self.l(slot))
        return frozenset(r)


# -- U_I -------------------------------------------------------------------------------------------------

class UntilComponent(_SlotComponent):
    """`φ1 U_I φ2` with I = ⟨l, u⟩: pending obligations in at most K groups (`until_groups`).

    A group is a run of consecutive obligations that will share one witness (a φ2-position whose
    distance to every member lies in I). Its slot has a clock `f` since its first member (needed
    when u < ∞: the oldest member must not be older than u) and a clock `l` since its last member
    (needed when l > 0: the youngest member must be at least l old). At a position:

    1. a prefix of the groups, oldest first, may be discharged: demands φ2, needs `l` of the youngest
       discharged group ⊵ l and `f` of the oldest ⊴ u;
    2. the groups left must still be dischargeable later: `f` of the oldest left ⊴ u;
    3. a raised obligation joins the youngest group left (span `f` ⊴ u − l) or opens a new group;
       when 0 ∈ I it may instead be discharged at once (demands φ2);
    4. φ1 is demanded when some group is left pending.

    Options outside the canonical runs of docs/compiler.md §5.2 are not offered or carry the
    canonical runs' extra constraints (maximal discharges, spacing of new groups).

    When l = 0 and the lower end is closed the canonical run is eager (docs/compiler.md): demanding
    φ2 discharges everything, so only "discharge all" and "discharge nothing" are offered.
    For u = ∞ the component is Büchi: a run must infinitely often discharge or have no group
    (discharges are oldest first, so then every group is discharged); the state remembers whether
    the last position discharged.

    State: (start, n, fresh, discharged): groups in slots start..start+n−1 (mod K); `fresh` marks
    an obligation raised at position 0 that is not yet recorded (only used where the clocks could
    not tell position 0 apart, see `pre_raised`).
    """

    def __init__(self, node: Until, name: str, scale: int = 1, max_groups: int | None = None):
        super().__init__(node, name)
        iv = self.iv = Ends.scaled(node.interval, scale)
        self.K = until_groups(node.interval)
        if max_groups is not None:
            self.K = min(self.K, max_groups)
        self.need_first = iv.hi is not None
        self.need_last = iv.lo > 0
        self.eager = iv.lo == 0 and iv.lo_closed
        self.buchi = iv.hi is None
        self.A, self.B = node.left, node.right

    def initial(self):
        return (0, 0, False, False)

    def pre_raised(self):
        # A group opened "at time 0" is an obligation raised at position 0 whenever the clocks tell
        # position 0 apart from later ones: they do if some clock is used (all are 0 at position 0,
        # positive later). Only for the clock-free case (0, inf) is the obligation kept fresh.
        if self.need_first or self.need_last or self.eager:
            return (0, 1, False, False)
        return (0, 0, True, False)

    def accepting(self, state):
        _, n, fresh, discharged = state
        return (n == 0 and not fresh) or discharged

    def describe(self, state):
        start, n, fresh, discharged = state
        slots = [(start + j) % self.K for j in range(n)]
        text = "no pending group" if not n else "groups in slots " + ",".join(map(str, slots))
        if fresh:
            text += ", raised at 0"
        if discharged:
            text += ", just discharged"
        return text

    def options(self, state, raised):
        start, n, fresh, _ = state
        raised = raised or fresh
        slots = [(start + j) % self.K for j in range(n)]
        if n == 0 and not raised:
            return (Option((), (), frozenset(), (0, 0, False, False)),)
        if self.eager:
            return self._eager_options(start, slots, raised)
        iv = self.iv
        out: list[Option] = []
        if self.need_first and self.need_last:
            choices: Sequence[int] = range(min(n, 1) + 1)  # canonical runs discharge only the oldest
        else:
            choices = range(n + 1)
        for d in choices:
            cons: list[Constraint] = []
            demands: tuple[Formula, ...] = ()
            if d > 0:
                demands = (self.B,)
                young, old = slots[d - 1], slots[0]
                if self.need_last:
                    cons.append(_ge_lo(self.l(young), iv))
                elif self.need_first:  # (0, u>: never at a member's own position (the group of 0)
                    cons.append((self.f(young), ">", ZERO))
                if self.need_first:
                    cons.append(_le_hi(self.f(old), iv))
                if d < n and self.need_last:
                    # canonical runs discharge maximally: u < ∞, the next group's first member is too
                    # young for this witness; u = ∞, the next group's youngest member is
                    cons.append(_lt_lo(self.f(slots[d]) if self.need_first else self.l(slots[d]), iv))
            rest = slots[d:]
            if rest and self.need_first:
                cons.append(_le_hi(self.f(rest[0]), iv))
            rest_start = (start + d) % self.K if rest else 0
            news = self._record(rest, rest_start) if raised else [((), frozenset(), len(rest))]
            for extra, resets, new_n in news:
                out.append(Option(_dedupe(demands + ((self.A,) if new_n else ())), tuple(cons) + extra, resets,
                                  (rest_start if new_n else 0, new_n, False, self.buchi and d > 0 and new_n > 0)))
        return tuple(out)

    def _eager_options(self, start: int, slots: list[int], raised: bool) -> tuple[Option, ...]:
        """l = 0, closed: demand φ2 and discharge everything (a raised obligation too), or demand
        nothing and keep everything (recording a raised obligation). At most one group."""
        iv = self.iv
        keep = (_le_hi(self.f(slots[0]), iv),) if slots and self.need_first else ()
        out = [Option((self.B,), keep, frozenset(), (0, 0, False, False))]
        news = self._record(slots, start) if raised else [((), frozenset(), len(slots))]
        for extra, resets, new_n in news:
            out.append(Option((self.A,) if new_n else (), keep + extra, resets,
                              (start if new_n else 0, new_n, False, False)))
        return tuple(out)

    def _record(self, rest: list[int], rest_start: int):
        """Ways to record a raised obligation that is not discharged at once: (constraints, resets,
        number of groups after): join the youngest group or open a new one."""
        iv, K = self.iv, self.K
        out = []
        if not self.need_first and self.need_last and len(rest) < K:
            # u = ∞, l > 0: the canonical run opens a group while fewer than K = 2 are pending
            return [((), self._open_resets((rest_start + len(rest)) % K), len(rest) + 1)]
        if rest:
            young = rest[-1]
            cons: tuple[Constraint, ...] = ()
            if self.need_first:  # the group's span must stay within u − l
                both = iv.lo_closed and iv.hi_closed
                cons = ((self.f(young), "<=" if both else "<", iv.finite_hi - iv.lo),)
            resets = frozenset({self.l(young)}) if self.need_last else frozenset()
            out.append((cons, resets, len(rest)))
        if len(rest) < K:
            slot = (rest_start + len(rest)) % K
            cons = ()
            if self.need_first and self.need_last and len(rest) >= 2:
                # canonical runs: first members two groups apart are more than u − l apart
                both_open = not iv.lo_closed and not iv.hi_closed
                cons = ((self.f(rest[-2]), ">=" if both_open else ">", iv.finite_hi - iv.lo),)
            out.append((cons, self._open_resets(slot), len(rest) + 1))
        return out


# -- R_I -------------------------------------------------------------------------------------------------

class ReleaseComponent(_SlotComponent):
    """`φ1 R_I φ2` with I = ⟨l, u⟩: pending obligations as at most K windows (`release_groups`).

    An obligation raised at i demands φ2 at every position j with τ(j) − τ(i) ∈ I up to and including
    the first φ1-position ≥ i. Obligations whose windows ⟨τ+l, τ+u⟩ overlap or touch (consecutive
    raise times within u − l) form one group, whose windows cover exactly ⟨first+l, last+u⟩; its slot
    has a clock `f` since the first member (l > 0) and `l` since the last (u < ∞). At a position,
    groups are expired (`l` ▷ u: dropped), in their window (`f` ⊵ l and `l` ⊴ u: φ2 demanded) or
    not started (`f` ⋪ l); being ordered, these form a prefix, a middle and a suffix of the list.
    A raised obligation demands φ2 here when 0 ∈ I and joins the youngest group if the windows
    touch, else opens a new group. Demanding φ1 releases every obligation (all groups are dropped
    after this position's check). Safety: no acceptance set.

    State: (start, n, fresh).
    """

    def __init__(self, node: Release, name: str, scale: int = 1, max_groups: int | None = None):
        super().__init__(node, name)
        iv = self.iv = Ends.scaled(node.interval, scale)
        self.K = release_groups(node.interval)
        if max_groups is not None:
            self.K = min(self.K, max_groups)
        self.need_first = iv.lo > 0
        self.need_last = iv.hi is not None
        self.zero_in = iv.contains(0)
        self.group_word = "window"
        self.A, self.B = node.left, node.right

    def initial(self):
        return (0, 0, False)

    def pre_raised(self):
        # as for U: a window opened at time 0 is exact when its clocks tell position 0 apart
        if self.need_first or self.iv.lo_closed or self.need_last:
            return (0, 1, False)
        return (0, 0, True)

    def describe(self, state):
        start, n, fresh = state
        slots = [(start + j) % self.K for j in range(n)]
        text = "no window" if not n else "windows in slots " + ",".join(map(str, slots))
        return text + (", raised at 0" if fresh else "")

    def _started(self, slot: int) -> Constraint | None:
        iv = self.iv
        if self.need_first:
            return _ge_lo(self.f(slot), iv)
        if not iv.lo_closed and self.need_last:
            return (self.l(slot), ">", ZERO)  # (0, u>: not at the position of the (last) member
        return None

    def _not_started(self, slot: int) -> Constraint | None:
        iv = self.iv
        if self.need_first:
            return _lt_lo(self.f(slot), iv)
        if not iv.lo_closed and self.need_last:
            return (self.l(slot), "<=", ZERO)
        return None

    def options(self, state, raised):
        start, n, fresh = state
        raised = raised or fresh
        K, iv = self.K, self.iv
        slots = [(start + j) % K for j in range(n)]
        if n == 0 and not raised:
            return (Option((), (), frozenset(), (0, 0, False)),)
        out: list[Option] = []
        can_expire = self.need_last
        can_wait = self._not_started(0) is not None
        for e in (range(n + 1) if can_expire else (0,)):
            for s in (range(n - e + 1) if can_wait else (0,)):
                m = n - e - s
                cons: list[Constraint] = []
                if e > 0:
                    cons.append(_gt_hi(self.l(slots[e - 1]), iv))
                if m > 0:
                    if self.need_last:
                        cons.append(_le_hi(self.l(slots[e]), iv))
                    st = self._started(slots[e + m - 1])
                    if st is not None:
                        cons.append(st)
                if s > 0:
                    cons.append(self._not_started(slots[e + m]))  # type: ignore[arg-type]
                demands: tuple[Formula, ...] = (self.B,) if (m > 0 or (raised and self.zero_in)) else ()
                rest = slots[e:]
                rest_start = (start + e) % K if rest else 0
                # release: φ1 here frees every obligation raised so far (including a new one)
                if self.A != FALSE:
                    out.append(Option(_dedupe(demands + (self.A,)), tuple(cons), frozenset(), (0, 0, False)))
                if not raised:
                    out.append(Option(demands, tuple(cons), frozenset(), (rest_start, len(rest), False)))
                    continue
                for extra, resets, new_n in self._record(rest, rest_start):
                    out.append(Option(demands, tuple(cons) + extra, resets, (rest_start, new_n, False)))
        return tuple(out)

    def _record(self, rest: list[int], rest_start: int):
        iv, K = self.iv, self.K
        if not rest:
            return [((), self._open_resets(0), 1)]
        young = rest[-1]
        if not self.need_last:  # u = ∞: all windows [τ+l, ∞) of pending obligations touch
            return [((), frozenset(), len(rest))]
        d = iv.finite_hi - iv.lo
        touch_op = "<=" if (iv.hi_closed or iv.lo_closed) else "<"
        apart_op = ">" if touch_op == "<=" else ">="
        out = [(((self.l(young), touch_op, d),), frozenset({self.l(young)}), len(rest))]
        if len(rest) < K:
            slot = (rest_start + len(rest)) % K
            out.append((((self.l(young), apart_op, d),), self._open_resets(slot), len(rest) + 1))
        return out


def _dedupe(items: tuple) -> tuple:
    seen, out = set(), []
    for x in items:
        if x not in seen:
            seen.add(x)
            out.append(x)
    return tuple(out)
