"""Third-party 7-DOF arms treated end to end from their unmodified URDFs (example-robot-data's
Panda and xArm7), in orbit: a scenario naming only the robot, the failed joint, the
configuration at failure and one goal 0.2 m from the end-effector. Every trajectory the
treatment writes is checked independently: FK of its samples against the goal and the attitude
at failure, its positions against the URDF's limits, its rates by finite differences."""
import csv

import numpy as np
import pytest

import freeswing as fs
from third_party_arms import CHAINS, GOAL_OFFSET, TEST_SIZED, CoalContacts, erd_path, erd_robots, sized_scenario

Q_DEG = {"panda": [0, -45, 0, -135, 0, 90, 45], "xarm7": [0, 20, 0, 60, 0, 40, 0]}


def scenario(tmp_path, arm, joint, sized=True):
    text, robot, goal = sized_scenario(arm, joint, Q_DEG[arm], LOCK_PINNED.get((arm, joint), ""), sized)
    path = tmp_path / f"{arm}_{joint}.yaml"
    path.write_text(text)
    return path, robot, goal


def chain_scenario(tmp_path, name, rel, base, tip, joint, q_deg):
    """(path, robot, goal): the test-sized scenario of a whole robot's sub-chain (base_link ->
    tip_link), failing at `joint` from `q_deg`, with one goal 0.2 m from the end-effector."""
    robot = fs.Robot.from_file(str(erd_path(rel)), base_link=base, tip_link=tip)
    p0 = robot.fk(np.radians(q_deg))[:3, 3]
    goal = p0 + GOAL_OFFSET
    lo, hi = np.minimum(p0, goal) - 0.06, np.maximum(p0, goal) + 0.06
    path = tmp_path / f"{name}.yaml"
    path.write_text(f"robot: {{file: '{erd_path(rel)}', base_link: {base}, tip_link: {tip}}}\n"
                    f"failed_joint: {joint}\nq_at_failure_deg: {list(q_deg)}\n"
                    f"planning: {{tasks: [{{name: reach, goal: [{', '.join(f'{x:.6f}' for x in goal)}]}}]}}\n"
                    + TEST_SIZED.format(box=", ".join(f"{x:.4f}" for x in np.r_[lo, hi]), lock=""))
    return path, robot, goal


EFFORTS = {"panda": np.array([87, 87, 87, 87, 12, 12, 12.0]), "xarm7": np.array([50, 50, 30, 30, 30, 20, 20.0])}


def urdf_torques(arm, robot, Q, t):
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(erd_path(CHAINS[arm][0])))
    model.gravity.linear[:] = 0
    data = model.createData()
    vidx = [model.joints[model.getJointId(lb)].idx_v for lb in robot.joint_labels]
    qidx = [model.joints[model.getJointId(lb)].idx_q for lb in robot.joint_labels]
    V = np.gradient(Q, t, axis=0)
    A = np.gradient(V, t, axis=0)
    out = np.empty_like(Q)
    for m in range(len(t)):
        qp, v, a = pin.neutral(model), np.zeros(model.nv), np.zeros(model.nv)
        qp[qidx], v[vidx], a[vidx] = Q[m], V[m], A[m]
        out[m] = pin.rnea(model, data, qp, v, a)[vidx]
    return out


