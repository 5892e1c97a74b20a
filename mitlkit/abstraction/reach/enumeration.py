"""A layer of T_p by writing out every joint successor row, in pieces of bounded size (`reach.layers`' default).

Per block of source states, each agent's distinct configurations pr_i(l) get their successor lists
(`successors_batch`), and the cartesian products of those lists are written out agent by agent, a
piece at a time: before an agent's column is added, the rows it would produce are counted, and a
piece that would exceed `ROW_LIMIT` rows is split (depth first), so no array holds more than about
`ROW_LIMIT` × N entries. The rows are encoded (`codes`) and deduplicated as they come (`Collector`).
"""
from __future__ import annotations

import itertools
from typing import Callable

import numpy as np

from ...errors import RowBudgetExceeded
from .codes import encode, merge, unique_ints
from .state import Layers

__all__ = ["ROW_LIMIT", "Collector", "successor_lists", "expand", "enumerated_step"]

#: rows of joint successors materialized at once (each row N int64)
ROW_LIMIT = 1 << 21


def successor_lists(st: Layers, block: np.ndarray, k: int) -> tuple[list, np.ndarray, int, int]:
    """Per agent (flat successors, offsets, lengths, inverse row → configuration) and the row products."""
    ab, model, ncell = st.ab, st.model, st.ncell
    per_agent = []
    prod = np.ones(len(block), dtype=np.float64)
    nconf = nbad = 0
    for i in range(model.N):
        cols = [i, *model.neighbours(i)]
        confs = block[:, cols]
        if ncell ** len(cols) < 2 ** 62:
            _, first, inv = np.unique(encode(confs, ncell), return_index=True, return_inverse=True)
            uniq = confs[first]
        else:
            uniq, inv = np.unique(confs, axis=0, return_inverse=True)
        inv = inv.reshape(-1)
        succs = ab.successors_batch(i, uniq)
        obs = st.observed[i]
        fresh = [u for u, row in enumerate(uniq.tolist()) if (row[0], tuple(row[1:])) not in obs]
        if fresh:
            for u in fresh:
                row = uniq[u].tolist()
                obs[(row[0], tuple(row[1:]))] = succs[u]
            nconf += len(fresh)
            am = ab.input_bound_margins(i, uniq[fresh])
            bad = np.flatnonzero(am < 0)
            nbad += len(bad)
            for b in bad[:max(0, 5 - sum(e["check"] == "agent" for e in st.examples))]:
                st.examples.append({"check": "agent", "step": k - 1, "agent": model.agent_names[i],
                                      "configuration": uniq[fresh[int(b)]].tolist(), "margin": float(am[b])})
        lens = np.array([len(s) for s in succs], dtype=np.int64)
        offs = np.concatenate([[0], np.cumsum(lens)[:-1]]).astype(np.int64) if len(lens) else np.zeros(0, np.int64)
        flat = np.fromiter(itertools.chain.from_iterable(succs), dtype=np.int64, count=int(lens.sum()))
        per_agent.append((flat, offs, lens, inv))
        prod *= lens[inv]
    return per_agent, prod, nconf, nbad

def expand(st: Layers, per_agent: list, rows: np.ndarray, chosen: list[np.ndarray], i: int, emit: Callable[[list[np.ndarray]], None]) -> None:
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
        expand(st, per_agent, rows[:cut], [c[:cut] for c in chosen], i, emit)
        expand(st, per_agent, rows[cut:], [c[cut:] for c in chosen], i, emit)
        return
    st.reserve(total * 8 * (len(chosen) + 3), "abstraction: reachable T_p")
    first = np.repeat(offs[inv[rows]], cnt)
    within = np.arange(total) - np.repeat(np.cumsum(cnt) - cnt, cnt)
    col = flat[first + within]
    expand(st, per_agent, np.repeat(rows, cnt), [np.repeat(c, cnt) for c in chosen] + [col], i + 1, emit)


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
            self.parts.append(unique_ints(code))
        else:
            self.parts.append(np.unique(np.stack(chosen, axis=1), axis=0))
        self.held += len(self.parts[-1])
        if self.held > 2 * ROW_LIMIT:
            merged = merge(self.parts, st.use_code)
            self.parts[:] = [merged]
            self.held = len(merged)
            if st.max_states is not None and self.held > st.max_states:
                raise st.too_many(self.held, f"step {self.k} has at least")
        st.check_memory(f"abstraction: reachable T_p, step {self.k}")

    def result(self) -> np.ndarray:
        if self.parts:
            return merge(self.parts, self.st.use_code)
        return np.zeros(0, np.int64) if self.st.use_code else np.zeros((0, self.st.model.N), np.int64)

    def count_rows(self, rows: float) -> None:
        """Account for `rows` successor rows about to be written (the --max-transitions budget)."""
        st = self.st
        if st.transitions + rows > st.max_transitions:
            raise RowBudgetExceeded(
                f"abstraction: step {self.k} needs more than {st.max_transitions} joint successor rows in all "
                f"(the product WTS branches too much to count its states exactly; {st.result().summary()})",
                st.result(), limit=st.max_transitions)
        st.transitions += int(rows)


def enumerated_step(st: Layers, src: np.ndarray, k: int, chunk: int) -> tuple[np.ndarray, int, int, int]:
    """Layer k from the source rows by writing out every joint successor: (codes or rows, nconf, nbad, transitions)."""
    out = Collector(st, k)
    nconf = nbad = ntrans = 0
    for start in range(0, len(src), chunk):
        block = src[start:start + chunk]
        per_agent, prod, c, b = successor_lists(st, block, k)
        nconf, nbad = nconf + c, nbad + b
        rows_here = float(prod.sum())
        out.count_rows(rows_here)
        ntrans += int(rows_here)
        expand(st, per_agent, np.arange(len(block)), [], 0, out.emit)
    return out.result(), nconf, nbad, ntrans
