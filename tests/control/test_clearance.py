"""The simulator's obstacle check on hand-made dense trajectories: obstacles are closed boxes, so a
trajectory that only grazes a face fails (clearance 0), one inside fails with its depth, and one
that keeps any positive distance passes."""
from __future__ import annotations

import numpy as np
import pytest

from mitlkit.control.clearance import check_team
from mitlkit.scenario import scenario_from_dict

SCENARIO = scenario_from_dict({
    "name": "room", "dimension": 2, "v_max": 8.0, "lambda": 0.2, "d_max": 0.5, "dt": 0.1, "horizon": 4,
    "workspace": {"lower": [0.0, 0.0], "upper": [2.0, 2.0]},
    "agents": [{"name": "a", "position": [0.2, 0.2], "services": ["p"], "formula": "F p"}],
    "services": {"p": {"lower": [1.5, 1.5], "upper": [2.0, 2.0]}},
    "obstacles": {"box": {"lower": [1.0, 1.0], "upper": [1.5, 1.5]}}, "graph": {"edges": []}}, source="room.toml")


def _check(points):
    """The obstacle check of one agent moving through `points` (one sample)."""
    x = np.asarray(points, dtype=float)[None, :, None, :]
    t = np.linspace(0.0, 0.1, x.shape[1])
    checks, _, clearance, _, _ = check_team(SCENARIO, ("a",), t, x, x[:, :1], None)
    (c,) = [c for c in checks if c.check == "obstacle"]
    return c, clearance


@pytest.mark.parametrize("points, clearance, ok", [
    ([[0.5, 1.0], [1.2, 1.0], [1.8, 1.0]], 0.0, False),          # slides along the lower face
    ([[0.5, 0.5], [1.0, 1.0], [1.2, 0.5]], 0.0, False),          # touches the corner at a grid point
    ([[0.8, 1.2], [1.7, 1.2]], 0.0, False),                       # crosses between two grid points
    ([[0.5, 1.0 - 1e-6], [1.8, 1.0 - 1e-6]], 1e-6, True),        # a micrometre below the face
    ([[0.5, 1.2], [1.1, 1.2], [1.7, 1.2]], -0.1, False),         # inside: minus the depth
])
def test_a_trajectory_grazing_a_closed_obstacle_fails_its_clearance_check(points, clearance, ok):
    c, got = _check(points)
    assert c.ok is ok and got == pytest.approx(clearance, abs=1e-12)
    if not ok:
        assert "obstacle 'box'" in c.detail and ("closed boxes" in c.detail or "depth" in c.detail)
