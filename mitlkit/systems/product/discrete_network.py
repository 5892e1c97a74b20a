"""A network of components (`mitlkit.automata.network.Network`) as the integer tables of one automaton.

`DiscreteNetwork` has the interface of `DiscreteTBA` (`step(a, letter, delay)` memoized in
`table` under the same integer keys, `start`, `acc_bits`, `decode`, `taken`), so that `BuchiWTS`
takes a network wherever it takes a TBA and composes the components on the fly: the monolithic
TBA of the formula is never built. An automaton state is a *configuration*: one location per
component and the capped integer valuation of all their clocks (the capping of `DiscreteTBA`,
exact for the same reason). Configurations are interned to dense ids in the order they are met,
so codes stay small whatever the size of the components' joint space; `na` bounds the ids
(the joint space, or `CAPACITY` when that is smaller). A clock that its component never reads
again before resetting it (`mitlkit.automata.acceptance.live_clocks`) is kept at 0, as in
`Network.accepts`: configurations that differ only there behave alike, so they are one.

Reading a letter at a position, every component takes one edge whose propositions read the
letter and whose clock guards hold, and the bits are raised on demand by
`mitlkit.automata.network.choices_in_order` (the rule `Network.accepts` uses): a bit is raised
exactly when an edge chosen earlier in the network's order demands it. The bits are never
guessed, so a position has as many successors as the components have consistent edge
combinations, not 2^bits. With `subset` the letter is chosen, not read (`BuchiWTS`'s
`subset_letters`): propositions of the components' guards are then free literals of the same
rule (an edge needs its positive ones in the label, and the components must agree on each), while
the bits stay exact. Acceptance: one generalized-Büchi set per acceptance set of each component.
"""
from __future__ import annotations

import itertools
import math
from fractions import Fraction
from typing import Iterable

from ...automata.acceptance import live_clocks
from ...automata.network import Network, choices_in_order
from ...automata.tba import Edge
from ...errors import InternalCheckError, SearchBudgetExceeded
from .discrete import INF, INT_OPS, DiscreteAutomaton

__all__ = ["DiscreteNetwork", "CAPACITY", "LOCATION_SEPARATOR"]

#: most configurations one network may intern (ids must fit the product's mixed-radix codes)
CAPACITY = 1 << 32
#: the separator of the component locations in a configuration's location name
LOCATION_SEPARATOR = ";"


def _effect(payload: tuple) -> tuple:
    """What an edge does to its component once its guard holds: target and zeroed clocks."""
    return payload[0], payload[1]


