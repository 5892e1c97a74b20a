"""Exact reachable layers of the product WTS T_p (the paper's Tables 1-2), in bounded memory.

Layer k is the set of joint configurations reachable in exactly k steps. Each layer is expanded in
blocks of source states: per agent the distinct configurations pr_i(l) get their successor lists
(`Abstraction.successors_batch`), and the cartesian products of those lists are written out agent
by agent, a piece at a time: before an agent's column is added, the rows it would produce are
counted, and a piece that would exceed `ROW_LIMIT` rows is split (depth first), so no array holds
more than about `ROW_LIMIT` × N entries. Joint states are encoded as integers (when cells^N < 2^62)
and deduplicated by sorting; accumulated pieces are merged as they grow.

When the product branches so widely that writing the rows out would cost more than tabulating
every agent's successor sets, the layers come from those tables instead (`reach_tables.py`,
`dense.py`: counts without rows, unions on a dense array of the joint cells); the counts are the
same. A layer equal to the previous one ends the computation (later layers repeat it).

Budgets (each a `BudgetExceeded` carrying the `Reachability` of the steps completed):
`max_states` (distinct states of one layer or in total), `max_transitions` (successor rows
written out, counted exactly *before* a layer is expanded) and the abstraction's `MemoryBudget`
(checked every piece, and before each large merge).
"""
from __future__ import annotations

import itertools
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

import numpy as np

from ..budget import resident_bytes
from ..errors import ArgumentError, MemoryBudgetExceeded, RowBudgetExceeded, SearchBudgetExceeded

if TYPE_CHECKING:  # pragma: no cover
    from collections.abc import Mapping

    from ..executor import AgentExecutor
    from .abstraction import Abstraction

__all__ = ["StepStats", "Reachability", "reachable_layers", "ROW_LIMIT", "DEFAULT_MAX_TRANSITIONS", "METHODS"]

#: rows of joint successors materialized at once (each row N int64)
ROW_LIMIT = 1 << 21
#: default bound on the successor rows one reachability computation may generate
DEFAULT_MAX_TRANSITIONS = 10**8
#: ways of computing the layers (`reachable_layers`)
METHODS = ("auto", "enumerate", "products", "dense")
#: "auto" switches to successor tables when the next layer would need at least this many rows
SWITCH_ROWS = 1 << 22
#: ... and at least this many rows per entry of the tables (`_tables_pay`)
TABLE_ROWS = 8


@dataclass(frozen=True)
class StepStats:
    """Reachability of one step k: |layer k| and the cumulative number of distinct joint states."""

    step: int
    states: int
    cumulative: int
    seconds: float
    joint_ill_posed: int        # joint states of layer k failing the joint input-bound check
    agent_ill_posed: int        # of the next: those failing the agent check
    agent_configurations: int   # (agent, configuration) pairs first met as actions of step k (from layer k−1)
    transitions: int = 0        # joint successor rows generated from layer k−1 (with repetitions)


@dataclass(frozen=True)
class Reachability:
    """Per-step reachable product-WTS states from the initial configuration (paper Tables 1-2)."""

    steps: tuple[StepStats, ...]
    abstraction_seconds: float
    failing_examples: tuple[dict, ...] = ()   # up to 5 failing configurations per check, with margins

    @property
    def total_seconds(self) -> float:
        return self.abstraction_seconds + sum(s.seconds for s in self.steps)

    def summary(self) -> str:
        """One line: states per completed step and the cumulative count."""
        if not self.steps:
            return "no step completed"
        per = ", ".join(str(s.states) for s in self.steps)
        return f"{len(self.steps)} step(s) completed: states per step {per}; {self.steps[-1].cumulative} distinct in total"


