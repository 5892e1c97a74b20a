"""Graph constants of the consensus dynamics and the paper's bounds (Thm. 1, eqs. (dmax), (deltat)).

Dynamics (paper eq. (1)): ẋ_i = f_i(x_i, x_J) + v_i with f_i = −Σ_{j∈N(i)} (x_i − x_j), ||v_i|| ≤ v_max.

Constants, for an undirected connected graph with incidence matrix D (N × |E|; the paper calls it
the "adjacency matrix" in Thm. 1, but x̃ = (Dᵀ ⊗ I_n) x makes it the incidence matrix):
  Laplacian L = D Dᵀ, λ2 (algebraic connectivity), λmax, ||Dᵀ|| = sqrt(λmax),
  K2 = 2 √N (N−1) ||Dᵀ|| / λ2², Theorem 1: R̄ > K2 v_max,
  M: bound of ||f_i|| on 𝒳 = {||x̃|| ≤ R̄}. The paper (App. "Sufficient Conditions", (C1)) takes
     M = R̄ via Σ_edges ||x_i − x_j|| ≤ R̄, which is false (e.g. P3 with x = (0, 1, 0): ||x̃|| = √2,
     ||f_2|| = 2). The correct, tight bound is M = √(max_i N_i) · R̄ (Cauchy–Schwarz on the N_i terms).
  L1 = max_i √N_i (C2), L2 = max_i N_i (C3), L = max_i (3 L2 + 4 L1 √N_i).
  (dmax): d_max ≤ (1−λ)² v_max² / (4 M L); (deltat): δt between the roots of
     M L δt² − (1−λ) v_max δt + d_max = 0, i.e. d_max/δt + M L δt ≤ (1−λ) v_max.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np


@dataclass(frozen=True)
class GraphConstants:
    """Spectral constants of the communication graph of `N` agents with `edges` (0-based pairs)."""

    N: int
    edges: tuple[tuple[int, int], ...]

    @cached_property
    def incidence(self) -> np.ndarray:
        """D(G): column e = (a, b) has +1 at a and −1 at b (orientation is irrelevant)."""
        D = np.zeros((self.N, len(self.edges)))
        for e, (a, b) in enumerate(self.edges):
            D[a, e] = 1.0
            D[b, e] = -1.0
        return D

    @cached_property
    def laplacian(self) -> np.ndarray:
        D = self.incidence
        return D @ D.T

    @cached_property
    def eigenvalues(self) -> np.ndarray:
        """Laplacian eigenvalues in increasing order (the first is 0)."""
        return np.clip(np.linalg.eigvalsh(self.laplacian), 0.0, None)

    @property
    def lambda2(self) -> float:
        """Algebraic connectivity (0 for a single agent, which has no coupling)."""
        return float(self.eigenvalues[1]) if self.N > 1 else 0.0

    @property
    def lambda_max(self) -> float:
        return float(self.eigenvalues[-1])

    @property
    def norm_Dt(self) -> float:
        """Spectral norm ||Dᵀ|| = sqrt(λmax(D Dᵀ))."""
        return float(np.linalg.norm(self.incidence.T, 2)) if self.edges else 0.0

    @cached_property
    def degrees(self) -> tuple[int, ...]:
        """N_i, the number of neighbours of each agent."""
        deg = [0] * self.N
        for a, b in self.edges:
            deg[a] += 1
            deg[b] += 1
        return tuple(deg)

    @property
    def K2(self) -> float:
        """K2 = 2 √N (N−1) ||Dᵀ|| / λ2² (0 for one agent: no coupling, no drift)."""
        if self.N < 2:
            return 0.0
        return 2.0 * math.sqrt(self.N) * (self.N - 1) * self.norm_Dt / self.lambda2 ** 2

    @property
    def L1(self) -> float:
        """(C2) Lipschitz constant in the neighbours' states: max_i √N_i."""
        return max(math.sqrt(d) for d in self.degrees)

    @property
    def L2(self) -> float:
        """(C3) Lipschitz constant in the agent's own state: max_i N_i."""
        return float(max(self.degrees))

    @property
    def L(self) -> float:
        """L = max_i (3 L2 + 4 L1 √N_i)."""
        return max(3 * self.L2 + 4 * self.L1 * math.sqrt(d) for d in self.degrees)

    def exact_spectrum(self) -> list[str]:
        """Laplacian eigenvalues as exact sympy expressions (strings), for small graphs (N ≤ 8)."""
        import sympy

        if self.N > 8:
            return [repr(float(x)) for x in self.eigenvalues]
        m = sympy.zeros(self.N, self.N)
        for a, b in self.edges:
            m[a, a] += 1
            m[b, b] += 1
            m[a, b] -= 1
            m[b, a] -= 1
        vals: list = []
        for val, mult in m.eigenvals().items():
            vals.extend([sympy.nsimplify(sympy.simplify(val))] * mult)
        vals.sort(key=lambda e: float(sympy.re(sympy.N(e))))
        return [str(v) for v in vals]


def coupling(laplacian: np.ndarray, x: np.ndarray) -> np.ndarray:
    """f(x) = −(L ⊗ I_n) x for positions x of shape (..., N, n): f_i = −Σ_j (x_i − x_j)."""
    return -(laplacian @ x)


def relative_norm(edges, x: np.ndarray) -> float:
    """||x̃|| = ||(Dᵀ ⊗ I_n) x||, the edge-difference norm of Theorem 1."""
    return float(math.sqrt(sum(float(np.sum((x[a] - x[b]) ** 2)) for a, b in edges)))


