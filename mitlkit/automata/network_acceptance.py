"""Exact acceptance of lasso timed words by a `Network`, on the fly over its components.

The configuration graph is that of `mitlkit.automata.acceptance` (same capping, same canonical
positions, same inactive-clock zeroing), with a tuple of component locations in place of one
location. Reading a letter from a tuple, each component takes one edge reading the letter, and
the components are visited in the network's order, where every bit's owner comes after every
component that demands it. A bit is raised exactly when an edge chosen before its owner demands
it (`mitlkit.automata.network.choices_in_order`, the rule the Büchi WTS of a network shares): the
product of docs/compiler.md §4, whose runs are the network's runs with the fewest bits raised
(exact: raising more is never needed, by the completeness argument). Only the tuples
reachable on the word are ever built: the product of the components is never formed. The successors of a (tuple, letter) pair are computed once and turned into a
generated function, as for a single automaton.
"""
from __future__ import annotations

import itertools
import math
from fractions import Fraction
from typing import Callable

from ..logic.words import LassoWord
from .acceptance import TakeFunctions, compile_advance, live_clocks, search
from .network import Network, choices_in_order

__all__ = ["accepts"]

Node = tuple[int, tuple[str, ...], tuple[int, ...]]


class _Prepared:
    """The network's side of the search at one time scale: clock indices, caps, per-component
    edges by location with their letter part split from their bit part."""

    def __init__(self, net: Network, scale: int):
        self.net = net
        self.scale = scale
        comps = net.components
        caps: dict[str, Fraction] = {}
        for c in comps:
            used = {k.clock for e in c.edges for k in e.constraints}
            for x, v in c.largest_constant_per_clock().items():
                if x in used:
                    caps[x] = v
        self.clock_names = tuple(x for c in comps for x in c.clocks if x in caps)
        self.index = {x: i for i, x in enumerate(self.clock_names)}
        self.top = tuple(int(caps[x] * scale) + 1 for x in self.clock_names)
        self.advance = compile_advance(self.top)
        live = [live_clocks(c) for c in comps]
        self.live_count = [{q: len(live[k].get(q, ())) for q in c.locations} for k, c in enumerate(comps)]
        ap = net.ap
        # per component, per location: (letter pos, letter neg, bits raised, bits not raised,
        # checks, clock indices zeroed, target)
        self.out: list[dict[str, list[tuple]]] = []
        for k, c in enumerate(comps):
            table: dict[str, list[tuple]] = {}
            own = [self.index[x] for x in c.clocks if x in self.index]
            for e in c.edges:
                checks = tuple(sorted({(self.index[g.clock], g.op, int(g.bound * scale)) for g in e.constraints}))
                alive = live[k].get(e.target, frozenset())
                zero = frozenset(i for i in own if self.clock_names[i] in e.resets or self.clock_names[i] not in alive)
                table.setdefault(e.source, []).append(
                    (e.positive & ap, e.negative & ap, e.positive - ap, e.negative - ap, checks, zero, e.target))
            self.out.append(table)
        owner = dict(net.owner)
        own_of = {comp: bit for bit, comp in owner.items()}
        self.own = [own_of.get(c.name) for c in comps]
        self.initial = [sorted(c.initial) for c in comps]
        self.acc = [(k, acc) for k, c in enumerate(comps) for acc in c.acceptance]
        self._reading: dict[tuple, Callable] = {}
        self._take = TakeFunctions()

    def reading(self, loc: tuple[str, ...], letter: frozenset) -> Callable:
        """`(v, pos) -> nodes`: the nodes reached from the tuple `loc` reading `letter`."""
        key = (loc, letter)
        got = self._reading.get(key)
        if got is not None:
            return got
        options = [[(up, down, (checks, zero, target)) for pos, neg, up, down, checks, zero, target in self.out[k].get(q, ())
                    if pos <= letter and not (neg & letter)] for k, q in enumerate(loc)]
        groups: dict[tuple, list] = {}
        n = len(self.clock_names)
        live = self.live_count
        # fewest live clocks first: the search tries an obligation discharged now before waiting
        # (else `F[0,10^6] p` with p at position 0 is searched through 10^6 positions first)
        for chosen in sorted(choices_in_order(options, self.own),
                             key=lambda ch: sum(live[k][o[2]] for k, o in enumerate(ch))):
            checks = tuple(c for o in chosen for c in o[0])
            zero = frozenset().union(*(o[1] for o in chosen))
            targets = tuple(o[2] for o in chosen)
            mask = tuple(i in zero for i in range(n))
            effect = (tuple(sorted(set(checks))), mask if any(mask) else None, ())
            ts = groups.setdefault(effect, [])
            if targets not in ts:
                ts.append(targets)
        got = self._reading[key] = self._take(groups)
        return got


