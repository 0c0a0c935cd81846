"""fs.LockedIk, the prepared locked arm for hot loops: its solution sets against EAIK (an
independent analytic solver, pip `eaik`) on ssrms_bupt, canadarm2 (one copy per joint, what
EAIK returns) and the KUKA iiwa 14, its per-call status, and its argument errors."""
import numpy as np
import pytest
import freeswing as fs

from ik_references import eaik_exact
from thirdparty_arms import load


def wrap(Q):
    return (np.asarray(Q) + np.pi) % (2 * np.pi) - np.pi


def eaik_set(robot, joint0, angle, T):
    """EAIK's exact solutions with some 2π copy of every joint within the limits, wrapped."""
    Q = eaik_exact(robot, joint0, angle, T)
    k = np.ceil((robot.lower - 1e-9 - Q) / (2 * np.pi))
    return wrap(Q[np.all(Q + 2 * np.pi * k <= robot.upper + 1e-9, axis=1)])


def same_set(A, B, tol=1e-6):
    """Every row of A has a row of B within tol (mod 2π), and the reverse."""
    if len(A) == 0 or len(B) == 0:
        return len(A) == len(B)
    d = np.abs(wrap(A[:, None, :] - B[None, :, :])).max(axis=2)
    return bool((d.min(axis=1) < tol).all() and (d.min(axis=0) < tol).all())


@pytest.mark.parametrize("arm,joint,all_turns", [
    ("ssrms_bupt", 1, True), ("ssrms_bupt", 2, True), ("ssrms_bupt", 6, True),
    ("ssrms_bupt", 7, True), ("canadarm2", 2, False), ("canadarm2", 6, False),
    ("iiwa", 1, True), ("iiwa", 6, True)])
def test_same_solution_sets_as_eaik(arm, joint, all_turns):
    robot = (fs.Robot.from_file(str(fs.data_path("robots", arm + ".yaml")))
             if arm != "iiwa" else load("iiwa"))
    rng = np.random.default_rng(10 * joint + all_turns)
    Q = rng.uniform(robot.lower, robot.upper, size=(12, robot.n))
    angle = float(Q[0, joint - 1])
    Q[:, joint - 1] = angle
    solver = fs.LockedIk(robot, joint, angle, all_turns=all_turns)
    assert solver.method in ("three_parallel", "spherical_wrist")
    for q, T in zip(Q, robot.fk(Q)):
        S = solver(T)
        assert solver.last_complete and not solver.last_continuum
        assert S.shape[1] == robot.n and np.all(S[:, joint - 1] == angle)
        assert np.all((S >= robot.lower - 1e-12) & (S <= robot.upper + 1e-12))
        if not all_turns:  # one copy per joint: no two rows equal mod 2π
            d = np.abs(wrap(S[:, None] - S[None])).max(axis=2) + np.eye(len(S))
            assert d.min() > 1e-7
        assert same_set(wrap(S), eaik_set(robot, joint - 1, angle, T))
        assert np.abs(wrap(S - q)).max(axis=1).min() < 1e-6  # the generating configuration
        Tk = robot.fk(S)
        assert np.abs(Tk - T).max() < 1e-9


def test_unreachable_pose_and_argument_errors():
    robot = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
    solver = fs.LockedIk(robot, "J2", 0.3)
    T = np.eye(4)
    T[:3, 3] = [100.0, 0, 0]  # far beyond the arm's reach
    assert solver(T).shape == (0, robot.n)
    with pytest.raises(fs.InputError, match="pose"):
        solver(np.eye(3))
    bad = np.eye(4)
    bad[0, 0] = 2.0
    with pytest.raises(fs.InputError, match="pose"):
        solver(bad)
    with pytest.raises(fs.InputError, match="pose"):
        solver(np.full((4, 4), np.nan))
    with pytest.raises(fs.InputError, match="failed_joint"):
        fs.LockedIk(robot, 9, 0.0)
    with pytest.raises(fs.InputError, match="locked_angle"):
        fs.LockedIk(robot, 2, 10.0)
    assert solver(np.eye(4).tolist()).shape[1] == robot.n  # any array-like is accepted
