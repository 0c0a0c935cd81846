"""Any healthy joint as the active one, and braking in motion, checked against Pinocchio on
third-party arms (example-robot-data's xArm7): the reduced model is the full model's block, and
the written series obey the passive joint's equation of motion (second differences of the written
positions through Pinocchio's rnea), end at rest at the written lock angle and keep every limit."""
import csv
import io
import json

import numpy as np
import pinocchio as pin
import pytest

import freeswing as fs
from third_party_arms import in_orbit


@pytest.fixture(scope="module")
def xarm():
    return in_orbit("xarm7")


def pin_index(model, robot):
    vidx = [model.joints[model.getJointId(lb)].idx_v for lb in robot.joint_labels]
    qidx = [model.joints[model.getJointId(lb)].idx_q for lb in robot.joint_labels]
    return qidx, vidx


def rnea(model, robot, q, v, a):
    qidx, vidx = pin_index(model, robot)
    data = model.createData()
    qp, vp, ap = pin.neutral(model), np.zeros(model.nv), np.zeros(model.nv)
    qp[qidx], vp[vidx], ap[vidx] = q, v, a
    return pin.rnea(model, data, qp, vp, ap)[vidx]


def test_any_active_joint_is_the_full_model_block_by_pinocchio(xarm):
    robot, model = xarm
    qidx, vidx = pin_index(model, robot)
    data = model.createData()
    rng = np.random.default_rng(3)
    for k in range(robot.n):
        q = rng.uniform(np.maximum(robot.lower, -3), np.minimum(robot.upper, 3))
        for a in range(robot.n):
            if a == k:
                continue
            m = fs.reconfigure(robot, k + 1, q, active=f"J{a + 1}")
            assert (m.active_index, m.passive_index) == (a, k)
            qp = pin.neutral(model)
            qp[qidx] = q
            M = pin.crba(model, data, qp)
            M = np.triu(M) + np.triu(M, 1).T
            blk = M[np.ix_([vidx[a], vidx[k]], [vidx[a], vidx[k]])]
            np.testing.assert_allclose(m.mass_matrix(q[a], q[k]), blk, rtol=1e-8, atol=1e-10)
            v = np.zeros(robot.n)
            v[a], v[k] = 0.4, -0.3
            h = rnea(model, robot, q, v, np.zeros(robot.n))
            np.testing.assert_allclose(m.bias(q[a], q[k], 0.4, -0.3), h[[a, k]], rtol=1e-7, atol=1e-10)


def read(text):
    rows = list(csv.DictReader(io.StringIO(text)))
    return {c: np.array([float(r[c]) for r in rows]) for c in rows[0]}


def check_written_series(robot, model, res, tol_resid=0.02):
    """The adjust_passive.csv of `res`: every joint's columns, the passive row of
    M q'' + h = tau from second differences of the written positions by Pinocchio, rest at the
    written lock angle, and every limit by finite differences."""
    s, files = json.loads(res.to_json()), dict(res.series_csv())
    P = read(files["adjust_passive.csv"])
    n, k = robot.n, robot.joint_index(s["failed_joint"])
    a = robot.joint_index(s["active_joint"])
    t = P["t_s"]
    assert np.diff(t).max() <= 0.01 + 1e-9
    Q = np.radians(np.column_stack([P[f"J{i + 1}_deg"] for i in range(n)]))
    np.testing.assert_allclose(np.degrees(Q[:, a]), P["active_deg"])
    np.testing.assert_allclose(np.degrees(Q[:, k]), P["passive_deg"])
    V = np.gradient(Q, t, axis=0)
    A = np.gradient(V, t, axis=0)
    # The passive joint's equation of motion while it swings, away from the brake instant.
    tb = s["passive_settle_time_s"]
    free = t < tb - 0.05
    mu = s["friction"]
    resid, coupling = [], []
    for i in np.flatnonzero(free)[2:-2]:
        tau = rnea(model, robot, Q[i], V[i], A[i])
        resid.append(tau[k] + mu * V[i, k])
        a_only = A[i].copy()
        a_only[k] = 0
        v_only = V[i].copy()
        v_only[k] = 0
        coupling.append(rnea(model, robot, Q[i], v_only, a_only)[k])
    resid, coupling = np.abs(resid), np.abs(coupling)
    assert coupling.max() > 0
    assert resid.max() <= tol_resid * coupling.max(), (resid.max(), coupling.max())
    # The written passive torque is its friction before the brake.
    np.testing.assert_allclose(P[f"J{k + 1}_torque_nm"][free], -mu * np.radians(P["passive_rate_deg_s"][free]),
                               atol=0.02 * coupling.max())
    # At rest at the written lock angle.
    assert abs(P["passive_deg"][-1] - s["passive_final_deg"]) <= 0.1
    assert abs(s["passive_final_deg"] - s["target_deg"]) <= 0.1
    assert abs(P["passive_rate_deg_s"][-1]) <= 0.01
    assert abs(V[-3:, k]).max() <= np.radians(0.01) + 1e-12
    # Every joint within its limits, by finite differences of the written positions.
    L = s["passive_stage"]["active_limits"]
    assert np.all(Q >= robot.lower - 1e-9) and np.all(Q <= robot.upper + 1e-9)
    vel = np.abs(np.diff(Q[:, a])) / np.diff(t)
    assert vel.max() <= np.radians(L["max_velocity_deg_s"]) * 1.001
    acc = np.abs(np.diff(np.diff(Q[:, a]) / np.diff(t))) / (0.5 * (t[2:] - t[:-2]))  # midpoint speeds
    assert acc.max() <= np.radians(L["max_acceleration_deg_s2"]) * 1.05
    still = [i for i in range(n) if i not in (a, k)]
    np.testing.assert_allclose(Q[:, still], np.broadcast_to(Q[0, still], Q[:, still].shape), atol=1e-12)
    return s, P


