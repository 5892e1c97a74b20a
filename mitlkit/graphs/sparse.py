"""The batch engine's graph algorithms on scipy sparse matrices (CSR)."""
from __future__ import annotations

from ..errors import InternalCheckError


def unwind_predecessors(pred, t: int) -> list[int]:
    """The path to `t` from a scipy predecessor array (negative = no predecessor)."""
    out = [t]
    while pred[t] >= 0:
        t = int(pred[t])
        out.append(t)
    out.reverse()
    return out


def csr_accepting_sccs(g, masks, full: int):
    """(labels, accepting) for the CSR matrix `g` (non-zero entries are edges): `labels[node]` is its
    SCC and `accepting[label]` says the SCC is non-trivial (two nodes or a self-loop) and the
    int64 `masks` of its nodes cover `full`."""
    import numpy as np
    from scipy.sparse.csgraph import connected_components

    ncomp, labels = connected_components(g, directed=True, connection="strong")
    ok = np.bincount(labels, minlength=ncomp) > 1
    ok[labels[g.diagonal() != 0]] = True
    for j in range(full.bit_length()):
        if full >> j & 1:
            has = np.zeros(ncomp, dtype=bool)
            has[labels[((masks >> j) & 1) == 1]] = True
            ok &= has
    return labels, ok


def csr_bfs_path(g, start: int, target) -> list[int] | None:
    """A fewest-steps path in the CSR matrix `g` from `start` to a node with `target[node]`
    (possibly `start` itself), or None."""
    import numpy as np
    from scipy.sparse.csgraph import breadth_first_order

    order, pred = breadth_first_order(g, start, directed=True, return_predecessors=True)
    hit = np.nonzero(target[order])[0]
    if not len(hit):
        return None
    return unwind_predecessors(pred, int(order[hit[0]]))


def csr_accepting_cycle(g, x: int, lmask, full: int, weighted: bool) -> list[int]:
    """`accepting_cycle` on a CSR matrix: cycle legs through `x` inside its SCC (`lmask` holds the
    acceptance masks and is 0 outside that SCC): nearest state of a missing set, repeatedly, then
    the shortest way back to `x` (at least one step). Weights are the matrix entries if `weighted`.

    Raises:
        InternalCheckError: `x`'s SCC does not meet every set.
    """
    import numpy as np
    from scipy.sparse.csgraph import breadth_first_order, dijkstra

    def leg(src: int, target) -> list[int]:
        if not weighted:
            p = csr_bfs_path(g, src, target)
        else:
            d, pr = dijkstra(g, directed=True, indices=src, return_predecessors=True)
            cands = np.nonzero(target & np.isfinite(d))[0]
            p = unwind_predecessors(pr, int(cands[np.argmin(d[cands])])) if len(cands) else None
        if p is None:
            raise InternalCheckError("accepting SCC without the path a cycle needs")
        return p

    covered = int(lmask[x])
    path = [x]
    cur = x
    while covered & full != full:
        p = leg(cur, (lmask & (full & ~covered)) != 0)
        path += p[1:]
        cur = p[-1]
        covered |= int(lmask[cur])
    is_x = np.zeros(g.shape[0], dtype=bool)
    is_x[x] = True
    if cur != x:
        return path + leg(cur, is_x)[1:-1]
    # x itself meets every set: the shortest cycle through x is x -> t, then t's shortest way back,
    # read off one search from x in the reverse graph (its predecessors are next hops towards x)
    gt = g.T.tocsr()
    if weighted:
        d_back, nxt = dijkstra(gt, directed=True, indices=x, return_predecessors=True)
    else:
        _, nxt = breadth_first_order(gt, x, directed=True, return_predecessors=True)
    lo, hi = g.indptr[x], g.indptr[x + 1]
    best = None
    for t, w in zip(g.indices[lo:hi].tolist(), g.data[lo:hi].tolist()):
        if t != x and nxt[t] < 0:
            continue  # t cannot reach x: outside the SCC
        back = [t]
        while back[-1] != x:
            back.append(int(nxt[back[-1]]))
        cost = (w + (d_back[t] if t != x else 0)) if weighted else len(back)
        if best is None or cost < best[0]:
            best = (cost, back)
    if best is None:
        raise InternalCheckError("accepting SCC without a cycle back to its entry state")
    return [x] + best[1][:-1]