class Layers:
    """The state of one `reachable_layers` computation (kept together for the budget errors)."""

    def __init__(self, ab: "Abstraction", max_states: int | None, max_transitions: int | None):
        self.ab = ab
        self.max_states = max_states
        self.max_transitions = DEFAULT_MAX_TRANSITIONS if max_transitions is None else max_transitions
        self.ncell = len(ab.cells)
        self.use_code = self.ncell ** ab.N < 2 ** 62
        self.steps: list[StepStats] = []
        self.examples: list[dict] = []
        self.transitions = 0
        self.observed: dict[int, dict[tuple, tuple[int, ...]]] = {i: {} for i in range(ab.N)}

    def result(self) -> Reachability:
        return Reachability(tuple(self.steps), self.ab.build_seconds, tuple(self.examples))

    def reserve(self, nbytes: int, where: str) -> None:
        """Refuse an allocation of `nbytes` that would take the process past its memory budget."""
        if self.ab.memory is not None:
            self.ab.memory.reserve(f"{where} ({self.result().summary()})", nbytes, self.result(),
                                   "raise --max-memory or lower --steps")

    def headroom(self) -> int:
        """Bytes this process may still take under its memory budget (unbounded without one: 2^62)."""
        mem = self.ab.memory
        return 1 << 62 if mem is None else max(0, mem.limit - resident_bytes())

    def check_memory(self, where: str) -> None:
        if self.ab.memory is not None:
            try:
                self.ab.memory.check(where, self.result())
            except MemoryBudgetExceeded as e:
                raise MemoryBudgetExceeded(f"{e} ({self.result().summary()})", self.result(), limit=e.limit) from None

    def too_many(self, count: int, what: str) -> SearchBudgetExceeded:
        return SearchBudgetExceeded(
            f"abstraction: {what} {count} reachable product-WTS states, more than --max-states {self.max_states} "
            f"({self.result().summary()})", self.result(), limit=self.max_states)

    # -- one block of source states ----------------------------------------------------------------
    def successor_lists(self, block: np.ndarray, k: int) -> tuple[list, np.ndarray, int, int]:
        """Per agent (flat successors, offsets, lengths, inverse row → configuration) and the row products."""
        ab, ncell = self.ab, self.ncell
        per_agent = []
        prod = np.ones(len(block), dtype=np.float64)
        nconf = nbad = 0
        for i in range(ab.N):
            cols = [i, *ab.neighbours(i)]
            confs = block[:, cols]
            if ncell ** len(cols) < 2 ** 62:
                _, first, inv = np.unique(encode(confs, ncell), return_index=True, return_inverse=True)
                uniq = confs[first]
            else:
                uniq, inv = np.unique(confs, axis=0, return_inverse=True)
            inv = inv.reshape(-1)
            succs = ab.successors_batch(i, uniq)
            obs = self.observed[i]
            fresh = [u for u, row in enumerate(uniq.tolist()) if (row[0], tuple(row[1:])) not in obs]
            if fresh:
                for u in fresh:
                    row = uniq[u].tolist()
                    obs[(row[0], tuple(row[1:]))] = succs[u]
                nconf += len(fresh)
                am = ab.input_bound_margins(i, uniq[fresh])
                bad = np.flatnonzero(am < 0)
                nbad += len(bad)
                for b in bad[:max(0, 5 - sum(e["check"] == "agent" for e in self.examples))]:
                    self.examples.append({"check": "agent", "step": k - 1, "agent": ab.scenario.agents[i].name,
                                          "configuration": uniq[fresh[int(b)]].tolist(), "margin": float(am[b])})
            lens = np.array([len(s) for s in succs], dtype=np.int64)
            offs = np.concatenate([[0], np.cumsum(lens)[:-1]]).astype(np.int64) if len(lens) else np.zeros(0, np.int64)
            flat = np.fromiter(itertools.chain.from_iterable(succs), dtype=np.int64, count=int(lens.sum()))
            per_agent.append((flat, offs, lens, inv))
            prod *= lens[inv]
        return per_agent, prod, nconf, nbad

    def expand(self, per_agent: list, rows: np.ndarray, chosen: list[np.ndarray], i: int, emit) -> None:
        """Write out the products for source rows `rows` from agent i on, at most ROW_LIMIT rows at a time."""
        if i == len(per_agent):
            emit(chosen)
            return
        flat, offs, lens, inv = per_agent[i]
        cnt = lens[inv[rows]]
        total = int(cnt.sum())
        if total > ROW_LIMIT and len(rows) > 1:
            cut = int(np.searchsorted(np.cumsum(cnt), total // 2)) + 1
            cut = min(max(cut, 1), len(rows) - 1)
            self.expand(per_agent, rows[:cut], [c[:cut] for c in chosen], i, emit)
            self.expand(per_agent, rows[cut:], [c[cut:] for c in chosen], i, emit)
            return
        self.reserve(total * 8 * (len(chosen) + 3), "abstraction: reachable T_p")
        first = np.repeat(offs[inv[rows]], cnt)
        within = np.arange(total) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        col = flat[first + within]
        self.expand(per_agent, np.repeat(rows, cnt), [np.repeat(c, cnt) for c in chosen] + [col], i + 1, emit)


class Collector:
    """Distinct joint states emitted piece by piece (sorted codes, or rows without codes), merged as they grow."""

    def __init__(self, st: Layers, k: int):
        self.st, self.k = st, k
        self.parts: list[np.ndarray] = []
        self.held = 0

    def emit(self, chosen: list[np.ndarray]) -> None:
        st = self.st
        if st.use_code:
            code = np.zeros(len(chosen[0]), dtype=np.int64)
            for col in reversed(chosen):
                code *= st.ncell
                code += col
            self.parts.append(_unique_ints(code))
        else:
            self.parts.append(np.unique(np.stack(chosen, axis=1), axis=0))
        self.held += len(self.parts[-1])
        if self.held > 2 * ROW_LIMIT:
            merged = _merge(self.parts, st.use_code)
            self.parts[:] = [merged]
            self.held = len(merged)
            if st.max_states is not None and self.held > st.max_states:
                raise st.too_many(self.held, f"step {self.k} has at least")
        st.check_memory(f"abstraction: reachable T_p, step {self.k}")

    def result(self) -> np.ndarray:
        if self.parts:
            return _merge(self.parts, self.st.use_code)
        return np.zeros(0, np.int64) if self.st.use_code else np.zeros((0, self.st.ab.N), np.int64)

    def count_rows(self, rows: float) -> None:
        """Account for `rows` successor rows about to be written (the --max-transitions budget)."""
        st = self.st
        if st.transitions + rows > st.max_transitions:
            raise RowBudgetExceeded(
                f"abstraction: step {self.k} needs more than {st.max_transitions} joint successor rows in all "
                f"(the product WTS branches too much to count its states exactly; {st.result().summary()})",
                st.result(), limit=st.max_transitions)
        st.transitions += int(rows)


def _enumerated_step(st: Layers, src: np.ndarray, k: int, chunk: int) -> tuple[np.ndarray, int, int, int]:
    """Layer k from the source rows by writing out every joint successor: (codes or rows, nconf, nbad, transitions)."""
    out = Collector(st, k)
    nconf = nbad = ntrans = 0
    for start in range(0, len(src), chunk):
        block = src[start:start + chunk]
        per_agent, prod, c, b = st.successor_lists(block, k)
        nconf, nbad = nconf + c, nbad + b
        rows_here = float(prod.sum())
        out.count_rows(rows_here)
        ntrans += int(rows_here)
        st.expand(per_agent, np.arange(len(block)), [], 0, out.emit)
    return out.result(), nconf, nbad, ntrans


def reachable_layers(ab: "Abstraction", horizon: int, progress: Callable[[int], None] | None = None,
                     chunk: int = 200_000, max_states: int | None = None,
                     max_transitions: int | None = None, method: str = "auto",
                     executor: "AgentExecutor | None" = None) -> tuple[Reachability, "Mapping[int, dict]"]:
    """Layers 1..horizon of T_p from the initial configuration; returns (Reachability, observed configurations).

    `method`: "enumerate" writes out every joint successor row; "products" and "dense" use per-agent
    successor tables (`dense.py`, built on `executor`) and expand the product sets row by row, or
    unite them on a dense array of the joint cell space; "auto" enumerates while that is cheap, then
    switches to the tables when they fit in memory, choosing per step. All give the same layers.
    A layer equal to the previous one repeats for every later step (the successors of a layer
    depend on it alone), so the remaining steps are copied, not recomputed.

    Raises:
        ArgumentError: an unknown method.
        SearchBudgetExceeded: a layer, or all layers together, exceed `max_states`.
        RowBudgetExceeded: the successor rows to write out would exceed `max_transitions` (known
            before expanding them; a `SearchBudgetExceeded` whose budget is called "successor rows").
        MemoryBudgetExceeded: the abstraction's memory budget would be exceeded.
    """
    from .reach_tables import TableEngine  # it builds on this module's helpers

    if method not in METHODS:
        raise ArgumentError("method", f"unknown reachability method {method!r} ({', '.join(METHODS)})")
    st = Layers(ab, max_states, max_transitions)
    ncell, N = st.ncell, ab.N
    layer = np.array([ab.initial_configuration()], dtype=np.int64)   # rows (decoded only when enumerating)
    codes = encode(layer, ncell) if st.use_code else None           # the layer as sorted codes
    seen = codes
    seen_rows = None if st.use_code else {tuple(r) for r in layer.tolist()}
    bad_rows = joint_bad(ab, layer, 0, st.examples)
    engine: "TableEngine | None" = None
    # the successor tables (dense.py) know no obstacles: with obstacles every row comes from successors_batch
    tables_tried = method == "enumerate" or not st.use_code or bool(ab.scenario.obstacles)
    prev_src = None
    for k in range(1, horizon + 1):
        t0 = time.perf_counter()
        keep = ~bad_rows if ab.well_posedness == "joint" else None
        sources = len(bad_rows) if keep is None else int(keep.sum())
        if not tables_tried and (method != "auto" or _tables_pay(st, sources)):
            tables_tried = True
            engine = TableEngine.build(st, method, executor)
        src_codes = None if codes is None else (codes if keep is None else codes[keep])
        if engine is not None:
            new, nconf, nbad, ntrans = engine.step(k, codes, src_codes, prev_src,
                                                   st.steps[-1].transitions if st.steps else 0)
        else:
            if layer is None:
                layer = decode(codes, ncell, N)
            new, nconf, nbad, ntrans = _enumerated_step(st, layer if keep is None else layer[keep], k, chunk)
        prev_src = src_codes
        if st.max_states is not None and len(new) > st.max_states:
            raise st.too_many(len(new), f"step {k} has")
        st.reserve(len(new) * 8 * (N + 2), f"abstraction: reachable T_p, step {k}")
        if st.use_code:
            seen = union_sorted(seen, new)
            cumulative = len(seen)
            layer = None if engine is not None else decode(new, ncell, N)
        else:
            layer = new
            seen_rows.update(tuple(r) for r in layer.tolist())
            cumulative = len(seen_rows)
        bad_rows = engine.joint_bad(new, codes, bad_rows, k) if engine is not None else \
            joint_bad(ab, layer, k, st.examples)
        st.steps.append(StepStats(k, len(new), cumulative, time.perf_counter() - t0, int(bad_rows.sum()),
                                  nbad, nconf, ntrans))
        if st.max_states is not None and cumulative > st.max_states:
            raise st.too_many(cumulative, "in total")
        if progress is not None:
            progress(k)
        fixpoint = codes is not None and np.array_equal(new, codes)
        codes = new if st.use_code else None
        if fixpoint:
            last = st.steps[-1]
            for j in range(k + 1, horizon + 1):   # every later layer is this one
                st.steps.append(StepStats(j, last.states, last.cumulative, 0.0, last.joint_ill_posed, 0, 0,
                                          last.transitions))
                if progress is not None:
                    progress(j)
            break
    return st.result(), (engine.observed() if engine is not None else st.observed)


def _tables_pay(st: Layers, sources: int) -> bool:
    """Whether writing out the next layer's rows (estimated from the last step's branching) would cost
    more than building the successor tables: at least `SWITCH_ROWS` rows and `TABLE_ROWS` rows per
    table entry (a row costs tens of nanoseconds, a table entry about a microsecond)."""
    if not st.steps or st.steps[-1].transitions == 0:
        return False
    prev = st.steps[-2].states if len(st.steps) > 1 else 1
    rows = sources * st.steps[-1].transitions / max(prev, 1)
    entries = sum(st.ncell ** (1 + len(st.ab.neighbours(i))) for i in range(st.ab.N))
    return rows >= max(SWITCH_ROWS, TABLE_ROWS * entries)


def union_sorted(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The sorted distinct values of two sorted int64 arrays (a stable sort merges the two runs in linear time)."""
    s = np.sort(np.concatenate([a, b]), kind="stable")
    if len(s) == 0:
        return s
    keep = np.empty(len(s), dtype=bool)
    keep[0] = True
    np.not_equal(s[1:], s[:-1], out=keep[1:])
    return s[keep]


def joint_bad(ab: "Abstraction", layer: np.ndarray, step: int, examples: list[dict],
               chunk: int = 200_000) -> np.ndarray:
    """Which joint states of a layer fail the joint input-bound check (records up to 5 examples)."""
    bad = np.zeros(len(layer), dtype=bool)
    for s0 in range(0, len(layer), chunk):
        m = ab.joint_input_bound_margins(layer[s0:s0 + chunk])
        bad[s0:s0 + chunk] = np.any(m < 0, axis=1)
        room = 5 - sum(e["check"] == "joint" for e in examples)
        for r in np.flatnonzero(bad[s0:s0 + chunk])[:max(room, 0)]:
            a = int(np.argmin(m[r]))
            examples.append({"check": "joint", "step": step, "agent": ab.scenario.agents[a].name,
                             "configuration": [int(c) for c in layer[s0 + r]], "margin": float(m[r, a])})
    return bad


def _merge(parts: list[np.ndarray], use_code: bool) -> np.ndarray:
    return _unique_ints(np.concatenate(parts)) if use_code else np.unique(np.concatenate(parts), axis=0)


def encode(rows: np.ndarray, base: int) -> np.ndarray:
    code = np.zeros(len(rows), dtype=np.int64)
    for j in range(rows.shape[1] - 1, -1, -1):
        code = code * base + rows[:, j]
    return code


def decode(codes: np.ndarray, base: int, n: int) -> np.ndarray:
    out = np.empty((len(codes), n), dtype=np.int64)
    rest = codes.copy()
    for j in range(n):
        out[:, j] = rest % base
        rest //= base
    return out


def _unique_ints(a: np.ndarray) -> np.ndarray:
    """Sorted distinct values of an int64 array (sort-based: faster here than np.unique's hashing)."""
    if len(a) == 0:
        return a
    s = np.sort(a)
    keep = np.empty(len(s), dtype=bool)
    keep[0] = True
    np.not_equal(s[1:], s[:-1], out=keep[1:])
    return s[keep]
