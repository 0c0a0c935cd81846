"""The general 6R solver (method 'general_6r': Raghavan-Roth elimination, every real eigenvalue
of a 24x24 companion matrix): on a 7R arm of random DH geometry (no parallel or meeting axes),
against the numpy dense search; forced on the arms EAIK decomposes, against EAIK (every EAIK
solution found, every row verified by fk); and in 'auto' on the locks that have no closed form
(ssrms_bupt and canadarm2 J3-J5, Panda and xArm7 J1-J3), against the generating configuration."""
import numpy as np
import pytest

import freeswing as fs

from test_ik import dense_search, pose_errors, random_pose_solutions
from test_ik_thirdparty import circ, eaik_solutions
from thirdparty_arms import load


def general_arm(tmp_path, seed=5):
    """A 7R arm with random DH lengths and twists: no two axes parallel or meeting."""
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(7):
        d, a = rng.uniform(0.1, 0.6, 2)
        alpha = rng.uniform(25, 155) * rng.choice([-1, 1])
        rows.append(f"  - {{offset_deg: 0, d: {d:.6f}, a: {a:.6f}, alpha_deg: {alpha:.6f}, "
                    f"limits_deg: [-180, 180], max_velocity_deg_s: 10}}")
    p = tmp_path / "general7r.yaml"
    p.write_text("name: general7r\nconvention: standard\njoints:\n" + "\n".join(rows) + "\n")
    return fs.Robot.from_file(str(p))


def in_limits(robot, Q):
    return Q[np.all((Q >= robot.lower - 1e-9) & (Q <= robot.upper + 1e-9), axis=1)]


@pytest.mark.parametrize("joint", [1, 4, 7])
def test_general_arm_every_dense_search_solution(tmp_path, joint):
    robot = general_arm(tmp_path)
    assert fs.ik_method(robot, joint, 0.3) == "general_6r"
    for k, q, T, res in random_pose_solutions(robot, joint, 100 + joint, 3, "general_6r"):
        assert len(res.q) <= 16 and len(res.q) % 2 == 0  # real roots of a degree-16 polynomial
        if k == 0 and joint == 4:  # the numpy search is slow: one pose
            ref = in_limits(robot, np.array(dense_search(robot, joint, q[joint - 1], T,
                                                         seeds=1500)))
            assert len(ref) >= 2
            for x in ref:
                assert circ(res.q, x).max(axis=1).min() < 1e-6
        assert res.complete or k > 0


@pytest.mark.parametrize("arm,joint", [("ssrms_bupt", 2), ("ssrms_bupt", 7), ("iiwa", 1),
                                       ("iiwa", 6), ("panda", 5), ("panda", 7)])
def test_forced_general_6r_certificate_against_eaik(arm, joint, bupt):
    """On chains EAIK decomposes (parallel and meeting axes: the special geometry an
    elimination can trip on), forced general_6r: every row verified by fk, and whenever it
    certifies complete, every EAIK solution within the limits is among its rows."""
    robot = bupt if arm == "ssrms_bupt" else load(arm)
    rng = np.random.default_rng(30 + joint)
    certified = 0
    for _ in range(8):
        q = rng.uniform(robot.lower, robot.upper)
        T = robot.fk(q)
        res = fs.ik_locked(robot, joint, q[joint - 1], T, full=True, method="general_6r")
        dp, ang = pose_errors(robot, res.q, T)
        assert len(res.q) == 0 or (dp.max() <= 1e-9 and ang.max() <= 1e-9)
        if res.complete:
            certified += 1
            for x in eaik_solutions(robot, joint - 1, q[joint - 1], T):
                assert circ(res.q, x).max(axis=1).min() < 1e-6
            assert np.abs(res.q - q).max(axis=1).min() < 1e-6
    assert certified >= 1


@pytest.mark.parametrize("arm,joints", [("ssrms_bupt", [3, 4, 5]), ("canadarm2", [3, 5]),
                                        ("panda", [1, 2, 3]), ("xarm7", [1, 2, 3]),
                                        ("xarm7", [4, 5])])
def test_auto_uses_general_6r_without_a_closed_form(arm, joints, bupt, canadarm2):
    """xArm7 J4-J7: the axes miss by ~1 µm (URDF π/2 = 1.5708), the eigenvalues may cluster and
    the certificate fail; then the snapped closed form (not asserted complete)."""
    robot = {"ssrms_bupt": bupt, "canadarm2": canadarm2}.get(arm) or load(arm)
    for joint in joints:
        rng = np.random.default_rng(50 + joint)
        Q = rng.uniform(robot.lower, robot.upper, size=(25, robot.n))
        Q[:, joint - 1] = Q[0, joint - 1]
        n_complete = 0
        for q, T in zip(Q, robot.fk(Q)):
            res = fs.ik_locked(robot, joint, q[joint - 1], T, full=True, all_turns=False)
            snapped = arm == "xarm7" and joint >= 4
            assert res.method == "general_6r" or (snapped and res.method == "spherical_wrist")
            dp, ang = pose_errors(robot, res.q, T)
            assert dp.max() <= 1e-9 and ang.max() <= 1e-9
            assert np.all(res.q >= robot.lower) and np.all(res.q <= robot.upper)
            assert circ(res.q, q).max(axis=1).min() < 1e-6
            n_complete += res.complete
        if not (arm == "xarm7" and joint == 4):  # J4: test_xarm7_j4_certified_... below
            assert n_complete >= 23  # the certificate fails only near a singular pose


