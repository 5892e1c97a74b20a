"""The Büchi WTS `T ⊗ A_1 ⊗ … ⊗ A_k` (paper Def. def: buchi_WTS), built on the fly over integer codes.

A product state is `(s, (q_1, ν_1), …, (q_k, ν_k))`: a WTS state and, per automaton, the location
reached by the edge that read the current position and the clock valuation after that edge's
resets (the reading convention of `mitlkit.automata.tba`). All WTS weights and TBA constants are
scaled to integers by `time_scale` (the LCM of their denominators), so clocks take integer values;
a clock above its automaton's largest constant for that clock is kept at the sentinel `cap + 1`
("∞" in the paper): every constraint with a constant ≤ cap compares the same for all larger
integers, so capping is exact.

Why discrete clocks are exact here: a WTS run visits positions only at the sums of its weights, so
after scaling every clock value at every position is an integer (time 0 start, integer delays,
resets to 0), and the TBA's guards and invariants are only ever evaluated at positions (upper-bound
invariants hold over a delay iff they hold at its end). So the accepting runs of `T ⊗ A` are
exactly the runs of T whose timed words A accepts with the reading convention above; no region or
zone abstraction is needed, and a lasso of product states is a lasso timed word (the loop shift is
the cycle's duration; capped valuations repeat, exact ones need not, which capping makes harmless).

A step `(s, …) → (s', …)` along a WTS transition of weight d: each automaton's clocks advance by d
(capped), the invariant of its current location must hold at the advanced valuation (upper bounds:
they held all along the delay), then an edge from that location reading automaton i's letter of s'
with satisfied clock guards is taken, its resets applied, and the target's invariant must hold.
Initial product states read position 0 (time 0) from the initial locations with all clocks 0.
Acceptance: one acceptance set of the product per acceptance set of each automaton (generalized
Büchi; automata without sets are safety automata and add none).

Letters: automaton i reads `projection_i(s)` (default `ts.label(s)`; the planner passes
`lambda joint: L_i(joint[i])`). With `subset_letters` the automaton may read ANY subset of that
letter (the paper's "services the agent may provide"): an edge is then enabled iff its positive
literals are in the letter. The witness word of such an automaton (`Run.automaton_words`) is the
word of services actually provided: at each position the positive literals of the edge taken, a
subset of the state's label, not the label itself.

Lower-level API used by the search and the planner (states are `int` codes):
  `BuchiWTS(ts, automata, projections=None, subset_letters=False, time_scale=None)`
  `.initial_codes() -> list[int]`, `.successor_codes(code) -> list[int]` (may repeat),
  `.weighted_successors(code) -> list[(code, scaled weight)]`, `.acceptance_mask(code) -> int`
  (bit j = the j-th product acceptance set, automaton by automaton), `.full_mask`,
  `.mask_function()` (a fast closure), `.decode(code) -> ProductState`, `.wts_state(code)`,
  `.steps(code, code2) -> [(action, scaled weight)]` (the WTS transitions realising a product
  step), `.scale` (the time scale), `.explore(max_states=None) -> BuchiWTSGraph` (explicit,
  immutable, for exporters), `.explore_arrays(...) -> ExploredArrays` (numpy, for the batch engine).
A typical planner use, one automaton per agent reading its own cell's label:

    product = BuchiWTS(joint_ts, [tba_1, tba_2], [lambda j: L_1(j[0]), lambda j: L_2(j[1])])
    run = mitlkit.systems.emptiness.search(product, strategy="least_time", max_states=10**6)

`time_scale` must be given for implicit systems whose weights are not integers multiples of
1/lcm(TBA denominators) (there is no list of weights to inspect); a weight that does not scale to
an integer raises `InputError("time_scale", ...)` when it is met.
`BuchiWTS` itself implements the `TransitionSystem` protocol (labels `L(s)`, weights unscaled), so
products can be nested or handed to anything that takes a WTS.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Callable, Hashable, Iterable, Sequence

from ..automata.tba import Edge, TimedBuchiAutomaton
from ..errors import InputError, SearchBudgetExceeded
from ..logic.numbers import fraction_text
from .wts import TransitionSystem

INF = math.inf  # the paper's "∞" clock value in decoded product states

Projection = Callable[[Hashable], Iterable[str]]
ProductState = tuple  # (s, ((q_1, ν_1), ..., (q_k, ν_k))), ν_i a tuple of Fraction or INF

_OPS = {"<": int.__lt__, "<=": int.__le__, ">": int.__gt__, ">=": int.__ge__, "==": int.__eq__}


def time_scale_for(ts: TransitionSystem, automata: Sequence[TimedBuchiAutomaton]) -> int:
    """LCM of the denominators of the automata's constants and, if `ts` lists them, its weights."""
    dens = [a.denominator_lcm() for a in automata]
    weights = getattr(ts, "weights", None)
    if callable(weights):
        dens += [Fraction(w).denominator for w in weights()]
    return math.lcm(1, *dens)


