"""A self-motion continuum counts once in the lock-angle study and the fixed-attitude map
(docs/method.md §3 step 1, §6), on an arm that has one: the KUKA iiwa 14 with J4 locked (spherical
shoulder and wrist: at every pose the arm turns about the shoulder-wrist line). Checked against
the per-angle IK collapsed by hand in numpy; on arms without a continuum, set A is every IK
solution exactly as the batched IK returns it."""
import sys
from pathlib import Path

import numpy as np
import pytest

import freeswing as fs
from freeswing.lock_angle import lock_angle_study

from test_lock_angle import _top_fraction_numpy

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "ik"))
from thirdparty_arms import load  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "dwwikp"))
from test_dwwikp import numpy_ikpi  # noqa: E402

KEYS = ("manipulability", "condition_number", "min_singular_value")
STUDY = dict(samples=2000, seeds=2, step=np.radians(10.0), cell=0.2)


@pytest.fixture(scope="module")
def iiwa():
    return load("iiwa")


@pytest.fixture(scope="module")
def q_fail(iiwa):
    """J4 at 40°, on the 10° sweep from its -120° limit. The shoulder-wrist distance depends on J4
    alone (±40° give the same), so only those two swept angles reach the pose."""
    q = np.random.default_rng(7).uniform(iiwa.lower, iiwa.upper)
    q[3] = np.radians(40.0)
    return q


@pytest.fixture(scope="module")
def study(iiwa, q_fail):
    return lock_angle_study(iiwa, "J4", q=q_fail, **STUDY)


def families_by_hand(robot, joint, angles, pose, q_fail):
    """Per swept angle: the IK rows (one call each) and, for a continuum, the row nearest q_fail
    with the failed joint at the angle (joint motion: with every range under one turn, the only
    way within the limits is the plain difference)."""
    assert np.all(robot.upper - robot.lower < 2 * np.pi)
    out = []
    for k, a in enumerate(angles):
        res = fs.ik_locked(robot, joint, a, pose, full=True)
        if len(res.q) == 0:
            continue
        frm = q_fail.copy()
        frm[joint - 1] = a
        pick = res.q[np.argmin(np.linalg.norm(res.q - frm, axis=1))]
        out.append((k, res.continuum, len(res.q), pick, res.q))
    return out


def test_continuum_family_counts_once_in_set_a(iiwa, q_fail, study):
    L = study
    pose = iiwa.fk(q_fail)
    fam = families_by_hand(iiwa, 4, np.asarray(L.angles), pose, q_fail)
    assert fam and all(c for _, c, _, _, _ in fam)  # every angle is a continuum on this arm
    samples = sum(n for _, _, n, _, _ in fam)
    assert samples > 20 * len(fam)  # what counting each sample would have made of set A
    assert L.set_a_count == L.set_a_families == len(fam)
    assert L.set_a_samples == samples
    A = L.set_a
    for m, (k, _, n, pick, _) in zip(A, fam):
        assert m.angle_index == k and m.continuum and m.family_samples == n
        np.testing.assert_allclose(m.q, pick, atol=1e-12)
    # the members' indices are their own, and set B is the top-fraction rule over the members
    Q = np.array([m.q for m in A])
    d = fs.degraded_indices(iiwa, Q, failed_joint="J4")
    for key in KEYS:
        np.testing.assert_allclose([getattr(m.indices, key) for m in A], getattr(d, key), rtol=1e-12)
    in_b = _top_fraction_numpy(*(getattr(d, key) for key in KEYS), 0.1)
    assert np.array_equal(in_b, [m.in_b for m in A]) and L.set_b_count == in_b.sum()
    assert L.set_c_count == len({m.angle_index for m, b in zip(A, in_b) if b})
    # the winner is a member of B at the chosen angle, and keeps the pose
    assert L.ok
    w = A[L.best_configuration_index]
    assert w.in_b and L.angles[w.angle_index] == L.best_angle
    np.testing.assert_allclose(iiwa.fk(w.q), pose, atol=1e-9)


def test_json_reports_the_families(study):
    import json
    js = json.loads(study.to_json())
    assert js["set_a_families"] == study.set_a_families and js["set_a_samples"] == study.set_a_samples
    assert js["set_a_count"] == study.set_a_count


@pytest.mark.parametrize("arm,joint", [("ssrms_bupt", 2), ("ssrms_bupt", 4), ("panda", 4)])
def test_without_a_continuum_set_a_is_every_solution(arm, joint):
    robot = (fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml"))) if arm == "ssrms_bupt"
             else load(arm))
    q = np.random.default_rng(11).uniform(robot.lower, robot.upper)
    L = lock_angle_study(robot, joint, q=q, **{**STUDY, "step": np.radians(20.0), "cell": 0.5})
    angles = np.asarray(L.angles)
    B = fs.ik_locked_batch(robot, joint, angles, np.broadcast_to(robot.fk(q), (len(angles), 4, 4)).copy(),
                           full=True)
    assert not np.any(B.continuum)
    A = L.set_a
    assert L.set_a_families == 0 and L.set_a_count == L.set_a_samples == len(B.q) == len(A)
    assert not any(m.continuum for m in A) and all(m.family_samples == 1 for m in A)
    assert np.array_equal(np.array([m.q for m in A]).reshape(B.q.shape), B.q)
    assert np.array_equal([m.angle_index for m in A], B.index)


def test_fixed_attitude_cell_of_a_continuum_counts_once(iiwa, q_fail):
    """A fixed-attitude cell whose centre is a continuum: its count is 1 (one family) and its value
    the minimum IKPI over the family's samples, by direct IK at the centre. With J4 locked the
    wrist point must lie on a sphere about the shoulder (a measure-zero set of grid centres), so
    each case is a one-cell map whose centre is put on it: the pose at failure with the wrist
    point moved along the sphere, the attitude kept."""
    angle = q_fail[3]
    T0 = iiwa.fk(q_fail)
    F = iiwa.joint_frames(q_fail)
    S, W = F[1, :3, 3], F[5, :3, 3]  # shoulder (J1-J3 meet) and wrist (J5-J7 meet) points
    rng = np.random.default_rng(1)
    ranges = None
    cells = 0
    for _ in range(6):
        u = rng.normal(size=3)
        c = T0[:3, 3] + S + np.linalg.norm(W - S) * u / np.linalg.norm(u) - W
        cell = 0.1
        m = fs.build_map(iiwa, "J4", angle, q_fail, mode="fixed-attitude", box=[*(c - cell / 2), *(c + cell / 2)],
                         cell=cell, samples=2000, seed=1, ranges=ranges, progress=False)
        ranges = m.meta["ranges"]
        np.testing.assert_allclose(m.centers().reshape(-1, 3)[0], c, atol=1e-12)
        T = T0.copy()
        T[:3, 3] = c
        res = fs.ik_locked(iiwa, 4, angle, T, full=True)
        u_cell, n_cell = float(m.ikpi.ravel()[0]), int(m.layers["count"].ravel()[0])
        if len(res.q) == 0:  # out of the limits
            assert np.isnan(u_cell) and n_cell == 0 and m.meta["continuum_cells"] == 0
            continue
        cells += 1
        assert res.continuum and len(res.q) > 20
        assert n_cell == 1 and m.meta["continuum_cells"] == 1
        v = numpy_ikpi(fs.degraded_indices(iiwa, res.q, failed_joint=4).to_dict(), ranges)
        assert u_cell == pytest.approx(float(np.float32(v.min())), abs=1e-6)
    assert cells >= 3
