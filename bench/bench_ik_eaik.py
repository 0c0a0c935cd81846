"""Locked-joint IK against EAIK (pip `eaik`, Ostermeier et al. 2024), in one run, one thread,
Python call against Python call, on the same poses: for every lock of ssrms_bupt, canadarm2, the
KUKA iiwa 14, Panda and xArm7 (example-robot-data). Columns: our method and its flags, µs per
pose for freeswing (all 2π copies, and all_turns=False: one copy per joint, EAIK's output) and
for EAIK (where EAIK has a decomposition; the call alone, and with its solutions fetched into
Python: `.Q`), the ratios, and how the
solution sets compare within the joint limits (poses where they differ, solutions one side
lacks), and whether the generating configuration was found. Times are the best of 7 runs
(the machine is shared: the least disturbed run), freeswing and EAIK interleaved.

What each timed call includes: `fs.ik_locked(robot, j, angle, T)` parses its arguments (the
joint, the pose, the keyword options) and looks its plan up in a per-thread cache;
`solver(T)` (`solver = fs.LockedIk(robot, j, angle)`, built once outside the loop, as EAIK's
HPRobot is) takes the pose alone. Both validate the pose (finite, orthonormal, last row),
solve, clean up (wrap, deduplicate, 2π copies, sort) and return a new (M, n) numpy array.
EAIK's `IK(T)` returns its solution object (its `.Q` not fetched: column `EAIK+Q` adds that).

    PYTHONPATH=python python bench/bench_ik_eaik.py [poses=300] [arms=ssrms_bupt,canadarm2,iiwa,panda,xarm7]
"""
import os
import sys
import time

import numpy as np

import freeswing as fs

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests", "python", "ik"))
import thirdparty_arms  # noqa: E402

try:
    from eaik.IK_HP import HPRobot
except ImportError:  # pragma: no cover
    HPRobot = None


def load(name):
    if name in ("ssrms_bupt", "canadarm2"):
        return fs.Robot.from_file(str(fs.data_path("robots", name + ".yaml")))
    return thirdparty_arms.load(name)


def eaik_robot(robot, joint0, angle):
    """EAIK's H-P model of `robot` (axes and offsets at q = 0), joint0 fixed at angle, and the
    end-effector orientation at q = 0 (EAIK's tool frame is the base orientation)."""
    F = robot.joint_frames(np.zeros(robot.n))
    o = F[:, :3, 3]
    H = F[: robot.n, :3, 2]
    P = np.vstack([o[0], np.diff(o, axis=0)])
    return HPRobot(H, P, fixed_axes=[(joint0, angle)]), F[robot.n, :3, :3], F[0]


def wrap(Q):
    return (np.asarray(Q) + np.pi) % (2 * np.pi) - np.pi


def in_limits(robot, Q):
    """Rows of Q (any 2π copy) within the limits."""
    ok = np.ones(len(Q), bool)
    for i in range(robot.n):
        lo, hi = robot.lower[i], robot.upper[i]
        x = Q[:, i]
        k = np.ceil((lo - 1e-9 - x) / (2 * np.pi))
        ok &= x + 2 * np.pi * k <= hi + 1e-9
    return Q[ok]


def unique_rows(Q, tol=1e-6):
    out = []
    for q in wrap(Q):
        if not any(np.abs(wrap(q - p)).max() < tol for p in out):
            out.append(q)
    return np.array(out).reshape(-1, Q.shape[1])


def set_diff(A, B, tol=1e-6):
    """Rows of A with no row of B within tol (mod 2π)."""
    if len(A) == 0:
        return 0
    if len(B) == 0:
        return len(A)
    d = np.abs(wrap(A[:, None, :] - B[None, :, :])).max(axis=2).min(axis=1)
    return int((d > tol).sum())


def best_of(f, repeats=7):
    """µs of the fastest of `repeats` runs (the machine may be shared: the minimum is the
    least disturbed)."""
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        best = min(best, time.perf_counter() - t0)
    return best * 1e6


