"""The duck-typed objects the exporters accept besides `TimedBuchiAutomaton` and `WTS`.

**Explicit Büchi WTS** (the reachable part of `T ⊗ A`, paper Def. buchi_WTS, as returned by the
product's `explore()`): any object with

- `states`: the states (any hashable values; written with `str`),
- `initial` (or a method `initial_states()`): the initial states,
- `edges` (or `transitions`): items that are objects with `source`, `target`, `weight` (and an
  optional `action`), or tuples `(source, target, weight)` or `(source, action, target, weight)`,
- `label(state)` or `labels` (a mapping or `(state, props)` pairs): the propositions of a state,
- `acceptance` (a sequence of state sets, generalized Büchi) or `accepting` (one set).

`as_buchi_graph(obj)` turns it into the frozen `BuchiGraph` (= `mitlkit.systems.product.BuchiWTSGraph`)
the writers use.

**Multi-agent network** (paper Def. product_TS with one TBA per agent): any object with `agents`,
each having `name`, `wts` (an explicit `WTS` or any `TransitionSystem`, explored here), `tba` (a
`TimedBuchiAutomaton` or None for "no specification") and `neighbours` (agent names). An agent's
transition is allowed only when its action's neighbour configuration holds: the action is a
sequence `(own state, state of neighbour 1, ...)` in the order of `neighbours` (the paper's
`pr_i(l)`), a mapping {neighbour: state}, a JSON text of either (how WTS files store actions) or
the abstraction's text "(c1,c4,c7)" (`AgentWTS.to_wts`);
any other action (None, a plain name) does not constrain the neighbours. `AgentNetwork`/`Agent` below
are ready-made values of this interface; a `(WTS, TBA)` pair is the one-agent network `T ⊗ A`.
An optional `team` (`TeamAutomaton`) is one more TBA, reading at each position the propositions
`a.r` that hold in the agents' states (a team formula's A_team in T_p ⊗ A_1 ⊗ … ⊗ A_N ⊗ A_team).
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from fractions import Fraction
from typing import Any, Hashable, Mapping

from mitlkit.automata.tba import TimedBuchiAutomaton
from mitlkit.errors import InputError
from mitlkit.systems.product.graph import BuchiWTSGraph, GraphEdge
from mitlkit.systems.wts import WTS, Transition


BuchiGraph = BuchiWTSGraph  # the one explicit Büchi WTS class (mitlkit.systems.product.graph)


def _edge(item: Any, where: str) -> tuple[Hashable, Hashable, Fraction, Any]:
    if all(hasattr(item, a) for a in ("source", "target", "weight")):
        return item.source, item.target, Fraction(item.weight), getattr(item, "action", None)
    if isinstance(item, tuple) and len(item) == 3:
        return item[0], item[1], Fraction(item[2]), None
    if isinstance(item, tuple) and len(item) == 4:
        return item[0], item[2], Fraction(item[3]), item[1]
    raise InputError(where, "expected an edge with source, target, weight (object or tuple)")


def as_buchi_graph(obj: Any) -> BuchiGraph:
    """Read an explicit Büchi WTS through the interface in the module docstring."""
    if callable(getattr(obj, "explore", None)) and not hasattr(obj, "states"):
        obj = obj.explore()
    if isinstance(obj, BuchiGraph):
        return obj
    states = tuple(obj.states)
    initial = obj.initial_states() if callable(getattr(obj, "initial_states", None)) else obj.initial
    raw = getattr(obj, "edges", None)
    if raw is None:
        raw = obj.transitions
    edges = tuple(_edge(e, f"edges[{k}]") for k, e in enumerate(raw))
    if callable(getattr(obj, "label", None)):
        labels = {s: frozenset(obj.label(s)) for s in states}
    else:
        lab = obj.labels
        lab = dict(lab.items() if isinstance(lab, Mapping) else lab)
        labels = {s: frozenset(lab.get(s, ())) for s in states}
    if hasattr(obj, "acceptance"):
        acceptance = tuple(frozenset(a) for a in obj.acceptance)
    else:
        acceptance = (frozenset(obj.accepting),)
    known = set(states)
    for k, (s, t, w, _) in enumerate(edges):
        for key, v in (("source", s), ("target", t)):
            if v not in known:
                raise InputError(f"edges[{k}].{key}", f"{v!r} is not a state")
        if not w > 0:
            raise InputError(f"edges[{k}].weight", f"weights must be positive, got {w}")
    for s in initial:
        if s not in known:
            raise InputError("initial", f"{s!r} is not a state")
    return BuchiGraph(states, frozenset(initial), tuple(GraphEdge(*e) for e in edges), tuple(labels.items()),
                      acceptance, str(getattr(obj, "name", "BuchiWTS")))


@dataclass(frozen=True)
class Agent:
    """One agent of a network: its WTS, its TBA (None: no specification) and its neighbours."""

    name: str
    wts: WTS
    tba: TimedBuchiAutomaton | None = None
    neighbours: tuple[str, ...] = ()


@dataclass(frozen=True)
class TeamAutomaton:
    """A team formula's TBA over agent-qualified propositions: per proposition (its name, the agent
    it is about, the states of that agent's WTS where it holds), e.g. ("r1.dock", "r1", {"c3", "c4"})."""

    tba: TimedBuchiAutomaton
    holds: tuple[tuple[str, str, frozenset[str]], ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "holds", tuple((str(p), str(a), frozenset(s)) for p, a, s in self.holds))
        props = [p for p, _, _ in self.holds]
        if len(set(props)) != len(props):
            raise InputError("network.team.holds", "duplicate propositions")
        missing = sorted(set(self.tba.ap) - set(props))
        if missing:
            raise InputError("network.team.holds", f"the team automaton reads {missing[0]!r}, which no entry defines")


