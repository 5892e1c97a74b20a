"""Per-agent and product WTSs: successor sets, reachability, feedback laws, input bounds, CLI."""
from __future__ import annotations

import itertools
import json
import math
from importlib import resources

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import mitlkit
from mitlkit.abstraction import Abstraction, cell_name
from mitlkit.cli import main
from mitlkit.scenario import scenario_from_dict
from mitlkit.systems.wts import WTS, TransitionSystem


def bundled(name: str) -> str:
    with resources.as_file(resources.files("mitlkit.examples").joinpath(name)) as p:
        return str(p)


@pytest.fixture(scope="module")
def tiny():
    return mitlkit.load_scenario(bundled("tiny.toml"))


@pytest.fixture(scope="module")
def ab(tiny):
    return Abstraction(tiny)


def brute_successors(ab, i, cell, nbs):
    """Geometric definition, cell by cell in plain Python: int(S_l) ∩ B(c + δt f(c), λ v_i δt) ≠ ∅."""
    c = ab.cells.centres
    f = [sum(c[j][k] - c[cell][k] for j in nbs) for k in range(ab.cells.dimension)]
    p = [c[cell][k] + float(ab.dt) * f[k] for k in range(len(f))]
    r = ab.scenario.lam * ab.scenario.speeds[i] * float(ab.dt)
    out = []
    for l in range(len(ab.cells)):
        lo, hi = ab.cells.lower[l], ab.cells.upper[l]
        d2 = sum(max(lo[k] - p[k], 0.0, p[k] - hi[k]) ** 2 for k in range(len(p)))
        if d2 < r * r:
            out.append(l)
    return tuple(out)


def test_interface_basics(ab, tiny):
    assert ab.N == 3 and ab.neighbours(1) == (0, 2)
    init = ab.initial_configuration()
    for i, a in enumerate(tiny.agents):
        lo, hi = ab.cells.box(init[i])
        assert np.all(lo <= a.position) and np.all(np.asarray(a.position) <= hi)
        assert ab.initial_cell(i) == init[i]
    assert ab.configuration(1, init) == (init[1], (init[0], init[2]))
    p_cell = int(ab.cells.cells_of("p")[0])
    assert ab.label(0, p_cell) == {"p"} and ab.label(1, p_cell) == frozenset()


def test_successors_match_brute_force_on_random_configurations(ab):
    rng = np.random.default_rng(5)
    ncell = len(ab.cells)
    for _ in range(60):
        i = int(rng.integers(ab.N))
        cell = int(rng.integers(ncell))
        nbs = tuple(int(x) for x in rng.integers(ncell, size=len(ab.neighbours(i))))
        got = ab.successors_under(i, cell, nbs)
        assert got == brute_successors(ab, i, cell, nbs)
        assert ab.successors_batch(i, np.array([[cell, *nbs]]))[0] == got
        # the successors depend on the neighbours' cells, not their order
        assert ab.successors_under(i, cell, nbs[::-1]) == got
    with pytest.raises(ValueError):
        ab.successors_under(1, 0, (0,))


def test_product_wts_successors_and_labels(ab):
    T = ab.product_wts()
    assert isinstance(T, TransitionSystem)
    (init,) = T.initial_states()
    succ = list(T.successors(init))
    lists = [ab.successors_under(i, *ab.configuration(i, init)) for i in range(ab.N)]
    assert sorted(t for _, t, _ in succ) == sorted(itertools.product(*lists))
    assert all(w == ab.dt for _, _, w in succ)
    state = (int(ab.cells.cells_of("p")[0]), int(ab.cells.cells_of("q")[0]), int(ab.cells.cells_of("p")[0]))
    assert T.label(state) == {"p", "q"}


def test_vectorized_reachability_equals_plain_bfs(ab):
    T = ab.product_wts()
    layer = set(T.initial_states())
    seen = set(layer)
    expected = []
    for _ in range(3):
        layer = {t for s in layer for _, t, _ in T.successors(s)}
        seen |= layer
        expected.append((len(layer), len(seen)))
    r = ab.reachable_by_step(3, chunk=37)
    assert [(s.states, s.cumulative) for s in r.steps] == expected
    assert expected[-1][0] > 100


def test_joint_mode_blocks_ill_posed_configurations(tiny):
    d = _tiny_dict(v_max=3.0, well_posedness="joint")
    sc = scenario_from_dict(d)
    ab = Abstraction(sc)
    T = ab.product_wts()
    rng = np.random.default_rng(6)
    blocked = passed = 0
    for _ in range(100):
        s = tuple(int(x) for x in rng.integers(len(ab.cells), size=3))
        ok = bool(np.all(ab.joint_input_bound_margins(s) >= 0))
        succ = list(T.successors(s))
        if ok:
            passed += 1
            assert succ
        else:
            blocked += 1
            assert succ == []
    assert blocked and passed
    r = ab.reachable_by_step(2)
    rep = Abstraction(sc, well_posedness="report").reachable_by_step(2)
    assert r.steps[-1].states <= rep.steps[-1].states