XARM_Q_J4 = [0, 20, 0, 76.4, 0, 40, 0]


def test_xarm7_j4_lock_angle_refused_by_its_neighbour_is_treated_by_another_joint(xarm):
    """J4 failing at 76.4 deg with a lock angle 3.6 deg away: its neighbour J3 cannot bring it
    there (the refusal of before), another healthy joint can."""
    robot, model = xarm
    q, target = np.radians(XARM_Q_J4), np.radians(80.0)
    front = fs.adjust(robot, "J4", q, target, fs.AdjustmentOptions(
        passive=fs.PassiveOptions(brake="settled", dt=0.002), active="front", band_samples=0))
    assert front.status == 3
    assert "[pd-shooting, active J3, closest 76.4 deg] pd-shooting: no set-point" in front.message
    assert "[pfl, active J3" in front.message  # every controller's attempt, with its closest angle
    res = fs.adjust(robot, "J4", q, target, fs.AdjustmentOptions(passive=fs.PassiveOptions(dt=0.002), band_samples=9))
    s = json.loads(res.to_json())
    assert res.status == 0, res.message
    assert s["attempts"][0]["active_joint"] == "J3" and not s["attempts"][0]["reached"]
    assert s["active_joint"] != "J3"
    # auto's rule: the earliest brake among the joints that reach.
    reached = [a for a in s["attempts"] if a["reached"]]
    assert s["passive_settle_time_s"] == min(a["passive_settle_time_s"] for a in reached)
    assert s["active_joint"] in s["decision"]
    # One band per healthy joint (J4 is not cyclic: no band of all of them at once, cruise).
    assert {b["active_joint"] for b in s["reachable_bands"]} == {f"J{i}" for i in (1, 2, 3, 5, 6, 7)}
    assert s["stage2_settled"] and s["ee_position_error_m"] < 1e-3
    check_written_series(robot, model, res)


def test_single_joint_braked_in_motion_obeys_the_equation_of_motion(xarm):
    """The same failure driven by J6 alone, braked in motion by pd-shooting: the passive joint's equation of
    motion on the written series by Pinocchio, at rest at the written lock angle."""
    robot, model = xarm
    q, target = np.radians(XARM_Q_J4), np.radians(80.0)
    res = fs.adjust(robot, "J4", q, target, fs.AdjustmentOptions(
        passive=fs.PassiveOptions(controller="pd-shooting", brake="in-motion", dt=0.002), active="J6", band_samples=0))
    assert res.status == 0, res.message
    assert res.passive.brake_in_motion and abs(res.passive.active_speed_at_brake) > np.radians(0.1)
    check_written_series(robot, model, res)
