"""Joint trajectory along a Cartesian path: checked with FK and finite differences in numpy."""
import numpy as np
import pytest

import freeswing as fs
from freeswing import _core

PAPER_Q = np.radians([114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61])


def seg_dist(p, a, b):
    u = b - a
    t = np.clip(np.dot(p - a, u) / np.dot(u, u), 0, 1)
    return np.linalg.norm(p - (a + t * u))


@pytest.fixture(scope="module")
def bupt():
    return fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))


def test_follows_path_within_limits(bupt):
    p0 = bupt.fk(PAPER_Q)[:3, 3]
    W = np.array([p0, [4.0, 4.0, 2.0], [3.0, 5.0, 1.0], [4.5, 2.4, 0.3]])
    T = _core.joint_trajectory(bupt, "J2", PAPER_Q, W)
    assert T.ok, T.message
    q, t = T.q, T.t
    np.testing.assert_allclose(q[0], PAPER_Q, atol=1e-12)
    assert np.all(q[:, 1] == PAPER_Q[1])                       # the locked joint never moves
    F = bupt.fk(q)
    np.testing.assert_allclose(F[-1, :3, 3], W[-1], atol=1e-6)  # ends at the goal
    R0 = bupt.fk(PAPER_Q)[:3, :3]
    assert np.abs(F[:, :3, :3] - R0).max() < 1e-6              # attitude kept
    err = max(min(seg_dist(F[k, :3, 3], a, b) for a, b in zip(W[:-1], W[1:])) for k in range(len(F)))
    assert err <= T.options.path_tolerance
    # limits, by finite differences of the samples written here
    vmax, amax = bupt.max_velocity, bupt.max_acceleration
    qd = np.gradient(q, t, axis=0)
    assert np.all(np.abs(qd) <= vmax * 1.02)
    qdd = np.diff(q, 2, axis=0) / np.diff(t)[:-1, None] ** 2
    assert np.all(np.abs(qdd) <= amax * 1.05)
    assert np.all(np.diff(t) > 0)
    # one branch: no jumps between samples
    assert np.abs(np.diff(q, axis=0)).max() < np.radians(1.0)


def test_unreachable_goal_reports_not_raises(bupt):
    p0 = bupt.fk(PAPER_Q)[:3, 3]
    T = _core.joint_trajectory(bupt, "J2", PAPER_Q, np.array([p0, [40.0, 0, 0]]))
    assert not T.ok and "segment 1" in T.message


def test_bad_input(bupt):
    p0 = bupt.fk(PAPER_Q)[:3, 3]
    with pytest.raises(ValueError, match="waypoints"):
        _core.joint_trajectory(bupt, "J2", PAPER_Q, np.array([p0]))
    with pytest.raises(ValueError, match="waypoints"):
        _core.joint_trajectory(bupt, "J2", PAPER_Q, np.array([p0, [np.nan, 0, 0]]))
    with pytest.raises(ValueError, match="failed_joint"):
        _core.joint_trajectory(bupt, 0, PAPER_Q, np.array([p0, p0 + 0.1]))
    T = _core.joint_trajectory(bupt, "J2", PAPER_Q, np.array([p0 + 1.0, p0]))
    assert not T.ok and "q_start" in T.message


def test_failure_in_a_later_segment_leaves_no_partial_trajectory(bupt):
    p0 = bupt.fk(PAPER_Q)[:3, 3]
    T = _core.joint_trajectory(bupt, "J2", PAPER_Q, np.array([p0, [4.5, 2.4, 0.3], [40.0, 0, 0]]))
    assert not T.ok and "segment 2" in T.message
    assert len(T.t) == 0 and T.q.shape[0] == 0 and T.qd.shape[0] == 0
