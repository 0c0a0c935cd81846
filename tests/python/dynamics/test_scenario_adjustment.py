"""The packaged scenarios get through the underactuated adjustment for their own failed joint
(or, where physics forbids it, refuse with the reason), and paper_j2 is at the paper's pose.
About 5 s in all (pd-shooting at dt = 2 ms)."""
import re

import numpy as np
import pytest

import freeswing as fs
from freeswing import _core

PAPER_Q_DEG = [114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61]  # paper §5, optimal config

# Representative target (deg) inside the range each failed joint can be brought to with the
# active joint within its speed, acceleration (and for Canadarm2 torque) limits.
TARGETS = {"paper_j2": 94, "bupt_j3": 42, "bupt_j4": 60, "bupt_j5": 0, "bupt_j6": -85,
           "canadarm2_j3": 35}
# Nothing in the reduced model depends on these joints' angles: no neighbour can move them.
UNCONTROLLABLE = {"bupt_j1", "bupt_j7"}


def load(name):
    s = _core.load_scenario(str(fs.data_path("scenarios", name + ".yaml")), str(fs.data_path()))
    robot = fs.Robot.from_file(s["robot_path"])
    model = fs.reconfigure(robot, s["failed_joint"], s["q_at_failure"], dq=s["dq_at_failure"])
    return s, robot, model


def test_paper_scenario_is_at_the_paper_pose():
    s, robot, _ = load("paper_j2")
    T = robot.fk(s["q_at_failure"])
    T_paper = robot.fk(np.radians(PAPER_Q_DEG))
    assert np.abs(T - T_paper).max() < 1e-9
    # ...and on the paper configuration's IK branch: the nearest of ik_locked's solutions.
    S = fs.ik_locked(robot, 2, s["q_at_failure"][1], T_paper)
    nearest = S[np.argmin(np.abs(S - np.radians(PAPER_Q_DEG)).sum(1))]
    assert np.abs(nearest - s["q_at_failure"]).max() < 1e-8


@pytest.mark.parametrize("name", sorted(TARGETS))
def test_adjustment_settles_for_each_packaged_scenario(name):
    s, robot, model = load(name)
    a = model.active_index
    target = np.radians(TARGETS[name])
    r = _core.adjust_passive(model, target, controller=s["adjustment"]["controller"], dt=2e-3)
    assert r.settled
    assert abs(np.degrees(r.passive_final) - TARGETS[name]) < 0.1
    qa = r.series.qa
    assert np.all((qa >= robot.lower[a]) & (qa <= robot.upper[a]))
    assert abs(np.degrees(r.active_final - model.qa0)) > 1  # the active joint did the work
    # Within its rate limits, by finite differences of the recorded angles (10 ms apart).
    t = r.series.t
    k = 5
    h = t[2 * k:] - t[k:-k]
    v = (qa[2 * k:] - qa[:-2 * k]) / (2 * h)
    acc = (qa[2 * k:] - 2 * qa[k:-k] + qa[:-2 * k]) / h**2
    assert np.abs(v).max() <= r.limits.velocity * (1 + 1e-6)
    assert np.abs(acc[:-1]).max() <= r.limits.acceleration * (1 + 1e-3)
    if r.limits.torque > 0:
        assert r.peak_torque <= r.limits.torque


def test_paper_scenario_has_the_papers_shape():
    # J1 moves and stops; J2, swinging at failure, is braked at the target well after J1 is still.
    # Within J1's limits (4°/s, 2°/s²) pd-shooting reaches 93.4–102°, not the paper's 92°.
    s, robot, model = load("paper_j2")
    assert np.degrees(model.dqp0) == pytest.approx(4.0)
    for tgt in (94, 95, 97):
        r = _core.adjust_passive(model, np.radians(tgt), dt=2e-3)
        assert r.settled and abs(np.degrees(r.passive_error)) < 0.1
        assert np.degrees(abs(r.qa_star - model.qa0)) < 60
        assert r.active_settle_time < 20 and r.passive_settle_time > 15
        assert np.degrees(r.peak_active_speed) <= 4 + 1e-9
    refused = _core.adjust_passive(model, np.radians(92), dt=2e-3, brake="settled")
    assert not refused.settled and len(refused.series.t) == 0
    assert re.search(r"settles only within \[93\.\d+, 10\d(\.\d+)?\] deg", refused.refusal), refused.refusal


