"""Region membership has one definition (closed boxes, `mitlkit.scenario.in_region`): the planner's
initial-cell labels, the cell labels and the simulator's sampled words agree on every start point,
faces and corners of regions included (issue: a start on the corner of a forbidden box planned as
"holds" and then failed its own simulation)."""
from __future__ import annotations

import copy
import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from mitlkit.abstraction import Abstraction
from mitlkit.cli import main
from mitlkit.control.simulate import services_at, simulate_plan
from mitlkit.errors import InputError
from mitlkit.scenario import in_region, scenario_from_dict
from mitlkit.synthesis.planner import plan

FORBIDDEN = {"lower": [1.0, 2.0], "upper": [2.0, 3.0]}
BASE = {
    "name": "corner", "dimension": 2, "v_max": 8.0, "lambda": 0.2, "d_max": 0.5, "dt": 0.1, "horizon": 4,
    "well_posedness": "joint", "workspace": {"lower": [0, 0], "upper": [4, 4]},
    "agents": [
        {"name": "r1", "position": [1.1, 1.2], "services": ["p"], "formula": "F[0.1,0.4] p"},
        {"name": "r4", "position": [2.0, 2.0], "services": ["forbidden_4"], "formula": "G !forbidden_4"},
    ],
    "services": {"p": {"lower": [1.25, 1.25], "upper": [1.75, 1.75]}, "forbidden_4": FORBIDDEN},
    "graph": {"edges": [["r1", "r4"]]},
}


def scenario(position, formula="G !forbidden_4", **services):
    d = copy.deepcopy(BASE)
    d["agents"][1]["position"] = list(position)
    d["agents"][1]["formula"] = formula
    d["services"].update(services)
    d["agents"][1]["services"] = sorted(set(d["services"]) - {"p"})
    return scenario_from_dict(d)


CORNERS = [list(c) for c in itertools.product(*zip(FORBIDDEN["lower"], FORBIDDEN["upper"]))]


@pytest.mark.parametrize("corner", CORNERS)
def test_a_start_on_a_corner_of_a_forbidden_box_is_never_planned_as_holding(corner):
    sc = scenario(corner)
    result = plan(sc)
    assert not result.found                      # the start is in the closed box: G !forbidden_4 fails at 0
    assert "r4" in result.reason and "G !forbidden_4" in result.reason


@pytest.mark.parametrize("corner", CORNERS)
def test_a_start_on_a_corner_of_a_goal_plans_and_passes_its_simulation(corner):
    sc = scenario(corner, "F[0,0.05] forbidden_4")   # only position 0 can meet it: the start must count
    result = plan(sc)
    assert result.found
    report = simulate_plan(sc, result, samples=0)
    assert report.ok, report.failures


def test_the_issue_scenario_from_the_command_line_does_not_claim_holds(tmp_path, capsys):
    p = tmp_path / "corner.json"
    import json
    p.write_text(json.dumps(BASE))
    code = main(["plan", str(p), "-o", str(tmp_path / "out"), "--simulate", "--no-progress"])
    out = capsys.readouterr().out
    assert code == 1 and "NO PLAN" in out and "holds" not in out


def test_a_start_where_two_regions_only_touch_is_refused_at_load_in_one_line():
    with pytest.raises(InputError) as e:
        scenario([2.0, 2.5], "G !forbidden_4 && F s", s={"lower": [2.0, 2.0], "upper": [3.0, 3.0]})
    assert e.value.where.endswith("agents[1].position")
    assert "forbidden_4, s" in e.value.message and "\n" not in str(e.value)


# coordinates on the region faces, the cell breakpoints and in between
COORD = st.sampled_from([1.0, 2.0, 3.0, 1.5, 2.5, 1.25, 1.75, 0.0, 4.0]) | st.floats(0.0, 4.0)


@settings(max_examples=60, deadline=None)
@given(x=COORD, y=COORD)
def test_initial_cell_label_is_the_start_points_membership(x, y):
    """Differential: the planner's label of the initial cell = the simulator's Λ_i(x_i(0)) = in_region."""
    sc = scenario([x, y], "G !forbidden_4 && F s", s={"lower": [2.5, 1.0], "upper": [3.5, 2.0]})
    ab = Abstraction(sc)
    for i in range(sc.N):
        point = sc.agents[i].position
        expected = {s for s in sc.agents[i].services if in_region(point, sc.region(s).lower, sc.region(s).upper)}
        cell = ab.initial_cell(i)
        assert ab.label(i, cell) == services_at(sc, i, point) == expected
        assert ab.cells.locate(point)[0] >= 0
        lo, hi = ab.cells.box(cell)
        assert bool(in_region(point, lo, hi))    # the initial cell contains the start


