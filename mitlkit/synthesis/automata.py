"""Step 1: one automaton A_i per agent for φ_i, reading agent i's own labels L_i(l_i).

By default A_i is the formula's network of components (`mitlkit.automata.network`: one small TBA
per temporal subformula, composed on the fly by every product the planner builds, so a formula
whose monolithic TBA is huge still plans); `flat=True` gives the monolithic TBA instead.
"""
from __future__ import annotations

from ..automata.compile import compile_tba
from ..automata.network import Network, compile_network
from ..automata.tba import TimedBuchiAutomaton
from ..logic.ast import Formula


def agent_automaton(formula: Formula, name: str, *, flat: bool = False) -> Network | TimedBuchiAutomaton:
    """The network (or with `flat` the compiled TBA) of `formula`, named `name` (the agent's
    automaton in exports and reports).

    Examples:
        >>> from mitlkit.logic.parser import parse
        >>> agent_automaton(parse("G (p -> F[0,2] q)"), "A_r1").name
        'A_r1'
        >>> len(agent_automaton(parse("G (p -> F[0,2] q)"), "A_r1", flat=True).locations)
        2
    """
    if not flat:
        return compile_network(formula, name=name)
    return flat_automaton(formula, name)


def flat_automaton(formula: Formula, name: str) -> TimedBuchiAutomaton:
    """The monolithic TBA of `formula` named `name` (within the compile budget)."""
    tba = compile_tba(formula)
    if tba.name == name:
        return tba
    return TimedBuchiAutomaton(tba.locations, tba.initial, tba.clocks, tba.edges, tba.ap, tba.acceptance,
                               tba.invariants, name, tba.meta)
