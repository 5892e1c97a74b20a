"""plan.json and summary.txt give every step's time, cell centre and the point the lifted laws reach,
which the closed-loop simulation confirms (differential: simulated x_i(kδt) against the file)."""
from __future__ import annotations

import json

import numpy as np

from mitlkit.abstraction import Abstraction
from mitlkit.cli import main
from mitlkit.control.simulate import simulate_plan
from mitlkit.scenario import load_scenario
from tests.support.paths import EXAMPLES

TINY = EXAMPLES / "tiny.toml"


def test_waypoints_in_plan_json_are_where_the_simulation_goes(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["plan", str(TINY), "-o", str(out), "--no-progress"]) == 0
    summary = capsys.readouterr().out
    obj = json.loads((out / "plan.json").read_text())
    sc = load_scenario(TINY)
    ab = Abstraction(sc)
    report = simulate_plan(sc, obj, abstraction=ab)   # the file, waypoints included, reads back
    assert report.ok
    for i, agent in enumerate(obj["agents"]):
        rows = agent["waypoints"]
        assert [r["cell"] for r in rows] == agent["cells"] and [r["time"] for r in rows] == agent["times"]
        for k, r in enumerate(rows):
            assert np.allclose(r["centre"], ab.cells.centres[r["cell"]])
            assert np.allclose(r["point"], report.x_k[0, k, i], atol=1e-7)
        assert f"  {agent['name']}: t=0 c{rows[0]['cell']} (" in summary
    assert "waypoints (time, cell" in (out / "summary.txt").read_text()


def test_waypoints_that_are_not_a_list_are_refused(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["plan", str(TINY), "-o", str(out), "--no-progress"]) == 0
    obj = json.loads((out / "plan.json").read_text())
    obj["agents"][1]["waypoints"] = "somewhere"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(obj))
    capsys.readouterr()
    assert main(["simulate", str(TINY), "--plan", str(bad)]) == 2
    assert "agents[1].waypoints" in capsys.readouterr().err