def seg_dist(p, a, b):
    u = b - a
    t = np.clip(np.dot(p - a, u) / max(np.dot(u, u), 1e-300), 0, 1)
    return np.linalg.norm(p - (a + t * u))


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def check_treatment(tmp_path, arm, joint, sized=True):
    path, robot, goal = scenario(tmp_path, arm, joint, sized)
    out = tmp_path / "out"
    s = fs.treat(str(path), str(out), figures=False).summary()
    assert s["exit_code"] == 0, s["message"]
    t = s["tasks"][0]
    assert t["path"]["found"] and t["trajectory"]["ok"]
    k = robot.joint_index(joint)
    X = read_csv(out / "trajectory_reach.csv")
    Q = np.radians(np.column_stack([X[f"J{i + 1}_deg"] for i in range(robot.n)]))
    # Within the URDF's position limits; the failed joint stays where it was braked.
    assert np.all(Q >= robot.lower - 1e-9) and np.all(Q <= robot.upper + 1e-9)
    np.testing.assert_allclose(Q[:, k], np.radians(s["map"]["locked_angle_deg"]), atol=1e-12)
    # Speeds by finite differences of the positions, against the URDF's velocity limits.
    dt = np.diff(X["t_s"])
    v = np.abs(np.diff(Q, axis=0)) / dt[:, None]
    assert np.all(v <= robot.max_velocity * (1 + 1e-6)), (v.max(0), robot.max_velocity)
    # Accelerations by second differences, against the documented default (a URDF has none): the
    # joint's speed limit / 2 s (docs/defaults.md).
    # robot.max_acceleration reports that default.
    assert not any(robot.max_acceleration_given)
    amax = robot.max_velocity / 2.0
    np.testing.assert_allclose(robot.max_acceleration, amax, rtol=1e-12)
    acc = np.abs(np.diff(np.diff(Q, axis=0) / dt[:, None], axis=0)) / (0.5 * (dt[1:] + dt[:-1]))[:, None]
    assert np.all(acc <= amax * (1 + 1e-6)), (acc.max(0) / amax)
    # Torques: Pinocchio's Newton-Euler of the whole tree (other joints locked, in orbit) on the
    # differenced positions, against the URDF's efforts.
    tau = urdf_torques(arm, robot, Q, X["t_s"])
    assert np.all(np.abs(tau) <= EFFORTS[arm] * (1 + 1e-3)), np.abs(tau).max(0) / EFFORTS[arm]
    # FK: the arm ends at the goal, holding one attitude throughout: the pose at failure's, as
    # the healthy-joint stage brought it back (within its tolerance).
    T = robot.fk(Q)
    tol = t["trajectory"]["path_tolerance_m"]
    assert np.linalg.norm(T[-1, :3, 3] - goal) <= tol
    W = np.array([T[0, :3, 3]] + t["path"]["waypoints"][1:])  # the path, from where the arm is
    assert max(min(seg_dist(p, a, b) for a, b in zip(W, W[1:])) for p in T[:, :3, 3]) <= tol
    angle = lambda A, B: np.arccos(np.clip((np.einsum("...ij,...ij->...", A, B) - 1) / 2, -1, 1))  # noqa: E731
    drift = angle(T[:, :3, :3], T[0, :3, :3]).max()
    assert drift <= t["trajectory"]["max_attitude_error_rad"] + 1e-9 and drift < 1e-3  # honest, small
    assert angle(T[0, :3, :3], np.asarray(s["pose_at_failure"]["rotation"])) < 1e-4
    np.testing.assert_allclose(T[0, :3, 3], s["pose_at_failure"]["position_m"], atol=1e-3)
    # The adjustment's written series (the active joint in adjust_passive.csv, every joint in
    # adjust_healthy.csv) within the limits by finite differences, the excursion equal to FK of
    # adjust_healthy.csv, and the chosen configuration the tied set-B member nearest the
    # post-brake configuration (brute force), as on paper_j2.
    from test_treat import check_excursion_and_choice, check_written_series_within_limits

    _, H, QH = check_written_series_within_limits(out, s, robot)
    check_excursion_and_choice(s, robot, H, QH)
    return s


@pytest.mark.parametrize("arm, joint", [
    ("panda", "J3"), ("xarm7", "J2"),
    # 35-65 s of CPU each: over the default tier's budget (tests/python/conftest.py)
    pytest.param("panda", "J6", marks=pytest.mark.slow), pytest.param("xarm7", "J5", marks=pytest.mark.slow)])
def test_treated_end_to_end_test_sized(tmp_path, arm, joint):
    check_treatment(tmp_path, arm, joint)


