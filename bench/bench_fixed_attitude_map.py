"""The default fixed-attitude map of the paper arm (ssrms_bupt) with J3, J4 or J5 failed, 0.5 m
cells, the default box, against the per-cell solve it replaced, in the same run: the map skips
the cells whose wrist point lies outside the locked chain's provable reach (the wrist-distance
bound) and solves every other cell with all IK solutions; the reference solves every cell
centre (`ik_locked_batch` on all of them, the old map's whole IK cost, without the indices).
Both must agree on every cell's solution count.

CPU time (time.process_time: every thread of the process) is reported next to wall time: a
shared machine's preemption inflates the wall time, not the CPU time. `load` is the 1-minute
load average before each map.

    PYTHONPATH=python python bench/bench_fixed_attitude_map.py [joints=3,4,5] [threads=2] [arm=ssrms_bupt]
"""
import os
import sys
import time

import numpy as np

import freeswing as fs

RANGES = {"manipulability": [2.1e-7, 215.3], "condition_number": [4.43, 7.04e7],
          "min_singular_value": [7.9e-8, 0.99993]}


def timed(f):
    t0, c0 = time.perf_counter(), time.process_time()
    r = f()
    return r, time.perf_counter() - t0, time.process_time() - c0


def main():
    joints = [int(j) for j in (sys.argv[1] if len(sys.argv) > 1 else "3,4,5").split(",")]
    fs.set_num_threads(int(sys.argv[2]) if len(sys.argv) > 2 else 2)
    name = sys.argv[3] if len(sys.argv) > 3 else "ssrms_bupt"
    robot = fs.Robot.from_file(str(fs.data_path("robots", name + ".yaml")))
    rng = np.random.default_rng(0)
    while True:  # a well-conditioned configuration at failure (seeded)
        q = rng.uniform(0.9 * robot.lower, 0.9 * robot.upper)
        if fs.degraded_indices(robot, q, 3).min_singular_value > 0.3:
            break
    print(f"{name}, fixed-attitude, 0.5 m cells, default box, {fs.num_threads()} thread(s)")
    print(f"{'joint':<5} {'cells':>6} {'reachable':>9} {'map wall s':>10} {'map CPU s':>9} "
          f"{'ref wall s':>10} {'ref CPU s':>9} {'CPU ratio':>9} {'load':>5} counts equal")
    for j in joints:
        load = os.getloadavg()[0]
        m, t, c = timed(lambda: fs.build_map(robot, j, q[j - 1], q, mode="fixed-attitude",
                                             cell=0.5, ranges=RANGES, progress=False))
        C = m.centers().reshape(-1, 3)
        P = np.repeat(robot.fk(q)[None], len(C), axis=0)
        P[:, :3, 3] = C
        (Q, idx), tr, cr = timed(lambda: fs.ik_locked_batch(robot, j, q[j - 1], P))
        count = np.bincount(idx, minlength=len(C))
        same = bool(np.array_equal(count, np.asarray(m.layers["count"]).reshape(-1)))
        print(f"J{j:<4} {len(C):>6} {int((count > 0).sum()):>9} {t:>10.2f} {c:>9.2f} "
              f"{tr:>10.2f} {cr:>9.2f} {c / cr:>9.2f} {load:>5.1f} {same}", flush=True)


if __name__ == "__main__":
    main()