class _Automaton:
    """One TBA compiled to integer tables: locations × capped integer clock valuations."""

    def __init__(self, tba: TimedBuchiAutomaton, scale: int, subset: bool, bit0: int):
        self.tba = tba
        self.subset = subset
        self.locs = tuple(tba.locations)
        self.loc_index = {q: i for i, q in enumerate(self.locs)}
        self.clocks = tuple(tba.clocks)
        cidx = {c: i for i, c in enumerate(self.clocks)}
        self.scale = scale
        per_clock = tba.largest_constant_per_clock()
        self.caps = tuple(self._scaled(per_clock[c], f"automaton {tba.name}: constant of clock {c}") for c in self.clocks)
        self.radix = tuple(cap + 2 for cap in self.caps)  # values 0..cap, cap+1 = "∞"
        self.nv = math.prod(self.radix)
        self.na = len(self.locs) * self.nv
        self.wcap = max(self.caps, default=0) + 1  # weights ≥ wcap push every clock to "∞"
        self.ap = frozenset(tba.ap)
        self.lbits = max(len(self.ap), 1)
        self.wbits = (self.wcap + 1).bit_length()
        self.letters: dict[frozenset, int] = {}
        self.letter_list: list[frozenset] = []

        def constraints(cs) -> tuple[tuple[int, Callable, int], ...]:
            return tuple((cidx[c.clock], _OPS[c.op], self._scaled(c.bound, f"automaton {tba.name}: constant {c}")) for c in cs)

        self.inv = [constraints(tba.invariant(q)) for q in self.locs]
        self.out: list[list[tuple[Edge, int, tuple, tuple[int, ...]]]] = [[] for _ in self.locs]
        for e in tba.edges:
            self.out[self.loc_index[e.source]].append(
                (e, self.loc_index[e.target], constraints(e.constraints), tuple(sorted(cidx[c] for c in e.resets))))
        self.initial = tuple(sorted(self.loc_index[q] for q in tba.initial))
        self.acc_bits = [0] * len(self.locs)
        for j, acc in enumerate(tba.acceptance):
            for q in acc:
                self.acc_bits[self.loc_index[q]] |= 1 << (bit0 + j)
        self.nsets = len(tba.acceptance)
        self.table: dict[int, tuple[int, ...]] = {}  # (a, letter, weight) key -> successor codes
        self.init_table: dict[int, tuple[int, ...]] = {}  # letter -> initial codes

    def _scaled(self, q: Fraction, what: str) -> int:
        v = Fraction(q) * self.scale
        if v.denominator != 1:
            raise InputError("time_scale", f"{what} times the time scale {self.scale} is not an integer")
        return int(v)

    # -- valuations ---------------------------------------------------------------------------
    def encode(self, vals: Sequence[int]) -> int:
        code = 0
        for v, r in zip(vals, self.radix):
            code = code * r + v
        return code

    def decode_vals(self, code: int) -> list[int]:
        out = [0] * len(self.radix)
        for i in range(len(self.radix) - 1, -1, -1):
            code, out[i] = divmod(code, self.radix[i])
        return out

    def letter_id(self, letter: Iterable[str]) -> int:
        key = self.ap.intersection(letter)
        lid = self.letters.get(key)
        if lid is None:
            lid = len(self.letter_list)
            self.letters[key] = lid
            self.letter_list.append(key)
        return lid

    def reads(self, e: Edge, letter: frozenset) -> bool:
        if self.subset:
            return e.positive <= letter
        return e.positive <= letter and not (e.negative & letter)

    @staticmethod
    def _holds(cs, vals) -> bool:
        for i, op, b in cs:
            if not op(vals[i], b):
                return False
        return True

    def fire(self, q: int, vals: list[int], lid: int) -> list[tuple[int, Edge, int]]:
        """(target code, edge, target location) for every edge of `q` enabled at `vals` on `lid`."""
        letter = self.letter_list[lid]
        out = []
        for e, q2, cs, resets in self.out[q]:
            if not self.reads(e, letter) or not self._holds(cs, vals):
                continue
            v2 = list(vals)
            for i in resets:
                v2[i] = 0
            if not self._holds(self.inv[q2], v2):
                continue
            out.append((q2 * self.nv + self.encode(v2), e, q2))
        return out

    def advance(self, vals: list[int], w: int) -> list[int]:
        return [min(v + w, cap + 1) for v, cap in zip(vals, self.caps)]

    def step(self, a: int, lid: int, w: int) -> tuple[int, ...]:
        """Successor codes of automaton state `a` after a delay `w` (scaled) reading letter `lid`."""
        key = self.key(a, lid, w)
        got = self.table.get(key)
        if got is None:
            q, vcode = divmod(a, self.nv)
            vals = self.advance(self.decode_vals(vcode), w)
            if not self._holds(self.inv[q], vals):
                got = ()
            else:
                got = tuple(sorted({c for c, _, _ in self.fire(q, vals, lid)}))
            self.table[key] = got
        return got

    def key(self, a: int, lid: int, w: int) -> int:
        return (((a << self.lbits) | lid) << self.wbits) | min(w, self.wcap)

    def start(self, lid: int) -> tuple[int, ...]:
        """Codes after reading position 0 (all clocks 0) with letter `lid`."""
        got = self.init_table.get(lid)
        if got is None:
            zero = [0] * len(self.clocks)
            codes = set()
            for q in self.initial:
                if self._holds(self.inv[q], zero):
                    codes.update(c for c, _, _ in self.fire(q, zero, lid))
            got = tuple(sorted(codes))
            self.init_table[lid] = got
        return got

    def decode(self, a: int) -> tuple[str, tuple]:
        q, vcode = divmod(a, self.nv)
        vals = self.decode_vals(vcode)
        return self.locs[q], tuple(INF if v > cap else Fraction(v, self.scale) for v, cap in zip(vals, self.caps))


