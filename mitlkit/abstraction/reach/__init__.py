"""Exact reachable layers of the product WTS T_p (paper Tables 1-2) in bounded memory (on `model.Queries`).

Modules: `codes` (joint states as integer codes, sorted-set operations), `state` (`StepStats`,
`Reachability` and the budgets of one computation, `Layers`), `enumeration` (a layer by writing
out every successor row in bounded pieces), `dense` (per-agent successor tables and the union of
product sets on a dense array), `tables` (layers from those tables, incrementally), `layers`
(`reachable_layers`: the driver choosing per step between enumeration and tables).
"""
from .layers import METHODS, reachable_layers
from .state import DEFAULT_MAX_TRANSITIONS, Layers, Reachability, StepStats

__all__ = ["reachable_layers", "METHODS", "Reachability", "StepStats", "Layers", "DEFAULT_MAX_TRANSITIONS"]
