"""Reports of an abstraction: the paper's constants and conditions, and per-step reachability."""
from __future__ import annotations

import math
from typing import Any

from .abstraction import Abstraction, Reachability

# Sec. "Simulation Results" states L1 = √2 and L2 = 2 for both examples (path graphs, max degree 2)
PAPER_STATED = {"L1": math.sqrt(2), "L2": 2.0}

# Tables table1-table2 of the paper: reachable product-WTS states per step (MATLAB, 8 cores)
PAPER_TABLES = {
    ("example1", 0.14): (2, 12, 18, 54, 250, 250, 250, 475, 875, 1100),
    ("example1", 0.21): (24, 235, 1006, 3104, 7983, 12545, 13493, 16078, 23690, 33171),
    ("example2", 0.14): (8, 39, 216, 1610, 3168, 5346, 5808, 10168, 23004, 52877),
    ("example2", 0.21): (24, 208, 6702, 26843, 89817, 133904, 222037, 358941, 644489, 1255547),
}
PAPER_SECONDS = {("example1", 0.14): 11.41, ("example1", 0.21): 514.37,
                 ("example2", 0.14): 609.50, ("example2", 0.21): 26429.0}


def _num(x: float | None) -> float | str | None:
    if x is None:
        return None
    if isinstance(x, float) and math.isinf(x):
        return "inf"
    return float(x)


def constants_report(ab: Abstraction) -> dict[str, Any]:
    """Graph constants, Theorem 1, (dmax), (deltat), and the per-configuration checks at the start."""
    g, c, sc = ab.graph, ab.conditions, ab.scenario
    init = ab.initial_configuration()
    agent_margins = [ab.input_bound_margin(i, *ab.configuration(i, init)) for i in range(ab.N)]
    joint = ab.joint_input_bound_margins(init)
    return {
        "scenario": sc.name,
        "N": ab.N,
        "dimension": sc.dimension,
        "v_max": sc.v_max, "agent_v_max": list(sc.speeds), "lambda": sc.lam, "d_max": sc.d_max, "dt": float(sc.dt), "horizon": sc.horizon,
        "degrees": list(g.degrees),
        "laplacian_eigenvalues": [float(x) for x in g.eigenvalues],
        "laplacian_eigenvalues_exact": g.exact_spectrum(),
        "lambda2": g.lambda2,
        "lambda_max": g.lambda_max,
        "norm_Dt": g.norm_Dt,
        "K2": g.K2,
        "R_bar_min": c.R_bar_min,
        "R_bar": c.R_bar,
        "x_tilde0": c.x_tilde0,
        "R_bar_ok": c.R_bar_ok,
        "M": c.M,
        "M_paper": c.M_paper,
        "L1": g.L1, "L2": g.L2, "L": g.L,
        "paper_stated": {"L1": PAPER_STATED["L1"], "L2": PAPER_STATED["L2"],
                         "L1_agrees": math.isclose(g.L1, PAPER_STATED["L1"]),
                         "L2_agrees": math.isclose(g.L2, PAPER_STATED["L2"])},
        "dmax_max": _num(c.dmax_max),
        "dt_range": None if c.dt_range is None else [_num(c.dt_range[0]), _num(c.dt_range[1])],
        "dmax_ok": c.dmax_ok,
        "dt_ok": c.dt_ok,
        "paper_conditions_hold": c.paper_conditions_hold,
        "with_paper_M": {"dmax_max": _num(c.dmax_max_paper),
                         "dt_range": None if c.dt_range_paper is None else
                         [_num(c.dt_range_paper[0]), _num(c.dt_range_paper[1])]},
        "suggestions": {
            "largest_dt_for_this_dmax": _num(c.largest_dt_for_dmax),
            "smallest_dt_for_this_dmax": _num(c.smallest_dt_for_dmax),
            "largest_dmax_for_this_dt": _num(c.largest_dmax_for_dt),
            "smallest_vmax_for_this_dmax_and_dt": _num(c.smallest_vmax_for_dmax_dt),
            "dt_bound_for_any_vmax": _num(c.dt_max_any_vmax),
        },
        "cells": len(ab.cells),
        "cell_diameter": ab.cells.diameter,
        "ball_radius": list(ab.ball_radii),
        "initial_configuration": list(init),
        "initial_agent_check_margins": agent_margins,
        "initial_joint_check_margins": [float(x) for x in joint],
        "initial_joint_check_vmax": ab.joint_vmax_needed(init),
        "well_posedness": ab.well_posedness,
    }