def main():
    n_poses = int(sys.argv[1]) if len(sys.argv) > 1 else 300
    arms = sys.argv[2].split(",") if len(sys.argv) > 2 else [
        "ssrms_bupt", "canadarm2", "iiwa", "panda", "xarm7"]
    fs.set_num_threads(1)
    print(f"{n_poses} random poses per lock (generating q uniform in the limits), one thread")
    hdr = (f"{'arm':<11} {'lock':<4} {'method':<20} {'cmpl':>5} {'cont':>5} {'fs us':>8} "
           f"{'1turn us':>8} {'obj us':>8} {'obj1 us':>8} {'EAIK us':>8} {'EAIK+Q':>8} "
           f"{'fs/EAIK':>8} {'1turn/E':>8} {'obj/E':>6} {'obj1/E':>6} "
           f"{'EAIK family':<38} {'pose diff':>9} "
           f"{'fs-only':>7} {'EAIK-only':>9} {'q found':>8}")
    print(hdr)
    for name in arms:
        robot = load(name)
        rng = np.random.default_rng(7)
        for j in range(robot.n):
            Q = rng.uniform(robot.lower, robot.upper, size=(n_poses, robot.n))
            angle = float(Q[0, j])
            Q[:, j] = angle  # one lock angle, as in a workspace map
            T = robot.fk(Q)
            res = fs.ik_locked(robot, j + 1, angle, T[0], full=True)
            us_fs = best_of(lambda: [fs.ik_locked(robot, j + 1, angle, t) for t in T]) / n_poses
            sols = [fs.ik_locked(robot, j + 1, angle, t) for t in T]
            found = sum(len(S) > 0 and np.abs(S - q).max(axis=1).min() < 1e-6
                        for S, q in zip(sols, Q))
            flags = [fs.ik_locked(robot, j + 1, angle, t, full=True) for t in T[:50]]
            cmpl = all(f.complete for f in flags)
            cont = sum(f.continuum for f in flags)
            us_1 = best_of(lambda: [fs.ik_locked(robot, j + 1, angle, t, all_turns=False)
                                    for t in T]) / n_poses
            solver = fs.LockedIk(robot, j + 1, angle)
            solver1 = fs.LockedIk(robot, j + 1, angle, all_turns=False)
            Tl = list(T)
            us_o = best_of(lambda: [solver(t) for t in Tl]) / n_poses
            us_o1 = best_of(lambda: [solver1(t) for t in Tl]) / n_poses
            assert all(np.array_equal(solver(t), S) for t, S in zip(Tl, sols))
            us_e = us_eq = float("nan")
            fam, ndiff, only_fs, only_e = "-", "-", "-", "-"
            if HPRobot is not None:
                er, Ree, _ = eaik_robot(robot, j, angle)
                fam = er.getKinematicFamily() if er.hasKnownDecomposition() else "(none)"
                if er.hasKnownDecomposition():
                    Te = T.copy()
                    Te[:, :3, :3] = T[:, :3, :3] @ Ree.T
                    us_e = best_of(lambda: [er.IK(t) for t in Te]) / n_poses
                    us_eq = best_of(lambda: [er.IK(t).Q for t in Te]) / n_poses
                    # again, interleaved with ours, so that a load change shows in both
                    us_fs = min(us_fs, best_of(lambda: [fs.ik_locked(robot, j + 1, angle, t)
                                                        for t in T]) / n_poses)
                    Tel = list(Te)
                    us_o = min(us_o, best_of(lambda: [solver(t) for t in Tl]) / n_poses)
                    us_e = min(us_e, best_of(lambda: [er.IK(t) for t in Tel]) / n_poses)
                    us_o1 = min(us_o1, best_of(lambda: [solver1(t) for t in Tl]) / n_poses)
                    us_e = min(us_e, best_of(lambda: [er.IK(t) for t in Tel]) / n_poses)
                    es = [er.IK(t) for t in Te]
                    ndiff = only_fs = only_e = 0
                    for S, e in zip(sols, es):
                        E = np.array(e.Q).reshape(-1, robot.n)[~np.asarray(e.is_LS, bool)]
                        E = unique_rows(in_limits(robot, E))
                        U = unique_rows(S)
                        a, b = set_diff(U, E), set_diff(E, U)
                        only_fs += a
                        only_e += b
                        ndiff += (a + b) > 0
            ratio = us_fs / us_e if us_e == us_e else float("nan")
            ratio1 = us_1 / us_e if us_e == us_e else float("nan")
            ratio_o = us_o / us_e if us_e == us_e else float("nan")
            ratio_o1 = us_o1 / us_e if us_e == us_e else float("nan")
            print(f"{name:<11} J{j + 1:<3} {res.method:<20} {str(cmpl):>5} {cont:>5} "
                  f"{us_fs:8.1f} {us_1:8.1f} {us_o:8.2f} {us_o1:8.2f} {us_e:8.2f} {us_eq:8.1f} "
                  f"{ratio:8.2f} {ratio1:8.2f} {ratio_o:6.2f} {ratio_o1:6.2f} "
                  f"{fam[:38]:<38} {ndiff!s:>9} "
                  f"{only_fs!s:>7} {only_e!s:>9} {found:>4}/{n_poses}", flush=True)


if __name__ == "__main__":
    main()
