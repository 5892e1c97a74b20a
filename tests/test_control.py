"""Feedback laws, closed-loop simulation and plots (mitlkit.control)."""
from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from mitlkit.abstraction import Abstraction
from mitlkit.control.feedback import (best_target, box_margin, lift_plan, loop_is_physical, make_law, planned_runs,
                                      validate_transitions)
from mitlkit.control.simulate import simulate_plan
from mitlkit.errors import SimulationCheckFailed
from mitlkit.datafiles import read_data
from mitlkit.errors import InputError
from mitlkit.scenario import load_scenario, scenario_from_dict

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
TINY = EXAMPLES / "tiny.toml"


@pytest.fixture(scope="module")
def tiny():
    sc = load_scenario(TINY)
    return sc, Abstraction(sc)


def greedy_plan(ab, steps: int) -> dict:
    """A consistent run of the product WTS built by hand: every agent heads for its region's centre."""
    sc = ab.scenario
    goal = [(np.array(sc.region(a.services[0]).lower) + sc.region(a.services[0]).upper) / 2 for a in sc.agents]
    joint = ab.initial_configuration()
    cells = [[c] for c in joint]
    for _ in range(steps):
        nxt = []
        for i in range(ab.N):
            succ = ab.successors_under(i, *ab.configuration(i, joint))
            assert succ, "the hand-built plan needs successors"
            nxt.append(min(succ, key=lambda c: float(np.linalg.norm(ab.cells.centres[c] - goal[i]))))
        joint = tuple(nxt)
        for i in range(ab.N):
            cells[i].append(joint[i])
    return {"agents": {a.name: {"cells": cells[i], "formula": a.formula_text} for i, a in enumerate(sc.agents)}}


@pytest.fixture(scope="module")
def tiny_plan(tiny):
    return greedy_plan(tiny[1], tiny[0].horizon)


@pytest.fixture(scope="module")
def planner_plan(tiny):
    from mitlkit.synthesis.planner import plan

    sc, ab = tiny
    p = plan(sc, abstraction=ab)
    assert p.found
    return p.to_json()


def far_cell(ab, i, cell, nbs):
    """A cell whose interior misses agent i's reachable ball (the tampered jump)."""
    p, r = ab.ball(cell, nbs)
    d = np.linalg.norm(ab.cells.centres - p, axis=1) - ab.cells.radii
    return int(np.flatnonzero(d > 2 * r)[0])


# -- the feedback law ----------------------------------------------------------------------------
def test_law_reaches_y_from_every_start_whatever_the_neighbours_do(tiny):
    """x_i(δt) = y for start points all over the cell, neighbours moving arbitrarily (paper's claim)."""
    sc, ab = tiny
    rng = np.random.default_rng(1)
    i = 1                                             # a2 has two neighbours
    joint = ab.initial_configuration()
    cell, nbs = ab.configuration(i, joint)
    for target in ab.successors_under(i, cell, nbs):
        law = make_law(ab, i, 0, cell, nbs, target)
        assert law.reachable and law.w_norm <= 1 + 1e-12
        lo, hi = ab.cells.box(target)
        assert box_margin(law.y, lo, hi) == pytest.approx(law.target_margin) and law.target_margin > 0
        for _ in range(4):
            x0 = rng.uniform(*ab.cells.box(cell))
            amp = rng.normal(size=(len(nbs), 2)) * 5
            freq = rng.uniform(5, 60, size=(len(nbs), 1))
            base = np.array([rng.uniform(*ab.cells.box(c)) for c in nbs])

            def x_J(t):                          # arbitrary neighbour motion (not even inside their cells)
                return base + amp * np.sin(freq * t)

            v = law.controller(x0)

            def rhs(t, z):
                x = np.zeros((ab.N, 2))
                x[i] = z
                x[list(ab.neighbours(i))] = x_J(t)
                return -np.sum(z - x_J(t), axis=0) + v(t, x)

            sol = solve_ivp(rhs, (0, law.dt), x0, method="DOP853", rtol=1e-11, atol=1e-13)
            assert np.allclose(sol.y[:, -1], law.y, atol=1e-9)
            assert int(ab.cells.locate(sol.y[:, -1])[0]) == target