class DiscreteNetwork(DiscreteAutomaton):
    """A `Network` as integer tables over interned configurations (module docstring).

    `bit0` is the position of the network's first acceptance set in the product's mask; `nv` is 1
    (the acceptance bits `acc_bits` are per configuration id, grown as configurations are met).

    Raises:
        InputError: a constant does not scale to an integer.
        SearchBudgetExceeded: more than `capacity` configurations are met.
    """

    def __init__(self, net: Network, scale: int, subset: bool, bit0: int, capacity: int = CAPACITY):
        self.tba = net
        self.subset = subset
        self.scale = scale
        comps = net.components
        self.clocks = tuple(x for c in comps for x in c.clocks)
        cidx = {x: i for i, x in enumerate(self.clocks)}
        per_clock = {x: v for c in comps for x, v in c.largest_constant_per_clock().items()}
        self.caps = tuple(self._scaled(per_clock[x], f"network {net.name}: constant of clock {x}") for x in self.clocks)
        self.wcap = max(self.caps, default=0) + 1
        self.ap = frozenset(net.ap)
        self.lbits = max(len(self.ap), 1)
        self.wbits = (self.wcap + 1).bit_length()
        self._init_letters()
        self.locs = tuple(tuple(c.locations) for c in comps)
        index = [{q: i for i, q in enumerate(locs)} for locs in self.locs]
        # per component, per location index: (ap true, ap false, bits true, bits false, checks, resets, target, edge)
        self.out: list[list[list[tuple]]] = []
        self.live: list[tuple[int, ...]] = []  # per component, per location index: its live clocks
        for k, c in enumerate(comps):
            rows: list[list[tuple]] = [[] for _ in c.locations]
            live = live_clocks(c)
            self.live.append(tuple(len(live.get(q, ())) for q in c.locations))
            for e in c.edges:
                checks = tuple((cidx[g.clock], INT_OPS[g.op], self._scaled(g.bound, f"network {net.name}: constant {g}"))
                               for g in e.constraints)
                alive = live.get(e.target, frozenset())
                resets = tuple(sorted(cidx[x] for x in c.clocks if x in e.resets or x not in alive))
                rows[index[k][e.source]].append((e.positive & self.ap, e.negative & self.ap, e.positive - self.ap,
                                                 e.negative - self.ap, checks, resets, index[k][e.target], e))
            self.out.append(rows)
        own_of = {comp: bit for bit, comp in net.owner}
        self.own = tuple(own_of.get(c.name) for c in comps)
        self.initial = tuple(tuple(sorted(index[k][q] for q in c.initial)) for k, c in enumerate(comps))
        self.acceptance: list[tuple[int, frozenset[int]]] = []  # (component, accepting location ids) per set
        for k, c in enumerate(comps):
            for acc in c.acceptance:
                self.acceptance.append((k, frozenset(index[k][q] for q in acc)))
        self.nsets = len(self.acceptance)
        self.bit0 = bit0
        space = math.prod(len(locs) for locs in self.locs) * math.prod(cap + 2 for cap in self.caps)
        self.na = max(1, min(space, capacity))
        self.nv = 1
        self.ids: dict[tuple, int] = {}
        self.configs: list[tuple[tuple[int, ...], tuple[int, ...]]] = []
        self.acc_bits: list[int] = []
        self.table: dict[int, tuple[int, ...]] = {}
        self.init_table: dict[int, tuple[int, ...]] = {}
        self.decoded: dict[int, tuple[str, tuple]] = {}

    # -- configurations -----------------------------------------------------------------------------
    def _intern(self, locs: tuple[int, ...], vals: tuple[int, ...]) -> int:
        key = (locs, vals)
        i = self.ids.get(key)
        if i is None:
            i = len(self.configs)
            if i >= self.na:
                raise SearchBudgetExceeded(f"network {self.tba.name}: more than {self.na} configurations of its "
                                           "components", {"configurations": i}, limit=self.na)
            self.ids[key] = i
            self.configs.append(key)
            m = 0
            for j, (k, acc) in enumerate(self.acceptance):
                if locs[k] in acc:
                    m |= 1 << (self.bit0 + j)
            self.acc_bits.append(m)
        return i

    def advance(self, vals: tuple[int, ...], w: int) -> tuple[int, ...]:
        return tuple(min(v + w, cap + 1) for v, cap in zip(vals, self.caps))

    def _combinations(self, locs: tuple[int, ...], vals: tuple[int, ...], lid: int) -> list[tuple]:
        """The edge combinations the components take from `locs` at `vals` reading letter `lid`
        (`choices_in_order`), each as a tuple of (target, resets, edge) per component."""
        letter = self.letter_list[lid]
        options = []
        for k, q in enumerate(locs):
            opts = []
            for pos, neg, up, down, checks, resets, target, e in self.out[k][q]:
                if not pos <= letter:
                    continue
                if self.subset:
                    up, down = up | pos, down | neg
                elif neg & letter:
                    continue
                if all(op(vals[i], b) for i, op, b in checks):
                    opts.append((up, down, (target, resets, e)))
            if not opts:
                return []
            options.append(opts)
        return choices_in_order(options, self.own, _effect)

    def _targets(self, locs: tuple[int, ...], vals: tuple[int, ...], lid: int) -> list[tuple[int, tuple[Edge, ...]]]:
        out = []
        for chosen in self._combinations(locs, vals, lid):
            v2 = list(vals)
            for _, resets, _ in chosen:
                for i in resets:
                    v2[i] = 0
            out.append((self._intern(tuple(t for t, _, _ in chosen), tuple(v2)), tuple(e for _, _, e in chosen)))
        return out

    def step(self, a: int, lid: int, w: int) -> tuple[int, ...]:
        """Successor ids of configuration `a` after a delay `w` (scaled) reading letter `lid`."""
        key = self.key(a, lid, w)
        got = self.table.get(key)
        if got is None:
            locs, vals = self.configs[a]
            got = self.table[key] = self._ordered({c for c, _ in self._targets(locs, self.advance(vals, w), lid)})
        return got

    def _ordered(self, ids: set[int]) -> tuple[int, ...]:
        """`ids` with the fewest live clocks first (then the smallest valuations, then by id), the
        order the depth-first search tries them in: an obligation discharged now (its clocks dead)
        comes before waiting for a later position, so `F[0,10^6] p` with p at position 0 is not
        searched through 10^6 waiting steps before its short lasso."""
        configs, live = self.configs, self.live

        def key(c: int) -> tuple[int, int, int]:
            locs, vals = configs[c]
            return sum(live[k][q] for k, q in enumerate(locs)), sum(vals), c

        return tuple(sorted(ids, key=key))

    def _initial(self) -> Iterable[tuple[int, ...]]:
        return itertools.product(*self.initial)

    def start(self, lid: int) -> tuple[int, ...]:
        """Ids after reading position 0 (all clocks 0) with letter `lid`."""
        got = self.init_table.get(lid)
        if got is None:
            zero = (0,) * len(self.clocks)
            got = self.init_table[lid] = self._ordered({c for locs in self._initial()
                                                        for c, _ in self._targets(locs, zero, lid)})
        return got

    def taken(self, before: int | None, lid: int, w: int | None, after: int) -> tuple[Edge, ...]:
        """One edge per component realising the step from `before` (None: position 0) to `after`."""
        if before is None:
            starts = [(locs, (0,) * len(self.clocks)) for locs in self._initial()]
        else:
            assert w is not None, "a step after position 0 has a delay"
            locs, vals = self.configs[before]
            starts = [(locs, self.advance(vals, w))]
        for locs, vals in starts:
            for c, edges in self._targets(locs, vals, lid):
                if c == after:
                    return edges
        raise InternalCheckError("no edge combination realises this product step")  # pragma: no cover

    def decode(self, a: int) -> tuple[str, tuple]:
        """(the components' locations joined by `LOCATION_SEPARATOR`, unscaled clock values of all
        components with `INF` above the caps, 0 for clocks not live) of configuration `a`."""
        got = self.decoded.get(a)
        if got is None:
            locs, vals = self.configs[a]
            name = LOCATION_SEPARATOR.join(self.locs[k][q] for k, q in enumerate(locs))
            got = name, tuple(INF if v > cap else Fraction(v, self.scale) for v, cap in zip(vals, self.caps))
            self.decoded[a] = got
        return got