@pytest.mark.parametrize("name", sorted(UNCONTROLLABLE))
def test_uncontrollable_joints_refuse_with_their_rest_angle(name):
    s, robot, model = load(name)
    assert _core.passive_is_cyclic(model)
    k = model.passive_index
    refused = _core.adjust_passive(model, s["q_at_failure"][k] + 0.5, dt=2e-3, brake="settled")
    assert not refused.settled and "comes to rest at" in refused.refusal


def test_cyclic_j7_is_moved_by_j2_braked_in_motion():
    """J7 of ssrms_bupt is cyclic (axisymmetric last link): no rest-to-rest motion moves it, but
    J2 cruising when J7 is braked at rest shifts it by -M_72 qdot_2(T) / mu (M_72/M_77 = 0.97 at
    the packaged state). Checked against the momentum balance of the full arm: for a cyclic joint
    mu (q7(T) - q7(0)) = p_7(0) - p_7(T) exactly, p_7 = (M(q) qdot)_7 from the full mass matrix."""
    s, robot, _ = load("bupt_j7")
    q0 = s["q_at_failure"]
    m = fs.reconfigure(robot, "J7", q0, active="J2", dq=s["dq_at_failure"])
    assert _core.passive_is_cyclic(m)
    target = q0[6] + np.radians(5.0)
    r = _core.adjust_passive(m, target, dt=2e-3)
    assert r.settled and r.brake_in_motion
    assert abs(np.degrees(r.passive_final - target)) < 0.05
    assert abs(r.active_speed_at_brake) > 1e-3  # braked while J2 still moves
    i = int(np.searchsorted(r.series.t, r.passive_settle_time)) - 1  # the last sample before the brake
    q = q0.copy()
    q[1], q[6] = r.series.qa[i], r.series.qp[i]
    M = robot.mass_matrix(q)
    v = np.zeros(robot.n)
    v[1], v[6] = r.series.dqa[i], r.series.dqp[i]
    p_T = (M @ v)[6]
    v0 = np.zeros(robot.n)
    v0[1], v0[6] = m.dqa0, m.dqp0
    p_0 = (robot.mass_matrix(q0) @ v0)[6]
    assert r.friction * (r.series.qp[i] - q0[6]) == pytest.approx(p_0 - p_T, rel=2e-3, abs=1e-6 * abs(p_0 - p_T) + 1e-9)
    # J2 within its limits, then at rest.
    L = r.limits
    assert np.abs(r.series.dqa).max() <= L.velocity * (1 + 1e-6)
    assert abs(r.series.dqa[-1]) < 1e-4
    assert np.all((r.series.qa >= robot.lower[1]) & (r.series.qa <= robot.upper[1]))


def test_adjust_command_takes_velocities_at_failure(tmp_path):
    import json

    from freeswing.cli import main

    s, robot, _ = load("paper_j2")
    out = tmp_path / "a.json"
    rc = main(["adjust", "--robot", s["robot_path"], "--failed-joint", "J2",
               "--q-deg", *map(str, np.degrees(s["q_at_failure"])), "--dq-deg-s", "0", "4", "0", "0", "0", "0", "0",
               "--target-deg", "96", "--dt", "0.002", "--json", str(out)])
    assert rc == 0
    j = json.loads(out.read_text())
    assert j["dq_failure_deg_s"][1] == pytest.approx(4.0)
    assert abs(j["passive_final_deg"] - 96) < 0.1
    assert j["passive_stage"]["peak_velocity_ratio"] <= 1 and j["passive_stage"]["peak_acceleration_ratio"] <= 1
    assert j["ee_position_error_m"] < 1e-3