# xArm7 J6: pd-shooting reaches only [-154°, 40°] of it, so it is locked at -97° (its lower limit),
# where the goal cell lies next to a singularity: the joints change fast there, 38.8° between the
# goal cell and its corner neighbour (√3 cells apart: 0.56 of √3 × the 38.4° step per cell).
XARM7_J6 = ("xarm7", "J6")
# Pinned to the study as it was (a sweep from the lower limit, -97, -87, ... deg, and set B = the
# best 10 % of set A): with the multiples of the step (-90, -80, ...) and the relative set B the
# treatment locks J6 elsewhere within pd-shooting's reach, where the goal cell's IKPI is 0.87 < u_min
# (exit 3: a finding about that lock angle, not an error). This case tests the pipeline at -97 deg.
LOCK_PINNED = {XARM7_J6: ", range_deg: [-97, 180], thresholds: {top_fraction: 0.1}"}


@pytest.mark.slow
@pytest.mark.parametrize("arm, joint", [("panda", "J5"), XARM7_J6])
def test_more_failed_joints_test_sized(tmp_path, arm, joint):
    check_treatment(tmp_path, arm, joint)


@pytest.mark.slow
@pytest.mark.parametrize("arm, joint", [("panda", "J6"), ("xarm7", "J5")])
def test_minimal_scenario_with_every_default(tmp_path, arm, joint):
    """Nothing but the robot, the failed joint, q at failure and the goal: the defaults follow the
    arm's size (cells of reach / 25, the whole workspace, 10 samples per 3 cells)."""
    s = check_treatment(tmp_path, arm, joint, sized=False)
    assert s["map"]["cell"] == erd_robots()[arm].default_cell
    assert s["lock_angle"]["thresholds"]["rule"] == "relative"


@pytest.mark.slow  # 25 s of CPU: over the default tier's budget
def test_locked_elbow_is_a_finding_not_bad_input(tmp_path):
    """Panda J4 (the elbow) locked: with the attitude held the end-effector can only move on a
    sphere, so the map cannot start there or does not reach the goal off that sphere. The
    scenario is fine: exit 3 (infeasible), not 2 (bad input)."""
    path, _, _ = scenario(tmp_path, "panda", "J4")
    s = fs.treat(str(path), str(tmp_path / "out"), figures=False).summary()
    assert s["exit_code"] == 3, s["message"]
    assert (s["message"].startswith("map: branch_start:")
            or "lies in an unreachable cell" in s["message"]), s["message"]


@pytest.mark.slow
def test_on_the_ground_the_passive_joint_falls(tmp_path):
    """With gravity the passive joint hangs where gravity puts it: the treatment says so."""
    path, _, _ = scenario(tmp_path, "panda", "J6")
    path.write_text(path.read_text().replace("adjustment: {dt: 0.005}", "adjustment: {dt: 0.005}\ngravity: [0, 0, -9.81]"))
    s = fs.treat(str(path), str(tmp_path / "out"), figures=False).summary()
    assert s["exit_code"] == 3
    assert "did not settle" in s["message"] and "With gravity the passive joint is pulled toward" in s["message"]
    assert "run the scenario in orbit" in s["message"]
    # What it computed up to there is written: the passive joint, in the written series, never
    # comes to rest at the study's angle.
    P = read_csv(tmp_path / "out" / "adjust_passive.csv")
    assert abs(P["passive_deg"][-1] - s["lock_angle"]["best_angle_deg"]) > 1.0
    # The study is kinematic: the same angle and configuration as the same scenario in orbit.
    orbit = tmp_path / "orbit.yaml"
    orbit.write_text(path.read_text().replace("\ngravity: [0, 0, -9.81]", ""))
    assert "gravity" not in orbit.read_text()
    o = fs.treat(str(orbit), str(tmp_path / "out_orbit"), figures=False).summary()
    assert s["lock_angle"]["ok"] and o["lock_angle"]["ok"], o["message"]
    assert s["lock_angle"]["best_angle_deg"] == o["lock_angle"]["best_angle_deg"]
    assert s["lock_angle"]["best_configuration_deg"] == o["lock_angle"]["best_configuration_deg"]


