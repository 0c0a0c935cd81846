"""The arm's size and the defaults derived from it (docs/defaults.md)."""
import numpy as np
import pytest

import freeswing as fs
from third_party_arms import erd_robots


def _arms(bupt):
    return {"ssrms_bupt": bupt, **erd_robots()}


def test_reach_bounds_the_end_effector_distance(bupt):
    for name, r in _arms(bupt).items():
        Q = np.random.default_rng(1).uniform(r.lower, r.upper, (20000, r.n))
        o1 = r.joint_frames(np.zeros(r.n))[0][:3, 3]  # J1's frame origin never moves
        d = np.linalg.norm(r.positions(Q) - o1, axis=1)
        assert d.max() <= r.reach + 1e-12, name
        assert d.max() > 0.8 * r.reach, name  # and it is not a loose bound
        # Each term is fixed: the joint-frame origins keep their distances in every configuration.
        F = np.array([r.joint_frames(q)[:, :3, 3] for q in Q[:5]])
        steps = np.linalg.norm(np.diff(F, axis=1), axis=2)
        np.testing.assert_allclose(steps, np.broadcast_to(steps[0], steps.shape), atol=1e-12)
        assert r.reach == pytest.approx(steps[0].sum(), rel=1e-12)


def test_default_cell_is_reach_over_25(bupt):
    assert bupt.default_cell == 0.5  # the paper's cell on the reference arm
    for name, r in _arms(bupt).items():
        c = r.default_cell
        assert c == pytest.approx(r.reach / 25, rel=0.05), name
        assert float(f"{c:.2g}") == c, name  # two significant digits


def test_lock_angle_defaults_follow_the_arm(bupt):
    """Cell and sample count default to the arm's: reach / 25 and 10 samples per 3 cells of the
    common grid (rounded up to 10 000; 400 000 on the reference arm)."""
    panda = erd_robots()["panda"]
    q = np.radians([0, -45, 0, -135, 0, 90, 45])
    r = fs.lock_angle_study(panda, "J1", q=q, step=np.radians(60), seeds=1)
    assert r.ok, r.message
    g = r.grid
    assert g.cell == panda.default_cell
    cells = int(np.prod(g.shape))
    n = -(-10 * cells // 3)  # ceil(10 cells / 3)
    assert r.samples == max(10000, -(-n // 10000) * 10000)


def test_default_samples_on_the_reference_arm_are_the_trustworthy_count(bupt):
    q = np.radians([114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61])
    r = fs.lock_angle_study(bupt, "J2", q=q, step=np.radians(45), seeds=1, thresholds=(100, 9, 0.85))
    assert np.prod(r.grid.shape) == 120000 and r.samples == 400000  # docs/lock_angle.md
