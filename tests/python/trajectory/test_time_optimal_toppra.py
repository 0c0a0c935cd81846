"""The trajectory's time law against pip `toppra` (Pham & Pham 2018), an independent TOPP-RA: the
written joint series, timed again by toppra along the same joint path under the same limits
(rest to rest, split where the path has a corner and every timing stops), is no more than 2 %
faster than ours (5 % with torque limits); and the written positions keep every limit by finite
differences, torques by Pinocchio's recursive Newton-Euler on those differences. Arms: the
reference ssrms_bupt, example-robot-data's Panda (efforts lowered until they bind) and xArm7."""
import numpy as np
import pinocchio as pin
import pytest

import freeswing as fs
from freeswing import _core
from third_party_arms import erd_path, erd_robots, rnea_torques, weak_urdf
from toppra_check import fd_ratios, toppra_written_time

PAPER_Q = np.radians([114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61])
PANDA = "panda_description/urdf/panda.urdf"
PANDA_Q = np.radians([0, -30, 0, -120, 0, 90, 45])


def limits(robot):
    L = _core.motion_limits(robot)
    return L.velocity, L.acceleration


def check_against_toppra(robot, T, bound=1.02):
    vmax, amax = limits(robot)
    rv, ra, _ = fd_ratios(T.t, T.q, vmax, amax)
    assert rv <= 1 + 1e-6 and ra <= 1 + 1e-6, (rv, ra)
    ref = toppra_written_time(T.t, T.q, T.segment, vmax, amax)
    assert T.duration <= bound * ref, (T.duration, ref)
    assert T.duration >= T.lower_bound - 1e-9  # no timing beats the bound
    return T.duration / ref


def cart_path(robot, q, offsets):
    p0 = robot.fk(q)[:3, 3]
    return np.array([p0] + [p0 + np.asarray(o) for o in offsets])


@pytest.mark.parametrize("case", ["bupt_line", "bupt_corner", "panda", "xarm7"])
def test_cartesian_path_within_2_percent_of_toppra(case):
    if case.startswith("bupt"):
        robot = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
        offs = [[0.0, 0.6, -0.4]] if case == "bupt_line" else [[0.6, -0.4, 0.3], [1.2, 0.2, 0.1]]
        T = _core.joint_trajectory(robot, "J2", PAPER_Q, cart_path(robot, PAPER_Q, offs), dt=0.05)
    else:
        robot = erd_robots()[case]
        q0 = PANDA_Q if case == "panda" else np.radians([0, -20, 0, 40, 0, 60, 0])
        T = _core.joint_trajectory(robot, "J3", q0, cart_path(robot, q0, [[0.08, 0.05, -0.05], [0.1, -0.06, 0.0]]),
                                   dt=0.02)
    assert T.ok, T.message
    ratio = check_against_toppra(robot, T)
    assert T.time_law_duration <= T.duration * (1 + 1e-9)


@pytest.fixture(scope="module")
def weak_panda(tmp_path_factory):
    """Panda with its efforts lowered until the torque limits bind (in orbit: no gravity)."""
    labels = fs.Robot.from_file(str(erd_path(PANDA))).joint_labels
    efforts = [1.0, 1.0, 1.0, 1.0, 0.3, 0.3, 0.3]
    path = weak_urdf(tmp_path_factory.mktemp("weak"), PANDA, labels, efforts)
    model = pin.buildModelFromUrdf(str(path))
    model.gravity.linear[:] = 0
    return fs.Robot.from_file(str(path)), model, np.array(efforts)


def toppra_torque(model, robot, locked):
    """(inverse dynamics of the chain for toppra, limits): the fingers and the locked joint at rest."""
    data = model.createData()
    vidx = [model.joints[model.getJointId(lb)].idx_v for lb in robot.joint_labels]
    qidx = [model.joints[model.getJointId(lb)].idx_q for lb in robot.joint_labels]

    def inv_dyn(q, v, a):
        qp, vp, ap = pin.neutral(model), np.zeros(model.nv), np.zeros(model.nv)
        qp[qidx], vp[vidx], ap[vidx] = q, v, a
        vp[vidx[locked]] = ap[vidx[locked]] = 0
        tau = pin.rnea(model, data, qp, vp, ap)[vidx]
        tau[locked] = 0
        return tau

    return inv_dyn