@pytest.mark.slow
def test_excursion_bound_makes_the_treatment_infeasible(tmp_path):
    """adjustment.max_ee_excursion_m: a healthy-joint motion that takes the end-effector farther
    from its pose at failure is infeasible (exit 3), the message giving both distances; the
    distance is FK of the written adjust_healthy.csv."""
    path, robot, _ = scenario(tmp_path, "panda", "J6")
    text = path.read_text()
    assert "adjustment: {dt: 0.005}" in text
    path.write_text(text.replace("adjustment: {dt: 0.005}", "adjustment: {dt: 0.005, max_ee_excursion_m: 0.002}"))
    out = tmp_path / "out"
    s = fs.treat(str(path), str(out), figures=False).summary()
    assert s["exit_code"] == 3, s["message"]
    assert s["message"].startswith("healthy-joint stage: the motion to the final configuration takes the end-effector")
    assert "more than max_ee_excursion_m = 0.002 m" in s["message"]
    H = read_csv(out / "adjust_healthy.csv")
    Q = np.radians(np.column_stack([H[f"J{i + 1}_deg"] for i in range(robot.n)]))
    exc = np.linalg.norm(robot.fk(Q)[:, :3, 3] - np.asarray(s["pose_at_failure"]["position_m"]), axis=1)
    assert exc.max() > 0.002
    assert abs(exc.max() - s["adjustment"]["healthy_max_ee_excursion_m"]) < 1e-3
    said = float(s["message"].split("takes the end-effector ")[1].split(" m from")[0])
    assert said == pytest.approx(exc.max(), abs=1e-3)
    assert not s["tasks"] or not any(t.get("ok") for t in s["tasks"])  # stopped before planning


# Mobile manipulators' and dual-arm robots' right arms, with their fixed
# parts (torso, head, the other arm) as obstacles and the sampled allowed-collision matrix: the
# default collision settings. (file, base_link, tip_link, q at failure in deg, failed joint)
WHOLE_ROBOT_ARMS = {
    "pr2": ("pr2_description/urdf/pr2.urdf", "torso_lift_link", "r_wrist_roll_link", [-20, 10, -40, -60, 0, -40, 0], "J3"),
    "baxter": ("baxter_description/urdf/baxter.urdf", "right_arm_mount", "right_gripper", [0, -30, 0, 60, 0, 30, 0], "J2"),
}


