"""Vectorized breadth-first exploration of a `BuchiWTS` on numpy arrays (the batch engine's graph).

WTS states are expanded once each (in Python, through the protocol); the automaton steps are
table lookups done for a whole breadth-first layer at once (`_StepTable`), and product codes are
mapped to dense state ids by `_IdMap`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

from ...errors import InputError, SearchBudgetExceeded
from .discrete import DiscreteTBA

if TYPE_CHECKING:
    import numpy as np

    from ...budget import MemoryBudget
    from .buchi_wts import BuchiWTS
    from .discrete_network import DiscreteNetwork


def explore_arrays(product: BuchiWTS, max_states: int | None = None, max_depth: int | None = None,
                   on_layer: Callable[[int], None] | None = None,
                   memory: MemoryBudget | None = None) -> ExploredArrays:
    """The reachable product as numpy arrays, breadth-first layer by layer (ids = BFS order).

    WTS states are expanded once each (in Python, through the protocol); the automaton steps
    are table lookups done for a whole layer at once. Raises `SearchBudgetExceeded` when more
    than `max_states` states would be stored and `MemoryBudgetExceeded` when the process grows
    past `memory` (checked after each layer; both carry {"states", "depth_counts"});
    `max_depth` stops after that many steps.
    """
    import numpy as np

    auts = product.automata
    k = len(auts)
    na = product.na
    # per-WTS-state CSR of successors (grown as WTS states are met)
    w_start, w_len = _Grow(np.int64), _Grow(np.int64)
    w_t, w_w = _Grow(np.int64), _Grow(np.int64)
    lid_arr = [_Grow(np.int64) for _ in auts]
    done = _Grow(np.bool_)

    def sync_states() -> None:
        n = len(product.wts_states)
        m = len(done)
        if m < n:
            new = product.letter_ids[m:n]
            for i, a in enumerate(lid_arr):
                a.extend([lids[i] for lids in new])
            done.extend([False] * (n - m))
            w_start.extend([0] * (n - m))
            w_len.extend([0] * (n - m))

    def expand(ids) -> None:
        idl = ids.tolist()
        rows = product.rows
        flat, lens = [], []
        for i in idl:
            row = rows[i]
            if row is None:
                row = product.expand_row(i)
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
    init = np.array(product.initial_codes(), dtype=np.int64)
    ids = _IdMap(na)
    _, init = ids.lookup_add(init)  # ids in the map's order (sorted once it is a dict), duplicates once
    codes = _Grow(np.int64)
    codes.extend(init.tolist())
    src_parts, dst_parts, w_parts = [], [], []
    depth_counts = [len(init)]
    frontier = np.arange(len(init), dtype=np.int64)
    depth = 0
    wtype = np.int32
    budget = max_states
    if budget is not None and len(init) > budget:
        raise SearchBudgetExceeded(f"search of {product.name}: state budget of {budget} product states exhausted",
                                   {"states": 0})
    if not product.batch_ok():
        raise InputError("engine", f"{product.name}: product codes do not fit 64 bits for the batch engine; use engine='dfs'")
    while len(frontier):
        if len(product.wts_states) * na >= 1 << 62:
            raise InputError("engine", f"{product.name}: more WTS states than the batch engine's 64-bit codes allow; "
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
            if combo is None or valid is None:   # the first automaton (both are set together)
                combo, valid = succ, ok
            else:
                combo = (combo[:, :, None] * aut.na + succ[:, None, :]).reshape(total, -1)
                valid = (valid[:, :, None] & ok[:, None, :]).reshape(total, -1)
        assert combo is not None and valid is not None, "a product has at least one automaton"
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
                f"search of {product.name}: state budget of {budget} product states exhausted at depth {depth + 1}",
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
        if memory is not None:
            memory.check(f"search of {product.name}", {"states": len(codes), "depth_counts": depth_counts})
        if on_layer is not None:
            on_layer(len(codes))
    cat = (lambda parts: np.concatenate(parts) if parts else np.zeros(0, dtype=np.int32))
    if len(codes) >= 2 ** 31:  # pragma: no cover - far beyond memory anyway
        raise SearchBudgetExceeded(f"search of {product.name}: more than 2^31 product states", {"states": len(codes)})
    return ExploredArrays(codes.data[:len(codes)].copy(), cat(src_parts), cat(dst_parts), cat(w_parts),
                          len(init), tuple(depth_counts), max_depth is None or depth < max_depth)


@dataclass(frozen=True)
class ExploredArrays:
    """The reachable product from `BuchiWTS.explore_arrays`: `codes[id]` (int64), edges `src`, `dst`
    (int32 ids; parallel WTS transitions may repeat an edge), scaled weights `w`, the first `n_initial` ids are the initial states, states first reached per
    depth, and whether exploration ran to exhaustion (no depth cut)."""

    codes: np.ndarray
    src: np.ndarray
    dst: np.ndarray
    w: np.ndarray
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

    def __init__(self, aut: DiscreteTBA | DiscreteNetwork):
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
        dense = self.dense
        assert dense is not None, "the map is still dense"
        known = np.nonzero(dense >= 0)[0]
        self.d = dict(zip(known.tolist(), dense[known].tolist()))
        self.dense = None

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


