"""The adjustment's torques against the URDF's torque (effort) limits on third-party arms
(example-robot-data's Panda and xArm7), checked with Pinocchio's recursive Newton-Euler on the
whole tree (fingers and flanges locked at zero), in orbit, from finite differences of the
positions the treatment writes (adjust_passive.csv, adjust_healthy.csv), not from the torques it
reports. The efforts are lowered until they bind, so the stages must slow down to keep them."""
import csv
import io
import json

import numpy as np
import pinocchio as pin
import pytest

import freeswing as fs
from third_party_arms import erd_path, rnea_torques, weak_urdf

# arm: (URDF, configuration at failure (deg), failed joint, target (deg), efforts J1..J7 (N m))
CASES = {
    # J6 free-swinging, J5 drives it (peak 0.057 N m with the file's 12 N m), the healthy joints
    # peak at 0.2-1.1 N m: every limit below what the unconstrained motions use.
    "panda": ("panda_description/urdf/panda.urdf", [0, -45, 0, -135, 0, 90, 45], "J6", 80,
              [0.4, 0.4, 0.4, 0.4, 0.03, 0.4, 0.4]),
    # J5 free-swinging, J4 drives it (0.71 N m unconstrained), healthy joints 0.02-0.3 N m.
    "xarm7": ("xarm_description/urdf/xarm7.urdf", [0, 20, 0, 60, 0, 40, 0], "J5", 10,
              [0.15, 0.15, 0.15, 0.35, 0.15, 0.15, 0.15]),
}


def read(text):
    rows = list(csv.DictReader(io.StringIO(text)))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


@pytest.mark.parametrize("arm", sorted(CASES))
def test_both_stages_keep_the_urdf_torque_limits_by_rnea(tmp_path, arm):
    rel, q_deg, failed, target_deg, efforts = CASES[arm]
    labels = fs.Robot.from_file(str(erd_path(rel))).joint_labels
    path = weak_urdf(tmp_path, rel, labels, efforts)
    robot = fs.Robot.from_file(str(path))
    q = np.radians(q_deg)
    res = fs.adjust(robot, failed, q, np.radians(target_deg), fs.AdjustmentOptions(passive=fs.PassiveOptions(dt=0.002)))
    r, files = json.loads(res.to_json()), dict(res.series_csv())  # as `freeswing adjust` writes them
    assert r["status"] == 0 and r["settled"] and r["stage2_settled"], r["message"]
    ps, hs = r["passive_stage"], r["healthy_stage"]
    # The limits bind: both stages had to slow down.
    assert ps["slowdowns"] >= 1 and hs["slowdowns"] >= 1
    k, a = robot.joint_index(failed), robot.joint_index(r["active_joint"])
    assert ps["active_limits"]["max_torque_nm"] == efforts[a]  # read from the file
    model = pin.buildModelFromUrdf(str(path))
    model.gravity.linear[:] = 0  # in orbit

    # Passive stage: the active joint's torque within its limit. The passive joint carries only
    # its viscous friction, so Newton-Euler must give -mu dq_p there (the simulation obeys the
    # same rigid-body dynamics as Pinocchio's model).
    P = read(files["adjust_passive.csv"])
    Q1 = np.tile(q, (len(P["t_s"]), 1))
    Q1[:, a], Q1[:, k] = np.radians(P["active_deg"]), np.radians(P["passive_deg"])
    tau1, V1 = rnea_torques(model, robot, Q1, P["t_s"], [a, k])
    ratio1 = np.abs(tau1[:, a]).max() / efforts[a]
    assert 0.8 < ratio1 <= 1.0 + 0.01, ratio1  # 10 ms samples of a 2 ms controller
    assert ratio1 == pytest.approx(ps["peak_torque_ratio"], abs=0.02)
    resid = tau1[:, k] + r["friction"] * V1[:, k]
    assert np.abs(resid).max() <= 0.1 * np.abs(tau1[:, k]).max() + 1e-9

    # Healthy-joint stage: every healthy joint within its limit; the locked joint does not move.
    H = read(files["adjust_healthy.csv"])
    Q2 = np.radians(np.column_stack([H[f"J{i + 1}_deg"] for i in range(robot.n)]))
    np.testing.assert_allclose(Q2[:, k], Q2[0, k], atol=1e-12)
    healthy = [i for i in range(robot.n) if i != k]
    tau2, _ = rnea_torques(model, robot, Q2, H["t_s"], healthy)
    ratio2 = (np.abs(tau2[:, healthy]) / np.asarray(efforts)[healthy]).max()
    assert 0.7 < ratio2 <= 1.0 + 0.01, ratio2  # 50 ms samples smooth the peaks
    assert ratio2 <= hs["peak_torque_ratio"] + 0.01