@pytest.mark.slow  # 10-50 s each under load: the meshes' self-distances of the healthy stage
@pytest.mark.parametrize("arm", ["baxter", "pr2"])
def test_right_arm_of_a_whole_robot_treated_with_default_collision(tmp_path, arm):
    """A minimal test-sized scenario (robot, failed joint, q, a goal 0.2 m away) treated end to end
    with the default collision model; the written trajectory is checked here: within the URDF's
    limits (positions, speeds by finite differences), FK at the goal, and free of contacts when
    re-sampled densely (the world's own check at 10 points per written step). Both adjustment
    stages and the trajectory are also free of contact by coal on the exact meshes (Pinocchio's
    geometry of the whole URDF), and the stages' written rates keep the URDF's speed limits.
    Baxter J2: the motion that first brakes J2 at the study's angle collides (the ocp motion
    strikes right_arm_mount with right_lower_elbow): that attempt is refused, and the treatment
    goes on to a motion that is clear."""
    rel, base, tip, q_deg, joint = WHOLE_ROBOT_ARMS[arm]
    path, robot, goal = chain_scenario(tmp_path, arm, rel, base, tip, joint, q_deg)
    out = tmp_path / "out"
    s = fs.treat(str(path), str(out), figures=False).summary()
    assert s["exit_code"] == 0, s["message"]
    assert not s["collision"]["at_failure_collides"] and s["collision"]["allowed_matrix"] in ("sampled", "cache")
    X = read_csv(out / "trajectory_reach.csv")
    Q = np.radians(np.column_stack([X[f"J{i + 1}_deg"] for i in range(robot.n)]))
    assert np.all(Q >= robot.lower - 1e-9) and np.all(Q <= robot.upper + 1e-9)
    v = np.abs(np.diff(Q, axis=0)) / np.diff(X["t_s"])[:, None]
    assert np.all(v <= robot.max_velocity * (1 + 1e-6))
    assert np.linalg.norm(robot.fk(Q[-1])[:3, 3] - goal) <= s["tasks"][0]["trajectory"]["path_tolerance_m"]
    world = fs.collision.scenario_world(path)
    dense = (Q[:-1, None, :] + np.linspace(0, 1, 10)[None, :, None] * (Q[1:] - Q[:-1])[:, None, :]).reshape(-1, robot.n)
    assert not world.collides(dense).any()
    # The adjustment's two stages, as written: within the limits, clear by the world's check and by coal.
    P, H = read_csv(out / "adjust_passive.csv"), read_csv(out / "adjust_healthy.csv")
    coal = CoalContacts(rel, robot, world)
    for X in (P, H, read_csv(out / "trajectory_reach.csv")):
        Q = np.radians(np.column_stack([X[f"J{i + 1}_deg"] for i in range(robot.n)]))
        assert np.all(Q >= robot.lower - 1e-9) and np.all(Q <= robot.upper + 1e-9)
        v = np.abs(np.diff(Q, axis=0)) / np.diff(X["t_s"])[:, None]
        moving = [i for i in range(robot.n) if i != robot.joint_index(joint)]  # the passive joint swings free
        assert np.all(v[:, moving] <= robot.max_velocity[moving] * (1 + 1e-3)), v.max(axis=0)
        dense = (Q[:-1, None, :] + np.linspace(0, 1, 4)[None, :, None] * (Q[1:] - Q[:-1])[:, None, :]).reshape(-1, robot.n)
        assert not world.collides(dense).any()
        hits = [(np.degrees(q).round(2).tolist(), c) for q in dense[::2] for c in [coal.contacts(q)] if c]
        assert hits == [], hits[:3]
    if arm == "baxter":
        # The first motion found collides (the summary's attempts are the last round's: the note
        # says why the angle was re-chosen); the one chosen is certified clear.
        note = s["lock_angle"]["note"]
        assert "without a collision" in note and "collides at t = " in note and "right_lower_elbow" in note, note
        assert s["collision"]["passive_stage"]["ok"] and s["collision"]["passive_stage"]["min_distance_m"] > 0


@pytest.mark.slow  # about 20 s: Baxter's sampled matrix and study
def test_every_rule_kept_lock_candidate_colliding_is_said_as_such(tmp_path):
    """Baxter's right arm, J3 failed: every configuration the relative rule keeps collides. The
    message says what decided: the rule's bounds (recomputed here from set A's indices), how many
    it kept, that all of them collide, and how many members of set A are free outside the bounds;
    not absolute thresholds the rule never used."""
    import re

    from freeswing import _core
    from freeswing.data import data_dir

    rel, base, tip, q_deg, _ = WHOLE_ROBOT_ARMS["baxter"]
    path, robot, goal = chain_scenario(tmp_path, "baxter_j3", rel, base, tip, "J3", q_deg)
    res = _core.treat(str(path), str(data_dir()), None)
    L = res.lock
    assert res.status == 3 and not L.ok and L.set_b_count == 0
    msg = res.message
    assert "w > 100" not in msg and "kappa < 9" not in msg, msg
    m = re.search(r"relative rule \(each index within 25 % of set A's best: w >= ([0-9.e+-]+), kappa <= ([0-9.e+-]+), "
                  r"s >= ([0-9.e+-]+)\) keeps (\d+) of the (\d+) configurations of set A, and every one collides "
                  r"\((\d+) of set A collide\); (\d+) members of set A are free", msg)
    assert m, msg
    I = np.array([[c.indices.manipulability, c.indices.condition_number, c.indices.min_singular_value] for c in L.set_a])
    hit = np.array([c.collides for c in L.set_a])
    bounds = [0.75 * I[:, 0].max(), I[:, 1].min() / 0.75, 0.75 * I[:, 2].max()]
    np.testing.assert_allclose([float(m.group(i)) for i in (1, 2, 3)], bounds, rtol=1e-3)
    kept = (I[:, 0] >= bounds[0]) & (I[:, 1] <= bounds[1]) & (I[:, 2] >= bounds[2])
    assert int(m.group(4)) == kept.sum() > 0 and hit[kept].all()
    assert int(m.group(5)) == len(I) and int(m.group(6)) == hit.sum() and int(m.group(7)) == (~hit).sum() > 0


