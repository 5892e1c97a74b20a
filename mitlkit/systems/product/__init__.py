"""The Büchi WTS `T ⊗ A_1 ⊗ … ⊗ A_k` (paper Def. def: buchi_WTS): on the fly, explicit, or as arrays.

Modules, one job each:
  `discrete`   one TBA as integer tables over capped integer clocks (`DiscreteTBA`), `time_scale_for`;
  `discrete_network`  a network of components as the same tables over interned configurations
               (`DiscreteNetwork`: bits raised on demand, never the flat TBA);
  `buchi_wts`  the on-the-fly product `BuchiWTS` over integer codes (successors, masks, decoding);
  `graph`      the explicit reachable product `BuchiWTSGraph` (exporters, JSON) and `explore_graph`;
  `arrays`     the vectorized breadth-first exploration `explore_arrays` (the batch engine's graph).

Examples:
    >>> from mitlkit.systems.wts import WTS, Transition
    >>> from mitlkit.automata.compile import compile_tba
    >>> from mitlkit.logic.parser import parse
    >>> ts = WTS(("a", "b"), {"a"}, {"p"}, (("a", frozenset()), ("b", frozenset({"p"}))),
    ...          (Transition("a", "b", 1), Transition("b", "b", 1)))
    >>> g = BuchiWTS(ts, compile_tba(parse("F p"))).explore()
    >>> len(g.states) >= 2 and bool(g.acceptance)
    True
    >>> from mitlkit.automata.network import compile_network
    >>> len(BuchiWTS(ts, compile_network(parse("F p"))).explore().states) == len(g.states)
    True
"""
from .arrays import ExploredArrays, explore_arrays
from .buchi_wts import BuchiWTS
from .discrete import INF, DiscreteTBA, ProductState, Projection, time_scale_for
from .discrete_network import DiscreteNetwork
from .graph import BuchiWTSGraph, GraphEdge, explore_graph

__all__ = ["BuchiWTS", "BuchiWTSGraph", "GraphEdge", "ExploredArrays", "DiscreteTBA", "DiscreteNetwork", "INF",
           "ProductState",
           "Projection", "time_scale_for", "explore_graph", "explore_arrays"]
