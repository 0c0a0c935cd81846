"""The plan/compare commands, the OMPL benchmark log, and the planning task files."""
import csv
import json
from pathlib import Path

import numpy as np
import pytest

import freeswing as fs
from freeswing.cli import main
from freeswing.planning.task import load_task, make_task
from plan_maps import SHELL_GOAL, SHELL_START, shell_map

REPO = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def map_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("maps") / "shell.npz"
    shell_map().save(p)
    return p


def test_plan_command_json_and_figures(map_file, tmp_path, capsys):
    out = tmp_path / "res.json"
    rc = main(["plan", "--map", str(map_file), "--start", *map(str, SHELL_START), "--goal", *map(str, SHELL_GOAL),
               "--reduce", "--json", str(out), "--plot", str(tmp_path / "fig.png"), "--figures", str(tmp_path / "figs")])
    assert rc == 0
    res = json.loads(out.read_text())
    for k in ("planner", "found", "waypoints", "length_m", "cost", "min_ikpi", "mean_ikpi", "cells_below_u_min",
              "time_s"):
        assert k in res
    assert res["planner"] == "astar-ikpi" and res["found"] and res["cells_below_u_min"] == 0
    assert list(res)[-1] == "map" and res["map"] == str(map_file)  # after the core's own keys
    assert res["waypoints"][0] == list(SHELL_START) and res["waypoints"][-1] == list(SHELL_GOAL)
    assert (tmp_path / "fig.png").stat().st_size > 10000
    for f in ("fig8_straight_line.png", "fig9_paths.png", "fig10_ikpi_profile.png"):
        assert (tmp_path / "figs" / f).stat().st_size > 10000
    assert "below u_min 0" in capsys.readouterr().out


def test_plan_command_bad_input(map_file, capsys):
    rc = main(["plan", "--map", str(map_file), "--start", "0", "0", "0", "--goal", *map(str, SHELL_GOAL)])
    assert rc == 2
    assert "start:" in capsys.readouterr().err
    assert main(["plan", "--map", str(map_file) + ".missing", "--start", "0", "0", "0", "--goal", "1", "1", "1"]) == 2
    assert main(["plan", "--list"]) == 0


def parse_ompl_log(text):
    """A reader written from OMPL's log-file grammar (doc: benchmark log file format)."""
    lines = text.split("\n")
    i = 0
    if " version " in lines[0]:
        i += 1
    assert lines[i].startswith("Experiment ")
    i += 1
    assert lines[i].startswith("Running on ") and lines[i + 1].startswith("Starting at ")
    i += 2
    for _ in range(2):  # setup and cpu info blocks
        assert lines[i] == "<<<|"
        while lines[i] != "|>>>":
            i += 1
        i += 1
    seed = int(lines[i].split()[0])
    float(lines[i + 1].split()[0]), float(lines[i + 2].split()[0])
    runs_per = int(lines[i + 3].split()[0])
    assert lines[i + 3].endswith("runs per planner")
    i += 5
    n_enum = int(lines[i].split()[0])
    enums = {ln.split("|")[0]: ln.split("|")[1:] for ln in lines[i + 1:i + 1 + n_enum]}
    i += 1 + n_enum
    n_planners = int(lines[i].split()[0])
    i += 1
    planners = {}
    for _ in range(n_planners):
        name = lines[i]
        nc = int(lines[i + 1].split()[0])
        i += 2 + nc
        npr = int(lines[i].split()[0])
        props = lines[i + 1:i + 1 + npr]
        i += 1 + npr
        nr = int(lines[i].split()[0])
        runs = []
        for ln in lines[i + 1:i + 1 + nr]:
            assert ln.endswith("; ")
            vals = ln.split("; ")[:-1]
            assert len(vals) == npr
            runs.append({" ".join(p.split()[:-1]): (None if v == "" else float(v)) for p, v in zip(props, vals)})
        i += 1 + nr
        assert lines[i] == "."
        i += 1
        planners[name] = runs
    assert lines[i:] == [""]
    return seed, runs_per, enums, planners