# (arm chain, q at failure in deg or None for q = 0 clamped into the limits, failed joint)
FOUND_IS_FLOWN = [
    (("tiago_description/robots/tiago.urdf", "torso_lift_link", "arm_tool_link"), None, "J4"),
    (("pr2_description/urdf/pr2.urdf", "torso_lift_link", "r_wrist_roll_link"), [-20, 10, -40, -60, 0, -40, 0], "J4"),
    (("tiago_pro_description/robots/tiago_pro.urdf", "torso_lift_link", "arm_right_tool_link"), None, "J2"),
    (("baxter_description/urdf/baxter.urdf", "right_arm_mount", "right_gripper"), [0, -30, 0, 60, 0, 30, 0], "J5"),
]


@pytest.mark.slow  # 2-40 s each under load
@pytest.mark.parametrize("chain, q_deg, joint", FOUND_IS_FLOWN, ids=["tiago-J4", "pr2-J4", "tiago_pro-J2", "baxter-J5"])
def test_a_found_path_is_flown_or_refused_before_the_search(tmp_path, chain, q_deg, joint):
    """Third-party arms, default collision, a test-sized scenario with a goal 0.2 m away: a task
    whose path is found is flown (trajectory ok); otherwise it is refused with its reason before
    any search (no path, and the message is one of the endpoint refusals), or an earlier stage
    said why. Never: a path found that the trajectory cannot follow (as TIAGo Pro J2 once had)."""
    rel, base, tip = chain
    robot = fs.Robot.from_file(str(erd_path(rel)), base_link=base, tip_link=tip)
    q = np.radians(q_deg) if q_deg is not None else np.clip(np.zeros(robot.n), robot.lower, robot.upper)
    path, robot, goal = chain_scenario(tmp_path, "arm", rel, base, tip, joint, np.degrees(q).round(9).tolist())
    s = fs.treat(str(path), str(tmp_path / "out"), figures=False).summary()
    for t in s["tasks"]:
        if t["path"]["found"]:
            assert t["trajectory"]["ok"], t["trajectory"]["message"]
        else:
            assert any(k in t["message"] for k in ("lies in an unreachable cell", "is below u_min",
                                                   "not reachable on the arm's IK branch", "outside the map")), t["message"]
    if s["exit_code"] != 0 and not s["tasks"]:
        assert not s["message"].startswith("map: branch_start"), s["message"]  # the map starts from the arm


# #24: every joint of the third-party arms is treated. Each of the 14 failures of Panda's and
# xArm7's test-sized scenario (in orbit) ends done, its written series checked as above, except the
# elbow (J4): there a controller finds the motion (the adjustment's series are checked within the
# limits) but with the elbow and the attitude held the end-effector moves on a sphere, off which
# the task's goal lies: a finding about the task (exit 3 at the map or the planning), not the drive.
EVERY_JOINT = [(arm, f"J{j}") for arm in ("panda", "xarm7") for j in range(1, 8)]


@pytest.mark.slow  # 1-3 s of CPU each, 15 s in all
@pytest.mark.parametrize("arm, joint", EVERY_JOINT, ids=[f"{a}-{j}" for a, j in EVERY_JOINT])
def test_every_joint_of_the_third_party_arms_is_treated(tmp_path, arm, joint):
    if joint != "J4":
        check_treatment(tmp_path, arm, joint)
        return
    from test_treat import check_written_series_within_limits

    path, robot, _ = scenario(tmp_path, arm, joint)
    s = fs.treat(str(path), str(tmp_path / "out"), figures=False).summary()
    a = s["adjustment"]
    assert s["exit_code"] == 3 and a["settled"] and a["stage2_settled"], s["message"]
    assert (s["message"].startswith("map: branch_start:")
            or "lies in an unreachable cell" in s["message"]), s["message"]
    check_written_series_within_limits(tmp_path / "out", s, robot)