@dataclass(frozen=True)
class AgentNetwork:
    """Agents whose joint moves form the product WTS (paper Def. product_TS), each with its TBA, and
    optionally a team automaton reading every agent's state (`TeamAutomaton`)."""

    agents: tuple[Agent, ...]
    name: str = "network"
    team: TeamAutomaton | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "agents", tuple(self.agents))
        names = [a.name for a in self.agents]
        if not names:
            raise InputError("network.agents", "a network needs at least one agent")
        if len(set(names)) != len(names):
            raise InputError("network.agents", "duplicate agent names")
        for i, a in enumerate(self.agents):
            for n in a.neighbours:
                if n not in names or n == a.name:
                    raise InputError(f"network.agents[{i}].neighbours", f"{n!r} is not another agent")
        for k, (p, owner, states) in enumerate(self.team.holds if self.team is not None else ()):
            if owner not in names:
                raise InputError(f"network.team.holds[{k}]", f"{p!r} is about {owner!r}, which is not an agent")
            wrong = sorted(states - set(self.agent(owner).wts.states))
            if wrong:
                raise InputError(f"network.team.holds[{k}]", f"{wrong[0]!r} is not a state of {owner}")

    def agent(self, name: str) -> Agent:
        return next(a for a in self.agents if a.name == name)


def explicit_wts(ts: Any, name: str = "T", budget: int = 200_000) -> WTS:
    """The reachable part of a `TransitionSystem` as an explicit `WTS` (states named by `str`)."""
    if isinstance(ts, WTS):
        return ts
    start = list(ts.initial_states())
    seen = {str(s): s for s in start}
    stack, transitions, ap = list(start), [], set()
    while stack:
        s = stack.pop()
        ap |= set(ts.label(s))
        for action, t, w in ts.successors(s):
            transitions.append(Transition(str(s), str(t), Fraction(w), _action_text(action)))
            if str(t) not in seen:
                if len(seen) >= budget:
                    raise InputError(name, f"more than {budget} reachable states: too large to export")
                seen[str(t)] = t
                stack.append(t)
    labels = tuple((k, frozenset(ts.label(s))) for k, s in seen.items())
    return WTS(tuple(seen), frozenset(str(s) for s in start), frozenset(ap), labels, tuple(transitions), name)


def _action_text(action: Any) -> str | None:
    if action is None or isinstance(action, str):
        return action
    if isinstance(action, Mapping):
        return json.dumps({str(k): str(v) for k, v in action.items()})
    if isinstance(action, (tuple, list)):
        return json.dumps([str(v) for v in action])
    return str(action)


def as_network(obj: Any) -> AgentNetwork:
    """Read a network (or a `(WTS, TBA)` pair) through the interface in the module docstring."""
    if isinstance(obj, AgentNetwork):
        return obj
    if isinstance(obj, tuple) and len(obj) == 2:
        wts, tba = obj
        return AgentNetwork((Agent(getattr(wts, "name", "T"), explicit_wts(wts), tba, ()),), name=f"{getattr(wts, 'name', 'T')}_x_{tba.name}")
    agents = []
    for i, a in enumerate(obj.agents):
        name = str(a.name)
        agents.append(Agent(name, explicit_wts(a.wts, name), getattr(a, "tba", None), tuple(str(n) for n in getattr(a, "neighbours", ()))))
    return AgentNetwork(tuple(agents), str(getattr(obj, "name", "network")), getattr(obj, "team", None))


def coupling(network: AgentNetwork, agent: Agent, k: int, t: Transition) -> dict[str, str]:
    """The neighbour states {neighbour: state} that transition `k` of `agent` requires."""
    where = f"{agent.name}.transitions[{k}].action"
    action: Any = t.action
    if isinstance(action, str):
        text = action.strip()
        if text.startswith("(") and text.endswith(")"):  # the abstraction's "(c1,c4,c7)"
            action = [v.strip() for v in text[1:-1].split(",")]
        else:
            try:
                action = json.loads(text)
            except ValueError:
                return {}
    if isinstance(action, list):
        if len(action) != 1 + len(agent.neighbours):
            raise InputError(where, f"configuration {t.action} has {len(action)} entries, expected 1 + {len(agent.neighbours)} neighbours")
        if str(action[0]) != t.source:
            raise InputError(where, f"configuration {t.action} starts with {action[0]!r}, not the source {t.source!r}")
        required = dict(zip(agent.neighbours, (str(v) for v in action[1:])))
    elif isinstance(action, dict):
        required = {str(n): str(v) for n, v in action.items()}
        for n in required:
            if n not in agent.neighbours:
                raise InputError(where, f"{n!r} is not a neighbour of {agent.name}")
    else:
        return {}
    for n, v in required.items():
        if v not in network.agent(n).wts.states:
            raise InputError(where, f"{v!r} is not a state of neighbour {n}")
    return required

