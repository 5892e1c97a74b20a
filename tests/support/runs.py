"""Small random WTSs and an independent check that a witness is a run of its WTS (test support).

`random_wts` draws 1–4 states with rational weights and labels over `atoms`, everything from the
given `random.Random` (so a seed replays a case); `is_run_of` re-checks a lasso `Run` against the
WTS's transitions without any of the product's code.
"""
from __future__ import annotations

import random
from fractions import Fraction as F

from mitlkit.systems.wts import WTS, Transition


def random_wts(rng: random.Random, atoms=("p", "q")) -> WTS:
    """A WTS of 1–4 states `s0…`, initial `s0`, 1–3 successors each, weights in {1, 3/2, …, 3}."""
    n = rng.randint(1, 4)
    states = [f"s{i}" for i in range(n)]
    trans = [Transition(s, t, F(rng.randint(1, 3), rng.choice((1, 1, 2))))
             for s in states for t in rng.sample(states, rng.randint(1, min(n, 3)))]
    labels = [(s, frozenset(p for p in atoms if rng.random() < 0.5)) for s in states]
    return WTS(tuple(states), frozenset({"s0"}), frozenset(atoms), tuple(labels), tuple(trans))


def is_run_of(ts: WTS, run) -> bool:
    """Whether `run` starts in an initial state and each step, the wrap-around included, is a
    transition of `ts` with the weight of the time elapsed."""
    steps = {(t.source, t.target, t.weight) for t in ts.transitions}
    times = list(run.times) + [run.times[run.loop_start] + run.period]
    states = list(run.states) + [run.states[run.loop_start]]
    return states[0] in ts.initial and all(
        (a, b, t2 - t1) in steps for a, b, t1, t2 in zip(states, states[1:], times, times[1:]))
