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
from freeswing.report.data import table_columns
from numpy_geometry import bupt_distance, chain_length, resample, trajectory_q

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
TRUSS_BOX = {"center": [5.68, 1.25, -1.70], "size": [0.6, 0.6, 6.0]}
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


def both_halves_by_numpy(bupt, planned, line_q):
    """Independently of FCL: the planned trajectory the treatment wrote, resampled between its
    samples to 2 cm of link-point motion, keeps every capsule off the truss and off the other
    capsules; the straight line's joint trajectory, resampled alike, drives one into the truss."""
    box = TRUSS_BOX
    _, Q = trajectory_q(planned)
    reach = chain_length(bupt, Q[0])
    d, d_self = bupt_distance(bupt, resample(Q, 0.02, reach), box)
    assert d.min() > 0 and d_self.min() > 0, (d.min(), d_self.min())
    d, _ = bupt_distance(bupt, resample(np.asarray(line_q), 0.02, reach), box)
    assert d.min() < -0.05, d.min()  # well into the truss, not a graze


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
    assert s["collision"]["warnings"] == []  # everything the scenario asks for is checked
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
    assert not hit.ok and hit.contact.obstacle == "truss"
    both_halves_by_numpy(bupt, table_columns(res.tables())["trajectory_around_truss.csv"], line.q)
    assert t["path"]["length_m"] > np.linalg.norm(np.subtract(t["goal"], t["start"])) + 0.5


def test_joint_space_planner_flies_its_own_certified_path(tmp_path, bupt):
    """planning.planner: ompl-joint:RRTConnect. The trajectory the treatment writes is the
    planner's joint path itself (every sample on its straight joint-space segments, or near them
    where its corners are blended), within the
    robot file's speed and acceleration limits by finite differences of the written positions,
    ending at the goal with the attitude at failure, and free by the numpy distance on the
    written series resampled to 2 cm of link-point motion."""
    p = write(tmp_path)
    p.write_text(p.read_text().replace("planner: astar-ikpi", "planner: ompl-joint:RRTConnect"))
    s, res = run(p)
    assert s["status"] == "done", s["message"]
    (t,) = s["tasks"]
    assert t["ok"] and t["path"]["planner"] == "ompl-joint:RRTConnect" and t["trajectory"]["collision"]["ok"]
    assert t["trajectory"]["follows"] == "joint_path"
    P = np.radians(np.asarray(t["path"]["joint_path_deg"]))
    tt, Q = trajectory_q(table_columns(res.tables())["trajectory_around_truss.csv"])
    q_final = np.radians(s["adjustment"]["final_configuration_deg"])
    np.testing.assert_allclose(Q[0], q_final, atol=1e-9)
    np.testing.assert_allclose(P[0], q_final, atol=1e-9)
    assert np.all(Q[:, 1] == Q[0, 1])  # J2 braked
    # On the planner's segments (the CSV holds degrees to its printed precision); with its corners
    # blended (trajectory corners: blend, the default; its motion certified by the treatment's
    # check and by the numpy distance below), within the largest blend (half-size 0.5 x half the
    # shorter segment at a vertex) of them.
    dist = np.full(len(Q), np.inf)
    for a, b in zip(P[:-1], P[1:]):
        u = b - a
        w = np.clip((Q - a) @ u / (u @ u), 0, 1)
        dist = np.minimum(dist, np.linalg.norm(Q - (a + w[:, None] * u), axis=1))
    if t["trajectory"]["corners"] == "blend":
        L = np.linalg.norm(np.diff(P, axis=0), axis=1)
        assert dist.max() <= 0.25 * np.minimum(L[:-1], L[1:]).max() + 1e-7, dist.max()
    else:
        assert dist.max() < 1e-7, dist.max()
    # The robot file's limits, by finite differences of the written positions, up to what the
    # CSV's 10 significant digits allow (the moves reach the acceleration limit, and at 0.1 s
    # steps a position rounded by e moves a second difference by up to 4 e / h²).
    h = np.diff(tt)
    v = np.diff(Q, axis=0) / h[:, None]
    acc = 2 * (v[1:] - v[:-1]) / (h[1:] + h[:-1])[:, None]
    e_q = np.radians(0.5 * 10.0 ** (np.floor(np.log10(np.degrees(np.abs(Q)).max())) - 9))  # rad
    e_t = 0.5 * 10.0 ** (np.floor(np.log10(tt.max())) - 9)  # s
    v_tol = (2 * e_q + 2 * e_t * np.abs(v).max()) / h.min() / bupt.max_velocity.min()
    a_tol = (4 * e_q + 4 * e_t * np.abs(v).max()) / h.min() ** 2 / bupt.max_acceleration.min()
    assert a_tol < 1e-4  # the check still means something
    assert (np.abs(v) / bupt.max_velocity).max() <= 1 + 1e-9 + v_tol
    assert (np.abs(acc) / bupt.max_acceleration).max() <= 1 + 1e-9 + a_tol
    # Ends at the goal with the attitude at failure.
    F, F0 = bupt.fk(Q[-1]), bupt.fk(q_final)
    assert np.linalg.norm(F[:3, 3] - t["goal"]) <= t["trajectory"]["path_tolerance_m"]
    assert np.abs(F[:3, :3] - F0[:3, :3]).max() < 1e-4
    # Blended, it flies in less time than stopping at every vertex of the same path.
    stop = fs.joint_path_trajectory(bupt, "J2", P, np.asarray(t["goal"]), F0[:3, :3], dt=0.1)
    assert stop.ok and (tt[-1] < stop.duration) == (t["trajectory"]["corners"] == "blend" and len(P) > 2), \
        (tt[-1], stop.duration, t["trajectory"]["corners"])
    # Free, independently of FCL.
    d, d_self = bupt_distance(bupt, resample(Q, 0.02, chain_length(bupt, Q[0])), TRUSS_BOX)
    assert d.min() > 0 and d_self.min() > 0, (d.min(), d_self.min())


