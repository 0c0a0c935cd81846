"""The trajectory's sample interval and tolerances: a coarse dt (10 s) is checked at what a
controller interpolating the samples executes, and reported not ok when that leaves the path; a
tiny dt or ds is refused before work (the counts are computed in floating point against their
caps); path_tolerance must be a positive length; a zero-length path is one sample at rest.
Checked with FK and finite differences here."""
import numpy as np
import pytest

import freeswing as fs
from freeswing import _core

PAPER_Q = np.radians([114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61])


@pytest.fixture(scope="module")
def bupt():
    return fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))


def max_seg_dist(bupt, Q, a, b):
    """Largest distance of FK(Q) (a batch) from the segment a-b."""
    P = bupt.fk(Q)[:, :3, 3]
    u = b - a
    t = np.clip((P - a) @ u / (u @ u), 0, 1)
    return np.linalg.norm(P - (a + t[:, None] * u), axis=1).max()


def path(bupt):
    p0 = bupt.fk(PAPER_Q)[:3, 3]
    return np.array([p0, p0 + [0.0, 0.6, -0.4]])


def test_coarse_dt_is_checked_between_samples(bupt):
    """dt = 10 s gave ok=True with 2 samples and max_velocity_ratio = 0 (nothing was checked)."""
    W = path(bupt)
    T = _core.joint_trajectory(bupt, "J2", PAPER_Q, W, dt=10.0)
    q, t = T.q, T.t
    assert len(t) >= 2
    # What the samples command: straight joint-space lines between them. Their midpoints' FK,
    # and the interval speeds, measured here.
    dev = max_seg_dist(bupt, 0.5 * (q[1:] + q[:-1]), W[0], W[1])
    speed = np.max(np.abs(np.diff(q, axis=0)) / np.diff(t)[:, None] / bupt.max_velocity)
    assert T.max_path_error >= dev - 1e-12
    assert T.max_velocity_ratio >= speed - 1e-12 and T.max_velocity_ratio > 0
    assert T.ok == (dev <= T.options.path_tolerance)
    assert not T.ok and "dt" in T.message, (dev, T.message)


def test_fine_dt_is_ok_and_checked_the_same_way(bupt):
    W = path(bupt)
    T = _core.joint_trajectory(bupt, "J2", PAPER_Q, W, dt=0.05)
    q = T.q
    dev = max_seg_dist(bupt, 0.5 * (q[1:] + q[:-1]), W[0], W[1])
    assert T.ok and dev <= T.options.path_tolerance
    # accelerations from rest at both ends, by finite differences here
    t = T.t
    a0 = 2 * np.abs(q[1] - q[0]) / (t[1] - t[0]) ** 2 / bupt.max_acceleration
    assert T.max_acceleration_ratio >= a0.max() - 1e-12


@pytest.mark.parametrize("kw, field", [({"dt": 1e-9}, "dt"), ({"ds": 1e-9}, "ds")])
def test_tiny_steps_refused_before_work(bupt, kw, field):
    """dt = 1e-9 overflowed an int (2 samples, ok=True); ds = 1e-9 grew past 3 GB."""
    with pytest.raises(fs.InputError, match=rf"^{field}: .*above the cap"):
        _core.joint_trajectory(bupt, "J2", PAPER_Q, path(bupt), **kw)


@pytest.mark.parametrize("tol", [0.0, -1.0, float("nan"), float("inf")])
def test_path_tolerance_must_be_a_positive_length(bupt, tol):
    with pytest.raises(fs.InputError, match="path_tolerance"):
        _core.joint_trajectory(bupt, "J2", PAPER_Q, path(bupt), path_tolerance=tol)


def test_zero_length_path_is_one_sample_at_rest(bupt):
    p0 = bupt.fk(PAPER_Q)[:3, 3]
    T = _core.joint_trajectory(bupt, "J2", PAPER_Q, np.array([p0, p0]))
    assert T.ok and T.duration == 0
    np.testing.assert_array_equal(T.q, PAPER_Q[None, :])
    assert T.max_velocity_ratio == 0 and T.max_acceleration_ratio == 0