def test_law_matches_the_paper_formula(tiny):
    """v_i = f_i(c) − f_i(x) + (c_i − x_i(0))/δt + λ v_max w, and y = c_i + δt f_i(c) + δt λ v_max w."""
    sc, ab = tiny
    cell, nbs = ab.configuration(1, ab.initial_configuration())
    target = ab.successors_under(1, cell, nbs)[0]
    law = make_law(ab, 1, 0, cell, nbs, target)
    c = ab.cells.centres
    f_c = np.sum(c[list(nbs)] - c[cell], axis=0)
    assert np.allclose(law.f_c, f_c)
    assert np.allclose(law.y, c[cell] + law.dt * f_c + law.dt * law.lam_w)
    x0, xi, xJ = np.array([1.3, 1.6]), np.array([1.35, 1.62]), np.array([[1.1, 1.2], [2.3, 1.1]])
    f_x = -((xi - xJ[0]) + (xi - xJ[1]))
    assert np.allclose(law.input(x0, xi, xJ), f_c - f_x + (c[cell] - x0) / law.dt + law.lam_w)
    assert np.allclose(f_x + law.input(x0, xi, xJ), law.velocity(x0))


def test_best_target_maximises_the_margin_over_the_ball():
    rng = np.random.default_rng(3)
    for _ in range(40):
        lo = rng.uniform(-1, 1, 2)
        hi = lo + rng.uniform(0.1, 1, 2)
        p = rng.uniform(-2, 2, 2)
        r = rng.uniform(0.05, 1.5)
        y, m, ok = best_target(p, r, lo, hi)
        assert np.linalg.norm(y - p) <= r * (1 + 1e-12)
        d = float(np.linalg.norm(p - np.clip(p, lo, hi)))
        assert ok == (d < r)
        if not ok:
            assert m <= 0
            continue
        assert m > 0 and m == pytest.approx(box_margin(y, lo, hi))
        u = rng.normal(size=(4000, 2))
        pts = p + r * u / np.linalg.norm(u, axis=1, keepdims=True) * np.sqrt(rng.uniform(0, 1, (4000, 1)))
        inside = np.min(np.minimum(pts - lo, hi - pts), axis=1)      # box margin of the inside points
        assert inside.max() <= m + 1e-9


# -- plan loading and validation -------------------------------------------------------------------
def test_hand_plan_is_consistent_and_lifts(tiny, tiny_plan):
    sc, ab = tiny
    runs = planned_runs(sc, tiny_plan, ncell=len(ab.cells), initial_cells=ab.initial_configuration())
    validate_transitions(ab, runs)
    ctrl = lift_plan(ab, runs)
    assert ctrl.steps == sc.horizon
    assert all(law.reachable and law.target_margin > 0 for row in ctrl.laws for law in row)


@pytest.mark.parametrize("edit, key", [
    (lambda p: p["agents"].pop("a2"), "agents"),
    (lambda p: p["agents"].__setitem__("zz", p["agents"]["a1"]), "agents.zz"),
    (lambda p: p["agents"]["a1"]["cells"].__setitem__(2, 10 ** 6), "agents.a1.cells[2]"),
    (lambda p: p["agents"]["a3"]["cells"].pop(), "agents.a3.cells"),
    (lambda p: p["agents"]["a1"]["cells"].__setitem__(0, 0), "agents.a1.cells[0]"),
    (lambda p: p["agents"]["a1"]["cells"].__setitem__(1, "cell7"), "agents.a1.cells[1]"),
    (lambda p: p["agents"]["a2"].__setitem__("formula", "G p"), "agents.a2.formula"),
    (lambda p: p["agents"]["a2"].__setitem__("times", [0, 1]), "agents.a2.times"),
    (lambda p: p.__setitem__("dt", 0.2), "dt"),
    (lambda p: p.__setitem__("found", False), "found"),
])
def test_plans_not_matching_the_scenario_are_rejected(tiny, tiny_plan, edit, key):
    sc, ab = tiny
    bad = copy.deepcopy(tiny_plan)
    edit(bad)
    with pytest.raises(InputError) as e:
        simulate_plan(sc, bad, abstraction=ab, source="p.json")
    assert e.value.where == f"p.json: {key}"