def test_warnings_say_what_goes_unchecked(tmp_path, bupt):
    """collision.warnings: an arm without shapes cannot strike the obstacles; an obstacle farther
    from the base than the chain's length plus the shapes' reach can never be struck (checked
    here from the robot's DH frames: the bound is larger than any link point's distance)."""
    import re

    far = "  - {name: moon, sphere: {center: [40.0, 0.0, 0.0], radius: 1.0}}"
    s, _ = run(write(tmp_path, "far.yaml", obstacles=TRUSS + "\n" + far))
    (w,) = s["collision"]["warnings"]
    m = re.fullmatch(r"obstacle 'moon' lies ([0-9.]+) m from the base, beyond the ([0-9.]+) m any part of the arm "
                     r"can reach: it can never be struck \(a misplaced obstacle\?\)", w)
    assert m, w
    assert float(m.group(1)) == pytest.approx(39.0, abs=0.05)
    O = bupt.joint_frames(np.random.default_rng(0).uniform(bupt.lower, bupt.upper, (2000, 7)))[:, :, :3, 3]
    assert np.linalg.norm(O, axis=2).max() + 0.2 <= float(m.group(2)) < 39.0
    # The same arm without its capsules: nothing can be checked.
    bare = tmp_path / "bare.yaml"
    bare.write_text(fs.data_path("robots", "ssrms_bupt.yaml").read_text().replace(", collision: {radius: 0.2}", ""))
    p = write(tmp_path, "bare_s.yaml")
    p.write_text(p.read_text().replace(str(fs.data_path("robots", "ssrms_bupt.yaml")), str(bare)))
    s, _ = run(p)
    assert s["collision"]["warnings"] == [
        "robot 'ssrms_bupt' carries no collision shapes: its 1 obstacle(s) are not checked (give its DH joints "
        "collision: {radius: R}, or its URDF links <collision> elements)"]
    assert not s["collision"]["active"]


def test_goal_inside_an_obstacle_is_an_input_error(tmp_path):
    p = write(tmp_path, goal="[5.7, 1.3, -1.0]")
    with pytest.raises(fs.InputError, match=r"planning\.tasks\[0\]\.goal.*inside obstacle 'truss'"):
        run(p)


def test_start_inside_an_obstacle_is_an_input_error(tmp_path):
    p = write(tmp_path, goal="[5.75, 0.25, -3.25], start: [5.7, 1.3, -1.0]")
    with pytest.raises(fs.InputError, match=r"planning\.tasks\[0\]\.start.*\[5\.7, 1\.3, -1\] m lies inside obstacle 'truss'"):
        run(p)


def capsule_sphere_distance(robot, Q, c, r):
    """(N, 8) numpy distance of each capsule-carrying link of ssrms_bupt (L3, L4, L7: radius 0.2 m
    between consecutive joint frame origins) to a sphere; inf for the links without one."""
    O = robot.joint_frames(Q)[:, :, :3, 3]
    D = np.full((len(Q), 8), np.inf)
    for i in (3, 4, 7):
        a, b = O[:, i - 1], O[:, i]
        t = np.clip(np.einsum("ni,ni->n", c - a, b - a) / np.einsum("ni,ni->n", b - a, b - a), 0, 1)
        D[:, i] = np.linalg.norm(a + t[:, None] * (b - a) - c, axis=1) - r - 0.2
    return D


