"""Completeness of the searched (non-closed-form) locks on many random poses, one thread.

For every lock: N random configurations q (uniform in the limits, the locked joint at one
angle), T = fk(q), and the batched solve. Reported per lock:
  - found:     poses whose generating configuration q is among the rows (an independent root,
               known by construction), out of N;
  - certified: poses the method proves complete (`complete`);
  - us/pose:   the batch's mean CPU time per pose (the C++ kernel, one thread; CPU time, so
               that a shared machine's preemption is not counted) and the median wall time of
               single Python calls on 300 of the poses;
  - missed:    on a subsample of `dense` poses, roots of an independent dense search that the
               solver lacks: the 1-D sweep (parallel pair or end pair, whichever the chain has)
               with 360 samples, run from both ends, every row fk-verified; `extra` counts the
               solver's rows the dense search lacks (the search is not complete).
Rows are compared modulo 2π (all_turns=False: one copy per joint) as the solver deduplicates
them: the same solution when within 1e-6 rad, or within 1e-4 rad with the pose error at their
midpoint within the tolerance (1e-10 m and rad) and at most 4x that of the two rows (+1e-14).
Near a singular pose (σ_min ~ 1e-7) a root is located only to ~tolerance / σ_min in joint space,
so two landings on one root can be 1e-6..1e-4 apart; two distinct roots of a fold pair have a
bump of pose error between them.

    PYTHONPATH=python python bench/bench_ik_completeness.py [poses=100000] [dense=2000]
        [thirdparty_poses=10000] [arms=ssrms_bupt,canadarm2,panda,xarm7] [locks=all, e.g. 2,4]
"""
import os
import sys
import time

import numpy as np

import freeswing as fs

sys.path.insert(0, os.path.dirname(__file__))
from bench_ik_eaik import load, wrap  # noqa: E402

TOL = 1e-10  # the solver's accepted pose error (m and rad)


def pose_err(robot, Q, T):
    """Max of the position error (m) and the rotation angle (rad) of fk(Q) against T."""
    F = robot.fk(Q)
    dp = np.linalg.norm(F[..., :3, 3] - T[:3, 3], axis=-1)
    R = np.einsum("ji,...jk->...ik", T[:3, :3], F[..., :3, :3])
    v = np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1)
    # atan2 of sine and cosine: arccos of the trace alone is only good to ~1e-8 rad
    ang = np.arctan2(0.5 * np.linalg.norm(v, axis=-1), 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1))
    return np.maximum(dp, ang)


def unmatched(robot, T, A, B):
    """Rows of A that are no solution of B (the criterion above), as a boolean mask."""
    if len(A) == 0:
        return np.zeros(0, bool)
    if len(B) == 0:
        return np.ones(len(A), bool)
    D = wrap(A[:, None, :] - B[None, :, :])
    d = np.abs(D).max(axis=2)
    out = d.min(axis=1) > 1e-6
    for i in np.nonzero(out)[0]:
        near = np.nonzero(d[i] < 1e-4)[0]
        if len(near):
            em = pose_err(robot, B[near] + 0.5 * D[i, near], T)
            ends = np.maximum(pose_err(robot, A[i], T), pose_err(robot, B[near], T))
            out[i] = not ((em <= TOL) & (em <= 4 * ends + 1e-14)).any()
    return out

SEARCHED = {"ssrms_bupt": [3, 4, 5], "canadarm2": [3, 4, 5]}
THIRD_PARTY = {"panda": range(1, 8), "xarm7": range(1, 8)}


def reference_method(robot, j, angle):
    for m in ("parallel_pair_sweep", "end_pair_sweep"):
        try:
            fs.ik_method(robot, j, angle, method=m)
            return m
        except ValueError:
            pass
    return None


def groups(idx, n):
    """Start and end of each input's rows (rows are grouped by input in input order)."""
    counts = np.bincount(idx, minlength=n)
    end = np.cumsum(counts)
    return end - counts, end