def test_agent_mode_drops_transitions_failing_the_agent_check(tiny):
    ab = Abstraction(tiny, well_posedness="agent")
    init = ab.initial_configuration()
    assert ab.input_bound_margin(0, *ab.configuration(0, init)) < 0
    assert ab.successors_under(0, *ab.configuration(0, init)) == ()
    assert ab.geometric_successors(0, *ab.configuration(0, init))


def _tiny_dict(**changes):
    from mitlkit.datafiles import tomllib

    d = tomllib.loads(resources.files("mitlkit.examples").joinpath("tiny.toml").read_text(encoding="utf-8"))
    d.update(changes)
    return d


def _corners_and_samples(lo, hi, rng, k):
    corners = np.array(list(itertools.product(*zip(lo, hi))), dtype=float)
    return np.vstack([corners, lo + rng.uniform(size=(k, len(lo))) * (hi - lo)])


def _max_input_norm(ab, laws, starts, sol):
    worst = 0.0
    for t_idx in range(sol.y.shape[1]):
        x = sol.y[:, t_idx].reshape(ab.N, -1)
        for i in range(ab.N):
            nb = [x[j] for j in ab.neighbours(i)]
            worst = max(worst, float(np.linalg.norm(laws[i].input(starts[i], x[i], np.array(nb)))))
    return worst