def test_tampered_jump_is_rejected_by_validation_and_by_the_simulation(tiny, tiny_plan):
    sc, ab = tiny
    bad = copy.deepcopy(tiny_plan)
    k = 2
    cells = bad["agents"]["a1"]["cells"]
    joint = tuple(bad["agents"][a.name]["cells"][k - 1] for a in sc.agents)
    cells[k] = far_cell(ab, 0, *ab.configuration(0, joint))
    with pytest.raises(InputError) as e:
        simulate_plan(sc, bad, abstraction=ab, source="p.json")
    assert e.value.where == f"p.json: agents.a1.cells[{k}]" and "not a successor" in e.value.message
    report = simulate_plan(sc, bad, abstraction=ab, validate=False)
    assert not report.ok
    cell_fail = [c for c in report.failures if c.check == "cell"]
    assert cell_fail and cell_fail[0].agent == "a1" and cell_fail[0].step == k and cell_fail[0].margin < 0
    assert "a1" in cell_fail[0].describe(report.labels) and f"step {k}" in cell_fail[0].describe(report.labels)
    with pytest.raises(SimulationCheckFailed):
        report.raise_on_failure()


# -- simulation ----------------------------------------------------------------------------------
def test_tiny_hand_plan_simulates_and_passes_every_check(tiny, tiny_plan):
    sc, ab = tiny
    report = simulate_plan(sc, tiny_plan, samples=6, abstraction=ab, seed=5)
    assert report.ok, report.summary()
    assert report.samples == 1 + 4 + 6                       # nominal, 2^n corners, K random
    K = report.runs.steps
    assert report.x_k.shape == (report.samples, K + 1, 3, 2)
    assert {c.check for c in report.checks} >= {"cell", "target", "input", "formula"}
    # every agent lands in its planned cell with positive margin, on the law's end point
    for s in range(report.samples):
        for i in range(3):
            for k in range(1, K + 1):
                assert int(ab.cells.locate(report.x_k[s, k, i])[0]) == report.runs.cells[i][k]
                assert np.allclose(report.x_k[s, k, i], report.controller.law(i, k - 1).y, atol=1e-9)
    assert report.v_norm.max() <= sc.v_max
    assert report.worst("input") > 0 and report.worst("cell", from_step=1) > 0
    # the nominal trajectory starts at the scenario's initial positions
    assert np.allclose(report.x[0, 0], [a.position for a in sc.agents])
    json.dumps(report.to_json())


def test_piecewise_controller_and_input_maximum_at_step_ends(tiny, tiny_plan):
    """PlanController.input (the whole plan) reproduces the simulated inputs; ||v|| peaks at step ends."""
    sc, ab = tiny
    report = simulate_plan(sc, tiny_plan, samples=1, abstraction=ab, grid=10)
    ctrl, dt, G = report.controller, float(sc.dt), 11
    assert len(report.t) == report.runs.steps * G
    for s in range(report.samples):
        held = [report.x_k[s, k] for k in range(report.runs.steps + 1)]
        for j in range(len(report.t)):
            k = j // G
            if j % G == G - 1:
                continue                            # the step's end: ctrl.input is right-continuous there
            V = ctrl.input(report.t[j], report.x[s, j], held)
            assert np.allclose(np.linalg.norm(V, axis=-1), report.v_norm[s, j], atol=1e-9)
            assert np.allclose(ctrl.step_input(k, held[k])(report.t[j], report.x[s, j]), V)
        for k in range(report.runs.steps):
            seg = report.v_norm[s, k * G:(k + 1) * G]      # step k, both ends included
            assert np.all(seg.max(axis=0) <= np.maximum(seg[0], seg[-1]) + 1e-9)


