"""Decentralized abstraction of coupled multi-agent dynamics into per-agent WTSs (paper Sec. 4.1-4.2).

Modules: `dynamics` (graph constants and the paper's bounds), `cells` (cell decompositions),
`abstraction` (`Abstraction`: per-agent WTSs, product WTS, reachability), `law` (the feedback law
of one transition), `cover` (successor covers over sets of neighbour cells), `sumboxes` (binned
Minkowski sums with witnesses), `moves` (the planner's per-agent moves), `reach` (exact reachable
layers in bounded memory), `dense` and `reach_tables` (successor tables and dense-array layers),
`report` (constants, conditions and per-step reachability), `suggest` (parameters that satisfy
the conditions, `abstract --suggest`), `tubes` (where an agent can be during a step, and the team
tests on them).
"""
from .abstraction import Abstraction, AgentWTS, ProductWTS, cell_name

__all__ = ["Abstraction", "AgentWTS", "ProductWTS", "cell_name"]
