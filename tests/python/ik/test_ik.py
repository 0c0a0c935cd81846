"""ik_locked / ik_locked_batch from Python: round trips through fk, input validation, batch
bookkeeping, and an independent numpy dense search (vectorised damped Newton from many seeds)."""
import numpy as np
import pytest

import freeswing as fs

from conftest import random_q
from ik_references import newton_residual


def pose_errors(robot, Q, T):
    F = robot.fk(Q)
    dp = np.linalg.norm(F[:, :3, 3] - T[:3, 3], axis=1)
    Rr = np.einsum("ji,njk->nik", T[:3, :3], F[:, :3, :3])
    v = np.stack([Rr[:, 2, 1] - Rr[:, 1, 2], Rr[:, 0, 2] - Rr[:, 2, 0], Rr[:, 1, 0] - Rr[:, 0, 1]], 1)
    ang = np.arctan2(0.5 * np.linalg.norm(v, axis=1), 0.5 * (np.trace(Rr, axis1=1, axis2=2) - 1))
    return dp, ang


def random_pose_solutions(robot, joint, seed, count, method):
    """For `count` configurations drawn uniformly within the limits (numpy's generator, `seed`):
    the locked IK of each one's pose, checked against it by forward kinematics (every row within
    1e-9 m and rad, in the limits, the generating configuration among them, the given method).
    Yields (k, q, T, res)."""
    rng = np.random.default_rng(seed)
    for k in range(count):
        q = rng.uniform(robot.lower, robot.upper)
        T = robot.fk(q)
        res = fs.ik_locked(robot, joint, q[joint - 1], T, full=True)
        assert res.method == method
        dp, ang = pose_errors(robot, res.q, T)
        assert dp.max() <= 1e-9 and ang.max() <= 1e-9
        assert np.all(res.q >= robot.lower - 1e-9) and np.all(res.q <= robot.upper + 1e-9)
        assert np.abs(res.q - q).max(axis=1).min() < 1e-6
        yield k, q, T, res


@pytest.mark.parametrize("joint", [1, 2, 3, 4, 5, 6, 7])
def test_round_trip_both_arms(bupt, canadarm2, joint):
    for robot in (bupt, canadarm2):
        Q = random_q(robot, 20, seed=joint)
        T = robot.fk(Q)
        for q, t in zip(Q, T):
            S = fs.ik_locked(robot, joint, q[joint - 1], t)
            assert S.shape[1] == robot.n and S.shape[0] >= 1
            assert np.all(S >= robot.lower) and np.all(S <= robot.upper)
            assert np.all(S[:, joint - 1] == q[joint - 1])
            dp, ang = pose_errors(robot, S, t)
            assert dp.max() <= 1e-9 and ang.max() <= 1e-9
            assert np.abs(S - q).max(axis=1).min() < 1e-6


def test_joint_by_name_and_method(bupt):
    q = random_q(bupt, 1, seed=3)[0]
    T = bupt.fk(q)
    a = fs.ik_locked(bupt, "J2", q[1], T)
    b = fs.ik_locked(bupt, 2, q[1], T)
    assert np.array_equal(a, b)
    assert fs.ik_method(bupt, "J2", 0.3) == "three_parallel"
    assert fs.ik_method(bupt, "J4", 0.3) == "general_6r"
    assert fs.ik_method(bupt, "J4", 0.3, method="sweep") == "parallel_pair_sweep"
    # J2 locked at 0 makes J1 parallel to J3..J5 (four parallel axes): no 6-DOF closed form;
    # J1 and J2 (or J6 and J7) still meet
    assert fs.ik_method(bupt, "J2", 0.0, method="end_pair_sweep") == "end_pair_sweep"


def test_unreachable_gives_empty(bupt):
    T = np.eye(4)
    T[0, 3] = 50.0
    S = fs.ik_locked(bupt, 2, 0.1, T)
    assert S.shape == (0, 7)


def test_invalid_inputs(bupt):
    T = np.eye(4)
    T[1, 1] = np.nan
    with pytest.raises(ValueError, match="pose"):
        fs.ik_locked(bupt, 2, 0.0, T)
    R = np.eye(4)
    R[0, 1] = 0.2
    with pytest.raises(ValueError, match="pose.*orthonormal"):
        fs.ik_locked(bupt, 2, 0.0, R)
    with pytest.raises(ValueError, match="pose"):
        fs.ik_locked(bupt, 2, 0.0, np.eye(3))
    with pytest.raises(ValueError, match="failed_joint"):
        fs.ik_locked(bupt, 8, 0.0, np.eye(4))
    with pytest.raises(ValueError, match="locked_angle"):
        fs.ik_locked(bupt, 2, 4.0, np.eye(4))
    with pytest.raises(ValueError, match="poses"):
        fs.ik_locked_batch(bupt, 2, np.zeros(2), np.full((2, 4, 4), np.nan))


