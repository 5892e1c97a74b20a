"""Cell decomposition: diameters, labels, point location, ball queries."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings, strategies as st

from mitlkit.abstraction.cells import TANGENT_MARGIN, GridDecomposition, meets_interior

REGIONS = [("p", (0.13, 0.4), (1.07, 1.3)), ("q", (0.9, -1.0), (2.0, 0.25)), ("r", (-2.5, -1.5), (-2.0, -0.7))]


def grid(d=0.3, regions=REGIONS):
    return GridDecomposition.build((-3.0, -2.0), (3.0, 2.0), d, regions)


def test_diameter_and_cover():
    g = grid()
    assert g.diameter <= 0.3 + 1e-12
    assert np.all(g.radii <= 0.15 + 1e-12)
    area = np.prod(g.upper - g.lower, axis=1).sum()
    assert area == pytest.approx(6.0 * 4.0)
    # ids are consistent with the row-major ravel of the per-axis indices
    for cell in (0, 7, len(g) - 1):
        i, j = g.cell_index(cell)
        assert g.lower[cell][0] == g.breaks[0][i] and g.lower[cell][1] == g.breaks[1][j]


def test_region_boundaries_are_grid_lines_and_labels_are_constant():
    g = grid()
    for _, lo, hi in REGIONS:
        for k in range(2):
            assert np.any(np.isclose(g.breaks[k], lo[k])) and np.any(np.isclose(g.breaks[k], hi[k]))
    rng = np.random.default_rng(2)
    for cell in rng.integers(0, len(g), size=200):
        lo, hi = g.box(int(cell))
        pts = lo + rng.uniform(size=(20, 2)) * (hi - lo)
        for name, rlo, rhi in REGIONS:
            inside = np.all((pts >= rlo) & (pts <= rhi), axis=1)
            assert np.all(inside) or not np.any(inside)
            assert (name in g.labels(int(cell))) == bool(inside[0])
    assert len(g.cells_of("p")) > 0
    assert g.labels(int(g.cells_of("q")[0]), ["p", "r"]) == frozenset()


def test_locate_vectorized_and_boundary_convention():
    g = grid()
    rng = np.random.default_rng(3)
    pts = rng.uniform((-3, -2), (3, 2), size=(500, 2))
    ids = g.locate(pts)
    lo, hi = g.lower[ids], g.upper[ids]
    assert np.all((pts >= lo) & (pts <= hi))
    # a shared face belongs to the cell above; the workspace's upper corner to the last cell
    x = g.breaks[0][3]
    c = int(g.locate([x, 0.01])[0])
    assert g.lower[c][0] == x
    assert int(g.locate([3.0, 2.0])[0]) == len(g) - 1
    assert list(g.locate([[3.5, 0.0], [0.0, -2.1]])) == [-1, -1]


def bruteforce(g, centre, radius: float) -> np.ndarray:
    """`cells_meeting_ball` by testing every cell (the reference for the grid-indexed queries)."""
    p = np.asarray(centre, dtype=float)
    gap = np.maximum(np.maximum(g.lower - p, p - g.upper), 0.0)
    return np.flatnonzero(meets_interior(np.sum(gap * gap, axis=1), radius)).astype(np.int64)


@settings(max_examples=200, deadline=None)
@given(st.floats(-4, 4), st.floats(-3, 3), st.floats(0.001, 1.2))
@example(0.0, -1.0, 1 / 3)  # p_y + r lands on a grid line in floating point
def test_ball_query_matches_brute_force(x, y, r):
    g = grid()
    assert list(g.cells_meeting_ball((x, y), r)) == list(bruteforce(g, (x, y), r))


def test_batched_ball_query_matches_single():
    g = grid(0.2)
    rng = np.random.default_rng(4)
    P = rng.uniform((-3.5, -2.5), (3.5, 2.5), size=(400, 2))
    for r in (0.02, 0.25, 0.7):
        flat, counts = g.cells_meeting_balls(P, r, chunk=97)
        off = np.concatenate([[0], np.cumsum(counts)])
        for k, p in enumerate(P):
            assert list(flat[off[k]:off[k + 1]]) == list(bruteforce(g, p, r))


def test_ball_touching_a_face_does_not_meet_the_interior():
    g = GridDecomposition.build((0.0, 0.0), (2.0, 1.0), 1.5)
    assert g.shape == (2, 1)
    # centre inside the left cell, ball reaching exactly the face x = 1
    assert list(g.cells_meeting_ball((0.5, 0.5), 0.5)) == [0]
    assert list(g.cells_meeting_ball((0.5, 0.5), 0.5 * (1 + TANGENT_MARGIN / 2))) == [0]  # within rounding margin
    assert list(g.cells_meeting_ball((0.5, 0.5), 0.5 * (1 + 2 * TANGENT_MARGIN))) == [0, 1]


def test_one_and_three_dimensions():
    g1 = GridDecomposition.build((0.0,), (1.0,), 0.3, [("a", (0.5,), (0.6,))])
    assert g1.diameter <= 0.3 and "a" in g1.labels(int(g1.locate([0.55])[0]))
    g3 = GridDecomposition.build((0.0, 0.0, 0.0), (1.0, 1.0, 1.0), 0.5)
    assert g3.diameter <= 0.5 + 1e-12
    p = (0.4, 0.5, 0.61)
    assert list(g3.cells_meeting_ball(p, 0.3)) == list(bruteforce(g3, p, 0.3))
    flat, counts = g3.cells_meeting_balls(np.array([p, (0.9, 0.1, 0.2)]), 0.3)
    assert counts.sum() == len(flat)


def test_a_ball_that_only_touches_a_cell_is_no_transition():
    """Agent g's ball B(c + δt f(c), λ v_max δt) touches cell `target`'s face (distance 0.2 = radius, up
    to rounding): no feedback can aim inside that cell, so it is not a successor (it was, through
    rounding, and the lifted law landed on the cell's boundary, where the services are ambiguous)."""
    from mitlkit.abstraction.abstraction import Abstraction
    from mitlkit.scenario import scenario_from_dict

    d = {"name": "tangent", "dimension": 2, "v_max": 8.0, "lambda": 0.25, "d_max": 0.5, "dt": 0.1, "horizon": 1,
         "workspace": {"lower": [0.0, 0.0], "upper": [4.0, 4.0]},
         "agents": [{"name": "g", "position": [0.375, 0.625], "services": ["c"], "formula": "G !c"},
                    {"name": "h", "position": [1.125, 1.375], "services": ["a", "b", "x", "y"], "formula": "F a"}],
         "services": {"a": {"lower": [0.5, 1.5], "upper": [1.0, 2.0]}, "b": {"lower": [1.5, 1.5], "upper": [2.0, 2.0]},
                      "c": {"lower": [0.75, 2.5], "upper": [1.75, 3.0]}, "x": {"lower": [2.5, 1.5], "upper": [3.0, 2.0]},
                      "y": {"lower": [2.5, 0.5], "upper": [3.0, 1.0]}},
         "graph": {"edges": [["g", "h"]]}}
    ab = Abstraction(scenario_from_dict(d))
    start = ab.initial_configuration()
    target = int(ab.cells.locate(np.array([0.375, 0.375]))[0])
    p, r = ab.ball(0, *ab.configuration(0, start))
    lo, hi = ab.cells.box(target)
    assert abs(float(np.linalg.norm(p - np.clip(p, lo, hi))) - r) < 1e-12          # tangent, up to rounding
    successors = ab.successors_under(0, *ab.configuration(0, start))
    assert target not in successors and start[0] in successors
    # a ball reaching a little further into the cell does meet it
    deeper = ab.cells.cells_meeting_ball(p, r * (1 + 1e-4))
    assert target in deeper.tolist()


def test_region_bounds_equal_up_to_rounding_cut_one_breakpoint():
    """0.1 + 0.2 and 0.3 are one cut: two cuts a rounding apart made a sliver cell ~5e-17 wide, whose
    interior no feedback can aim into (plans landed on its faces and failed their service words)."""
    regions = [("a", (0.1 + 0.2, 0.0), (1.0, 1.0)), ("b", (-1.0, 0.0), (0.3, 0.5))]
    g = GridDecomposition.build((-2.0, -2.0), (2.0, 2.0), 0.5, regions)
    widths = np.diff(g.breaks[0])
    assert widths.min() > 0.1
    assert np.sum(np.isclose(g.breaks[0], 0.3, rtol=0, atol=1e-9)) == 1
    assert len(g) == int(np.prod([len(b) - 1 for b in g.breaks]))
    # both regions' labels stay constant on their cells (the merged cut lies within a rounding of both)
    for name, rlo, rhi in regions:
        for cell in g.cells_of(name).tolist():
            lo, hi = g.box(cell)
            assert np.all(lo >= np.asarray(rlo) - 1e-12) and np.all(hi <= np.asarray(rhi) + 1e-12)