def reachability_report(r: Reachability, paper: tuple[int, ...] | None = None) -> dict[str, Any]:
    steps = []
    for s in r.steps:
        row = {"step": s.step, "states": s.states, "cumulative": s.cumulative, "seconds": round(s.seconds, 4),
               "joint_ill_posed": s.joint_ill_posed, "agent_ill_posed": s.agent_ill_posed,
               "agent_configurations": s.agent_configurations, "transitions": s.transitions}
        if paper is not None and s.step <= len(paper):
            row["paper_states"] = paper[s.step - 1]
        steps.append(row)
    return {"steps": steps, "abstraction_seconds": round(r.abstraction_seconds, 4),
            "total_seconds": round(r.total_seconds, 4), "failing_examples": list(r.failing_examples)}


def paper_key(ab: Abstraction) -> tuple[str, float] | None:
    """Which paper table row a scenario reproduces (by name prefix and λ), if any."""
    name = ab.scenario.name
    for ex in ("example1", "example2"):
        if name.startswith(ex):
            key = (ex, round(ab.scenario.lam, 2))
            return key if key in PAPER_TABLES else None
    return None


def _f(x: Any) -> str:
    if x is None:
        return "none"
    if isinstance(x, str):
        return x
    if isinstance(x, bool):
        return "yes" if x else "NO"
    if isinstance(x, float):
        return f"{x:.6g}"
    return str(x)



def _dt_range_text(dt_range) -> str:
    """The admissible δt interval of eq. (deltat), or a plain statement that there is none."""
    if not dt_range:
        return "no δt is admissible for this d_max"
    lo, hi = dt_range
    return f"δt ∈ [{_f(lo)}, {_f(hi)}]"