class _Graph:
    """The configuration graph of one (network, word) pair (the interface of `acceptance.search`)."""

    def __init__(self, net: Network, word: LassoWord):
        n_pos = len(word.prefix) + len(word.loop)
        times = [word.time(i) for i in range(n_pos + 1)]
        base = net.memo.get("lcm")
        if base is None:
            base = net.memo["lcm"] = math.lcm(1, *(c.denominator_lcm() for c in net.components))
        scale = math.lcm(base, *(t.denominator for t in times), word.shift.denominator)
        prep = net.memo.get(("prepared", scale))
        if prep is None:
            prep = net.memo[("prepared", scale)] = _Prepared(net, scale)
        self.prep = prep
        self.advance = prep.advance
        self.delay = [int((times[i + 1] - times[i]) * scale) for i in range(n_pos)]
        self.succ = [word.canonical(i + 1) for i in range(n_pos)]
        self.letters = [word.letter(i) for i in range(n_pos)]
        self.acc_sets = prep.acc

    def initial(self) -> list[Node]:
        zero = tuple(0 for _ in self.prep.clock_names)
        out: list[Node] = []
        for loc in itertools.product(*self.prep.initial):
            out.extend(self.prep.reading(loc, self.letters[0])(zero, 0))
        return out

    def successors(self, node: Node) -> list[Node]:
        pos, loc, nu = node
        nu2 = self.advance(nu, self.delay[pos])
        nxt = self.succ[pos]
        return self.prep.reading(loc, self.letters[nxt])(nu2, nxt)

    def marks(self, node: Node) -> int:
        loc = node[1]
        return sum(1 << i for i, (k, acc) in enumerate(self.acc_sets) if loc[k] in acc)


def independent_parts(net: Network) -> list[Network]:
    """`net` split into sub-networks that share no bit (connected through the bits they read).

    On a fixed word, components that share no bit interact through nothing but the letter, so
    the network accepts the word iff every part does (zip the parts' accepting runs)."""
    got = net.memo.get("parts")
    if got is not None:
        return got
    comps = net.components
    parent = list(range(len(comps)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    bit_names = {b for b, _ in net.bits}
    holder: dict[str, int] = {}
    for k, c in enumerate(comps):
        for b in {x for e in c.edges for x in e.positive | e.negative} & bit_names | \
                 {b for b, o in net.owner if o == c.name}:
            if b in holder:
                parent[find(k)] = find(holder[b])
            else:
                holder[b] = k
    groups: dict[int, list[int]] = {}
    for k in range(len(comps)):
        groups.setdefault(find(k), []).append(k)
    if len(groups) == 1:
        got = [net]
    else:
        got = []
        for n, members in enumerate(groups.values()):
            names = {comps[k].name for k in members}
            owner = tuple((b, o) for b, o in net.owner if o in names)
            own_bits = {b for b, _ in owner}
            got.append(Network(net.formula, net.nnf, tuple(comps[k] for k in members),
                               tuple((b, t) for b, t in net.bits if b in own_bits), owner, net.ap,
                               f"{net.name}.{n}"))
    net.memo["parts"] = got
    return got


def accepts(net: Network, word: LassoWord, *, max_configurations: int | None = None) -> bool:
    """Whether `net` accepts the lasso word `word`: exact, on the fly (see the module docstring).
    Independent parts (`independent_parts`) are searched one by one.

    Raises `SearchBudgetExceeded` beyond `max_configurations` configurations (per part)."""
    return all(search(_Graph(part, word), f"network {part.name}", max_configurations)
               for part in independent_parts(net))