def test_in_region_is_closed_and_vectorized():
    pts = np.array([[1.0, 2.0], [2.0, 3.0], [0.999, 2.5], [1.5, 3.0001]])
    assert in_region(pts, FORBIDDEN["lower"], FORBIDDEN["upper"]).tolist() == [True, True, False, False]


def test_a_star_whose_service_bounds_agree_up_to_rounding_plans_and_passes():
    """Star of 6 (hub + 5 leaves on a ring of radius 1/3, services of half-width 0.35/3 around the
    starts): sin/cos of the ring make region bounds that agree up to the last bit, which cut sliver
    cells ~1e-16 wide; the plan's law aimed into one, landed on a face outside the leaf's service and
    the sampled word failed F[0.2,1.2] s3. With rounding-equal cuts merged it passes."""
    scale = 1 / 3
    half = 0.35 * scale
    pos = [(0.0, 0.0)] + [(scale * math.cos(2 * math.pi * k / 5), scale * math.sin(2 * math.pi * k / 5)) for k in range(5)]
    d = {"name": "star6", "dimension": 2, "v_max": 8.0, "lambda": 0.5, "d_max": 0.4, "dt": 0.1, "horizon": 12,
         "workspace": {"lower": [-1.0, -1.0], "upper": [1.0, 1.0]},
         "agents": [{"name": f"a{k}", "position": list(p), "services": [f"s{k}"], "formula": f"F[0.2,1.2] s{k}"}
                    for k, p in enumerate(pos)],
         "services": {f"s{k}": {"lower": [x - half, y - half], "upper": [x + half, y + half]}
                      for k, (x, y) in enumerate(pos)},
         "graph": {"edges": [["a0", f"a{k}"] for k in range(1, 6)]}}
    sc = scenario_from_dict(d)
    result = plan(sc)
    assert result.found
    report = simulate_plan(sc, result)
    assert report.ok, [c.describe(report.labels) for c in report.checks if not c.ok]
    # every cell has an interior: no two breakpoints of an axis a rounding apart
    ab = Abstraction(sc)
    assert min(float(np.diff(b).min()) for b in ab.cells.breaks) > 1e-6


def star16_starts() -> list[tuple[float, float]]:
    """The star of 16's starts: the hub at the origin, 15 leaves on the unit circle."""
    return [(0.0, 0.0)] + [(math.cos(2 * math.pi * k / 15), math.sin(2 * math.pi * k / 15)) for k in range(15)]


def star16():
    """Star of 16 at v_max = 6, λ = 0.26, δt = 0.1, each agent F[0.2,1.2] of a service 0.35 around its start."""
    pos = star16_starts()
    return scenario_from_dict({
        "name": "star16", "dimension": 2, "v_max": 6.0, "lambda": 0.26, "d_max": 0.25, "dt": 0.1, "horizon": 12,
        "workspace": {"lower": [-3.0, -3.0], "upper": [3.0, 3.0]},
        "agents": [{"name": f"a{k}", "position": list(p), "services": [f"s{k}"], "formula": f"F[0.2,1.2] s{k}"}
                   for k, p in enumerate(pos)],
        "services": {f"s{k}": {"lower": [x - 0.35, y - 0.35], "upper": [x + 0.35, y + 0.35]}
                     for k, (x, y) in enumerate(pos)},
        "graph": {"edges": [["a0", f"a{k}"] for k in range(1, 16)]}})


def test_a_star_hub_inputs_stay_within_v_max():
    """Star of 16 at v_max = 6, λ = 0.26, δt = 0.1 (hub at the centre, leaves on a ring of radius 1,
    services 0.35 around the starts; the smallest star of the bench's family that showed it): the hub's
    input pays for its 15 neighbours' displacements, and at the laws' deepest end points it reached
    ||v|| = 6.19 > v_max on step 3. Step 5 re-chooses those end points within the balls and cells
    (control/targets.py), and the simulation passes; the fitted inputs are computed exactly."""
    from mitlkit.control.feedback import lift_plan

    pos = star16_starts()
    sc = star16()
    result = plan(sc, mode="horizon")   # the in-turn horizon plan (auto mode then looks for a cycle)
    assert result.found
    ab = Abstraction(sc)
    ctrl = lift_plan(ab, result)
    x = np.array(pos)
    for k in range(ctrl.steps):
        y = np.stack([ctrl.law(i, k).y for i in range(ab.N)])
        vel, lap = (y - x) / 0.1, ab.graph.laplacian      # v_i = ẋ_i − f_i(x), affine in t: peaks at the ends
        assert np.all(np.linalg.norm(vel + lap @ x, axis=1) <= 6.0) and np.all(np.linalg.norm(vel + lap @ y, axis=1) <= 6.0)
        assert all(ctrl.law(i, k).reachable for i in range(ab.N))
        x = y
    report = simulate_plan(sc, result, abstraction=ab)
    assert report.ok, [c.describe(report.labels) for c in report.checks if not c.ok]
