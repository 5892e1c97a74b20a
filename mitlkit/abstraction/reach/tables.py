"""Reachable layers of T_p from per-agent successor tables (`dense`), for `layers.reachable_layers`.

Once the tables are built, every statistic of a step is computed from the source states' table
indices (no successor list is materialized): the configurations first met and those failing the
agent check, and the transitions Σ_l Π_i |S_i(l)|. The next layer is the union of the product sets,
written out row by row (`enumeration.expand`, when that is cheap) or on a dense array (`dense.next_layer`).

Layers that grow are expanded incrementally: successors distribute over unions, so when the
source states of step k contain those of step k − 1, layer k + 1 = layer k ∪ Post(new sources),
and the transitions of step k + 1 are those of step k plus the new sources' (exact, since the
new sources are disjoint from the old). The joint check is evaluated once per state.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...executor import run_per_agent
from .codes import decode, encode, union_sorted
from .dense import (DENSE_MAX_STATES, TABLE_MAX_CONFIGURATIONS, AgentTable, bitwise_shape, next_layer,
                    slicing, table_task)
from .enumeration import ROW_LIMIT, Collector, expand
from .state import Layers, joint_bad

if TYPE_CHECKING:  # pragma: no cover
    from ...executor import AgentExecutor

__all__ = ["TableEngine", "ObservedFromTables"]

#: "auto" writes the product sets out row by row below this many rows, else unites them densely
PRODUCT_ROWS = 4 * ROW_LIMIT
#: ... or when the rows cost less than the dense step, a row counting as this many of its array
#: entries (measured on 2 cores: about 4 for the einsum union, 32 for the bit-row union)
ROW_WORK = 4
ROW_WORK_BITS = 32
#: source states handled at once
_CHUNK = 1 << 20


class TableEngine:
    """The per-step work of `reachable_layers` once successor tables exist (`build`)."""

    def __init__(self, st: Layers, method: str, tables: list[AgentTable], slice_agents: tuple[int, ...],
                 dense_work: int):
        self.st, self.method, self.tables, self.slice_agents = st, method, tables, slice_agents
        self.dense_work = dense_work          # array entries one dense step touches (`dense.slicing`)
        self.row_work = ROW_WORK_BITS if bitwise_shape(tables, slice_agents) is not None else ROW_WORK
        model = st.model
        self.obs = [np.zeros(len(t.sigma), dtype=bool) for t in tables]
        for i, t in enumerate(tables):   # configurations the enumerated steps met already
            keys = list(st.observed[i])
            if keys:
                confs = np.array([(c, *nbs) for c, nbs in keys], dtype=np.int64)
                digits = np.zeros((len(confs), model.N), dtype=np.int64)
                digits[:, [i, *model.neighbours(i)]] = confs
                self.obs[i][t.index(digits)] = True

    @classmethod
    def build(cls, st: Layers, method: str, executor: "AgentExecutor | None") -> "TableEngine | None":
        """The engine, or None when the tables or the dense array would not fit (the caller enumerates)."""
        model, n, N = st.model, st.ncell, st.model.N
        sizes = [n ** (1 + len(model.neighbours(i))) for i in range(N)]
        if n ** N > DENSE_MAX_STATES or max(sizes) > TABLE_MAX_CONFIGURATIONS:
            return None
        need = 40 * sum(sizes) + 16 * n ** N          # sort keys and indices while a table is built
        if model.memory is not None and st.headroom() < need:
            return None
        plan = slicing([tuple(sorted((i, *model.neighbours(i)))) for i in range(N)], n,
                       max(0, st.headroom() - need) // 8 if model.memory is not None else 1 << 28)
        if plan is None:
            return None
        tables = run_per_agent(executor, table_task, st.ab, list(range(N)))
        st.check_memory("abstraction: successor tables")
        return cls(st, method, tables, *plan)

    # -- one step ------------------------------------------------------------------------------------
    def step(self, k: int, layer: np.ndarray, src: np.ndarray, prev_src: np.ndarray | None,
             prev_transitions: int) -> tuple[np.ndarray, int, int, int]:
        """Layer k from layer k − 1 (`layer`, sorted codes) and its source states `src`: (codes, nconf, nbad, transitions).

        `prev_src`: the source states of step k − 1 (None at the start); when they are contained in
        `src` only the new sources are expanded (module docstring).
        """
        st = self.st
        old = _positions(src, prev_src) if prev_src is not None else None
        grow = old is not None
        if grow:
            fresh = np.ones(len(src), dtype=bool)
            fresh[old] = False
            todo = src[fresh]
        else:
            todo = src
        nconf = nbad = 0
        rows = 0
        sigs = []
        for lo in range(0, len(todo), _CHUNK):
            digits = decode(todo[lo:lo + _CHUNK], st.ncell, st.model.N)
            sig, c, b = self._statistics(digits, k)
            nconf, nbad = nconf + c, nbad + b
            prod = np.ones(len(digits), dtype=np.int64)
            for t, s in zip(self.tables, sig):
                prod *= t.sizes[s]
            rows += int(prod.sum())
            sigs.append(sig)
        ntrans = (prev_transitions if grow else 0) + rows
        products = self.method == "products" or (
            self.method != "dense" and st.transitions + rows <= st.max_transitions
            and (rows <= PRODUCT_ROWS or self.row_work * rows < self.dense_work))
        if products:
            out = Collector(st, k)
            out.count_rows(rows)
            for sig in sigs:
                per_agent = []
                for t, s in zip(self.tables, sig):
                    u, inv = np.unique(s, return_inverse=True)
                    lens = t.sizes[u]
                    per_agent.append((np.nonzero(t.sets[u])[1].astype(np.int64),
                                      np.concatenate([[0], np.cumsum(lens)[:-1]]).astype(np.int64), lens,
                                      inv.reshape(-1)))
                expand(st, per_agent, np.arange(len(sig[0])), [], 0, out.emit)
            image = out.result()
        else:
            st.reserve(self._dense_bytes(), f"abstraction: reachable T_p, step {k} (dense)")
            image = next_layer(todo, self.tables, self.slice_agents)
            st.check_memory(f"abstraction: reachable T_p, step {k}")
        return (union_sorted(layer, image) if grow else image), nconf, nbad, ntrans

    def _statistics(self, digits: np.ndarray, k: int) -> tuple[list[np.ndarray], int, int]:
        """Per agent the set ids of these source states; the configurations first met, and how many fail the agent check."""
        st, ab = self.st, self.st.ab
        sig, nconf, nbad = [], 0, 0
        for i, t in enumerate(self.tables):
            idx = t.index(digits)
            sig.append(t.sigma[idx])
            met = np.zeros(len(t.sigma), dtype=bool)
            met[idx] = True
            fresh = np.flatnonzero(met & ~self.obs[i])
            self.obs[i] |= met
            nconf += len(fresh)
            bad = fresh[t.agent_bad[fresh]]
            nbad += len(bad)
            room = 5 - sum(e["check"] == "agent" for e in st.examples)
            if room > 0 and len(bad):
                confs = t.configurations(bad)
                confs = confs[np.argsort(encode(confs, st.ncell), kind="stable")[:room]]
                for conf, m in zip(confs.tolist(), ab.input_bound_margins(i, confs).tolist()):
                    st.examples.append({"check": "agent", "step": k - 1, "agent": st.model.agent_names[i],
                                        "configuration": conf, "margin": float(m)})
        return sig, nconf, nbad

    def _dense_bytes(self) -> int:
        n, N = self.st.ncell, self.st.model.N
        free = [[a for a in t.scope if a not in self.slice_agents] for t in self.tables]
        wide = [f for f in free if len(f) >= 2]
        x = n ** (N - len(self.slice_agents) + len(wide)) + sum(n ** (len(f) + 1) for f in wide)
        return 4 * (2 * x + 2 * n ** N) + n ** N

    def joint_bad(self, new: np.ndarray, old: np.ndarray | None, old_bad: np.ndarray, k: int) -> np.ndarray:
        """Which states of layer `new` fail the joint check, evaluating only those not in layer `old`."""
        ab = self.st.ab
        if old is None or len(old) == 0:
            return joint_bad(ab, decode(new, self.st.ncell, self.st.model.N), k, self.st.examples)
        known = np.searchsorted(old, new)
        known = np.minimum(known, len(old) - 1)
        was = old[known] == new
        bad = np.zeros(len(new), dtype=bool)
        bad[was] = old_bad[known[was]]
        fresh = np.flatnonzero(~was)
        for lo in range(0, len(fresh), _CHUNK):
            part = fresh[lo:lo + _CHUNK]
            bad[part] = joint_bad(ab, decode(new[part], self.st.ncell, self.st.model.N), k, self.st.examples)
        return bad

    def observed(self) -> "ObservedFromTables":
        return ObservedFromTables(self.tables, self.obs)


class ObservedFromTables:
    """Per agent the configurations met (as actions) and their successors, built from the tables on first use.

    `observed[i]` is the dict {(cell, neighbour cells): successors} of `AgentWTS`.
    """

    def __init__(self, tables: list[AgentTable], obs: list[np.ndarray]):
        self._tables, self._obs = tables, obs
        self._dicts: dict[int, dict] = {}

    def __getitem__(self, i: int) -> dict[tuple, tuple[int, ...]]:
        if i not in self._dicts:
            t = self._tables[i]
            idx = np.flatnonzero(self._obs[i])
            members = t.members()
            confs = t.configurations(idx).tolist()
            self._dicts[i] = {(c[0], tuple(c[1:])): members[s] for c, s in zip(confs, t.sigma[idx].tolist())}
        return self._dicts[i]

    def __len__(self) -> int:
        return len(self._tables)

    def transitions(self, i: int) -> int:
        """Σ over agent i's configurations met of its successors: the size of `self[i]`, without building it."""
        t = self._tables[i]
        return int(t.sizes[t.sigma[np.flatnonzero(self._obs[i])]].sum())


def _positions(big: np.ndarray, small: np.ndarray) -> np.ndarray | None:
    """Where the sorted codes `small` occur in the sorted codes `big`, or None when one does not."""
    if len(small) == 0:
        return np.zeros(0, dtype=np.int64)
    if len(big) == 0:
        return None
    pos = np.minimum(np.searchsorted(big, small), len(big) - 1)
    return pos if bool(np.all(big[pos] == small)) else None
