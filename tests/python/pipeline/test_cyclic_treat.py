"""A cyclic free joint (J1 of a fixed base in orbit; an axisymmetric last joint such as
ssrms_bupt's J7): nothing in the reduced model depends on its angle, so no rest-to-rest motion
moves it, but a healthy joint still moving when it is braked at rest shifts it. `treat` sweeps
the band the healthy joints can brake it at that way and locks it inside it (docs/dynamics.md).

Checked on the written adjust_passive.csv, independently of the controller's reduced model: the
momentum balance of the full arm, mu (q_k(T) - q_k(0)) = p_k(0) - p_k(T) with p_k = (M(q) qdot)_k
at the brake instant T (exact for a cyclic coordinate), M from a numpy model written here from
the DH file (ssrms_bupt) or from Pinocchio's crba on the URDF (xArm7). Whole treatments (map,
planning): slow tier."""
import csv
import json

import numpy as np
import pytest
import yaml

import freeswing as fs
from freeswing.io import as_read_back
from dh_numpy import dh_mass_matrix
from third_party_arms import CHAINS, erd_path, erd_robots


def view_bands(bands):
    """ActiveJointBands as summary.json writes them (reachable_bands), from the typed fields."""
    return [{"active_joint": b.active_joint, "intervals_deg": as_read_back(np.degrees(np.asarray(b.intervals)).reshape(-1, 2)),
             "note": b.note} for b in bands]


def pin_mass_matrix(arm, robot):
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(erd_path(CHAINS[arm][0])))
    data = model.createData()
    vidx = [model.joints[model.getJointId(lb)].idx_v for lb in robot.joint_labels]
    qidx = [model.joints[model.getJointId(lb)].idx_q for lb in robot.joint_labels]

    def M(q):
        qp = pin.neutral(model)
        qp[qidx] = q
        full = pin.crba(model, data, qp)
        full = np.triu(full) + np.triu(full, 1).T
        return full[np.ix_(vidx, vidx)]
    return M


def read_csv(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def check_cyclic_lock(out, mass_matrix, n, moved_deg):
    """The treatment in `out` locked its cyclic joint inside the healthy joints' bands, braked in
    motion, by the full arm's momentum balance on the written series; returns the summary."""
    s = json.loads((out / "summary.json").read_text())
    assert s["exit_code"] == 0, s["message"]
    ad, la = s["adjustment"], s["lock_angle"]
    k = int(s["failed_joint"][1:]) - 1
    lock = la["best_angle_deg"]
    # Inside the band of the joint that drove it, and in summary.json's union.
    # Inside the union of the bands the study swept (one joint's, or all of them at once: pfl,
    # whose reach the bands do not map, may then be the controller that gets there).
    ivs = [iv for b in ad["reachable_bands"] for iv in b["intervals_deg"]]
    assert any(lo - 1e-6 <= lock <= hi + 1e-6 for lo, hi in ivs), (lock, ad["reachable_bands"])
    assert la["reachable_bands"] == ad["reachable_bands"]
    assert ad["brake_in_motion"] and abs(ad["active_speed_at_brake_deg_s"]) > 1e-3
    P = read_csv(out / "adjust_passive.csv")
    t = P["t_s"]
    Q = np.radians(np.column_stack([P[f"J{i + 1}_deg"] for i in range(n)]))
    V = np.radians(np.column_stack([P[f"J{i + 1}_rate_deg_s"] for i in range(n)]))
    T = ad["passive_settle_time_s"]
    i = int(np.searchsorted(t, T - 1e-9)) - 1  # the last written sample before the brake
    assert 0 < T - t[i] <= 0.0101
    # The passive joint at rest at the lock angle from the brake on; healthy joints moving then.
    after = t >= T - 1e-9
    assert np.abs(np.degrees(Q[after, k]) - lock).max() < 0.1
    assert np.abs(np.degrees(V[after, k])).max() < 0.01
    assert np.abs(np.delete(V[i], k)).max() > 1e-4
    q0, v0 = np.radians(s["q_at_failure_deg"]), np.radians(ad["dq_failure_deg_s"])
    mu = ad["friction"]
    p0 = (mass_matrix(q0) @ v0)[k]
    pT = (mass_matrix(Q[i]) @ V[i])[k]
    lhs = mu * (Q[i, k] - q0[k])
    assert abs(Q[i, k] - q0[k]) > np.radians(moved_deg)  # moved, not left where it coasts to
    assert lhs == pytest.approx(p0 - pT, rel=5e-3, abs=1e-9)
    return s


def test_numpy_dh_model_is_the_robots_mass_matrix():
    """The test's numpy model against the library's KDL mass matrix (so the balance below does
    not rest on an unchecked model)."""
    path = fs.data_path("robots", "ssrms_bupt.yaml")
    joints = yaml.safe_load(path.read_text())["joints"]
    robot = fs.Robot.from_file(str(path))
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = rng.uniform(-np.pi, np.pi, 7)
        np.testing.assert_allclose(dh_mass_matrix(joints, q), robot.mass_matrix(q), rtol=1e-9, atol=1e-9)


@pytest.mark.slow
def test_bupt_j7_locks_inside_its_band_braked_in_motion(tmp_path):
    path = fs.data_path("robots", "ssrms_bupt.yaml")
    joints = yaml.safe_load(path.read_text())["joints"]
    text = fs.data_path("scenarios", "bupt_j7.yaml").read_text()
    text = text.replace("../robots/ssrms_bupt.yaml", str(path)).replace("compare_with: [astar]", "")
    text = text.replace("samples: 50000", "samples: 3000").replace("seeds: 3", "seeds: 1")
    scen = tmp_path / "bupt_j7.yaml"
    scen.write_text(text)
    t = fs.treat(str(scen), str(tmp_path / "out"), figures="none")
    s = check_cyclic_lock(tmp_path / "out", lambda q: dh_mass_matrix(joints, q), 7, moved_deg=0.2)
    # The typed result's bands (the report's source), the several-joint band too, are summary.json's.
    assert view_bands(t.result.adjustment.bands) == s["adjustment"]["reachable_bands"]
    assert "is cyclic" in s["lock_angle"]["note"]


@pytest.mark.slow
def test_xarm7_j1_in_orbit_locks_inside_its_band_braked_in_motion(tmp_path):
    from test_urdf_arms_treat import scenario

    path, robot, _ = scenario(tmp_path, "xarm7", "J1")
    # A sweep finer than the band (about 3 deg wide here): narrower, it locks where J1 coasts to.
    # (J1 turns the whole arm about the base: the volumes tie within their spread, and the study
    # picks 0.02 deg from the rest angle.)
    path.write_text(path.read_text().replace("step_deg: 10", "step_deg: 0.5"))
    assert fs._core.passive_is_cyclic(fs.reconfigure(robot, "J1", np.radians([0, 20, 0, 60, 0, 40, 0]), active="J2"))
    t = fs.treat(str(path), str(tmp_path / "out"), figures="none")
    s = check_cyclic_lock(tmp_path / "out", pin_mass_matrix("xarm7", robot), 7, moved_deg=0.01)
    # The typed result's bands (the report's source), the several-joint band too, are summary.json's.
    assert view_bands(t.result.adjustment.bands) == s["adjustment"]["reachable_bands"]
    assert "is cyclic" in s["lock_angle"]["note"]
