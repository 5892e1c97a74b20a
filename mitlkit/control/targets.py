"""Step 5's free end points chosen so that the lifted inputs stay within v_max along the plan.

A move's law leaves its end point free: every y in the ball B(c_i + δt f_i(c), λ v_max_i δt) inside
the target cell's interior realises it (`mitlkit.abstraction.law`); the law takes the deepest one.
Along the plan's nominal run every agent moves on a straight line at constant velocity, so its input

    v_i(t) = (y_i − x_i(0))/δt − f_i(x(t)),   f_i(x) = −(L x)_i,

is affine in t and its largest norm is at t = 0 or t = δt: ||(y_i − x_i(0))/δt + (L x(0))_i|| and
||(y_i − x_i(0))/δt + (L y)_i||. The second pays for every neighbour's displacement over the step
(the law cancels the actual coupling), N_i of them, so an agent with many neighbours — a star's hub —
can exceed v_max_i at the deepest end points although nearby ones keep it within (under
`well_posedness = "report"` nothing else bounds it; "joint" certifies every start point).

`fit_targets` walks the steps of the plan; where an agent's input at the deepest end points exceeds
its bound, it re-chooses that move's end points (a move recurring in a cycle: for every state it
starts from) nearest the deepest ones, with every agent's input within its bound, its end point in
its ball and at least half the default depth inside its target cell (SLSQP on this convex problem);
then walks again, since the next steps start from the new end points. A move it cannot fit keeps the
deepest end points (the simulation then reports the excess).
"""
from __future__ import annotations

from typing import Hashable, Sequence, TypeVar

import numpy as np
from scipy.optimize import minimize

from ..abstraction.law import TransitionLaw, transition_law

#: inputs are fitted to v_max_i (1 − SLACK), so that the simulation's integration sees them within bound
SLACK = 1e-6
ROUNDS = 6

K = TypeVar("K", bound=Hashable)


def step_input_peaks(lap: np.ndarray, dt: float, x0: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Per agent the largest ||v_i(t)|| of a step from states x0 to end points y (N, n): at t = 0 or δt."""
    vel = (y - x0) / dt
    return np.maximum(np.linalg.norm(vel + lap @ x0, axis=1), np.linalg.norm(vel + lap @ y, axis=1))


def fit_targets(ab, rows: dict[K, tuple[TransitionLaw, ...]], order: Sequence[K],
                x0: np.ndarray) -> dict[K, tuple[TransitionLaw, ...]]:
    """`rows` (one law per agent for each move key) with re-chosen end points where the inputs along
    the steps `order` (move keys, from the start states `x0`) exceed an agent's v_max_i."""
    rows = dict(rows)
    lap, dt = ab.graph.laplacian, float(ab.dt)
    v = np.asarray(ab.speeds, dtype=float)
    failed: set[K] = set()
    for _ in range(ROUNDS):
        starts: dict[K, list[np.ndarray]] = {}
        bad: list[K] = []
        x = np.asarray(x0, dtype=float)
        for key in order:
            y = np.stack([law.y for law in rows[key]])
            starts.setdefault(key, []).append(x)
            if key not in bad and key not in failed and np.any(step_input_peaks(lap, dt, x, y) > v * (1 - SLACK / 2)):
                bad.append(key)
            x = y
        if not bad:
            break
        for key in bad:
            fitted = _fit_move(ab, rows[key], starts[key], lap, dt, v)
            if fitted is None:
                failed.add(key)
            else:
                rows[key] = fitted
    return rows


def _fit_move(ab, laws: tuple[TransitionLaw, ...], starts: list[np.ndarray], lap: np.ndarray, dt: float,
              v: np.ndarray) -> tuple[TransitionLaw, ...] | None:
    """The move's laws with end points nearest the deepest ones keeping every input within bound from
    every state in `starts`, or None when SLSQP finds none (checked exactly, not trusted)."""
    N = len(laws)
    y0 = np.stack([law.y for law in laws])
    n = y0.shape[1]
    balls = [ab.ball(law.agent, law.cell, law.neighbour_cells) for law in laws]
    P = np.stack([b[0] for b in balls])
    R = np.array([b[1] for b in balls], dtype=float)
    boxes = [ab.cells.box(law.target) for law in laws]
    depth = np.array([max(law.target_margin, 0.0) / 2 for law in laws])
    lo = np.stack([b[0] for b in boxes]) + depth[:, None]
    hi = np.stack([b[1] for b in boxes]) - depth[:, None]
    cap = (v * (1 - SLACK)) ** 2
    R_fit = R * (1 - SLACK)
    eye = np.eye(N)

    scale = float(np.max(hi - lo + 2 * depth[:, None]))           # a cell's width: z = (y − y0) / scale

    def cons(z: np.ndarray) -> np.ndarray:
        y = y0 + scale * z.reshape(N, n)
        out = [1 - np.sum((y - P) ** 2, axis=1) / R_fit ** 2]
        for x in starts:
            vel = (y - x) / dt
            out.append(1 - np.sum((vel + lap @ x) ** 2, axis=1) / cap)
            out.append(1 - np.sum((vel + lap @ y) ** 2, axis=1) / cap)
        return np.concatenate(out)

    def jac(z: np.ndarray) -> np.ndarray:
        y = y0 + scale * z.reshape(N, n)
        blocks = [(-2 * scale * (y - P) / R_fit[:, None] ** 2)[:, None, :] * eye[:, :, None]]   # (row i, agent j, axis)
        for x in starts:
            vel = (y - x) / dt
            a = vel + lap @ x
            b = vel + lap @ y
            blocks.append((-2 * scale * a / (dt * cap[:, None]))[:, None, :] * eye[:, :, None])
            blocks.append((-2 * scale * b / cap[:, None])[:, None, :] * (eye / dt + lap)[:, :, None])
        return np.concatenate(blocks).reshape(-1, N * n)

    res = minimize(lambda z: float(z @ z), np.zeros(N * n), jac=lambda z: 2 * z, method="SLSQP",
                   bounds=list(zip(((lo - y0) / scale).ravel(), ((hi - y0) / scale).ravel())),
                   constraints=[{"type": "ineq", "fun": cons, "jac": jac}], options={"maxiter": 100, "ftol": 1e-8})
    y = np.clip(y0 + scale * res.x.reshape(N, n), lo, hi)
    if np.any(np.linalg.norm(y - P, axis=1) > R) or any(
            np.any(step_input_peaks(lap, dt, x, y) > v * (1 - SLACK / 2)) for x in starts):
        return None
    fitted = tuple(transition_law(ab, law.agent, law.cell, law.neighbour_cells, law.target, y[i])
                   for i, law in enumerate(laws))
    return fitted if all(law.reachable for law in fitted) else None