def test_planner_plan_simulates_with_its_self_loop(tiny, planner_plan):
    sc, ab = tiny
    runs = planned_runs(sc, planner_plan, ncell=len(ab.cells))
    report = simulate_plan(sc, planner_plan, samples=4, abstraction=ab)
    assert report.ok, report.summary()
    assert report.loop_physical == (planner_plan["loop"]["kind"] == "wts-self-loop") == loop_is_physical(ab, runs)
    if report.loop_physical:
        assert [c for c in report.checks if c.check == "periodic"]
        assert report.runs.steps > report.planned_steps
    for i, a in enumerate(sc.agents):
        w = report.words[0][i]
        assert w.shift > 0 and len(w.prefix) >= report.planned_steps


def test_a_violated_formula_fails_the_formula_check(tiny, tiny_plan):
    sc, ab = tiny
    raw = read_data(TINY)
    raw["agents"][0]["formula"] = "G[0,0.4] !p"                  # a1 enters p within the plan
    sc2 = scenario_from_dict(raw, "tiny2.toml")
    plan = copy.deepcopy(tiny_plan)
    for e in plan["agents"].values():
        e.pop("formula")
    report = simulate_plan(sc2, plan, abstraction=Abstraction(sc2))
    fails = report.failures
    assert fails and {(c.agent, c.check) for c in fails} == {("a1", "formula")}


@pytest.mark.parametrize("name", ["example1_lambda014", "example2_lambda014"])
def test_paper_examples_land_in_their_cells_and_input_excess_is_predicted(name):
    """Paper examples (well_posedness = "report"): cells, targets and formulas hold from every
    sampled start; ||v_i|| > v_max happens only where the abstraction's joint check fails."""
    from mitlkit.synthesis.planner import plan

    sc = load_scenario(EXAMPLES / f"{name}.toml")
    ab = Abstraction(sc)
    p = plan(sc, abstraction=ab)
    assert p.found
    report = simulate_plan(sc, p, samples=6, abstraction=ab)
    assert {c.check for c in report.failures} <= {"input"}, report.summary()
    assert all(c.ok for c in report.checks if c.check == "formula")
    for c in report.failures:
        joint = report.runs.joint(c.step)
        margin = ab.joint_input_bound_margins(joint)[report.agents.index(c.agent)]
        assert margin < 0, f"{c} violates the bound where the joint check holds ({margin})"


# -- plots ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("suffix", [".png", ".svg"])
def test_plots_render_headless(tmp_path, tiny, tiny_plan, suffix):
    import matplotlib.image

    from mitlkit.control.plot import plot_simulation

    sc, ab = tiny
    report = simulate_plan(sc, tiny_plan, samples=2, abstraction=ab)
    out = plot_simulation(sc, report, tmp_path / f"sim{suffix}", abstraction=ab)
    assert out.stat().st_size > 20_000
    if suffix == ".png":
        img = matplotlib.image.imread(out)
        assert img.ndim == 3 and img.shape[0] > 400 and img.shape[1] > 1000
        assert float(img[..., :3].std()) > 0.05             # not a blank canvas
    else:
        text = out.read_text()
        assert text.lstrip().startswith("<?xml") and "<svg" in text and text.count("<path") > 50


def test_plot_rejects_unknown_formats(tmp_path, tiny, tiny_plan):
    from mitlkit.control.plot import plot_simulation

    sc, ab = tiny
    report = simulate_plan(sc, tiny_plan, abstraction=ab)
    with pytest.raises(InputError):
        plot_simulation(sc, report, tmp_path / "sim.jpg", abstraction=ab)
    assert not (tmp_path / "sim.jpg").exists()