@dataclass(frozen=True, order=True)
class GraphEdge:
    """One edge of an explicit Büchi WTS: state names, exact unscaled weight, WTS action."""

    source: str
    target: str
    weight: Fraction
    action: object = None


@dataclass(frozen=True)
class BuchiWTSGraph:
    """The explicit reachable Büchi WTS, for exporters and inspection (immutable).

    Fields (the interface of `mitlkit.exporters.model`): `states` (unique readable names such as
    "s0|q1,c=3/2", in breadth-first order from the initial states), `product_states` (the decoded
    `(s, ((q, ν), ...))` per name, same order), `initial` (names), `edges` (`GraphEdge`s: source and
    target names, exact unscaled weight, WTS action), `labels` ((name, L(s)) pairs; also `label(name)`),
    `acceptance` (one frozenset of names per product acceptance set, automaton by automaton; the
    empty tuple means every infinite run accepts), `automata` (automaton names), `clocks` (clock
    names per automaton), `ap`, `time_scale` (clock values are unscaled; times this scale they are
    the integers the search used; ∞ is `INF`), `name`.
    """

    states: tuple[str, ...]
    product_states: tuple[ProductState, ...]
    initial: frozenset[str]
    edges: tuple[GraphEdge, ...]
    labels: tuple[tuple[str, frozenset[str]], ...]
    acceptance: tuple[frozenset[str], ...]
    automata: tuple[str, ...]
    clocks: tuple[tuple[str, ...], ...]
    ap: frozenset[str]
    time_scale: int
    name: str = "T⊗A"

    def label(self, state: str) -> frozenset[str]:
        cache = self.__dict__.get("_labels")
        if cache is None:
            cache = dict(self.labels)
            self.__dict__["_labels"] = cache
        return cache[state]

    def weights(self) -> tuple[Fraction, ...]:
        return tuple(e.weight for e in self.edges)

    def to_json(self) -> dict:
        """A JSON-ready dict (weights as exact numbers/strings "p/q", ∞ clocks as "inf")."""
        from ..logic.words import fraction_to_json

        def val(v):
            return "inf" if v == INF else fraction_to_json(v)

        return {
            "name": self.name,
            "time_scale": self.time_scale,
            "automata": list(self.automata),
            "clocks": [list(c) for c in self.clocks],
            "ap": sorted(self.ap),
            "states": [
                {"name": n, "wts_state": str(st[0]),
                 "automata": [{"location": q, "clocks": [val(v) for v in nu]} for q, nu in st[1]],
                 "label": sorted(lab)}
                for n, st, (_, lab) in zip(self.states, self.product_states, self.labels)
            ],
            "initial": sorted(self.initial),
            "edges": [{"source": e.source, "target": e.target, "weight": fraction_to_json(e.weight),
                       **({"action": str(e.action)} if e.action is not None else {})} for e in self.edges],
            "acceptance": [sorted(acc) for acc in self.acceptance],
        }

    def to_wts(self):
        """The graph as a plain `WTS` over the state names, forgetting acceptance."""
        from .wts import WTS, Transition

        return WTS(self.states, self.initial, self.ap, self.labels,
                   tuple(Transition(e.source, e.target, e.weight, None if e.action is None else str(e.action)) for e in self.edges),
                   self.name)


