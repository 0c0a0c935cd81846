"""Fixed-attitude-branch maps of the paper arm (ssrms_bupt) with J3, J4 or J5 failed, 0.5 m
cells, the default box: the branch continued cell to cell by Newton (default) against the
per-cell all-solutions IK (the fallback), in the same run. The start is the first well
conditioned configuration (min singular value of the locked arm > 0.3) of a seeded draw, since
a start near a singularity or a joint limit cannot be continued by either solver.

CPU time is reported next to wall time: on one thread it is the work itself, which a shared
machine's preemption does not inflate.

    PYTHONPATH=python python bench/bench_branch_map.py [joints=3,4,5] [solvers=continuation,per-cell] [threads=1]
"""
import sys
import time

import numpy as np

import freeswing as fs

RANGES = {"manipulability": [2.1e-7, 215.3], "condition_number": [4.43, 7.04e7],
          "min_singular_value": [7.9e-8, 0.99993]}


def start_configuration(robot, joint, seed=0):
    """The first draw that is well conditioned, away from the joint limits (a start within a
    step of a limit cannot move), and continued to its cell's centre by both solvers."""
    rng = np.random.default_rng(seed)
    while True:
        q = rng.uniform(0.9 * robot.lower, 0.9 * robot.upper)
        if fs.degraded_indices(robot, q, joint).min_singular_value < 0.3:
            continue
        p = robot.fk(q)[:3, 3]
        try:
            for solver in ("continuation", "per-cell"):
                fs.build_map(robot, joint, q[joint - 1], q, mode="fixed-attitude-branch",
                             cell=0.5, box=[*(p - 0.5), *(p + 0.5)], ranges=RANGES,
                             progress=False, branch_solver=solver)
            return q
        except fs.InputError:
            continue


def main():
    joints = [int(j) for j in (sys.argv[1] if len(sys.argv) > 1 else "3,4,5").split(",")]
    solvers = (sys.argv[2] if len(sys.argv) > 2 else "continuation,per-cell").split(",")
    fs.set_num_threads(int(sys.argv[3]) if len(sys.argv) > 3 else 1)
    robot = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
    print(f"ssrms_bupt, fixed-attitude-branch, 0.5 m cells, default box, {fs.num_threads()} thread(s)")
    for j in joints:
        q = start_configuration(robot, j)
        res = {}
        for solver in solvers:
            t0, c0 = time.perf_counter(), time.process_time()
            m = fs.build_map(robot, j, q[j - 1], q, mode="fixed-attitude-branch", cell=0.5,
                             ranges=RANGES, progress=False, branch_solver=solver)
            t, cpu = time.perf_counter() - t0, time.process_time() - c0
            Q = fs.branch_configurations(m)
            res[solver] = (t, np.isfinite(Q[..., 0]), Q)
            print(f"J{j} {solver:<13} {t:7.2f} s wall, {cpu:7.2f} s CPU  {m.meta['cells']} cells, "
                  f"{int(np.isfinite(Q[..., 0]).sum())} on the branch "
                  f"(solver used: {m.meta['branch']['solver']})", flush=True)
        if len(res) == 2:
            (ta, a, QA), (tb, b, QB) = res.values()
            both = a & b
            diff = float(np.abs(QA[both] - QB[both]).max()) if both.any() else 0.0
            print(f"J{j} per-cell / continuation time {tb / ta:.1f}x; cells only in "
                  f"continuation {int((a & ~b).sum())}, only per-cell {int((b & ~a).sum())}, "
                  f"max joint difference on both {diff:.2e} rad")


if __name__ == "__main__":
    main()
