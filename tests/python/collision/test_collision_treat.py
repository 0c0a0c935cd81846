"""The treatment with obstacles, on a test-sized version of the packaged paper_j2_truss case:
the planned path goes around the truss and its trajectory is certified free, while the straight
line strikes it; a goal inside an obstacle and a colliding configuration at failure each give
the clear error the docs promise."""
import json

import numpy as np
import pytest

import freeswing as fs
from freeswing import _core
from freeswing.collision import scenario_world
from freeswing.data import data_dir

SMALL = """name: small_truss
robot: {robot}
failed_joint: J2
q_at_failure_deg: [115.624920541, 76.0, 45.64160624, 105.431264912, -76.433979715, -82.051102988, -176.106940347]
dq_at_failure_deg_s: [0, 4, 0, 0, 0, 0, 0]
seed: 1
lock_angle: {{step_deg: 2, range_deg: [86, 98], samples: 5000, seeds: 1, cell: 1.0,
             thresholds: {{manipulability: 100, condition_number: 9, min_singular_value: 0.85}}}}
adjustment: {{controller: pd-shooting, dt: 0.004}}
map: {{mode: fixed-attitude-branch, cell: 0.5, samples: 20000, box: [2, -2, -5, 8, 5, 2]}}
planning:
  planner: astar-ikpi
  compare_with: [astar]
  reduce: true
  tasks:
    - {{name: around_truss, goal: {goal}}}
obstacles:
{obstacles}
trajectory: {{ds: 0.02, dt: 0.1, path_tolerance: 0.001}}
"""
TRUSS = "  - {name: truss, box: {center: [5.68, 1.25, -1.70], size: [0.6, 0.6, 6.0]}}"
GOAL = "[5.75, 0.25, -3.25]"


def write(tmp_path, name="s.yaml", goal=GOAL, obstacles=TRUSS):
    p = tmp_path / name
    p.write_text(SMALL.format(robot=fs.data_path("robots", "ssrms_bupt.yaml"), goal=goal, obstacles=obstacles))
    return p


def run(path):
    res = _core.treat(str(path), str(data_dir()), None)
    return json.loads(res.summary_json()), res


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    p = write(tmp_path_factory.mktemp("truss"))
    return p, *run(p)


def test_path_goes_around_the_truss_and_is_certified(small, bupt):
    path, s, res = small
    assert s["status"] == "done", s["message"]
    (t,) = s["tasks"]
    assert t["ok"] and t["trajectory"]["collision"]["ok"]
    assert t["trajectory"]["collision"]["min_distance_m"] > 0
    obs = s["collision"]["obstacles"]
    assert [o["name"] for o in obs] == ["truss"] and obs[0]["kind"] == "box"
    assert obs[0]["bounds"] == pytest.approx([5.38, 0.95, -4.7, 5.98, 1.55, 1.3])
    assert s["map"]["collision_cells"] > 0 and res.map.collision.sum() > 0
    # Independently: the planned trajectory's samples, re-checked, and the straight line, which
    # strikes the truss.
    world = scenario_world(path)
    q_final = np.radians(s["adjustment"]["final_configuration_deg"])
    R = bupt.fk(q_final)[:3, :3]
    wp = np.asarray(t["path"]["waypoints"])
    wp[0] = bupt.fk(q_final)[:3, 3]
    tr = fs.joint_trajectory(bupt, 2, q_final, wp, R)
    assert tr.ok and not world.collides(tr.q).any()
    line = fs.joint_trajectory(bupt, 2, q_final, np.array([wp[0], t["goal"]]), R)
    assert line.ok
    hit = world.check_motion(list(line.t), line.q)
    assert not hit["ok"] and hit["contact"]["obstacle"] == "truss"
    assert t["path"]["length_m"] > np.linalg.norm(np.subtract(t["goal"], t["start"])) + 0.5


def test_goal_inside_an_obstacle_is_an_input_error(tmp_path):
    p = write(tmp_path, goal="[5.7, 1.3, -1.0]")
    with pytest.raises(fs.InputError, match=r"planning\.tasks\[0\]\.goal.*inside obstacle 'truss'"):
        run(p)


def test_configuration_at_failure_that_collides_is_reported(tmp_path, bupt):
    q = np.radians([115.624920541, 76.0, 45.64160624, 105.431264912, -76.433979715, -82.051102988, -176.106940347])
    tip = bupt.fk(q)[:3, 3]
    ob = f"  - {{name: tank, sphere: {{center: [{tip[0]}, {tip[1]}, {tip[2]}], radius: 0.5}}}}"
    s, _ = run(write(tmp_path, obstacles=ob))
    assert s["exit_code"] == 3 and s["status"] == "infeasible"
    import re

    m = re.fullmatch(r"the configuration at failure already collides: link (L\d) and obstacle 'tank'", s["message"])
    assert m, s["message"]
    # The named link does reach into the tank (its capsule axis within 0.5 + 0.2 m of the centre).
    i = int(m.group(1)[1:])
    F = bupt.joint_frames(q)
    a, b = F[i - 1][:3, 3], F[i][:3, 3]
    t = np.clip(np.dot(tip - a, b - a) / np.dot(b - a, b - a), 0, 1)
    assert np.linalg.norm(a + t * (b - a) - tip) <= 0.7 + 1e-9
    assert s["collision"]["at_failure_collides"]


@pytest.mark.slow
def test_packaged_truss_scenario(bupt):
    """data/scenarios/paper_j2_truss.yaml: the planned path's trajectory is certified free, the
    straight line from the pose at failure to the goal strikes the truss."""
    path = fs.data_path("scenarios", "paper_j2_truss.yaml")
    s, _ = run(path)
    assert s["status"] == "done", s["message"]
    t = {x["name"]: x for x in s["tasks"]}["around_truss"]
    assert t["ok"] and t["trajectory"]["collision"]["ok"]
    world = scenario_world(path)
    q_final = np.radians(s["adjustment"]["final_configuration_deg"])
    F = bupt.fk(q_final)
    line = fs.joint_trajectory(bupt, 2, q_final, np.array([F[:3, 3], t["goal"]]), F[:3, :3])
    hit = world.check_motion(list(line.t), line.q)
    assert line.ok and not hit["ok"] and hit["contact"]["obstacle"] == "truss"