class BuchiWTS:
    """The on-the-fly Büchi WTS of a transition system and one or more TBAs (see module doc)."""

    def __init__(self, ts: TransitionSystem, automata: TimedBuchiAutomaton | Sequence[TimedBuchiAutomaton],
                 projections: Sequence[Projection | None] | None = None, *,
                 subset_letters: bool | Sequence[bool] = False, time_scale: int | None = None, name: str | None = None):
        auts = (automata,) if isinstance(automata, TimedBuchiAutomaton) else tuple(automata)
        if not auts:
            raise InputError("automata", "a Büchi WTS needs at least one automaton")
        k = len(auts)
        projs = tuple(projections) if projections is not None else (None,) * k
        if len(projs) != k:
            raise InputError("projections", f"expected {k} projections (one per automaton), got {len(projs)}")
        subs = (bool(subset_letters),) * k if isinstance(subset_letters, bool) else tuple(bool(b) for b in subset_letters)
        if len(subs) != k:
            raise InputError("subset_letters", f"expected {k} flags (one per automaton), got {len(subs)}")
        if time_scale is None:
            time_scale = time_scale_for(ts, auts)
        if not isinstance(time_scale, int) or isinstance(time_scale, bool) or time_scale < 1:
            raise InputError("time_scale", f"must be a positive integer, got {time_scale!r}")
        self.ts = ts
        self.scale = time_scale
        self.projections = tuple(p if p is not None else ts.label for p in projs)
        self.subset_letters = subs
        bit, comp = 0, []
        for a, sub in zip(auts, subs):
            comp.append(_Automaton(a, time_scale, sub, bit))
            bit += len(a.acceptance)
        self.automata = tuple(comp)
        self.tbas = auts
        self.full_mask = (1 << bit) - 1
        self.name = name or f"{getattr(ts, 'name', 'T')}⊗" + "⊗".join(a.name for a in auts)
        self.na = math.prod(a.na for a in comp)
        # WTS states are interned to dense indices; rows are filled on first expansion
        self._sid: dict[Hashable, int] = {}
        self._states: list[Hashable] = []
        self._lids: list[tuple[int, ...]] = []
        self._rows: list[tuple | None] = []  # fast rows: (s2, lw-keys...) per successor
        self._full: list[tuple | None] = []  # (s2, scaled weight, action) per WTS transition
        self.last_stats = None  # the SearchStats of the latest search on this product
        self._wcache: dict[int, tuple[object, int]] = {}
        self.parallel_weights = False
        self._fast: list[tuple | None] = []  # one automaton: (s2 code base, table key low bits, letter, weight)
        self._acc = [a.acc_bits for a in comp]
        self._single = k == 1

    # -- WTS state interning --------------------------------------------------------------------
    def _intern(self, s: Hashable) -> int:
        i = self._sid.get(s)
        if i is None:
            i = len(self._states)
            self._sid[s] = i
            self._states.append(s)
            if self._single:
                self._lids.append((self.automata[0].letter_id(self.projections[0](s)),))
            else:
                self._lids.append(tuple([a.letter_id(p(s)) for a, p in zip(self.automata, self.projections)]))
            self._rows.append(None)
            self._full.append(None)
            self._fast.append(None)
        return i

    def _scale_weight(self, w, s) -> int:
        if type(w) is int:
            v = w * self.scale
        else:
            if isinstance(w, float):
                w = Fraction(w)
            try:
                v, r = divmod(w.numerator * self.scale, w.denominator)
            except AttributeError:
                raise InputError(f"transition from {s!r}", f"weight {w!r} is not a number") from None
            if r:
                raise InputError("time_scale", f"weight {w} of a transition from {s!r} times the time scale "
                                 f"{self.scale} is not an integer")
        if v <= 0:
            raise InputError(f"transition from {s!r}", f"weights must be positive, got {w}")
        return v

    def _expand(self, i: int) -> tuple:
        s = self._states[i]
        sid, wc = self._sid, self._wcache
        if len(wc) > 4096:  # weights are usually a few shared objects; do not grow without bound
            wc.clear()
        full = []
        row = {}
        last_w = last_v = None
        for action, t, w in self.ts.successors(s):
            j = sid.get(t)
            if j is None:
                j = self._intern(t)
            if w is not last_w:
                c = wc.get(id(w))
                if c is None or c[0] is not w:  # keyed by identity, kept alive by the cache itself
                    last_v = self._scale_weight(w, s)
                    wc[id(w)] = (w, last_v)
                else:
                    last_v = c[1]
                last_w = w
            full.append((j, last_v, action))
            row[(j, last_v)] = None
        self._full[i] = tuple(full)
        row = self._rows[i] = tuple(row)
        if len(row) > 1 and not self.parallel_weights and len({j for j, _ in row}) < len(row):
            self.parallel_weights = True  # one target with two different weights: edges may repeat
        return row

    def _fast_row(self, i: int) -> tuple:
        row = self._rows[i]
        if row is None:
            row = self._expand(i)
        aut = self.automata[0]
        na, wb, wcap, lids = self.na, aut.wbits, aut.wcap, self._lids
        fast = tuple((j * na, (lids[j][0] << wb) | min(w, wcap), lids[j][0], w) for j, w in row)
        self._fast[i] = fast
        return fast

    # -- codes ----------------------------------------------------------------------------------
    def _split(self, code: int) -> tuple[int, list[int]]:
        s, rest = divmod(code, self.na)
        parts = [0] * len(self.automata)
        for i in range(len(self.automata) - 1, -1, -1):
            rest, parts[i] = divmod(rest, self.automata[i].na)
        return s, parts

    def _join(self, s: int, parts: Sequence[int]) -> int:
        code = s
        for a, p in zip(self.automata, parts):
            code = code * a.na + p
        return code

    def initial_codes(self) -> list[int]:
        out = []
        for s in self.ts.initial_states():
            i = self._intern(s)
            options = [a.start(lid) for a, lid in zip(self.automata, self._lids[i])]
            for combo in _cartesian(options):
                out.append(self._join(i, combo))
        return sorted(set(out))

    def successor_codes(self, code: int) -> list[int]:
        """Codes of the product successors (duplicates possible when WTS transitions differ only in action)."""
        if self._single:
            s, a = divmod(code, self.na)
            row = self._fast[s]
            if row is None:
                row = self._fast_row(s)
            aut = self.automata[0]
            table = aut.table
            hi = a << (aut.lbits + aut.wbits)
            out = []
            for base, lw, lid, w in row:
                got = table.get(hi | lw)
                if got is None:
                    got = aut.step(a, lid, w)
                for a2 in got:
                    out.append(base + a2)
            return out
        multi = self.__dict__.get("_multi")
        if multi is None:
            multi = self.__dict__["_multi"] = self._multi_successor_function()
        return multi(code)

    def successor_function(self) -> Callable[[int], list[int]]:
        """A fast `code -> successor codes` closure (constants bound) for the dfs search; an
        instance-level override of `successor_codes` (e.g. a counting wrapper) is respected."""
        if "successor_codes" in self.__dict__:
            return self.successor_codes
        if not self._single:
            return self._multi_successor_function()
        aut = self.automata[0]
        table, step, na, shift = aut.table, aut.step, self.na, aut.lbits + aut.wbits
        fast, fast_row = self._fast, self._fast_row

        def succ(code: int) -> list[int]:
            s, a = divmod(code, na)
            row = fast[s]
            if row is None:
                row = fast_row(s)
            hi = a << shift
            out = []
            for base, lw, lid, w in row:
                got = table.get(hi | lw)
                if got is None:
                    got = step(a, lid, w)
                for a2 in got:
                    out.append(base + a2)
            return out

        return succ

    def _multi_successor_function(self) -> Callable[[int], list[int]]:
        """`successor_function` for several automata: per-automaton table lookups, mixed-radix codes."""
        auts = self.automata
        k = len(auts)
        na = self.na
        rad = [a.na for a in auts]
        rev = list(range(k - 1, -1, -1))
        keyinfo = [(a.table, a.step, a.lbits + a.wbits, a.wbits, a.wcap) for a in auts]
        rows, expand, lids_of = self._rows, self._expand, self._lids

        def succ(code: int) -> list[int]:
            s, rest = divmod(code, na)
            parts = [0] * k
            for i in rev:
                rest, parts[i] = divmod(rest, rad[i])
            row = rows[s]
            if row is None:
                row = expand(s)
            out = []
            for s2, w in row:
                lids = lids_of[s2]
                combos = [s2]
                for i in range(k):
                    table, step, shift, wb, wcap = keyinfo[i]
                    a, lid = parts[i], lids[i]
                    got = table.get((a << shift) | (lid << wb) | (w if w < wcap else wcap))
                    if got is None:
                        got = step(a, lid, w)
                    if not got:
                        combos = ()
                        break
                    r = rad[i]
                    combos = [c * r + a2 for c in combos for a2 in got]
                out.extend(combos)
            return out

        return succ

    def weighted_successors(self, code: int) -> list[tuple[int, int]]:
        """(code, scaled weight) of each product successor."""
        s, parts = self._split(code)
        row = self._rows[s]
        if row is None:
            row = self._expand(s)
        out = []
        for s2, w in row:
            lids = self._lids[s2]
            options = [aut.step(p, lid, w) for aut, p, lid in zip(self.automata, parts, lids)]
            for combo in _cartesian(options):
                out.append((self._join(s2, combo), w))
        return out

    def acceptance_mask(self, code: int) -> int:
        if self._single:
            return self._acc[0][(code % self.na) // self.automata[0].nv]
        _, parts = self._split(code)
        m = 0
        for bits, aut, p in zip(self._acc, self.automata, parts):
            m |= bits[p // aut.nv]
        return m

    def mask_function(self) -> Callable[[int], int]:
        """A fast `code -> acceptance mask` closure for the search."""
        if self._single:
            bits, na, nv = self._acc[0], self.na, self.automata[0].nv
            return lambda code: bits[(code % na) // nv]
        if not self.full_mask:
            return lambda code: 0
        info = [(a.na, a.nv, bits) for a, bits in zip(reversed(self.automata), reversed(self._acc))]
        na = self.na

        def mask(code: int) -> int:
            rest = code % na
            m = 0
            for r, nv, bits in info:
                rest, p = divmod(rest, r)
                m |= bits[p // nv]
            return m

        return mask

    # -- decoding ---------------------------------------------------------------------------------
    def wts_state(self, code: int) -> Hashable:
        return self._states[code // self.na]

    def decode(self, code: int) -> ProductState:
        s, parts = self._split(code)
        return (self._states[s], tuple(aut.decode(p) for aut, p in zip(self.automata, parts)))

    def state_name(self, code: int) -> str:
        s, auts = self.decode(code)
        def num(v):
            return "inf" if v == INF else fraction_text(v)
        parts = []
        for aut, (q, nu) in zip(self.automata, auts):
            cl = ",".join(f"{c}={num(v)}" for c, v in zip(aut.clocks, nu))
            parts.append(q + (f",{cl}" if cl else ""))
        return f"{s}|" + "|".join(parts)

    def letters(self, code: int) -> tuple[frozenset, ...]:
        """The letter (projection) each automaton reads at the product state's position."""
        s = self._states[code // self.na]
        return tuple(frozenset(p(s)) for p in self.projections)

    def steps(self, code: int, code2: int) -> list[tuple[object, int]]:
        """(action, scaled weight) of every WTS transition that realises the product step code → code2."""
        s, parts = self._split(code)
        s2, parts2 = self._split(code2)
        if self._full[s] is None:
            self._expand(s)
        out = []
        for t, w, action in self._full[s]:
            if t != s2:
                continue
            if all(p2 in aut.step(p, lid, w) for aut, p, p2, lid in zip(self.automata, parts, parts2, self._lids[s2])):
                out.append((action, w))
        return out

    def edge_taken(self, index: int, code_before: int | None, code: int, weight: int | None) -> Edge:
        """An edge of automaton `index` realising its part of the step into `code` (position 0 if `code_before` is None)."""
        aut = self.automata[index]
        s2, parts2 = self._split(code)
        lid = self._lids[s2][index]
        target = parts2[index]
        if code_before is None:
            zero = [0] * len(aut.clocks)
            cands = [(q, zero) for q in aut.initial]
        else:
            _, parts = self._split(code_before)
            q, vcode = divmod(parts[index], aut.nv)
            cands = [(q, aut.advance(aut.decode_vals(vcode), weight))]
        for q, vals in cands:
            for c, e, _ in aut.fire(q, vals, lid):
                if c == target:
                    return e
        raise AssertionError("no edge realises this product step")  # pragma: no cover - search invariant

    # -- TransitionSystem protocol (labels L(s), unscaled weights) --------------------------------
    def initial_states(self) -> list[int]:
        return self.initial_codes()

    def label(self, code: int) -> frozenset[str]:
        return frozenset(self.ts.label(self.wts_state(code)))

    def successors(self, code: int) -> list[tuple[object, int, Fraction]]:
        out = []
        s = code // self.na
        if self._full[s] is None:
            self._expand(s)
        for c, w in dict.fromkeys(self.weighted_successors(code)):
            for action, w2 in self.steps(code, c):
                out.append((action, c, Fraction(w2, self.scale)))
        return list(dict.fromkeys(out))

    # -- vectorized breadth-first exploration (the batch engine) ----------------------------------
    def explore_arrays(self, max_states: int | None = None, max_depth: int | None = None,
                       on_layer: Callable[[int], None] | None = None) -> "ExploredArrays":
        """The reachable product as numpy arrays, breadth-first layer by layer (ids = BFS order).

        WTS states are expanded once each (in Python, through the protocol); the automaton steps
        are table lookups done for a whole layer at once. Raises `SearchBudgetExceeded` when more
        than `max_states` states would be stored; `max_depth` stops after that many steps.
        """
        import numpy as np

        auts = self.automata
        k = len(auts)
        na = self.na
        # per-WTS-state CSR of successors (grown as WTS states are met)
        w_start, w_len = _Grow(np.int64), _Grow(np.int64)
        w_t, w_w = _Grow(np.int64), _Grow(np.int64)
        lid_arr = [_Grow(np.int64) for _ in auts]
        done = _Grow(np.bool_)

        def sync_states() -> None:
            n = len(self._states)
            m = len(done)
            if m < n:
                new = self._lids[m:n]
                for i, a in enumerate(lid_arr):
                    a.extend([lids[i] for lids in new])
                done.extend([False] * (n - m))
                w_start.extend([0] * (n - m))
                w_len.extend([0] * (n - m))

        def expand(ids) -> None:
            idl = ids.tolist()
            rows = self._rows
            flat, lens = [], []
            for i in idl:
                row = rows[i]
                if row is None:
                    row = self._expand(i)
                lens.append(len(row))
                flat.extend(row)
            sync_states()
            lens_a = np.asarray(lens, dtype=np.int64)
            w_start.data[ids] = len(w_t) + np.cumsum(lens_a) - lens_a
            w_len.data[ids] = lens_a
            done.data[ids] = True
            if flat:
                pairs = np.asarray(flat, dtype=np.int64).reshape(-1, 2)
                w_t.extend(pairs[:, 0])
                w_w.extend(pairs[:, 1])

        tables = [_StepTable(a) for a in auts]
        radix_after = [math.prod(a.na for a in auts[i + 1:]) for i in range(k)]
        init = np.array(self.initial_codes(), dtype=np.int64)
        ids = _IdMap(na)
        ids.add(init)
        codes = _Grow(np.int64)
        codes.extend(init.tolist())
        src_parts, dst_parts, w_parts = [], [], []
        depth_counts = [len(init)]
        frontier = np.arange(len(init), dtype=np.int64)
        depth = 0
        wtype = np.int32
        budget = max_states
        if budget is not None and len(init) > budget:
            raise SearchBudgetExceeded(f"search of {self.name}: state budget of {budget} product states exhausted",
                                       {"states": 0})
        if not self.batch_ok():
            raise InputError("engine", f"{self.name}: product codes do not fit 64 bits for the batch engine; use engine='dfs'")
        while len(frontier):
            if len(self._states) * na >= 1 << 62:
                raise InputError("engine", f"{self.name}: more WTS states than the batch engine's 64-bit codes allow; "
                                 "use engine='dfs'")
            last = max_depth is not None and depth >= max_depth  # only edges among known states
            fc = codes.data[frontier]
            s = fc // na
            rest = fc % na
            sync_states()
            need = np.unique(s[~done.data[s]])
            if len(need):
                expand(need)
            cnt = w_len.data[s]
            total = int(cnt.sum())
            if total == 0:
                break
            src = np.repeat(frontier, cnt)
            first = np.repeat(w_start.data[s] - (np.cumsum(cnt) - cnt), cnt) + np.arange(total, dtype=np.int64)
            t = w_t.data[first]
            w = w_w.data[first]
            combo = None
            valid = None
            for i, (aut, tab) in enumerate(zip(auts, tables)):
                ai = (rest // radix_after[i]) % aut.na if k > 1 else rest
                ai = np.repeat(ai, cnt)
                succ = tab.lookup(ai, lid_arr[i].data[t], w)
                ok = succ >= 0
                if combo is None:
                    combo, valid = succ, ok
                else:
                    combo = (combo[:, :, None] * aut.na + succ[:, None, :]).reshape(total, -1)
                    valid = (valid[:, :, None] & ok[:, None, :]).reshape(total, -1)
            rows_i, cols_i = np.nonzero(valid)
            cand = t[rows_i] * na + combo[rows_i, cols_i]
            src = src[rows_i]
            w = w[rows_i]
            if last:
                dst = ids.lookup(cand)
                keep = dst >= 0
                src_parts.append(src[keep].astype(np.int32))
                dst_parts.append(dst[keep].astype(np.int32))
                w_parts.append(w[keep].astype(wtype))
                break
            dst, fresh = ids.lookup_add(cand)
            if budget is not None and ids.n > budget:
                raise SearchBudgetExceeded(
                    f"search of {self.name}: state budget of {budget} product states exhausted at depth {depth + 1}",
                    {"states": len(codes), "depth_counts": depth_counts})
            codes.extend(fresh)
            src_parts.append(src.astype(np.int32))
            dst_parts.append(dst.astype(np.int32))
            if len(w) and int(w.max()) >= 2 ** 31:
                wtype = np.int64
            w_parts.append(w.astype(wtype))
            frontier = np.arange(len(codes) - len(fresh), len(codes), dtype=np.int64)
            depth += 1
            if len(fresh):
                depth_counts.append(len(fresh))
            if on_layer is not None:
                on_layer(len(codes))
        cat = (lambda parts: np.concatenate(parts) if parts else np.zeros(0, dtype=np.int32))
        if len(codes) >= 2 ** 31:  # pragma: no cover - far beyond memory anyway
            raise SearchBudgetExceeded(f"search of {self.name}: more than 2^31 product states", {"states": len(codes)})
        return ExploredArrays(codes.data[:len(codes)].copy(), cat(src_parts), cat(dst_parts), cat(w_parts),
                              len(init), tuple(depth_counts), max_depth is None or depth < max_depth)

    def batch_ok(self) -> bool:
        """Whether the batch engine's int64 codes and table keys fit (else use the dfs engine)."""
        if self.na >= 1 << 40:  # leaves room for 2^22 WTS states
            return False
        return all(a.na * (1 << a.lbits) * (a.wcap + 1) < 1 << 62 for a in self.automata)

    def mask_array(self, codes):
        """Acceptance masks of an array of codes."""
        import numpy as np

        out = np.zeros(len(codes), dtype=np.int64)
        rest = codes % self.na
        for i, (aut, bits) in enumerate(zip(self.automata, self._acc)):
            after = math.prod(a.na for a in self.automata[i + 1:])
            loc = ((rest // after) % aut.na) // aut.nv
            out |= np.asarray(bits, dtype=np.int64)[loc]
        return out

    # -- explicit reachable graph -----------------------------------------------------------------
    def explore(self, max_states: int | None = None) -> BuchiWTSGraph:
        """The reachable part as an explicit `BuchiWTSGraph` (breadth-first ids)."""
        ids: dict[int, int] = {}
        order: list[int] = []
        for c in self.initial_codes():
            if c not in ids:
                ids[c] = len(order)
                order.append(c)
        edges = []
        k = 0
        while k < len(order):
            c = order[k]
            k += 1
            for c2 in dict.fromkeys(self.successor_codes(c)):
                if c2 not in ids:
                    if max_states is not None and len(order) >= max_states:
                        raise SearchBudgetExceeded(
                            f"exploring {self.name}: more than {max_states} reachable product states "
                            f"(raise --max-states)", {"states": len(order)})
                    ids[c2] = len(order)
                    order.append(c2)
                for action, w in self.steps(c, c2):
                    edges.append((ids[c], ids[c2], Fraction(w, self.scale), action))
        names = [self.state_name(c) for c in order]
        if len(set(names)) != len(names):
            raise InputError("wts", "two WTS states print the same; explicit export needs distinct str(state)")
        masks = [self.acceptance_mask(c) for c in order]
        nsets = self.full_mask.bit_length()
        acceptance = tuple(frozenset(names[i] for i, m in enumerate(masks) if m >> j & 1) for j in range(nsets))
        return BuchiWTSGraph(
            states=tuple(names),
            product_states=tuple(self.decode(c) for c in order),
            initial=frozenset(names[ids[c]] for c in self.initial_codes()),
            edges=tuple(GraphEdge(names[a], names[b], w, act) for a, b, w, act in edges),
            labels=tuple((n, self.label(c)) for n, c in zip(names, order)),
            acceptance=acceptance,
            automata=tuple(a.name for a in self.tbas),
            clocks=tuple(tuple(a.clocks) for a in self.tbas),
            ap=frozenset(getattr(self.ts, "ap", frozenset())) | frozenset().union(*(a.ap for a in self.tbas)),
            time_scale=self.scale,
            name=self.name,
        )


@dataclass(frozen=True)
class ExploredArrays:
    """The reachable product from `BuchiWTS.explore_arrays`: `codes[id]` (int64), edges `src`, `dst`
    (int32 ids; parallel WTS transitions may repeat an edge), scaled weights `w`, the first `n_initial` ids are the initial states, states first reached per
    depth, and whether exploration ran to exhaustion (no depth cut)."""

    codes: object
    src: object
    dst: object
    w: object
    n_initial: int
    depth_counts: tuple[int, ...]
    complete: bool


class _Grow:
    """A growable 1-d numpy array (amortized doubling); `data[:len]` holds the values."""

    def __init__(self, dtype):
        import numpy as np

        self.np = np
        self.data = np.zeros(1024, dtype=dtype)
        self.n = 0

    def __len__(self) -> int:
        return self.n

    def extend(self, values) -> None:
        m = len(values)
        if self.n + m > len(self.data):
            cap = max(2 * len(self.data), self.n + m)
            new = self.np.zeros(cap, dtype=self.data.dtype)
            new[:self.n] = self.data[:self.n]
            self.data = new
        self.data[self.n:self.n + m] = values
        self.n += m


class _StepTable:
    """One automaton's step function as a padded numpy table over (state, letter, capped delay) keys."""

    DENSE = 1 << 22

    def __init__(self, aut: _Automaton):
        import numpy as np

        self.np = np
        self.aut = aut
        self.nl = 1 << aut.lbits
        self.nw = aut.wcap + 1
        space = aut.na * self.nl * self.nw
        self.dense = np.full(space, -1, dtype=np.int32) if space <= self.DENSE else None
        self.slots: dict[int, int] = {}
        self.table = np.full((16, 1), -1, dtype=np.int64)
        self.nslots = 0

    def _slot(self, key: int) -> int:
        a, rest = divmod(key, self.nl * self.nw)
        lid, w = divmod(rest, self.nw)
        succ = self.aut.step(a, lid, w)
        width = self.table.shape[1]
        if len(succ) > width or self.nslots == len(self.table):
            new = self.np.full((max(2 * len(self.table), 16), max(width, len(succ))), -1, dtype=self.np.int64)
            new[:self.nslots, :width] = self.table[:self.nslots]
            self.table = new
        self.table[self.nslots, :len(succ)] = succ
        self.nslots += 1
        return self.nslots - 1

    def lookup(self, a, lid, w):
        """Successor codes (padded with -1) for arrays of automaton states, letters and delays."""
        np = self.np
        key = (a * self.nl + lid) * self.nw + np.minimum(w, self.nw - 1)
        if self.dense is not None:
            sl = self.dense[key]
            miss = sl < 0
            if miss.any():
                for kk in np.unique(key[miss]).tolist():
                    self.dense[kk] = self._slot(kk)
                sl = self.dense[key]
        else:
            uk, inv = np.unique(key, return_inverse=True)
            get = self.slots.get
            out = []
            for kk in uk.tolist():
                v = get(kk)
                if v is None:
                    v = self.slots[kk] = self._slot(kk)
                out.append(v)
            sl = np.asarray(out, dtype=np.int64)[inv]
        return self.table[sl]


class _IdMap:
    """Product code -> state id: a dense array while the code space is small, else a dict."""

    DENSE = 1 << 24  # at most 64 MiB of int32 ids before switching to a dict

    def __init__(self, na: int):
        import numpy as np

        self.np = np
        self.na = na
        self.dense = np.full(min(self.DENSE, max(na * 1024, 1)), -1, dtype=np.int32) if na * 1024 <= self.DENSE else None
        self.d: dict[int, int] | None = None if self.dense is not None else {}
        self.n = 0

    def _to_dict(self) -> None:
        np = self.np
        known = np.nonzero(self.dense >= 0)[0]
        self.d = dict(zip(known.tolist(), self.dense[known].tolist()))
        self.dense = None

    def add(self, codes) -> None:
        self.lookup_add(codes)

    def lookup(self, cand):
        """Ids of `cand`, -1 for codes never added."""
        np = self.np
        if self.dense is not None:
            out = np.full(len(cand), -1, dtype=np.int64)
            inside = cand < len(self.dense)
            out[inside] = self.dense[cand[inside]]
            return out
        get = self.d.get
        return np.asarray([get(c, -1) for c in cand.tolist()], dtype=np.int64)

    def lookup_add(self, cand):
        """(ids of `cand`, the codes that were new); new codes get fresh consecutive ids."""
        np = self.np
        if len(cand) == 0:
            return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
        if self.dense is not None:
            top = int(cand.max())
            if top >= len(self.dense):
                if top < self.DENSE:
                    new = np.full(min(self.DENSE, max(2 * len(self.dense), top + 1)), -1, dtype=np.int32)
                    new[:len(self.dense)] = self.dense
                    self.dense = new
                else:
                    self._to_dict()
        if self.dense is not None:
            cur = self.dense[cand].astype(np.int64)
            newmask = cur < 0
            if newmask.any():
                newc = cand[newmask]
                # dedupe without sorting: scatter positions, the surviving writer represents its code
                pos = np.arange(len(newc), dtype=np.int64)
                self.dense[newc] = -2 - pos
                fresh_codes = newc[self.dense[newc] == -2 - pos]
                self.dense[fresh_codes] = np.arange(self.n, self.n + len(fresh_codes), dtype=np.int32)
                self.n += len(fresh_codes)
                cur[newmask] = self.dense[newc]
            else:
                fresh_codes = np.zeros(0, dtype=np.int64)
            return cur, fresh_codes
        uc, inv = np.unique(cand, return_inverse=True)
        d = self.d
        get = d.get
        got = [get(c, -1) for c in uc.tolist()]
        arr = np.asarray(got, dtype=np.int64)
        newmask = arr < 0
        fresh_codes = uc[newmask]
        new_ids = range(self.n, self.n + len(fresh_codes))
        d.update(zip(fresh_codes.tolist(), new_ids))
        self.n += len(fresh_codes)
        if newmask.any():
            arr[newmask] = [d[c] for c in uc[newmask].tolist()]
        return arr[inv], fresh_codes


def _cartesian(options: Sequence[Sequence[int]]) -> Iterable[tuple[int, ...]]:
    if len(options) == 1:
        return ((x,) for x in options[0])
    import itertools

    return itertools.product(*options)
