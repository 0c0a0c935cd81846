"""The general 6R elimination (method 'general_6r', what 'auto' picks where no closed form exists)
against the 1-D sweep it replaced, in one run, one thread, Python call against Python call, on
the same random poses per lock: µs per pose of each, their ratio, how often the generating
configuration is found, how often the elimination certifies `complete`, and missed roots
against an independent dense reference (the sweep with `dense` samples from both ends, every
row verified by fk): rows the reference has that the elimination lacks. Times: the median of
per-call times (robust to a shared machine's preemption) and the mean over poses (best of 3
runs), which includes the uncertified poses where the sweep runs as second source.

    PYTHONPATH=python python bench/bench_ik_general6r.py [poses=300] [dense=720]
        [arms=ssrms_bupt,canadarm2,panda,xarm7]
"""
import os
import sys
import time

import numpy as np

import freeswing as fs

sys.path.insert(0, os.path.dirname(__file__))
from bench_ik_eaik import best_of, load, wrap  # noqa: E402


def median_us(f, items):
    ts = []
    for x in items:
        t0 = time.perf_counter()
        f(x)
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts)) * 1e6

LOCKS = {"ssrms_bupt": [3, 4, 5], "canadarm2": [3, 4, 5], "panda": [1, 2, 3],
         "xarm7": [1, 2, 3, 4]}


def main():
    n_poses = int(sys.argv[1]) if len(sys.argv) > 1 else 300
    dense = int(sys.argv[2]) if len(sys.argv) > 2 else 720
    arms = sys.argv[3].split(",") if len(sys.argv) > 3 else list(LOCKS)
    fs.set_num_threads(1)
    print(f"{n_poses} random poses per lock, one thread; reference: sweep with {dense} samples")
    print(f"{'arm':<11} {'lock':<4} {'method':<15} {'med us':>7} {'old med':>8} {'ratio':>6} "
          f"{'mean us':>8} {'old mean':>9} {'q found':>8} {'certified':>9} {'missed':>7} "
          f"{'extra':>6}")
    for name in arms:
        robot = load(name)
        rng = np.random.default_rng(11)
        for j in LOCKS[name]:
            Q = rng.uniform(robot.lower, robot.upper, size=(n_poses, robot.n))
            angle = float(Q[0, j - 1])
            Q[:, j - 1] = angle
            T = robot.fk(Q)
            method = fs.ik_method(robot, j, angle)
            old = "sweep" if name in ("ssrms_bupt", "canadarm2") else "end_pair_sweep"
            if name == "xarm7" and j >= 4:
                old = "spherical_wrist"
            kw = dict(all_turns=False)
            us_g6 = best_of(lambda: [fs.ik_locked(robot, j, angle, t, **kw) for t in T]) / n_poses
            us_old = best_of(lambda: [fs.ik_locked(robot, j, angle, t, method=old, **kw)
                                      for t in T]) / n_poses
            med_g6 = median_us(lambda t: fs.ik_locked(robot, j, angle, t, **kw), T)
            med_old = median_us(lambda t: fs.ik_locked(robot, j, angle, t, method=old, **kw), T)
            res = [fs.ik_locked(robot, j, angle, t, full=True, **kw) for t in T]
            found = sum(len(r.q) > 0 and np.abs(wrap(r.q - q)).max(axis=1).min() < 1e-6
                        for r, q in zip(res, Q))
            cert = sum(r.complete for r in res)
            missed = extra = 0
            for r, t in zip(res, T):
                ref = fs.ik_locked(robot, j, angle, t, method=old, sweep_samples=dense, **kw)
                if len(ref):
                    if len(r.q) == 0:
                        missed += len(ref)
                    else:
                        d = np.abs(wrap(ref[:, None] - r.q[None])).max(axis=2).min(axis=1)
                        missed += int((d > 1e-6).sum())
                if len(r.q):
                    if len(ref) == 0:
                        extra += len(r.q)
                    else:
                        d = np.abs(wrap(r.q[:, None] - ref[None])).max(axis=2).min(axis=1)
                        extra += int((d > 1e-6).sum())
            print(f"{name:<11} J{j:<3} {method:<15} {med_g6:7.1f} {med_old:8.1f} "
                  f"{med_g6 / med_old:6.3f} {us_g6:8.1f} {us_old:9.1f} {found:>4}/{n_poses:<3} "
                  f"{cert:>5}/{n_poses:<3} {missed:>7} {extra:>6}", flush=True)


if __name__ == "__main__":
    t0 = time.perf_counter()
    main()
    print(f"total {time.perf_counter() - t0:.0f} s")
