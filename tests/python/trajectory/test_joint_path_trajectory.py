"""The timing of a joint-space planner's path (joint_path_trajectory) on a third-party arm,
example-robot-data's Panda with its effort limits lowered until they bind, in orbit: every
sample lies on the path's straight joint-space segments; the speeds and accelerations by finite
differences of the sampled positions and the torques by Pinocchio's recursive Newton-Euler (whole
tree, fingers locked) on those finite differences stay within the limits; the last sample's
forward kinematics is the goal pose."""
import numpy as np
import pinocchio as pin
import pytest

import freeswing as fs
from freeswing import _core
from third_party_arms import erd_path, rnea_torques, weak_urdf

REL = "panda_description/urdf/panda.urdf"
EFFORTS = [0.4, 0.4, 0.4, 0.4, 0.4, 0.4, 0.4]  # N m (the file's 12-87 N m never bind)
PATH_DEG = np.array([[0, -45, 0, -135, 0, 90, 45], [30, -20, 10, -110, 20, 90, 60], [45, -30, -20, -100, 40, 90, 10]])


def on_segments(Q, P):
    """(T,) joint-space distance (rad) from each sample to the nearest segment of the polyline P."""
    best = np.full(len(Q), np.inf)
    for a, b in zip(P[:-1], P[1:]):
        u = b - a
        s = np.clip((Q - a) @ u / (u @ u), 0, 1)
        best = np.minimum(best, np.linalg.norm(Q - (a + s[:, None] * u), axis=1))
    return best


@pytest.fixture(scope="module")
def weak_panda(tmp_path_factory):
    labels = fs.Robot.from_file(str(erd_path(REL))).joint_labels
    path = weak_urdf(tmp_path_factory.mktemp("panda"), REL, labels, EFFORTS)
    return fs.Robot.from_file(str(path)), path


def test_joint_path_is_timed_within_every_limit(weak_panda):
    robot, urdf = weak_panda
    P = np.radians(PATH_DEG)
    G = robot.fk(P[-1])
    T = fs.joint_path_trajectory(robot, "J6", P, G[:3, 3], G[:3, :3], dt=0.02)
    assert T.ok, T.message
    assert T.max_torque_ratio > 0.9  # the torque limits bind (the time law includes them)
    Q, t = T.q, T.t
    np.testing.assert_allclose(Q[0], P[0], atol=1e-12)
    np.testing.assert_allclose(Q[-1], P[-1], atol=1e-12)
    assert np.all(Q[:, 5] == P[0, 5])                   # the locked joint never moves
    assert on_segments(Q, P).max() < 1e-9               # the path itself, not another motion
    # Stops at the path's vertex (rest-to-rest segments).
    k = np.argmin(np.linalg.norm(Q - P[1], axis=1))
    assert np.linalg.norm(Q[k] - P[1]) < 1e-12 and np.abs(Q[k + 1] - Q[k - 1]).max() < 1e-4
    # Limits, by finite differences of the sampled positions: the file's speeds, the default
    # accelerations (a URDF gives none).
    L = _core.motion_limits(robot)
    np.testing.assert_array_equal(L.velocity, robot.max_velocity)
    h = np.diff(t)
    v = np.diff(Q, axis=0) / h[:, None]
    assert (np.abs(v) / L.velocity).max() <= 1 + 1e-6
    a = 2 * (v[1:] - v[:-1]) / (h[1:] + h[:-1])[:, None]
    assert (np.abs(a) / L.acceleration).max() <= 1 + 1e-6
    model = pin.buildModelFromUrdf(str(urdf))
    model.gravity.linear[:] = 0  # in orbit
    healthy = [i for i in range(7) if i != 5]
    tau, _ = rnea_torques(model, robot, Q, t, healthy)
    ratio = (np.abs(tau[:, healthy]) / np.asarray(EFFORTS)[healthy]).max()
    assert 0.7 < ratio <= 1.0 + 0.02, ratio  # bound, and kept (20 ms samples)
    # Ends at the goal pose.
    F = robot.fk(Q[-1])
    assert np.linalg.norm(F[:3, 3] - G[:3, 3]) < 1e-9 and T.max_path_error < 1e-9


def test_end_off_the_goal_is_not_ok_and_bad_input_raises(weak_panda):
    robot, _ = weak_panda
    P = np.radians(PATH_DEG)
    G = robot.fk(P[-1])
    T = fs.joint_path_trajectory(robot, "J6", P, G[:3, 3] + [0, 0, 0.01], G[:3, :3])
    assert not T.ok and "from the goal pose" in T.message and T.max_path_error == pytest.approx(0.01)
    moved = P.copy()
    moved[1, 5] += 0.1
    with pytest.raises(ValueError, match=r"joint_path\[1\].*locked joint"):
        fs.joint_path_trajectory(robot, "J6", moved, G[:3, 3], G[:3, :3])
    with pytest.raises(ValueError, match="joint_path"):
        fs.joint_path_trajectory(robot, "J6", P[:, :6], G[:3, 3], G[:3, :3])


def _short_limits(robot):
    """The robot's motion limits with one joint too few."""
    L = _core.motion_limits(robot)
    L.velocity, L.acceleration, L.torque = L.velocity[:-1], L.acceleration[:-1], L.torque[:-1]
    return L


@pytest.mark.parametrize("kw, field", [
    ({"dt": 0.0}, "dt"),
    ({"path_tolerance": -1.0}, "path_tolerance"),
    ({"gravity": np.array([np.nan, 0.0, 0.0])}, "gravity"),
    ({"limit_tolerance": -0.1}, "limit_tolerance"),
    ("short", "limits"),
])
def test_both_entry_points_refuse_a_bad_shared_option_by_its_name(weak_panda, kw, field):
    """The Cartesian and the joint-path timing check the options they share alike."""
    robot, _ = weak_panda
    P = np.radians(PATH_DEG)
    G = robot.fk(P[-1])
    o = fs.TrajectoryOptions()
    if kw == "short":
        o.limits = _short_limits(robot)
    else:
        for k, v in kw.items():
            setattr(o, k, v)
    with pytest.raises(ValueError, match=rf"^{field}\b|trajectory options: {field}\b"):
        fs.joint_path_trajectory(robot, "J6", P, G[:3, 3], G[:3, :3], options=o)
    p0 = robot.fk(P[0])[:3, 3]
    with pytest.raises(ValueError, match=rf"^{field}\b|trajectory options: {field}\b"):
        fs.joint_trajectory(robot, "J6", P[0], np.array([p0, p0 + [0.0, 0.0, 0.01]]), options=o)
