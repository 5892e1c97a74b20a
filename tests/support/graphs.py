"""Brute-force references for accepting cycles (test support): networkx distances, no project code."""
from __future__ import annotations

import itertools

import networkx as nx


def reference_cycle_length(g: nx.DiGraph, masks, full: int, x, dist=None) -> int | None:
    """Fewest steps of a closed walk through `x` meeting every acceptance set (`masks[v]`: the sets
    of v as bits of `full`): it visits a state of each set in some order, so the least sum of networkx
    distances over the orders and a state per set; None without one. `dist`: all-pairs distances of
    `g` when the caller has them."""
    if dist is None:
        dist = dict(nx.all_pairs_shortest_path_length(g))
    sets = [[v for v in g if masks[v] >> j & 1] for j in range(full.bit_length())]
    best = None
    for order in itertools.permutations(range(len(sets))):
        for ys in itertools.product(*[sets[j] for j in order]):
            walk = [x, *ys, x]
            if any(b not in dist[a] for a, b in zip(walk, walk[1:])):
                continue
            c = sum(dist[a][b] for a, b in zip(walk, walk[1:]))
            if c == 0:   # x meets every set itself: its shortest cycle
                c = min((1 + dist[t][x] for t in g.successors(x) if x in dist[t]), default=None)
            if c is not None and (best is None or c < best):
                best = c
    return best
