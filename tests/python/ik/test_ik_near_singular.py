"""Locked IK at near-singular poses of the 2-D search (general_6r): the poses where
bench/bench_ik_completeness.py (seed 2026) once missed a root, each checked against the
generating configuration (a root known by construction) and a dense independent search (the
end-pair sweep with 3600 samples), every row verified by forward kinematics.

- Panda J2 (pose 201 of 10 000): a fold pair 1.6e-4 rad apart, σ_min 1.2e-7. The dense search
  lands on each root 3-5e-6 rad off (the pose is met to 1e-13, and a joint error of
  1e-13 / σ_min passes): the same roots, which the midpoint test below recognises.
- xArm7 J4 (pose 5182): the generating root's eigenvalue comes out as a complex pair with
  |Im θ3| ~ 2e-3 rad (the URDF's axes miss by ~1 µm); it is now tried as a candidate.
- xArm7 J4 (pose 8425, J2 = -3e-5: J1 and J3 nearly one axis): the sources landed on each root
  up to 32 times 1e-7..1e-6 apart; such rows are one solution now.
- canadarm2 J4 (pose 73377 of 100 000): the generating configuration and its twin, 2.6e-5 rad
  apart and each met to ~1e-15, must stay two rows (the pose error between them is a bump).
- xArm7 J7 (pose 6645): no row at all. Two real eigenvalues near the seam θ3 = φ + π (x3 ~ -1e6)
  made a cluster window proportional to 1 + x3² that swallowed every real root.
"""
import numpy as np
import pytest

import freeswing as fs

from ik_references import newton_residual
from test_ik import pose_errors
from thirdparty_arms import load

TOL = 1e-10  # the solver's accepted pose error (m and rad)

CASES = {
    "panda_j2_fold_pair": ("panda", 2, [-1.5207148933237082, 0.08067963507696807, -0.28633685567499123,
                                        -0.5149151721548839, -0.9993996188384364, 2.488848130709199,
                                        1.2720867614249545]),
    "xarm7_j4_near_real_pair": ("xarm7", 4, [3.602893520263983, -0.8665788303001396, -1.195656854647381,
                                             1.995510775137911, -4.712893330507756, 2.0009609209852535,
                                             -1.7280262879801365]),
    "xarm7_j4_shoulder_aligned": ("xarm7", 4, [2.9058828382594974, -2.9549062490641376e-05,
                                               -5.8864146092064455, 1.995510775137911, 3.3322344483418433,
                                               0.8255414272535255, -1.227050293333451]),
    "canadarm2_j4_close_fold_pair": ("canadarm2", 4, [-3.0370285135210935, 4.103552008927673,
                                                      0.29321280887613543, -4.041836477902729,
                                                      0.3746316440415205, -4.2813094457988035,
                                                      -3.4779631123156385]),
    "xarm7_j7_seam_cluster": ("xarm7", 7, [4.561771577136714, 1.939812656126418, -5.802352478110787,
                                           3.2276979011805547, 5.448292438182204, -1.2667157596957102,
                                           4.0852762742885425]),
}


def wrap(x):
    return (x + np.pi) % (2 * np.pi) - np.pi


def pose_err(robot, Q, T):
    dp, ang = pose_errors(robot, np.atleast_2d(Q), T)
    return np.maximum(dp, ang)


def newton_search(robot, joint, angle, T, seeds=200, iters=100, seed=0):
    """Independent: Newton steps by the pseudo-inverse of robot.jacobian (numpy, vectorised over
    seeds uniform in the limits, steps capped at 0.5 rad), the seeds that reach the pose to
    1e-12 (near a double root Newton converges only linearly: a looser acceptance keeps points
    up to ~1e-5 rad short of the root)."""
    rng = np.random.default_rng(seed)
    free = [i for i in range(robot.n) if i != joint - 1]
    Q = rng.uniform(robot.lower, robot.upper, size=(seeds, robot.n))
    Q[:, joint - 1] = angle
    for _ in range(iters):
        J, e = newton_residual(robot, Q, T, free)
        d = np.einsum("nij,nj->ni", np.linalg.pinv(J, rcond=1e-12), e)
        d *= np.minimum(1.0, 0.5 / np.maximum(np.abs(d).max(axis=1, keepdims=True), 1e-300))
        Q[:, free] += d
    return Q[pose_err(robot, Q, T) <= 1e-12]


