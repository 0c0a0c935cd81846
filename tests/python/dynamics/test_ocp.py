"""The ocp controller (several active joints at once, CasADi/IPOPT) checked independently on a
third-party arm (example-robot-data's xArm7, in orbit, low friction): the written series obey the
passive joint's equation of motion (second differences of the written positions through
Pinocchio's rnea), the passive joint ends at rest at the written lock angle, every written series
keeps the robot file's limits by finite differences, where no single joint reaches the target."""
import json

import numpy as np
import pytest

import freeswing as fs
from test_active_joints import read, rnea, xarm  # noqa: F401  (xarm: the shared fixture, in orbit)

pytestmark = pytest.mark.skipif("ocp" not in fs.controllers(), reason="built without CasADi (no ocp)")


def check_every_joint(robot, model, res, active):
    s, files = json.loads(res.to_json()), dict(res.series_csv())
    P = read(files["adjust_passive.csv"])
    n, k = robot.n, robot.joint_index(s["failed_joint"])
    t = P["t_s"]
    assert np.diff(t).max() <= 0.01 + 1e-9
    Q = np.radians(np.column_stack([P[f"J{i + 1}_deg"] for i in range(n)]))
    V = np.gradient(Q, t, axis=0)
    A = np.gradient(V, t, axis=0)
    tb, mu = s["passive_settle_time_s"], s["friction"]
    free = t < tb - 0.05
    resid, coupling = [], []
    for i in np.flatnonzero(free)[2:-2]:
        resid.append(rnea(model, robot, Q[i], V[i], A[i])[k] + mu * V[i, k])
        a_only, v_only = A[i].copy(), V[i].copy()
        a_only[k] = v_only[k] = 0
        coupling.append(rnea(model, robot, Q[i], v_only, a_only)[k])
    resid, coupling = np.abs(resid), np.abs(coupling)
    assert coupling.max() > 0
    assert resid.max() <= 0.02 * coupling.max(), (resid.max(), coupling.max())
    np.testing.assert_allclose(P[f"J{k + 1}_torque_nm"][free], -mu * V[free, k], atol=0.02 * coupling.max())
    # At rest at the written lock angle, which is the target.
    assert abs(np.degrees(Q[-1, k]) - s["passive_final_deg"]) <= 0.1
    assert abs(s["passive_final_deg"] - s["target_deg"]) <= 0.1
    assert abs(P[f"J{k + 1}_rate_deg_s"][-1]) <= 0.01
    assert abs(V[-3:, k]).max() <= np.radians(0.01) + 1e-12
    # Every joint within the robot file's limits, by finite differences of the written positions.
    assert np.all(Q >= robot.lower - 1e-9) and np.all(Q <= robot.upper + 1e-9)
    # The limits in force: the file's (speed: the URDF's <limit velocity>), the defaults where it has none.
    lim = fs._core.motion_limits(robot)
    vmax, amax = np.asarray(lim.velocity), np.asarray(lim.acceleration)
    file_v = np.asarray(robot.max_velocity)
    assert np.all((file_v == 0) | (vmax <= file_v + 1e-12))
    vidx = [model.joints[model.getJointId(lb)].idx_v for lb in robot.joint_labels]
    effort = np.asarray(model.effortLimit)[vidx]
    vel = np.abs(np.diff(Q, axis=0)) / np.diff(t)[:, None]
    acc = np.abs(np.diff(np.diff(Q, axis=0) / np.diff(t)[:, None], axis=0)) / (0.5 * (t[2:] - t[:-2]))[:, None]
    for j in active:
        if vmax[j] > 0:
            assert vel[:, j].max() <= vmax[j] * 1.001, (j, vel[:, j].max(), vmax[j])
        if amax[j] > 0:
            assert acc[:, j].max() <= amax[j] * 1.05, (j, acc[:, j].max(), amax[j])
        if effort[j] > 0:
            assert np.abs(P[f"J{j + 1}_torque_nm"]).max() <= effort[j], j
    still = [i for i in range(n) if i not in active and i != k]
    np.testing.assert_allclose(Q[:, still], np.broadcast_to(Q[0, still], Q[:, still].shape), atol=1e-12)
    return s, P, Q


@pytest.mark.slow
def test_two_joints_loop_the_free_joint_where_no_single_joint_reaches(xarm):
    """xArm7, J4 failing at 76.4 deg, in orbit, friction 0.002 N m s/rad, target 86 deg: J3 and J5
    alone cannot bring J4 there (their single-joint motions are refused); both at once can."""
    robot, model = xarm
    q = np.radians([0, 20, 0, 76.4, 0, 40, 0])
    target = np.radians(86.0)
    fq = q.copy()
    fq[3] = target
    res = fs.adjust(robot, "J4", q, target, fs.AdjustmentOptions(
        passive=fs.PassiveOptions(controller="ocp", dt=0.005, friction=0.002, params={"intervals": 10}),
        active=["J3", "J5"], band_samples=0), final_q=fq)
    s = json.loads(res.to_json())
    assert res.status == 0, res.message
    singles = [a for a in s["attempts"] if a["controller"] == "pd-shooting"]
    assert {a["active_joint"] for a in singles} == {"J3", "J5"} and not any(a["reached"] for a in singles)
    assert s["active_joints"] == ["J3", "J5"] and s["controller"] == "ocp"
    assert s["ocp"]["solver_status"] in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    _, _, Q = check_every_joint(robot, model, res, [2, 4])
    # Both joints moved (a two-joint motion, not one joint's).
    assert np.ptp(Q[:, 2]) > np.radians(1) and np.ptp(Q[:, 4]) > np.radians(1)
