"""mitlkit.graphs against networkx on random graphs: SCCs, accepting SCCs, paths, cycles, closures."""
from __future__ import annotations

import random

import networkx as nx
import pytest

from mitlkit.errors import InternalCheckError, SearchBudgetExceeded
from mitlkit.graphs import (accepting_components, accepting_cycle, closure, couvreur_search, depth_first_path,
                            scipy_components, shortest_accepting_cycle, shortest_lasso, shortest_path,
                            strongly_connected_components, tarjan_components)
from tests.support.graphs import reference_cycle_length


def _random_graph(rng: random.Random, n: int | None = None):
    n = rng.randint(1, 30) if n is None else n
    adj = [sorted({rng.randrange(n) for _ in range(rng.randint(0, 3))}) for _ in range(n)]
    masks = [rng.getrandbits(2) if rng.random() < 0.4 else 0 for _ in range(n)]
    return adj, masks


def _nx(adj) -> nx.DiGraph:
    g = nx.DiGraph()
    g.add_nodes_from(range(len(adj)))
    g.add_edges_from((v, t) for v, out in enumerate(adj) for t in out)
    return g


def _reference_accepting(adj, masks, full, start) -> set[int]:
    """States of reachable non-trivial SCCs covering `full`, by networkx."""
    g = _nx(adj)
    reach = nx.descendants(g, start) | {start}
    out: set[int] = set()
    for comp in nx.strongly_connected_components(g.subgraph(reach)):
        if len(comp) == 1 and not g.has_edge(next(iter(comp)), next(iter(comp))):
            continue
        m = 0
        for v in comp:
            m |= masks[v]
        if m & full == full:
            out |= comp
    return out


@pytest.mark.parametrize("seed", range(60))
def test_sccs_agree_with_networkx(seed):
    rng = random.Random(seed)
    adj, _ = _random_graph(rng, rng.choice([rng.randint(1, 30), rng.randint(500, 700)]))
    want = sorted(sorted(c) for c in nx.strongly_connected_components(_nx(adj)))
    for fn in (strongly_connected_components, tarjan_components, scipy_components):
        assert sorted(sorted(c) for c in fn(adj)) == want


def test_tarjan_lists_components_in_reverse_topological_order():
    comps = tarjan_components([[1], [2], [1, 3], []])
    assert comps == [[3], [2, 1], [0]]
    assert tarjan_components([]) == [] and scipy_components([]) == []


@pytest.mark.parametrize("seed", range(80))
def test_couvreur_and_accepting_components_match_the_reference(seed):
    rng = random.Random(seed)
    adj, masks = _random_graph(rng)
    full = rng.choice([0, 1, 3])
    masks = [m & full for m in masks]  # masks name acceptance sets among `full`'s
    want = _reference_accepting(adj, masks, full, 0)
    every = couvreur_search([0], adj.__getitem__, masks.__getitem__, full, stop_first=False)
    assert set(every.accepting) == want
    assert every.states == len(nx.descendants(_nx(adj), 0)) + 1 == sum(every.depth_counts)
    assert every.transitions == sum(len(adj[v]) for v in nx.descendants(_nx(adj), 0) | {0})
    first = couvreur_search([0], adj.__getitem__, masks.__getitem__, full, stop_first=True)
    assert (first.path is not None) == bool(want)
    if want:
        # the path is a path from 0, its last state the root of an accepting SCC held in `scc`
        assert first.path[0] == 0 and all(b in adj[a] for a, b in zip(first.path, first.path[1:]))
        assert first.path[-1] in first.scc and first.scc <= want
        wsucc = lambda v: [(t, 1) for t in adj[v]]  # noqa: E731
        cyc = accepting_cycle(first.path[-1], first.scc.__contains__, wsucc, masks.__getitem__, full, False)
        loop = cyc + [cyc[0]]
        assert all(b in adj[a] and b in first.scc for a, b in zip(loop, loop[1:]))
        m = 0
        for v in cyc:
            m |= masks[v]
        assert m & full == full
    comps = accepting_components(adj, masks.__getitem__, full)
    reach = nx.descendants(_nx(adj), 0) | {0}
    assert {v for c in comps for v in c} & reach == want


@pytest.mark.parametrize("seed", range(40))
def test_shortest_paths_match_networkx(seed):
    rng = random.Random(seed)
    adj, _ = _random_graph(rng)
    weights = {(v, t): rng.randint(1, 5) for v, out in enumerate(adj) for t in out}
    g = _nx(adj)
    nx.set_edge_attributes(g, weights, "w")
    target = rng.randrange(len(adj))
    wsucc = lambda v: [(t, weights[v, t]) for t in adj[v]]  # noqa: E731
    for weighted in (False, True):
        p = shortest_path(0, lambda v: v == target, wsucc, lambda v: True, weighted, min_one=False)
        if not nx.has_path(g, 0, target):
            assert p is None
            continue
        assert p[0] == 0 and p[-1] == target and all(b in adj[a] for a, b in zip(p, p[1:]))
        if weighted:
            assert sum(weights[a, b] for a, b in zip(p, p[1:])) == nx.shortest_path_length(g, 0, target, weight="w")
        else:
            assert len(p) - 1 == nx.shortest_path_length(g, 0, target)
    back = shortest_path(0, lambda v: v == 0, wsucc, lambda v: True, False, min_one=True)
    on_cycle = any(nx.has_path(g, t, 0) for t in adj[0])
    assert (back is not None) == on_cycle
    if back is not None:
        assert back[0] == back[-1] == 0 and len(back) >= 2