def test_closed_loop_lands_in_target_cells_within_input_bound(ab):
    """All agents apply their transition feedback from corners and random points of their cells."""
    rng = np.random.default_rng(7)
    T = ab.product_wts()
    lap = ab.graph.laplacian
    dt = float(ab.dt)
    states = [ab.initial_configuration()]
    checked = 0
    while states and checked < 12:
        s = states.pop(0)
        margins = ab.joint_input_bound_margins(s)
        succ = [t for _, t, _ in T.successors(s)]
        states.extend(succ[:: max(1, len(succ) // 3)][:3])
        if np.any(margins < 0):
            continue
        for target in [succ[int(k)] for k in rng.integers(len(succ), size=2)]:
            laws = [ab.transition_law(i, *ab.configuration(i, s), target[i]) for i in range(ab.N)]
            pts = [_corners_and_samples(*ab.cells.box(s[i]), rng, 3) for i in range(ab.N)]
            for trial in range(4):
                starts = np.array([p[int(rng.integers(len(p)))] if trial else p[0] for p in pts])

                def rhs(t, y, starts=starts, laws=laws):
                    x = y.reshape(ab.N, -1)
                    f = -(lap @ x)
                    v = [laws[i].input(starts[i], x[i], x[list(ab.neighbours(i))]) for i in range(ab.N)]
                    return (f + np.array(v)).ravel()

                sol = solve_ivp(rhs, (0, dt), starts.ravel(), rtol=1e-10, atol=1e-12,
                                t_eval=np.linspace(0, dt, 21))
                end = sol.y[:, -1].reshape(ab.N, -1)
                for i in range(ab.N):
                    assert np.allclose(end[i], laws[i].y, atol=1e-7)
                    assert int(ab.cells.locate(end[i])[0]) == target[i] or np.all(
                        (ab.cells.lower[target[i]] < end[i]) & (end[i] < ab.cells.upper[target[i]]))
                    lo, hi = ab.cells.box(target[i])
                    assert np.all((lo < end[i]) & (end[i] < hi))
                assert _max_input_norm(ab, laws, starts, sol) <= ab.scenario.v_max * (1 + 1e-9)
            checked += 1
    assert checked >= 5


def test_agent_check_certifies_against_arbitrary_neighbour_inputs():
    """Where the agent check (docs/abstraction.md, "When is ‖v_i‖ ≤ v_max? Two checks") holds, neighbours with any ||v_j|| ≤ v_max cannot break it."""
    d = {"dimension": 2, "v_max": 10.0, "lambda": 0.2, "d_max": 0.02, "dt": 0.05, "horizon": 2,
         "workspace": {"lower": [0, 0], "upper": [2, 2]},
         "agents": [{"name": "a", "position": [0.5, 0.5], "services": ["p"], "formula": "F p"},
                    {"name": "b", "position": [1.0, 0.8], "services": ["q"], "formula": "F q"}],
         "services": {"p": {"lower": [0, 0], "upper": [0.2, 0.2]}, "q": {"lower": [1, 1], "upper": [2, 2]}},
         "graph": {"edges": [["a", "b"]]}}
    ab = Abstraction(scenario_from_dict(d))
    assert ab.conditions.M >= ab.graph.K2 * 10.0
    rng = np.random.default_rng(8)
    init = ab.initial_configuration()
    dt = float(ab.dt)
    checked = 0
    for cell_b in [init[1], init[1] + 3, init[1] - 250]:
        conf = (init[0], (cell_b,))
        assert ab.input_bound_margin(0, *conf) >= 0
        targets = ab.successors_under(0, *conf)
        assert len(targets) > 3
        for target in [targets[0], targets[len(targets) // 2], targets[-1]]:
            law = ab.transition_law(0, *conf, target)
            for trial in range(3):
                x0a = _corners_and_samples(*ab.cells.box(init[0]), rng, 2)[trial * 2]
                x0b = _corners_and_samples(*ab.cells.box(cell_b), rng, 2)[int(rng.integers(6))]
                w = rng.normal(size=(3, 2))
                w /= np.linalg.norm(w, axis=1, keepdims=True)

                def vb(t):  # an arbitrary bounded input of the neighbour
                    k = min(int(3 * t / dt), 2)
                    return 10.0 * w[k] * math.cos(40 * t)

                def rhs(t, y):
                    xa, xb = y[:2], y[2:]
                    va = law.input(x0a, xa, np.array([xb]))
                    return np.concatenate([(xb - xa) + va, (xa - xb) + vb(t)])

                sol = solve_ivp(rhs, (0, dt), np.concatenate([x0a, x0b]), rtol=1e-9, atol=1e-11,
                                t_eval=np.linspace(0, dt, 21), max_step=dt / 20)
                end = sol.y[:2, -1]
                lo, hi = ab.cells.box(target)
                assert np.allclose(end, law.y, atol=1e-7) and np.all((lo < end) & (end < hi))
                for k in range(sol.y.shape[1]):
                    xa, xb = sol.y[:2, k], sol.y[2:, k]
                    assert np.linalg.norm(law.input(x0a, xa, np.array([xb]))) <= 10.0
                checked += 1
    assert checked >= 9


def test_agent_wts_projection_and_explicit_export(ab):
    a0 = ab.agent_wts(0, 2)
    assert isinstance(a0, TransitionSystem)
    init = ab.initial_configuration()
    succ = a0.successors(init[0])
    assert succ and all(w == ab.dt and act[0] == init[0] and len(act) == 2 for act, _, w in succ)
    cell, nbs = ab.configuration(0, init)
    assert (cell, *nbs) in a0.configurations(cell)
    assert {t for act, t, _ in succ if act == (cell, *nbs)} == set(ab.successors_under(0, cell, nbs))
    for act in a0.configurations(cell):
        assert {t for a, t, _ in succ if a == act} == set(ab.successors_under(0, act[0], act[1:]))
    w = a0.to_wts()
    assert isinstance(w, WTS)
    assert w.initial == {cell_name(init[0])}
    assert all(s.startswith("c") for s in w.states)
    assert any(t.action == "horizon" for t in w.transitions)
    assert all(t.action == "horizon" or t.action.startswith("(c") for t in w.transitions)
    assert WTS.from_json(json.loads(json.dumps(w.to_json()))) == w


def test_cli_report_json(capsys):
    assert main(["abstract", bundled("tiny.toml"), "--report", "--json", "--steps", "2"]) == 0
    rep = json.loads(capsys.readouterr().out)
    for key in ("lambda2", "lambda_max", "norm_Dt", "K2", "R_bar_min", "M", "L1", "L2", "L", "dmax_max",
                "dt_range", "paper_conditions_hold"):
        assert key in rep
    assert rep["lambda2"] == pytest.approx(1) and rep["K2"] == pytest.approx(12)
    assert rep["paper_conditions_hold"] is False
    assert [s["step"] for s in rep["reachability"]["steps"]] == [1, 2]


def test_cli_text_and_errors(capsys, tmp_path):
    assert main(["abstract", bundled("tiny.toml"), "--report", "--steps", "1"]) == 0
    out = capsys.readouterr().out
    assert "paper conditions hold: NO" in out and "L1 = 1.41421" in out
    bad = tmp_path / "bad.toml"
    bad.write_text(resources.files("mitlkit.examples").joinpath("tiny.toml").read_text(encoding="utf-8")
                   .replace("lambda = 0.2", "lambda = 1.5"), encoding="utf-8")
    assert main(["abstract", str(bad)]) == 2
    err = capsys.readouterr().err
    assert f"{bad}: lambda" in err and len(err.strip().splitlines()) == 1
    assert main(["abstract", bundled("tiny.toml"), "--to", "json"]) == 2


def test_cli_export_json(tmp_path, capsys):
    assert main(["abstract", bundled("tiny.toml"), "--steps", "1", "--to", "json", "-o", str(tmp_path)]) == 0
    files = sorted(p.name for p in tmp_path.iterdir())
    assert len(files) == 3 and all(f.startswith("tiny_a") for f in files)


def test_joint_vmax_needed_is_the_threshold(tiny):
    from dataclasses import replace

    ab = Abstraction(tiny)
    init = ab.initial_configuration()
    v = ab.joint_vmax_needed(init)
    assert 0 < v < tiny.v_max
    assert Abstraction(replace(tiny, v_max=v * 0.999)).joint_input_bound_margins(init).min() < 0
    assert Abstraction(replace(tiny, v_max=v * 1.001)).joint_input_bound_margins(init).min() >= 0


def test_reachability_counts_ill_posed_states_of_each_layer(tiny):
    from dataclasses import replace

    ab = Abstraction(replace(tiny, v_max=3.0), well_posedness="report")
    r = ab.reachable_by_step(2)
    T = ab.product_wts()
    layer = set(T.initial_states())
    for s in r.steps:
        layer = {t for st in layer for _, t, _ in T.successors(st)}
        bad = sum(bool(np.any(ab.joint_input_bound_margins(x) < 0)) for x in layer)
        assert s.joint_ill_posed == bad
    assert r.steps[-1].joint_ill_posed > 0
    kinds = {e["check"] for e in r.failing_examples}
    assert kinds == {"agent", "joint"}
    for e in r.failing_examples:
        conf = e["configuration"]
        i = [a.name for a in tiny.agents].index(e["agent"])
        if e["check"] == "joint":
            assert ab.joint_input_bound_margins(conf)[i] == pytest.approx(e["margin"]) and e["margin"] < 0
        else:
            assert ab.input_bound_margin(i, conf[0], conf[1:]) == pytest.approx(e["margin"]) and e["margin"] < 0


def test_joint_bound_dominates_simulated_inputs_on_random_configurations(tiny):
    """max_t ||v_i(t)|| ≤ v_max − margin_i (the joint bound) on random, also ill-posed, configurations."""
    from dataclasses import replace

    ab = Abstraction(replace(tiny, v_max=3.0), well_posedness="report")
    lap = ab.graph.laplacian
    dt = float(ab.dt)
    rng = np.random.default_rng(9)
    ncell = len(ab.cells)
    tight = 0.0
    for _ in range(25):
        s = tuple(int(x) for x in rng.integers(ncell, size=ab.N))
        succ = [ab.successors_under(i, *ab.configuration(i, s)) for i in range(ab.N)]
        if not all(succ):
            continue
        target = [l[int(rng.integers(len(l)))] for l in succ]
        laws = [ab.transition_law(i, *ab.configuration(i, s), target[i]) for i in range(ab.N)]
        bound = ab.scenario.v_max - ab.joint_input_bound_margins(s)
        pts = [_corners_and_samples(*ab.cells.box(s[i]), rng, 2) for i in range(ab.N)]
        starts = np.array([p[int(rng.integers(len(p)))] for p in pts])

        def rhs(t, y, starts=starts, laws=laws):
            x = y.reshape(ab.N, -1)
            v = [laws[i].input(starts[i], x[i], x[list(ab.neighbours(i))]) for i in range(ab.N)]
            return (-(lap @ x) + np.array(v)).ravel()

        sol = solve_ivp(rhs, (0, dt), starts.ravel(), rtol=1e-10, atol=1e-12, t_eval=np.linspace(0, dt, 11))
        for k in range(sol.y.shape[1]):
            x = sol.y[:, k].reshape(ab.N, -1)
            for i in range(ab.N):
                v = np.linalg.norm(laws[i].input(starts[i], x[i], x[list(ab.neighbours(i))]))
                assert v <= bound[i] + 1e-9
                tight = max(tight, v / bound[i])
    assert tight > 0.3  # the bound is not vacuous


@pytest.mark.parametrize("n", [1, 3])
def test_single_agent_and_other_dimensions(n):
    d = {"dimension": n, "v_max": 2.0, "lambda": 0.5, "d_max": 0.3, "dt": 0.1, "horizon": 2,
         "workspace": {"lower": [0] * n, "upper": [1] * n},
         "agents": [{"name": "solo", "position": [0.5] * n, "services": ["p"], "formula": "F[0,1] p"}],
         "services": {"p": {"lower": [0] * n, "upper": [0.2] * n}}, "graph": {"edges": []}}
    ab = Abstraction(scenario_from_dict(d))
    init = ab.initial_cell(0)
    succ = ab.successors_under(0, init, ())
    assert succ == brute_successors(ab, 0, init, ()) and init in succ
    r = ab.reachable_by_step(2)
    assert r.steps[0].states == len(succ)
    assert ab.conditions.paper_conditions_hold == (ab.conditions.dt_range[0] <= 0.1)
    assert ab.joint_input_bound_margins((init,)).shape == (1,)