def test_batch_matches_single(canadarm2):
    Q = random_q(canadarm2, 12, seed=8)
    T = canadarm2.fk(Q)
    S, idx = fs.ik_locked_batch(canadarm2, "J4", Q[:, 3], T)
    assert S.shape[0] == idx.shape[0]
    assert np.all(np.diff(idx) >= 0)
    for k in range(len(Q)):
        single = fs.ik_locked(canadarm2, "J4", Q[k, 3], T[k])
        assert np.array_equal(S[idx == k], single)
    # a scalar angle broadcasts
    S2, idx2 = fs.ik_locked_batch(canadarm2, 4, 0.3, T[:3])
    assert np.all(S2[:, 3] == 0.3)


def dense_search(robot, joint, angle, T, seeds=4000, iters=60, seed=0):
    """Independent: damped Newton from many random seeds on robot.fk / robot.jacobian (numpy,
    vectorised over seeds), distinct converged solutions modulo 2π."""
    rng = np.random.default_rng(seed)
    n = robot.n
    free = [i for i in range(n) if i != joint - 1]
    Q = rng.uniform(-np.pi, np.pi, size=(seeds, n))
    Q[:, joint - 1] = angle
    for _ in range(iters):
        J, e = newton_residual(robot, Q, T, free)
        H = np.einsum("nki,nkj->nij", J, J) + 1e-6 * np.eye(6)
        d = np.linalg.solve(H, np.einsum("nki,nk->ni", J, e)[..., None])[..., 0]
        m = np.abs(d).max(axis=1, keepdims=True)
        d *= np.minimum(1.0, 0.5 / np.maximum(m, 1e-300))
        Q[:, free] += d
    dp, ang = pose_errors(robot, Q, T)
    ok = (dp < 1e-9) & (ang < 1e-9)
    W = np.angle(np.exp(1j * Q[ok]))
    sols = []
    for x in W:
        if not any(np.abs(np.angle(np.exp(1j * (x - y)))).max() < 1e-6 for y in sols):
            sols.append(x)
    return sols


# One random state per joint in the default tier, a second in the slow tier (the dense search is
# 2 s of CPU per state).
@pytest.mark.parametrize("joint,seed", [(2, 40), (7, 40), pytest.param(2, 41, marks=pytest.mark.slow),
                                        pytest.param(7, 41, marks=pytest.mark.slow)])
def test_closed_form_count_equals_dense_search(bupt, joint, seed):
    q = random_q(bupt, 1, seed=seed)[0]
    T = bupt.fk(q)
    S = fs.ik_locked(bupt, joint, q[joint - 1], T)
    ref = dense_search(bupt, joint, q[joint - 1], T)
    assert len(ref) == S.shape[0]
    for x in ref:
        assert np.abs(np.angle(np.exp(1j * (S - x)))).max(axis=1).min() < 1e-6


def test_batch_error_inside_the_parallel_loop_is_an_input_error():
    """ik_locked_batch(r, "J2", [0.3, 0.0], [T, T], method="closed_form") aborted the process:
    the closed form exists at 0.3 but not at 0 (four parallel axes), and the InputError escaped
    an OpenMP region. Run in a child process so that a regression is a crash, not a dead runner."""
    import subprocess
    import sys
    import textwrap

    code = textwrap.dedent("""
        import numpy as np, freeswing as fs
        r = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
        T = r.fk(np.radians([10, 20, 30, 40, 50, 60, 70]))
        try:
            fs.ik_locked_batch(r, "J2", [0.3, 0.0], np.array([T, T]), method="closed_form")
        except fs.InputError as e:
            print("InputError:", e)
        q, idx = fs.ik_locked_batch(r, "J2", [0.3, 0.3], np.array([T, T]), method="closed_form")
        print("ok", len(q))
    """)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    first, second = p.stdout.splitlines()[:2]
    assert first.startswith("InputError: locked_angles[1]:") and "closed_form" in first, first
    assert second.startswith("ok")


@pytest.mark.parametrize("joint", [1, 4, 7])
def test_rows_sorted_and_every_turn_present(canadarm2, joint):
    """canadarm2's ±270° joints: the rows are sorted lexicographically (checked with numpy's
    lexsort) and hold every 2π copy within the limits of every geometric solution (rebuilt
    here from all_turns=False's one copy per solution: the Cartesian product of each joint's
    copies), no more and no fewer."""
    Q = random_q(canadarm2, 6, seed=30 + joint)
    for q in Q:
        T = canadarm2.fk(q)
        S = fs.ik_locked(canadarm2, joint, q[joint - 1], T)
        assert (np.lexsort(S.T[::-1]) == np.arange(len(S))).all()
        one = fs.ik_locked(canadarm2, joint, q[joint - 1], T, all_turns=False)
        expect = []
        for u in one:
            per_joint = []
            for i in range(canadarm2.n):
                k = np.arange(-3, 4)
                c = u[i] + 2 * np.pi * k
                ok = (c >= canadarm2.lower[i] - 1e-9) & (c <= canadarm2.upper[i] + 1e-9)
                per_joint.append(c[ok] if i != joint - 1 else np.array([u[i]]))
            grid = np.stack(np.meshgrid(*per_joint, indexing="ij"), -1).reshape(-1, canadarm2.n)
            expect.append(grid)
        E = np.concatenate(expect)
        assert len(E) == len(S)
        d = np.abs(S[:, None, :] - E[None, :, :]).max(axis=2)
        assert d.min(axis=1).max() < 1e-9 and d.min(axis=0).max() < 1e-9