@dataclass(frozen=True)
class Conditions:
    """Theorem 1 and eqs. (dmax), (deltat) evaluated for one scenario, with what would satisfy them."""

    R_bar_min: float          # K2 v_max (R̄ must exceed it)
    R_bar: float              # the R̄ used (scenario's, or max(K2 v_max, ||x̃(0)||))
    x_tilde0: float           # ||x̃(0)||
    R_bar_ok: bool            # R̄ > K2 v_max and ||x̃(0)|| ≤ R̄ (true for the default: its infimum)
    M: float                  # √(max N_i) R̄ (corrected (C1))
    M_paper: float            # R̄ (the paper's (C1))
    dmax_max: float           # (dmax) with the corrected M
    dt_range: tuple[float, float] | None   # (deltat) with the corrected M; None if empty
    dmax_ok: bool
    dt_ok: bool
    dmax_max_paper: float     # the same with the paper's M
    dt_range_paper: tuple[float, float] | None
    dt_max_any_vmax: float    # (1−λ)/(√(max N_i) K2 L): no v_max admits a larger δt
    largest_dt_for_dmax: float | None
    smallest_dt_for_dmax: float | None
    largest_dmax_for_dt: float | None
    smallest_vmax_for_dmax_dt: float | None

    @property
    def paper_conditions_hold(self) -> bool:
        return self.R_bar_ok and self.dmax_ok and self.dt_ok


def dt_interval(d_max: float, v_max: float, lam: float, ML: float) -> tuple[float, float] | None:
    """The δt-range of (deltat): {δt > 0 : d/δt + ML δt ≤ (1−λ) v}, or None when it is empty."""
    a = (1 - lam) * v_max
    if ML == 0:
        return (d_max / a, math.inf)
    disc = a * a - 4 * ML * d_max
    if disc < 0:
        return None
    r = math.sqrt(disc)
    return ((a - r) / (2 * ML), (a + r) / (2 * ML))


def conditions(g: GraphConstants, v_max: float, lam: float, d_max: float, dt: float,
               x0: np.ndarray, R_bar: float | None = None, v_min: float | None = None) -> Conditions:
    """Evaluate Theorem 1 and (dmax)/(deltat) at (d_max, δt) and compute admissible alternatives.

    Heterogeneous speeds (docs/abstraction.md): `v_max` is v̄ = max_i v_max_i (R̄ > K2 v̄, hence M),
    `v_min` = min_i v_max_i (default v̄) the input budget (1−λ) v of (dmax)/(deltat), which every
    agent must meet; the "any v_max"/"smallest v_max" figures scale all speeds together (v̄ reported).
    """
    v_lo = v_max if v_min is None else v_min
    ratio = v_lo / v_max                # ≤ 1: the slowest agent's share of v̄
    k2v = g.K2 * v_max
    xt0 = relative_norm(g.edges, x0)
    rb = R_bar if R_bar is not None else max(k2v, xt0)
    # the default R̄ stands for the infimum of the admissible R̄ > K2 v_max (constants reported there)
    rb_ok = True if R_bar is None else ((rb > k2v or g.N < 2) and xt0 <= rb + 1e-12)
    sq = math.sqrt(max(g.degrees)) if g.N > 1 else 0.0
    M = sq * rb
    L = g.L if g.N > 1 else 0.0
    tol = 1e-12

    def dmax_bound(m: float) -> float:
        return math.inf if m * L == 0 else (1 - lam) ** 2 * v_lo ** 2 / (4 * m * L)

    rng = dt_interval(d_max, v_lo, lam, M * L)
    rng_p = dt_interval(d_max, v_lo, lam, rb * L)
    dmax_max = dmax_bound(M)
    dt_ok = rng is not None and rng[0] * (1 - tol) <= dt <= rng[1] * (1 + tol)
    # no v_max makes a larger δt admissible: M ≥ √(max N_i) K2 v̄ ⇒ M L δt ≤ (1−λ) v_min = (1−λ) ratio v̄
    # needs this
    c = sq * g.K2 * L
    dt_cap = math.inf if c == 0 else (1 - lam) * ratio / c
    largest_dmax_dt = dt * ((1 - lam) * v_lo - M * L * dt)
    # smallest v̄ (speeds scaled together) with the default R̄ = max(K2 v̄, ||x̃(0)||), so M ≥ √(max N_i)
    # K2 v̄ and M ≥ √(max N_i) ||x̃(0)||: d/δt + M L δt ≤ (1−λ) ratio v̄ needs both
    #   v̄ ≥ d / (δt ((1−λ) ratio − c δt))   and   v̄ ≥ (d/δt + √(max N_i) ||x̃(0)|| L δt) / ((1−λ) ratio)
    denom = dt * ((1 - lam) * ratio - c * dt)
    vmin = None
    if denom > 0:
        vmin = max(d_max / denom, (d_max / dt + sq * xt0 * L * dt) / ((1 - lam) * ratio))
    return Conditions(
        R_bar_min=k2v, R_bar=rb, x_tilde0=xt0, R_bar_ok=rb_ok, M=M, M_paper=rb,
        dmax_max=dmax_max, dt_range=rng, dmax_ok=d_max <= dmax_max * (1 + tol), dt_ok=dt_ok,
        dmax_max_paper=dmax_bound(rb), dt_range_paper=rng_p, dt_max_any_vmax=dt_cap,
        largest_dt_for_dmax=rng[1] if rng else None, smallest_dt_for_dmax=rng[0] if rng else None,
        largest_dmax_for_dt=largest_dmax_dt if largest_dmax_dt > 0 else None,
        smallest_vmax_for_dmax_dt=vmin,
    )