def format_constants(rep: dict[str, Any]) -> str:
    """The constants report as text, saying plainly whether the paper's conditions hold."""
    speeds = rep["agent_v_max"]
    own = "" if len(set(speeds)) == 1 else (f" (per agent {', '.join(_f(v) for v in speeds)}: v̄ = {_f(max(speeds))}, "
                                            f"v̲ = {_f(min(speeds))})")
    radii = rep["ball_radius"]
    lines = [
        f"scenario {rep['scenario']}: N = {rep['N']}, n = {rep['dimension']}, v_max = {_f(rep['v_max'])}{own}, "
        f"λ = {_f(rep['lambda'])}, d_max = {_f(rep['d_max'])}, δt = {_f(rep['dt'])}",
        f"  Laplacian spectrum: {', '.join(rep['laplacian_eigenvalues_exact'])}",
        f"  λ2 = {_f(rep['lambda2'])}, λmax = {_f(rep['lambda_max'])}, ||Dᵀ|| = {_f(rep['norm_Dt'])}, "
        f"K2 = {_f(rep['K2'])}",
        f"  Theorem 1: R̄ > K2 {'v_max' if not own else 'v̄'} = {_f(rep['R_bar_min'])}; using R̄ = {_f(rep['R_bar'])} "
        f"(||x̃(0)|| = {_f(rep['x_tilde0'])}); ok: {_f(rep['R_bar_ok'])}",
        f"  M = √(max N_i) R̄ = {_f(rep['M'])}  (the paper's (C1) says M = R̄ = {_f(rep['M_paper'])}, "
        "which is not a bound of ||f_i||)",
        f"  L1 = {_f(rep['L1'])} (paper states {_f(rep['paper_stated']['L1'])}: "
        f"{'agrees' if rep['paper_stated']['L1_agrees'] else 'differs'}), "
        f"L2 = {_f(rep['L2'])} (paper states {_f(rep['paper_stated']['L2'])}: "
        f"{'agrees' if rep['paper_stated']['L2_agrees'] else 'differs'}), L = {_f(rep['L'])}",
        f"  (dmax): d_max ≤ {_f(rep['dmax_max'])}: {_f(rep['dmax_ok'])}",
        f"  (deltat): {_dt_range_text(rep['dt_range'])}: {_f(rep['dt_ok'])}",
        f"  paper conditions hold: {_f(rep['paper_conditions_hold'])}",
    ]
    if not rep["paper_conditions_hold"]:
        s = rep["suggestions"]
        lines.append("  what would satisfy them:")
        lines.append(f"    δt for this d_max: [{_f(s['smallest_dt_for_this_dmax'])}, {_f(s['largest_dt_for_this_dmax'])}]"
                     if s["largest_dt_for_this_dmax"] is not None else
                     f"    no δt works for d_max = {_f(rep['d_max'])}; (dmax) needs d_max ≤ {_f(rep['dmax_max'])}")
        lines.append(f"    largest d_max for this δt: {_f(s['largest_dmax_for_this_dt'])}")
        lines.append(f"    smallest {'v_max' if not own else 'v̄ (speeds scaled together)'} for this d_max and δt: {_f(s['smallest_vmax_for_this_dmax_and_dt'])}"
                     + ("" if s["smallest_vmax_for_this_dmax_and_dt"] is not None else
                        f" (no v_max: (deltat) forces δt < (1−λ)/(√(max N_i) K2 L) = "
                        f"{_f(s['dt_bound_for_any_vmax'])})"))
    radius = _f(radii[0]) if len(set(radii)) == 1 else "[" + ", ".join(_f(r) for r in radii) + "]"
    lines.append(f"  cells: {rep['cells']} (diameter {_f(rep['cell_diameter'])}); ball radius λ v_max δt = "
                 f"{radius}; well_posedness = {rep['well_posedness']}")
    am = ", ".join(_f(x) for x in rep["initial_agent_check_margins"])
    jm = ", ".join(_f(x) for x in rep["initial_joint_check_margins"])
    lines.append(f"  input-bound margins at the initial configuration (≥ 0 holds): agent check [{am}], "
                 f"joint check [{jm}]; the joint check holds there for v_max ≥ "
                 f"{_f(rep['initial_joint_check_vmax'])}")
    return "\n".join(lines)


def format_reachability(rep: dict[str, Any]) -> str:
    has_paper = any("paper_states" in s for s in rep["steps"])
    head = (f"{'step':>4} {'states':>10} {'cumulative':>11} {'transitions':>15} {'seconds':>9} {'joint ill-posed':>16} "
            f"{'agent ill-posed':>16}")
    if has_paper:
        head += f" {'paper':>10}"
    lines = [head]
    for s in rep["steps"]:
        line = (f"{s['step']:>4} {s['states']:>10} {s['cumulative']:>11} {s['transitions']:>15} {s['seconds']:>9.3f} "
                f"{s['joint_ill_posed']:>16} {s['agent_ill_posed']:>7}/{s['agent_configurations']:<8}")
        if has_paper:
            line += f" {s.get('paper_states', ''):>10}"
        lines.append(line)
    lines.append(f"abstraction {rep['abstraction_seconds']:.3f} s, total {rep['total_seconds']:.3f} s")
    return "\n".join(lines)


def agent_reachable_labels(ab: Abstraction, horizon: int) -> dict[str, list[int]]:
    """For each agent, the steps k ≤ horizon at which one of its services is reachable (projection)."""
    out: dict[str, list[int]] = {}
    for i, a in enumerate(ab.scenario.agents):
        steps = []
        cells = {ab.initial_cell(i)}
        wts = ab.agent_wts(i, horizon)
        for k in range(horizon + 1):
            if any(ab.label(i, c) for c in cells):
                steps.append(k)
            cells = {t for c in cells for _, t, _ in wts.successors(c)}
        out[a.name] = steps
    return out


__all__ = ["constants_report", "reachability_report", "format_constants", "format_reachability",
           "paper_key", "PAPER_TABLES", "PAPER_SECONDS", "agent_reachable_labels"]
