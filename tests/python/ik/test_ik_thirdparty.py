"""Locked-joint IK on third-party arms: the KUKA iiwa 14 (published DH) against EAIK (an
independent analytic solver, pip `eaik`), its J4 self-motion continuum, Panda and xArm7 (pip
`example-robot-data`) against the generating configuration and the numpy dense search, and the
typed result of full=True."""
import numpy as np
import pytest
import freeswing as fs

from ik_references import eaik_exact
from test_ik import dense_search, pose_errors, random_pose_solutions
from thirdparty_arms import load


@pytest.fixture(scope="module")
def iiwa():
    return load("iiwa")


@pytest.fixture(scope="module")
def panda():
    return load("panda")


@pytest.fixture(scope="module")
def xarm7():
    return load("xarm7")


def eaik_solutions(robot, joint0, angle, T):
    """EAIK's exact solutions within the joint limits."""
    Q = eaik_exact(robot, joint0, angle, T)
    lo, hi = robot.lower, robot.upper
    return Q[np.all((Q >= lo - 1e-9) & (Q <= hi + 1e-9), axis=1)]


def circ(a, b):
    return np.abs(np.angle(np.exp(1j * (a - b))))


@pytest.mark.parametrize("joint", [1, 2, 3, 5, 6, 7])
def test_iiwa_same_solution_sets_as_eaik(iiwa, joint):
    rng = np.random.default_rng(joint)
    for _ in range(15):
        q = rng.uniform(iiwa.lower, iiwa.upper)
        T = iiwa.fk(q)
        res = fs.ik_locked(iiwa, joint, q[joint - 1], T, full=True)
        assert res.method == "spherical_wrist" and res.complete and not res.continuum
        E = eaik_solutions(iiwa, joint - 1, q[joint - 1], T)
        assert len(E) == len(res.q)
        for x in E:
            assert circ(res.q, x).max(axis=1).min() < 1e-6
        assert np.abs(res.q - q).max(axis=1).min() < 1e-6


def test_iiwa_j4_is_a_continuum(iiwa):
    """J4 locked leaves two spherical joints (shoulder J1-J3, wrist J5-J7): the arm can turn
    about the shoulder-wrist line at a fixed pose. The sample reaches the pose everywhere, gets
    denser with continuum_samples, and comes as close as the sampling to the generating q."""
    rng = np.random.default_rng(3)
    for _ in range(2):
        q = rng.uniform(iiwa.lower, iiwa.upper)
        T = iiwa.fk(q)
        coarse = fs.ik_locked(iiwa, 4, q[3], T, full=True)
        assert coarse.continuum and coarse.method == "spherical_wrist"
        assert len(coarse.q) >= 10
        dp, ang = pose_errors(iiwa, coarse.q, T)
        assert dp.max() < 1e-9 and ang.max() < 1e-9
        fine = fs.ik_locked(iiwa, 4, q[3], T, full=True, continuum_samples=720)
        d_coarse = np.abs(coarse.q - q).max(axis=1).min()
        d_fine = np.abs(fine.q - q).max(axis=1).min()
        assert d_fine < 0.05 and d_fine <= d_coarse
    # a lock with isolated solutions is not flagged
    q = rng.uniform(iiwa.lower, iiwa.upper)
    assert not fs.ik_locked(iiwa, 2, q[1], iiwa.fk(q), full=True).continuum


@pytest.mark.parametrize("arm", ["panda", "xarm7"])
@pytest.mark.parametrize("joint", [4, 5, 6, 7])
def test_spherical_shoulder_arms(arm, joint, request):
    """Panda's shoulder axes meet exactly: the closed form, complete. xArm7's URDF rounds π/2 to
    1.5708, so its axes miss by ~1 µm: the elimination (general_6r) on the true chain where it
    certifies the chain's synthetic poses, with the snapped closed form as a second source;
    else the snapped closed form, Newton-polished on the true chain (not complete)."""
    robot = request.getfixturevalue(arm)
    rng = np.random.default_rng(10 + joint)
    missed = 0
    for k in range(8):
        q = rng.uniform(robot.lower, robot.upper)
        T = robot.fk(q)
        res = fs.ik_locked(robot, joint, q[joint - 1], T, full=True)
        assert res.method == "spherical_wrist" or (arm == "xarm7" and res.method == "general_6r")
        assert res.complete or arm == "xarm7"
        dp, ang = pose_errors(robot, res.q, T)
        assert len(res.q) == 0 or (dp.max() <= 1e-9 and ang.max() <= 1e-9)
        found = len(res.q) > 0 and np.abs(res.q - q).max(axis=1).min() < 1e-6
        missed += not found
        if k == 0 and joint == 5:  # every solution an independent dense search finds
            for x in dense_search(robot, joint, q[joint - 1], T, seeds=1500):
                if np.all((x >= robot.lower) & (x <= robot.upper)):
                    assert circ(res.q, x).max(axis=1).min() < 1e-6
    assert missed == 0


def test_full_result_is_typed(iiwa):
    q = np.random.default_rng(0).uniform(iiwa.lower, iiwa.upper)
    T = iiwa.fk(q)
    res = fs.ik_locked(iiwa, 2, q[1], T, full=True)
    assert isinstance(res, fs.IkResult)
    assert np.array_equal(res.q, fs.ik_locked(iiwa, 2, q[1], T))
    assert res.q.shape == (len(res), 7)
    d = res.to_dict()
    assert set(d) == {"q", "method", "complete", "continuum"}
    assert "spherical_wrist" in repr(res) and "complete=True" in repr(res)
    with pytest.raises(AttributeError):
        res.complete = False
    Q = np.random.default_rng(1).uniform(iiwa.lower, iiwa.upper, size=(5, 7))
    Q[:, 3] = 0.4
    B = fs.ik_locked_batch(iiwa, 4, 0.4, iiwa.fk(Q), full=True)
    assert isinstance(B, fs.IkBatchResult)
    assert B.continuum.shape == (5,) and B.continuum.all() and B.complete.all()
    assert B.method == ["spherical_wrist"] * 5
    S, idx = fs.ik_locked_batch(iiwa, 4, 0.4, iiwa.fk(Q))
    assert np.array_equal(S, B.q) and np.array_equal(idx, B.index)


@pytest.mark.parametrize("arm", ["panda", "xarm7"])
@pytest.mark.parametrize("joint", [1, 2, 3])
def test_shoulder_locks_general_6r(arm, joint, request):
    """J1-J3 locked: no closed form (only two shoulder axes meet): the elimination
    (general_6r). Every row reaches the pose within the limits, the generating configuration is
    always found, and one pose against the dense search."""
    robot = request.getfixturevalue(arm)
    for k, q, T, res in random_pose_solutions(robot, joint, 20 + joint, 10, "general_6r"):
        if k == 0 and joint == 1:
            for x in dense_search(robot, joint, q[joint - 1], T, seeds=1500):
                if np.all((x >= robot.lower) & (x <= robot.upper)):
                    assert circ(res.q, x).max(axis=1).min() < 1e-6
