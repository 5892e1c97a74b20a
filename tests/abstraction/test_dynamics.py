"""Graph constants and the paper's conditions against hand-computed values."""
from __future__ import annotations

import math

import numpy as np
import pytest

from mitlkit.abstraction.dynamics import GraphConstants, conditions, coupling, dt_interval, relative_norm

P3 = GraphConstants(3, ((0, 1), (1, 2)))
P4 = GraphConstants(4, ((0, 1), (1, 2), (2, 3)))


def test_path3_constants():
    assert np.allclose(P3.laplacian, [[1, -1, 0], [-1, 2, -1], [0, -1, 1]])
    assert np.allclose(P3.eigenvalues, [0, 1, 3])
    assert P3.exact_spectrum() == ["0", "1", "3"]
    assert P3.lambda2 == pytest.approx(1) and P3.lambda_max == pytest.approx(3)
    assert P3.norm_Dt == pytest.approx(math.sqrt(3))
    # K2 = 2 √3 · 2 · √3 / 1 = 12
    assert P3.K2 == pytest.approx(12)
    assert P3.degrees == (1, 2, 1)
    assert P3.L1 == pytest.approx(math.sqrt(2)) and P3.L2 == 2  # the paper's stated L1 = √2, L2 = 2
    assert P3.L == pytest.approx(3 * 2 + 4 * math.sqrt(2) * math.sqrt(2))


def test_path4_constants():
    assert np.allclose(P4.eigenvalues, [0, 2 - math.sqrt(2), 2, 2 + math.sqrt(2)])
    assert P4.exact_spectrum() == ["0", "2 - sqrt(2)", "2", "sqrt(2) + 2"]
    assert P4.norm_Dt == pytest.approx(math.sqrt(2 + math.sqrt(2)))
    k2 = 2 * 2 * 3 * math.sqrt(2 + math.sqrt(2)) / (2 - math.sqrt(2)) ** 2
    assert P4.K2 == pytest.approx(k2)
    assert P4.L == pytest.approx(14)


def test_incidence_gives_laplacian_and_relative_state():
    x = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, -1.0]])
    D = P3.incidence
    assert np.allclose(D @ D.T, P3.laplacian)
    xt = (np.kron(D.T, np.eye(2)) @ x.ravel())
    assert relative_norm(P3.edges, x) == pytest.approx(np.linalg.norm(xt))
    f = coupling(P3.laplacian, x)
    assert np.allclose(f[1], -((x[1] - x[0]) + (x[1] - x[2])))


def test_paper_M_is_not_a_bound_but_corrected_M_is():
    # x = (0, 1, 0) on P3: ||x̃|| = √2 while ||f_2|| = 2 = √(max N_i) ||x̃||
    x = np.array([[0.0], [1.0], [0.0]])
    f = coupling(P3.laplacian, x)
    xt = relative_norm(P3.edges, x)
    assert np.linalg.norm(f[1]) > xt  # the paper's M = R̄ fails at R̄ = ||x̃||
    assert np.linalg.norm(f[1]) == pytest.approx(math.sqrt(2) * xt)
    rng = np.random.default_rng(0)
    for g in (P3, P4):
        for _ in range(300):
            x = rng.normal(size=(g.N, 2)) * rng.uniform(0.1, 10)
            bound = math.sqrt(max(g.degrees)) * relative_norm(g.edges, x)
            assert np.max(np.linalg.norm(coupling(g.laplacian, x), axis=1)) <= bound * (1 + 1e-12)


def test_lipschitz_constants_hold():
    rng = np.random.default_rng(1)
    for g in (P3, P4):
        for _ in range(200):
            x, y = rng.normal(size=(2, g.N, 2))
            i = int(rng.integers(g.N))
            # (C2): vary neighbours only; (C3): vary the agent only
            x2 = x.copy(); x2[i] = y[i]
            y2 = y.copy(); y2[i] = x[i]
            fx = coupling(g.laplacian, x)[i]
            assert np.linalg.norm(fx - coupling(g.laplacian, y2)[i]) <= g.L1 * np.linalg.norm(x - y2) + 1e-12
            assert np.linalg.norm(fx - coupling(g.laplacian, x2)[i]) <= g.L2 * np.linalg.norm(x - x2) + 1e-12


def test_dt_interval_roots():
    lo, hi = dt_interval(0.01, 2.0, 0.2, 50.0)
    a = 0.8 * 2.0
    for t in (lo, hi):
        assert 0.01 / t + 50.0 * t == pytest.approx(a)
    assert dt_interval(1.0, 1.0, 0.5, 50.0) is None
    assert dt_interval(0.1, 1.0, 0.5, 0.0) == (0.2, math.inf)


def test_paper_example_parameters_violate_the_conditions():
    x0 = np.array([[-4, 4], [0, 6], [7, 0]], dtype=float)
    c = conditions(P3, 2.0, 0.14, 0.25, 0.1, x0)
    assert c.R_bar_min == pytest.approx(24) and c.R_bar == pytest.approx(24)
    assert c.M == pytest.approx(24 * math.sqrt(2)) and c.M_paper == pytest.approx(24)
    assert c.dmax_max == pytest.approx(0.86 ** 2 * 4 / (4 * 24 * math.sqrt(2) * 14))
    assert not c.paper_conditions_hold and not c.dmax_ok and c.dt_range is None
    # no v_max admits δt = 0.1: the cap (1−λ)/(√2 K2 L) is independent of v_max
    assert c.dt_max_any_vmax == pytest.approx(0.86 / (math.sqrt(2) * 12 * 14))
    assert c.smallest_vmax_for_dmax_dt is None


def test_conditions_satisfiable_and_suggestions_consistent():
    x0 = np.array([[0, 0], [0.1, 0], [0.2, 0]], dtype=float)
    c = conditions(P3, 1.0, 0.2, 1e-5, 0.5, x0)
    assert not c.dt_ok and c.dmax_ok
    lo, hi = c.smallest_dt_for_dmax, c.largest_dt_for_dmax
    for dt in (lo, (lo + hi) / 2, hi):
        assert conditions(P3, 1.0, 0.2, 1e-5, dt, x0).paper_conditions_hold
    # the smallest v_max for (d, δt) makes the conditions hold there, and slightly less does not
    c2 = conditions(P3, 1.0, 0.2, 1e-5, 1e-3, x0)
    v = c2.smallest_vmax_for_dmax_dt
    assert v is not None
    assert conditions(P3, v * (1 + 1e-9), 0.2, 1e-5, 1e-3, x0).paper_conditions_hold
    assert not conditions(P3, v * 0.99, 0.2, 1e-5, 1e-3, x0).paper_conditions_hold
    d = c2.largest_dmax_for_dt
    assert conditions(P3, 1.0, 0.2, d * (1 - 1e-9), 1e-3, x0).dt_ok
    assert not conditions(P3, 1.0, 0.2, d * 1.01, 1e-3, x0).dt_ok


def test_single_agent_has_no_coupling():
    g = GraphConstants(1, ())
    assert g.K2 == 0 and g.lambda2 == 0
    c = conditions(g, 1.0, 0.5, 0.1, 0.5, np.zeros((1, 2)))
    assert c.dt_range == (0.2, math.inf) and c.paper_conditions_hold