@pytest.mark.parametrize("seed", range(20))
def test_closure_is_descendants(seed):
    rng = random.Random(seed)
    adj, _ = _random_graph(rng)
    start = {rng.randrange(len(adj)) for _ in range(2)}
    want = set(start).union(*(nx.descendants(_nx(adj), s) for s in start))
    assert closure(start, adj.__getitem__) == want


@pytest.mark.parametrize("seed", range(60))
def test_depth_first_path_reaches_a_target_iff_networkx_does(seed):
    """A path exactly when a target is reachable (networkx), along edges of the graph, ending at its
    first target; without one, every reachable state stored and every edge from them drawn once."""
    rng = random.Random(seed)
    adj, _ = _random_graph(rng)
    start = sorted({rng.randrange(len(adj)) for _ in range(2)})
    targets = {rng.randrange(len(adj)) for _ in range(rng.randint(0, 2))}
    reach = set(start).union(*(nx.descendants(_nx(adj), s) for s in start))
    found = depth_first_path(start, adj.__getitem__, targets.__contains__)
    if reach & targets:
        path = found.path
        assert path is not None and path[0] in start and path[-1] in targets
        assert not targets & set(path[:-1]) and len(set(path)) == len(path)
        assert all(b in adj[a] for a, b in zip(path, path[1:]))
    else:
        assert found.path is None and found.states == len(reach)
        assert found.transitions == sum(len(adj[v]) for v in reach)


def test_depth_first_path_budget_and_progress():
    seen = []
    with pytest.raises(SearchBudgetExceeded) as e:
        depth_first_path([0], lambda v: [v + 1], lambda v: False, max_states=10,
                         on_progress=lambda r: seen.append(r.states), every=4)
    assert e.value.stats["states"] == 10 and e.value.limit == 10
    assert seen == [4, 8]
    assert depth_first_path([0], lambda v: [v + 1], lambda v: v == 10, max_states=11).path == list(range(11))


def test_couvreur_budget_and_progress():
    succ = lambda v: [v + 1]  # noqa: E731 - an infinite chain
    seen = []
    with pytest.raises(SearchBudgetExceeded) as e:
        couvreur_search([0], succ, lambda v: 0, 1, stop_first=True, max_states=10,
                        on_progress=lambda r: seen.append(r.states), every=4)
    assert e.value.stats["states"] == 10 and e.value.limit == 10
    assert seen == [4, 8]


def test_accepting_cycle_outside_an_accepting_scc_is_an_internal_error():
    adj = [[1], [0]]
    with pytest.raises(InternalCheckError):
        accepting_cycle(0, {0, 1}.__contains__, lambda v: [(t, 1) for t in adj[v]], lambda v: 0, 1, False)


@pytest.mark.parametrize("seed", range(30))
def test_live_states_are_those_reaching_a_cycle(seed):
    from mitlkit.graphs import live_states

    rng = random.Random(seed)
    adj, _ = _random_graph(rng)
    g = _nx(adj)
    cyclic = {v for c in nx.strongly_connected_components(g) for v in c
              if len(c) > 1 or g.has_edge(next(iter(c)), next(iter(c)))}
    want = [any(t in cyclic for t in nx.descendants(g, v) | {v}) for v in range(len(adj))]
    assert live_states(adj) == want


@pytest.mark.parametrize("seed", range(60))
def test_shortest_lasso_matches_the_reference(seed):
    """`shortest_lasso` with every SCC state as an entry: the fewest prefix + cycle steps (networkx
    distances and closed walks), a real lasso of the graph meeting every set, never longer than
    Couvreur's path with `accepting_cycle` through the root."""
    rng = random.Random(seed)
    n = rng.randint(2, 9)
    adj = [sorted({rng.randrange(n) for _ in range(rng.randint(1, 3))}) for _ in range(n)]
    masks = [rng.getrandbits(2) if rng.random() < 0.5 else 0 for _ in range(n)]
    full = 3
    found = couvreur_search([0], adj.__getitem__, masks.__getitem__, full, stop_first=True)
    if found.path is None:
        return
    scc = found.scc
    got = shortest_lasso([0], adj.__getitem__, found.stored.__contains__, scc.__contains__, sorted(scc),
                         masks.__getitem__, full)
    assert got is not None
    prefix, cycle = got
    assert prefix[0] == 0 and prefix[-1] == cycle[0]
    walk = prefix + cycle[1:] + [cycle[0]]
    assert all(t in adj[v] for v, t in zip(walk, walk[1:]))
    m = 0
    for v in cycle:
        m |= masks[v]
    assert m & full == full
    g = _nx(adj)
    sub = g.subgraph(scc)
    d0 = nx.single_source_shortest_path_length(g.subgraph(found.stored), 0)
    best = min(d0[x] + reference_cycle_length(sub, masks, full, x) for x in scc
               if x in d0 and reference_cycle_length(sub, masks, full, x) is not None)
    assert len(prefix) - 1 + len(cycle) == best
    first = accepting_cycle(found.path[-1], scc.__contains__, lambda v: [(t, 1) for t in adj[v]],
                            masks.__getitem__, full, False)
    assert len(prefix) - 1 + len(cycle) <= len(found.path) - 1 + len(first)
    assert shortest_accepting_cycle(cycle[0], scc.__contains__, adj.__getitem__, masks.__getitem__, full) == cycle
