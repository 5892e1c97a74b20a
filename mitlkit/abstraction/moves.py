"""The planner's per-agent moves over sets of neighbour cells, each with a configuration producing it.

`neighbour_moves(cover, i, own, sets)` answers, for every own cell c and every cell t, whether
some configuration (c, l_J) with l_j ∈ S_j has t among its geometric successors, and names one.
The ball centres are p = c + δt (s − N_i c) over the distinct exact neighbour-centre sums s
(`SuccessorCover.exact_sums`, one decomposition each), so the answer is **exact** (up to sums
merged within 1e-9 of the workspace's extent, as in `exact_sums`), and every listed configuration
passes the strict ball test of `cells_meeting_ball` (`meets_interior`) on its own sum.

On grids refined by region cuts the sums rarely coincide, so there are about Π_j |S_j| of them
and querying one ball per (own cell, sum) costs as much as enumerating. Instead the points
q = δt s are **binned**: bins of half-diagonal ≈ r/BIN_FRACTION (r = λ v_max δt), each with a
centre z and the largest distance h of a member from it (computed from the members). Per own cell
and bin one ball query with the radius enlarged by h gives candidate targets (sound: a member
reaching t lies within h of z, so z is within r + h of t); a target whose box is within r − h of
c' + z (c' = (1 − δt N_i) c) is reached by every member, and one member is taken as the witness;
the other candidates are resolved by testing the members of their bins one by one. Every
listed move is then re-checked with the exact test. When binning would not reduce the points
(few sums), each sum is its own bin (h = 0) and this is a plain ball query per sum.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

import numpy as np

from .cells import TANGENT_MARGIN

if TYPE_CHECKING:  # pragma: no cover
    from .cover import SuccessorCover

__all__ = ["neighbour_moves", "BIN_FRACTION"]

#: bins have a half-diagonal of about (ball radius) / BIN_FRACTION: the thinner the band of
#: uncertain targets, the more bins
BIN_FRACTION = 16
#: entries of the (point, candidate cell) arrays handled at once
_CHUNK = 1 << 21


def _bins(Q: np.ndarray, width: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Points Q grouped in cubes of side `width`: (order, starts, centres, spread).

    The members of bin b are Q[order[starts[b]:starts[b + 1]]]; `centres[b]` is the midpoint of
    their bounding box and `spread[b]` the largest distance of a member from it (0 for one point).
    `width` 0 puts every point in its own bin.
    """
    k = len(Q)
    if width <= 0:
        return np.arange(k), np.arange(k + 1), Q.copy(), np.zeros(k)
    key = np.floor((Q - Q.min(axis=0)) / width).astype(np.int64)
    _, inverse = np.unique(key, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    order = np.argsort(inverse, kind="stable")
    counts = np.bincount(inverse)
    starts = np.concatenate([[0], np.cumsum(counts)])
    grouped = Q[order]
    lo = np.minimum.reduceat(grouped, starts[:-1], axis=0)
    hi = np.maximum.reduceat(grouped, starts[:-1], axis=0)
    centres = (lo + hi) / 2
    dist = np.linalg.norm(grouped - np.repeat(centres, counts, axis=0), axis=1)
    spread = np.maximum.reduceat(dist, starts[:-1])
    return order, starts, centres, spread


def _box_d2(cells, ids: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Squared distances from points p[m] to the boxes of cells ids[m]."""
    gap = np.maximum(np.maximum(cells.lower[ids] - p, p - cells.upper[ids]), 0.0)
    return np.sum(gap * gap, axis=1)


def neighbour_moves(cover: "SuccessorCover", i: int, own: Sequence[int], sets: Sequence[Sequence[int]]
                    ) -> dict[int, list[tuple[tuple[int, ...], int]]]:
    """{cell: [((cell, l_j1, …), target), …]} over the own cells, targets increasing (module docstring).

    Cells without successors are omitted; `sets` are the neighbours' cell sets in `neighbours(i)`
    order, none empty.
    """
    ab = cover.ab
    cells = ab.cells
    C = cells.centres
    dt = cover.dt
    n_i = len(sets)
    sums = cover.exact_sums(sets)
    wit = sums.witnesses()                                   # (k, n_i) one configuration per sum
    wsum = C[wit].sum(axis=1)                                # each decomposition's own sum
    Q = dt * wsum
    r = ab.ball_radius
    reach = r * (1 - TANGENT_MARGIN)                          # `meets_interior`: d < reach
    extent = float(np.max(cells.upper.max(axis=0) - cells.lower.min(axis=0))) or 1.0
    eps = 1e-9 * max(extent, r)                               # rounding of the centres' arithmetic
    width = 2 * r / BIN_FRACTION / np.sqrt(C.shape[1])
    order, starts, Z, spread = _bins(Q, width)
    if 2 * len(Z) > len(Q):                                   # binning would not pay: one bin per sum
        order, starts, Z, spread = _bins(Q, 0.0)
    B = len(Z)
    radius = (reach + float(spread.max()) + 2 * eps) / (1 - TANGENT_MARGIN)
    ncell = len(cells)
    own_arr = np.asarray(own, dtype=np.int64)
    found_keys, found_sums = [], []
    group = max(1, _CHUNK // max(B * 16, 1))
    for g0 in range(0, len(own_arr), group):
        grp = own_arr[g0:g0 + group]
        base = C[grp] * (1 - dt * n_i)                        # (m, n)
        P = (base[:, None, :] + Z[None]).reshape(-1, C.shape[1])
        ids, counts = cells.cells_meeting_balls(P, radius)
        rows = np.repeat(np.arange(len(P)), counts)
        o, b = rows // B, rows % B
        d = np.sqrt(_box_d2(cells, ids, P[rows]))
        cand = d < reach + spread[b] + eps
        o, b, ids, d = o[cand], b[cand], ids[cand], d[cand]
        key = o * ncell + ids
        # targets every member of a bin reaches: its first member is the witness (re-checked below)
        sure = d < reach - spread[b] - eps
        k_sure, first = np.unique(key[sure], return_index=True)
        s_sure = order[starts[b[sure][first]]]
        ok = _reaches(cells, C, grp, dt, n_i, wsum, k_sure, s_sure, reach, ncell)
        k_done, s_done = k_sure[ok], s_sure[ok]
        # the others: every member of every candidate bin, until one reaches the target
        rest = ~np.isin(key, k_done)
        k_rest, s_rest = _resolve(cells, C, grp, dt, n_i, wsum, key[rest], b[rest], order, starts, reach, ncell)
        found_keys += [k_done + g0 * ncell, k_rest + g0 * ncell]
        found_sums += [s_done, s_rest]
        ab._check_memory("abstraction: agents' moves")
    keys = np.concatenate(found_keys) if found_keys else np.zeros(0, np.int64)
    sidx = np.concatenate(found_sums) if found_sums else np.zeros(0, np.int64)
    srt = np.argsort(keys, kind="stable")
    keys, sidx = keys[srt], sidx[srt]
    out: dict[int, list[tuple[tuple[int, ...], int]]] = {}
    wl = wit.tolist()
    for kk, s in zip(keys.tolist(), sidx.tolist()):
        cell = int(own_arr[kk // ncell])
        out.setdefault(cell, []).append(((cell, *wl[s]), kk % ncell))
    return out


def _reaches(cells, C, grp, dt, n_i, wsum, keys, sidx, reach, ncell) -> np.ndarray:
    """The exact test for (own cell, target) keys with sum sidx: the ball of the sum's own
    configuration meets the target's interior (the arithmetic of `geometric_successors`' check)."""
    if len(keys) == 0:
        return np.zeros(0, dtype=bool)
    own_c = C[grp[keys // ncell]]
    p = own_c + dt * (wsum[sidx] - n_i * own_c)
    return _box_d2(cells, keys % ncell, p) < reach * reach


def _resolve(cells, C, grp, dt, n_i, wsum, keys, bins, order, starts, reach, ncell):
    """For (key, bin) candidates: per key the first member sum of its bins that reaches the target."""
    if len(keys) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    srt = np.argsort(keys, kind="stable")
    keys, bins = keys[srt], bins[srt]
    sizes = starts[bins + 1] - starts[bins]
    hit_k, hit_s = [], []
    done = np.zeros(0, np.int64)
    lo = 0
    ends = np.cumsum(sizes)
    while lo < len(keys):  # chunks of whole candidates, about _CHUNK members each
        hi = int(np.searchsorted(ends, (ends[lo - 1] if lo else 0) + _CHUNK, side="right"))
        hi = max(hi, lo + 1)
        kk, bb, ss = keys[lo:hi], bins[lo:hi], sizes[lo:hi]
        keep = ~np.isin(kk, done)
        kk, bb, ss = kk[keep], bb[keep], ss[keep]
        rep = np.repeat(np.arange(len(kk)), ss)
        pos = np.arange(int(ss.sum())) - np.repeat(np.cumsum(ss) - ss, ss)
        member = order[starts[bb][rep] + pos]
        k_m = kk[rep]
        ok = _reaches(cells, C, grp, dt, n_i, wsum, k_m, member, reach, ncell)
        uk, first = np.unique(k_m[ok], return_index=True)
        hit_k.append(uk)
        hit_s.append(member[ok][first])
        done = np.union1d(done, uk)
        lo = hi
    k_all, s_all = np.concatenate(hit_k), np.concatenate(hit_s)
    uk, first = np.unique(k_all, return_index=True)
    return uk, s_all[first]