def test_compare_command_outputs(map_file, tmp_path):
    out = tmp_path / "cmp"
    rc = main(["compare", "--map", str(map_file), "--pair", *map(str, SHELL_START), *map(str, SHELL_GOAL),
               "--pair", "-6", "-3", "0.3", "6", "-3", "0.3", "--planners", "astar", "astar-ikpi", "ompl:RRTstar",
               "--seeds", "2", "--time-limit", "0.2", "--reduce", "--out", str(out)])
    assert rc == 0
    rows = list(csv.DictReader(open(out / "compare.csv")))
    assert len(rows) == 2 * 3 * 2
    table = json.loads((out / "compare.json").read_text())
    assert len(table["runs"]) == 12 and len(table["summary"]) == 6
    for pair in (0, 1):
        _, runs_per, enums, planners = parse_ompl_log((out / f"ompl_benchmark_pair{pair}.log").read_text())
        assert runs_per == 2 and "Exact solution" in enums["status"]
        assert set(planners) == {"geometric_astar", "geometric_astar_ikpi", "geometric_RRTstar"}
        mine = [r for r in rows if r["pair"] == str(pair)]
        for name, key in (("geometric_astar", "astar"), ("geometric_astar_ikpi", "astar-ikpi")):
            csv_rows = [r for r in mine if r["planner"] == key]
            for run, c in zip(planners[name], csv_rows):
                assert run["solved"] == (c["found"] == "True")
                assert run["solution length"] == pytest.approx(float(c["length_m"]))
                assert run["cells below u_min"] == float(c["cells_below_u_min"])
                assert enums["status"][int(run["status"])] == "Exact solution"


def test_make_task_with_given_pair_and_by_search(map_file, tmp_path):
    t = make_task(map_file, tmp_path / "task.json", start=SHELL_START, goal=SHELL_GOAL)
    task = load_task(tmp_path / "task.json")
    assert task["map_path"] == str(map_file.resolve()) and task["start"] == list(SHELL_START)
    trad = fs.plan(task["map_path"], task["start"], task["goal"], planner="astar")
    impr = fs.plan(task["map_path"], task["start"], task["goal"], planner="astar-ikpi")
    assert trad.cells_below_u_min > 0 and impr.cells_below_u_min == 0 and impr.found
    coarse = tmp_path / "coarse.npz"
    shell_map(cell=1.0).save(coarse)
    t = make_task(coarse, tmp_path / "task2.json", candidates=15, seed=3)
    trad = fs.plan(coarse, t["start"], t["goal"], planner="astar")
    impr = fs.plan(coarse, t["start"], t["goal"], planner="astar-ikpi")
    assert trad.cells_below_u_min > 0 and impr.cells_below_u_min == 0 and impr.found
    with pytest.raises(ValueError, match="does not qualify"):
        make_task(map_file, tmp_path / "bad.json", start=(-6, 3, 0.3), goal=(-6, 4, 0.3))


PAPER_TASK = REPO / "data" / "scenarios" / "plan_paper.json"


@pytest.mark.skipif(not PAPER_TASK.exists(), reason="no packaged paper planning task (data/scenarios/plan_paper.json)")
def test_packaged_paper_task():
    task = load_task(PAPER_TASK)
    if not Path(task["map_path"]).exists():
        pytest.skip(f"the paper map {task['map_path']} is absent")
    r, u_min = task["r"], task["u_min"]
    trad = fs.plan(task["map_path"], task["start"], task["goal"], planner="astar", r=r, u_min=u_min)
    impr = fs.plan(task["map_path"], task["start"], task["goal"], planner="astar-ikpi", r=r, u_min=u_min)
    red = fs.plan(task["map_path"], task["start"], task["goal"], planner="astar-ikpi", r=r, u_min=u_min, reduce=True)
    assert trad.found and trad.cells_below_u_min > 0
    assert impr.found and impr.cells_below_u_min == 0 and impr.min_ikpi >= u_min
    assert red.cells_below_u_min == 0 and len(red.waypoints) <= len(impr.waypoints)


def test_object_text_puts_keys_around_the_cores_text():
    """The --json files of plan and lock-angle: the core's object text, unparsed, between added keys."""
    from freeswing.io import object_text

    text = object_text('{"a":0.1,"b":[1,2]}', first={"robot": "r"}, last={"map": "m.npz", "x": float("nan")})
    assert json.loads(text) == {"robot": "r", "a": 0.1, "b": [1, 2], "map": "m.npz", "x": None}
    assert list(json.loads(text)) == ["robot", "a", "b", "map", "x"] and '"a":0.1,"b":[1,2]' in text
    assert json.loads(object_text("{}", last={"map": "m"})) == {"map": "m"}
    assert object_text('{"a":1}') == '{"a":1}'