def test_colliding_trajectory_is_infeasible_and_names_pair_and_time(tmp_path, bupt):
    """A task whose start lies 1 m from the arm: the trajectory first moves the end-effector
    there on a straight line the planner does not plan, through a pebble placed on it. The
    treatment stops with exit 3 naming the pair and the time; independently, on the written
    trajectory resampled 200 times per sample step, the numpy distance of the named link to the
    pebble first reaches zero at that time, and every link is clear of it before."""
    q = np.radians([115.624920541, 76.0, 45.64160624, 105.431264912, -76.433979715, -82.051102988, -176.106940347])
    p0 = bupt.fk(q)[:3, 3]
    start, peb = p0 + [0, -1.0, 0], p0 + [0, -0.5, 0]
    goal = start + [0, -0.5, -0.5]
    pebble = f"  - {{name: pebble, sphere: {{center: {peb.round(3).tolist()}, radius: 0.1}}}}"
    p = write(tmp_path, goal=f"{goal.round(3).tolist()}, start: {start.round(3).tolist()}", obstacles=pebble)
    s, res = run(p)
    assert s["exit_code"] == 3 and s["status"] == "infeasible"
    import re

    m = re.fullmatch(r"task 'around_truss': trajectory: collides at t = ([0-9.e+-]+) s: link (L\d) and obstacle 'pebble'",
                     s["message"])
    assert m, s["message"]
    t_hit, link = float(m.group(1)), int(m.group(2)[1:])
    col = s["tasks"][0]["trajectory"]["collision"]
    assert not col["ok"] and col["pair"] == f"link L{link} and obstacle 'pebble'"
    assert col["time_s"] == pytest.approx(t_hit, abs=1e-5)
    # The written trajectory, straight joint segments between its samples (as the check takes it).
    t, Q = trajectory_q(table_columns(res.tables())["trajectory_around_truss.csv"])
    u = np.linspace(0, 1, 200, endpoint=False)
    td = np.concatenate([t[:-1, None] + u * np.diff(t)[:, None]]).ravel()
    Qd = (Q[:-1, None] + u[None, :, None] * np.diff(Q, axis=0)[:, None]).reshape(-1, 7)
    D = capsule_sphere_distance(bupt, Qd, peb.round(3), 0.1)
    first = int(np.argmax(D.min(1) <= 0))
    assert D.min(1)[first] <= 0 and np.all(D[:first] > 0)  # a contact, and nothing before it
    assert int(np.argmin(D[first])) == link  # the named link is the one in contact
    dt = np.diff(td).max()
    assert td[first - 1] - 1e-6 <= t_hit <= td[first] + 1e-6, (t_hit, td[first - 1], td[first], dt)


def test_configuration_at_failure_that_collides_is_reported(tmp_path, bupt):
    q = np.radians([115.624920541, 76.0, 45.64160624, 105.431264912, -76.433979715, -82.051102988, -176.106940347])
    tip = bupt.fk(q)[:3, 3]
    ob = f"  - {{name: tank, sphere: {{center: [{tip[0]}, {tip[1]}, {tip[2]}], radius: 0.5}}}}"
    s, _ = run(write(tmp_path, obstacles=ob))
    assert s["exit_code"] == 3 and s["status"] == "infeasible"
    import re

    m = re.fullmatch(r"the configuration at failure already collides: link (L\d) and obstacle 'tank' "
                     r"\(penetration ([0-9.]+) mm; allow the pair with collision.allowed_pairs if the model is wrong\)",
                     s["message"])
    assert m, s["message"]
    # The named link does reach into the tank (its capsule axis within 0.5 + 0.2 m of the centre).
    i = int(m.group(1)[1:])
    F = bupt.joint_frames(q)
    a, b = F[i - 1][:3, 3], F[i][:3, 3]
    t = np.clip(np.dot(tip - a, b - a) / np.dot(b - a, b - a), 0, 1)
    assert np.linalg.norm(a + t * (b - a) - tip) <= 0.7 + 1e-9
    # The penetration depth: the radii's sum less the axis-to-centre distance (capsule 0.2 m,
    # sphere 0.5 m), numpy against FCL's contact.
    depth = 0.7 - np.linalg.norm(a + t * (b - a) - tip)
    assert abs(s["collision"]["at_failure_penetration_m"] - depth) < 1e-6
    assert abs(float(m.group(2)) - 1000 * depth) < 0.05 + 1e-3 * 1000 * depth
    assert s["collision"]["at_failure_collides"]


@pytest.mark.slow
def test_packaged_truss_scenario(bupt):
    """data/scenarios/paper_j2_truss.yaml: the planned path's trajectory is certified free, the
    straight line from the pose at failure to the goal strikes the truss."""
    path = fs.data_path("scenarios", "paper_j2_truss.yaml")
    s, res = run(path)
    assert s["status"] == "done", s["message"]
    t = {x["name"]: x for x in s["tasks"]}["around_truss"]
    assert t["ok"] and t["trajectory"]["collision"]["ok"]
    world = scenario_world(path)
    q_final = np.radians(s["adjustment"]["final_configuration_deg"])
    F = bupt.fk(q_final)
    line = fs.joint_trajectory(bupt, 2, q_final, np.array([F[:3, 3], t["goal"]]), F[:3, :3])
    hit = world.check_motion(list(line.t), line.q)
    assert line.ok and not hit.ok and hit.contact.obstacle == "truss"
    both_halves_by_numpy(bupt, table_columns(res.tables())["trajectory_around_truss.csv"], line.q)
