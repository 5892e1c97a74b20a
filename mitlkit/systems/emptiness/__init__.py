"""Discrete-clock generalized-Büchi emptiness of a Büchi WTS, returning accepting lassos as `Run`s.

Modules, one job each:
  `dispatch`  `search(product, ...) -> SearchResult`: checks, horizons, engine dispatch;
  `dfs`       the on-the-fly engine (Couvreur's SCC search, `mitlkit.graphs`) and its strategies;
  `batch`     the numpy/scipy engine over the whole reachable product;
  `horizon`   the states within a step or time horizon;
  `witness`   `build_run` and its independent re-check `recheck`;
  `recorder`  the statistics of a running search, its budgets and progress bar;
  `api`       `find_run` (WTS + formulas or TBAs -> Run or None), `to_automaton`, `reachable_states`.

Strategies (`strategy=`): "first" stops at the first accepting SCC found (prefix = the DFS path to
its root, cycle = shortest-step legs inside the SCC through every acceptance set and back);
"fewest_steps" explores everything, then takes a breadth-first prefix to the nearest state of an
accepting SCC and from there a cycle of fewest steps (per leg: nearest state of a not yet visited
acceptance set, then back; exact for ≤ 1 acceptance set); "least_time" does the same with
Dijkstra on the scaled weights. Every search returns its `SearchStats` (in the `SearchResult`,
and as `run.stats`), also when it finds nothing (then `complete` says whether that is a proof);
budget errors (`SearchBudgetExceeded`, `MemoryBudgetExceeded`) carry them too.
"""
from ...graphs import accepting_cycle, shortest_path
from ..run import Run, SearchResult, SearchStats
from .api import find_run, reachable_states, to_automaton
from .dispatch import ENGINES, HYBRID_DFS_STATES, STRATEGIES, search
from .witness import build_run, recheck

__all__ = ["search", "find_run", "to_automaton", "reachable_states", "build_run", "recheck", "Run", "SearchResult",
           "SearchStats", "STRATEGIES", "ENGINES", "HYBRID_DFS_STATES", "accepting_cycle", "shortest_path"]