def within_limits(robot, x):
    """Some 2π copy of every joint angle lies within its limits."""
    k = np.ceil((robot.lower - 1e-9 - x) / (2 * np.pi))
    return bool(np.all(x + 2 * np.pi * k <= robot.upper + 1e-9))


def same_root(robot, T, a, b):
    """a and b are one solution: within 1e-6 rad, or within 1e-4 rad with the pose error at their
    midpoint within the tolerance and no bump between them (at most 4x the rows' own, +1e-14)."""
    d = np.abs(wrap(a - b)).max()
    if d <= 1e-6:
        return True
    if d >= 1e-4:
        return False
    em = pose_err(robot, b + 0.5 * wrap(a - b), T)[0]
    return em <= TOL and em <= 4 * pose_err(robot, np.array([a, b]), T).max() + 1e-14


@pytest.fixture(scope="module")
def arms():
    return {"panda": load("panda"), "xarm7": load("xarm7"),
            "canadarm2": fs.Robot.from_file(str(fs.data_path("robots", "canadarm2.yaml")))}


@pytest.mark.parametrize("case", list(CASES))
def test_every_root_at_a_near_singular_pose(arms, case):
    name, j, q = CASES[case]
    robot, q = arms[name], np.array(q)
    T = robot.fk(q)
    # the pose is near-singular for the locked arm (that is what these cases are about)
    J = np.delete(robot.jacobian(q), j - 1, axis=1)
    assert np.linalg.svd(J, compute_uv=False)[-1] < 1e-5
    res = fs.ik_locked(robot, j, q[j - 1], T, full=True, all_turns=False)
    assert res.method == "general_6r" and len(res.q) > 0
    assert pose_err(robot, res.q, T).max() <= 1e-9
    assert np.all(res.q >= robot.lower - 1e-9) and np.all(res.q <= robot.upper + 1e-9)
    # the generating configuration is among the rows
    assert any(same_root(robot, T, q, r) for r in res.q)
    # every root of two dense independent searches is among the rows: the 1-D sweep with 3600
    # samples (it finds none at all on the xArm7 J4 near-real-pair pose) and numpy's Newton from
    # 200 random seeds, both verified by forward kinematics
    sweep = fs.ik_locked(robot, j, q[j - 1], T, all_turns=False, sweep_samples=3600,
                         method="sweep" if name == "canadarm2" else "end_pair_sweep")
    newton = [x for x in newton_search(robot, j, q[j - 1], T) if within_limits(robot, x)]
    assert len(newton) > 0
    for x in [*sweep, *newton]:
        assert pose_err(robot, x, T)[0] <= 1e-9
        assert any(same_root(robot, T, x, r) for r in res.q), x
    # and no two rows are one root
    for a in range(len(res.q)):
        for b in range(a + 1, len(res.q)):
            assert not same_root(robot, T, res.q[a], res.q[b])


@pytest.mark.parametrize("case,lo,hi", [("panda_j2_fold_pair", 1e-4, 1e-3),
                                         ("canadarm2_j4_close_fold_pair", 1e-5, 1e-4)])
def test_fold_pair_is_two_roots(arms, case, lo, hi):
    """The generating configuration and its twin across the fold are both rows, each converged
    to ~1e-14, with a bump of pose error between them far above their own."""
    name, j, q = CASES[case]
    robot, q = arms[name], np.array(q)
    T = robot.fk(q)
    res = fs.ik_locked(robot, j, q[j - 1], T, all_turns=False)
    near = [r for r in res if np.abs(wrap(r - q)).max() < 1e-3]
    assert len(near) == 2
    a, b = near
    assert lo < np.abs(wrap(a - b)).max() < hi
    assert pose_err(robot, np.array(near), T).max() < 1e-13
    assert pose_err(robot, a + 0.5 * wrap(b - a), T)[0] > 100 * pose_err(robot, np.array(near), T).max()