@pytest.mark.parametrize("kind", ["cartesian", "joint"])
def test_torque_limits_bind_by_rnea_within_5_percent_of_toppra(weak_panda, kind):
    robot, model, efforts = weak_panda
    k = 2  # J3 braked
    if kind == "cartesian":
        W = cart_path(robot, PANDA_Q, [[0.15, 0.1, -0.1]])
        T = _core.joint_trajectory(robot, "J3", PANDA_Q, W, dt=0.02)
    else:
        P = np.radians([[0, -30, 0, -120, 0, 90, 45], [40, -10, 0, -90, 30, 70, 80]])
        G = robot.fk(P[-1])
        T = fs.joint_path_trajectory(robot, "J3", P, G[:3, 3], G[:3, :3], dt=0.02)
    assert T.ok, T.message
    vmax, amax = limits(robot)
    rv, ra, _ = fd_ratios(T.t, T.q, vmax, amax)
    assert rv <= 1 + 1e-6 and ra <= 1 + 1e-6
    healthy = [i for i in range(7) if i != k]
    tau, _ = rnea_torques(model, robot, T.q, T.t, healthy)
    ratio = (np.abs(tau[1:-1, healthy]) / efforts[healthy]).max()  # central differences inside
    assert 0.8 < ratio <= 1 + 0.01, ratio  # they bind, and hold (20 ms samples)
    tmax = efforts.copy()
    tmax[k] = 1e9
    ref = toppra_written_time(T.t, T.q, T.segment, vmax, amax, torque=(toppra_torque(model, robot, k), tmax))
    assert T.duration <= 1.05 * ref, (T.duration, ref)


def test_joint_path_within_2_percent_of_toppra():
    robot = erd_robots()["panda"]
    P = np.radians([[0, -30, 0, -120, 0, 90, 45], [30, -20, 0, -110, 20, 90, 60], [45, -30, 0, -100, 40, 90, 10]])
    G = robot.fk(P[-1])
    T = fs.joint_path_trajectory(robot, "J3", P, G[:3, 3], G[:3, :3], dt=0.02)
    assert T.ok, T.message
    check_against_toppra(robot, T)


def test_blended_joint_path_keeps_moving_within_limits():
    """corners='blend': the path's vertex is passed without a rest, on a Bezier blend that stays
    within its size of the polyline; faster than stopping, still within 2 % of toppra along the
    blended path and within every limit by finite differences."""
    robot = erd_robots()["panda"]
    P = np.radians([[0, -30, 0, -120, 0, 90, 45], [30, -20, 0, -110, 20, 90, 60], [45, -30, 0, -100, 40, 90, 10]])
    G = robot.fk(P[-1])
    stop = fs.joint_path_trajectory(robot, "J3", P, G[:3, 3], G[:3, :3], dt=0.02)
    T = fs.joint_path_trajectory(robot, "J3", P, G[:3, 3], G[:3, :3], dt=0.02, corners="blend", blend_fraction=0.5)
    assert T.ok and T.corners_blended and not stop.corners_blended, T.message
    assert T.duration < 0.95 * stop.duration
    check_against_toppra(robot, T)
    Q = T.q
    np.testing.assert_array_equal(Q[0], P[0])
    np.testing.assert_array_equal(Q[-1], P[-1])
    assert np.all(Q[:, 2] == P[0, 2])  # the locked joint
    # no rest at the vertex: near it the arm moves at a good part of its top speed (stopping
    # there, the speed falls to zero)
    speed = np.linalg.norm(np.diff(Q, axis=0), axis=1) / np.diff(T.t)
    k = np.argmin(np.linalg.norm(Q - P[1], axis=1))
    assert speed[k - 1:k + 1].min() > 0.2 * speed.max()
    # within the blend's size (0.5 x half the shorter segment) of the polyline
    r = 0.25 * min(np.linalg.norm(P[1] - P[0]), np.linalg.norm(P[2] - P[1]))
    best = np.full(len(Q), np.inf)
    for a, b in zip(P[:-1], P[1:]):
        u = b - a
        s = np.clip((Q - a) @ u / (u @ u), 0, 1)
        best = np.minimum(best, np.linalg.norm(Q - (a + s[:, None] * u), axis=1))
    assert best.max() <= r
    assert best.max() > 1e-3  # it does leave the polyline (the corner is cut)


def test_collinear_waypoints_are_not_stops():
    """Waypoints on a straight line (an unreduced A* path) are not corners: the same flight as the
    straight line itself, one piece, no rest inside."""
    robot = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
    W = cart_path(robot, PAPER_Q, [[0.0, 0.6, -0.4]])
    line = _core.joint_trajectory(robot, "J2", PAPER_Q, W, dt=0.05)
    W3 = np.array([W[0], W[0] + 0.3 * (W[1] - W[0]), W[0] + 0.7 * (W[1] - W[0]), W[1]])
    T = _core.joint_trajectory(robot, "J2", PAPER_Q, W3, dt=0.05)
    assert T.ok and line.ok
    assert set(T.segment) == {0}
    assert T.duration == pytest.approx(line.duration, rel=1e-3)
    check_against_toppra(robot, T)