def test_xarm7_j4_certified_against_an_independent_search():
    """xArm7 J4: the shoulder axes miss by 1.08 µm (URDF π/2 = 1.5708), and the elimination
    carries eight roots at J2 = 0 and π with no real solution. Certified poses (most of them)
    prove those spurious (a lower bound of the eliminated equations); on each the rows must hold
    every root of a numpy Newton search from 250 seeds over the whole torus (independent of the
    elimination) and the generating configuration."""
    robot = load("xarm7")
    rng = np.random.default_rng(77)
    Q = rng.uniform(robot.lower, robot.upper, size=(30, robot.n))
    Q[:, 3] = Q[0, 3]
    n_complete = checked = 0
    for q, T in zip(Q, robot.fk(Q)):
        res = fs.ik_locked(robot, 4, q[3], T, full=True, all_turns=False)
        assert res.method == "general_6r"
        assert circ(res.q, q).max(axis=1).min() < 1e-6
        n_complete += res.complete
        if res.complete and checked < 2:
            checked += 1
            for x in dense_search(robot, 4, q[3], T, seeds=250):
                if np.all((x >= robot.lower) & (x <= robot.upper)):
                    assert circ(res.q, x).max(axis=1).min() < 1e-6
    assert checked == 2 and n_complete >= 27


def test_xarm7_j4_not_certified_with_a_root_at_the_spurious_angle():
    """A pose made with J2 = -3e-5 (J1 and J3 nearly one axis): a real root lies where the
    spurious eigenvalues are, so the bound cannot exclude them and the pose is not certified;
    the generating configuration is still found (the second sources run; σ_min ~ 1e-5 there,
    so the root is located only to ~1e-6 rad)."""
    robot = load("xarm7")
    q = np.array([2.9058828382594974, -2.9549062490641376e-05, -5.8864146092064455,
                  1.995510775137911, 3.3322344483418433, 0.8255414272535255, -1.227050293333451])
    res = fs.ik_locked(robot, 4, q[3], robot.fk(q), full=True, all_turns=False)
    assert not res.complete
    assert circ(res.q, q).max(axis=1).min() < 1e-5



def test_eigenvalue_that_makes_sigma_exactly_singular_still_gives_its_root():
    """xArm7 J3, pose 1024 of bench_ik_completeness.py 2000: one real eigenvalue is accurate
    enough that Σ(x3) is singular in floating point (a zero LU pivot), and inverse iteration
    returned no kernel vector, so its solution (the generating configuration) was never a
    candidate and the 120-sample sweeps missed it too. The root must be among the rows and the
    pose certified (its four real eigenvalues, four solutions)."""
    robot = load("xarm7")
    q = np.array([-3.6733505536693456, 0.6290199920805191, -1.2076755427803842, 3.105395634656521,
                  -4.479840391049282, 1.834126060153184, 1.3629904751791395])
    res = fs.ik_locked(robot, 3, q[2], robot.fk(q), full=True, all_turns=False)
    assert res.method == "general_6r"
    assert circ(res.q, q).max(axis=1).min() < 1e-9
    assert res.complete and len(res.q) == 4


# Two of 100 000 random poses (bench/bench_ik_completeness.py, ssrms_bupt J3) where the
# generating configuration was missed: near-singular poses (min singular value 0.003 and
# 0.0016) where it has a twin 0.049 and 0.0026 rad away across a fold; the elimination returned
# the twin, did not certify, and the 120-sample sweep straddled both. (The cause was the
# eigenvalue whose Σ(x3) came out singular in floating point, see the test above: both twins
# are now candidates of their own eigenvalues, and the pose certifies.)
FOLD_POSES = [
    [-1.5666136482543198, 0.9543886189964121, -0.20565870101575046, -0.7687879855305528,
     -2.3245130660253577, -3.0122699081329984, -2.2397231323912794],
    [2.8215876640189483, 1.63127414956291, -0.20565870101575046, -1.6561794707566917,
     -3.0496569444676256, -2.1679231213208654, 2.8500136057992256],
]


@pytest.mark.parametrize("k", [0, 1])
def test_fold_twin_found_near_a_singular_pose(bupt, k):
    """The generating configuration (a root known by construction) and its twin across the
    fold are among the rows, and so is every root of a dense 3600-sample sweep (independent of
    the elimination). Certified: each of the pair's two real eigenvalues is matched by its own
    verified solution."""
    q = np.array(FOLD_POSES[k])
    T = bupt.fk(q)
    res = fs.ik_locked(bupt, 3, q[2], T, full=True, all_turns=False)
    assert res.complete
    wrap = lambda x: (x + np.pi) % (2 * np.pi) - np.pi  # noqa: E731
    d = np.sort(np.abs(wrap(res.q - q)).max(axis=1))
    assert d[0] < 1e-9 and 1e-3 < d[1] < 0.05  # the root and its twin
    ref = fs.ik_locked(bupt, 3, q[2], T, all_turns=False, method="sweep", sweep_samples=3600)
    assert len(ref) >= 8
    d = np.abs(wrap(ref[:, None] - res.q[None])).max(axis=2).min(axis=1)
    assert d.max() < 1e-6