def run_lock(robot, name, j, n_poses, dense, rng, skip=False):
    Q = rng.uniform(robot.lower, robot.upper, size=(n_poses, robot.n))
    if skip:  # the same poses for the next locks as in a run of every lock
        return n_poses, n_poses, 0
    angle = float(Q[0, j - 1])
    Q[:, j - 1] = angle
    T = np.ascontiguousarray(robot.fk(Q))
    method = fs.ik_method(robot, j, angle)
    t0 = time.process_time()  # CPU time: one thread, so the work itself, not the preemption
    B = fs.ik_locked_batch(robot, j, angle, T, all_turns=False, full=True)
    us_batch = (time.process_time() - t0) / n_poses * 1e6
    ts = []
    for t in T[:300]:
        t1 = time.perf_counter()
        fs.ik_locked(robot, j, angle, t, all_turns=False)
        ts.append(time.perf_counter() - t1)
    us_med = float(np.median(ts)) * 1e6
    # the generating configuration among each pose's rows
    s0, s1 = groups(B.index, n_poses)
    best = np.full(n_poses, np.inf)
    if len(B.q):
        d = np.abs(wrap(B.q - Q[B.index])).max(axis=1)
        np.minimum.at(best, B.index, d)
    for k in np.nonzero((best >= 1e-6) & (best < 1e-4))[0]:  # near a singular pose: the criterion
        if not unmatched(robot, T[k], Q[k:k + 1], B.q[s0[k]:s1[k]])[0]:
            best[k] = 0
    found = int((best < 1e-6).sum())
    not_found = np.nonzero(best >= 1e-6)[0]
    cert = int(np.sum(B.complete))
    cont = int(np.sum(B.continuum))
    methods = sorted(set(B.method))
    # the dense independent search on a subsample
    missed = extra = nd = 0
    ref_m = reference_method(robot, j, angle)
    if ref_m is not None and dense > 0:
        nd = min(dense, n_poses)
        R = fs.ik_locked_batch(robot, j, angle, T[:nd], all_turns=False, method=ref_m,
                               sweep_samples=360)
        r0, r1 = groups(R[1], nd)
        for k in range(nd):
            ours, ref = B.q[s0[k]:s1[k]], R[0][r0[k]:r1[k]]
            m = int(unmatched(robot, T[k], ref, ours).sum())
            missed += m
            extra += int(unmatched(robot, T[k], ours, ref).sum())
            if m:
                print(f"    dense-search roots missing at pose {k}", flush=True)
    if len(not_found):
        print(f"    generating configuration not found at poses {not_found.tolist()}", flush=True)
    print(f"{name:<11} J{j:<3} {method:<16} {'/'.join(methods)[:34]:<34} {found:>6}/{n_poses:<6} "
          f"{cert:>6} {cont:>5} {us_batch:8.1f} {us_med:8.1f} {ref_m or '-':<19} {nd:>5} "
          f"{missed:>6} {extra:>6}", flush=True)
    return found, n_poses, missed


def main():
    n_poses = int(sys.argv[1]) if len(sys.argv) > 1 else 100000
    dense = int(sys.argv[2]) if len(sys.argv) > 2 else 2000
    n_third = int(sys.argv[3]) if len(sys.argv) > 3 else 10000
    arms = sys.argv[4].split(",") if len(sys.argv) > 4 else list(SEARCHED) + list(THIRD_PARTY)
    only = {int(x) for x in sys.argv[5].split(",")} if len(sys.argv) > 5 else None
    fs.set_num_threads(1)
    print(f"{n_poses} poses per searched lock (ssrms_bupt, canadarm2), {n_third} per third-party "
          f"lock, dense search on {dense} of them; one thread; load {os.getloadavg()}")
    print(f"{'arm':<11} {'lock':<4} {'plan':<16} {'methods used':<34} {'found':>13} "
          f"{'cert':>6} {'cont':>5} {'cpu us':>8} {'med us':>8} {'dense search':<19} "
          f"{'dense':>5} {'missed':>6} {'extra':>6}")
    total_missed = 0
    for name in arms:
        robot = load(name)
        rng = np.random.default_rng(2026)
        locks = SEARCHED.get(name) or THIRD_PARTY[name]
        for j in locks:
            n = n_poses if name in SEARCHED else n_third
            found, n, missed = run_lock(robot, name, j, n, dense, rng,
                                        skip=only is not None and j not in only)
            total_missed += missed + (n - found)
    print(f"total misses (generating configuration not found + dense-search roots missing): "
          f"{total_missed}")


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"total {time.perf_counter() - t0:.0f} s, load {os.getloadavg()}")
