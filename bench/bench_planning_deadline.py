"""Does a joint-space planner keep its time limit? ompl-joint:RRTConnect and RRT* with
self-collision on: ssrms_bupt beside the truss of paper_j2_truss (capsules), example-robot-data's
Panda (convex link hulls, 21 self pairs) and xArm7 (non-convex triangle-mesh links, 21 self
pairs), each beside a ball on the direct move (the cases of tests/python/collision). Per case
and limit, over RUNS calls in one process: the planner's reported time (PlanResult.time_s, the
wall time of the whole call), the process's CPU time around the call (process_time: one thread,
so what the call itself did, whatever else runs), when the last collision check began
(last_check_s, the planner's bookkeeping) and how many found a path. Prints the load average.

    PYTHONPATH=python python bench/bench_planning_deadline.py [RUNS]
"""
import os
import sys
import time
from importlib import metadata
from pathlib import Path

import numpy as np

import freeswing as fs
from freeswing.collision import collision_world
from freeswing.voxelmap import VoxelMap


def erd(rel):
    return Path(metadata.distribution("example-robot-data").locate_file("cmeel.prefix/share/example-robot-data/robots")) / rel


def open_map(lo, cells, cell):
    return VoxelMap(origin=[lo] * 3, cell=cell, layers={"ikpi": np.ones((cells,) * 3, np.float32)})


def ball_case(robot, joint, q0, shift, radius):
    """A ball where the hand passes midway on the straight joint-space move to the nearest goal
    solution, the goal `shift` from the start."""
    F = robot.fk(q0)
    goal = F[:3, 3] + shift
    pose = F.copy()
    pose[:3, 3] = goal
    S = fs.ik_locked(robot, joint, q0[int(joint[1:]) - 1], pose)
    q_goal = S[np.argmin(np.abs(S - q0).sum(1))]
    c = robot.fk(0.5 * (q0 + q_goal))[:3, 3]
    world = collision_world(robot, [{"name": "ball", "sphere": {"center": c.tolist(), "radius": radius}}])
    return F, goal, world


def cases():
    bupt = fs.Robot.from_file(fs.data_path("robots", "ssrms_bupt.yaml"))
    q = np.radians([115.624920541, 76.0, 45.64160624, 105.431264912, -76.433979715, -82.051102988, -176.106940347])
    F = bupt.fk(q)
    truss = collision_world(bupt, [{"name": "truss", "box": {"center": [5.68, 1.25, -1.70], "size": [0.6, 0.6, 6.0]}}])
    yield "ssrms_bupt + truss", bupt, "J2", q, F, np.array([5.75, 0.25, -3.25]), truss, open_map(-20.0, 40, 1.0)
    panda = fs.Robot.from_file(str(erd("panda_description/urdf/panda.urdf")))
    q = np.array([0, -np.pi / 4, 0, -3 * np.pi / 4, 0, np.pi / 2, np.pi / 4])
    F, goal, w = ball_case(panda, "J6", q, [0, 0.4, 0], 0.06)
    yield "Panda + ball, self", panda, "J6", q, F, goal, w, open_map(-1.5, 30, 0.1)
    xarm = fs.Robot.from_file(str(erd("xarm_description/urdf/xarm7.urdf")))
    q = np.radians([0, 20, 0, 60, 0, 40, 0])
    F, goal, w = ball_case(xarm, "J5", q, [0, 0.3, 0], 0.05)
    yield "xArm7 + ball, self", xarm, "J5", q, F, goal, w, open_map(-1.5, 30, 0.1)


def main():
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    print(f"load average before: {os.getloadavg()[0]:.1f}")
    print("| case | planner | time_limit [s] | found | time_s [s] max (median) | CPU [s] max (median) "
          "| last check began [s] max | over the limit [s] max |")
    print("|---|---|---|---|---|---|---|---|")
    for name, robot, joint, q, F, goal, world, vm in cases():
        for planner in ("ompl-joint:RRTConnect", "ompl-joint:RRTstar"):
            for limit in (0.2, 1.0):
                T, C, L, found = [], [], [], 0
                for seed in range(runs):
                    c0 = time.process_time()
                    res = fs.plan(vm, F[:3, 3], goal, planner=planner, seed=seed, time_limit=limit,
                                  arm=(robot, joint, q, F[:3, :3], world))
                    C.append(time.process_time() - c0)
                    T.append(res.time_s)
                    L.append(res.last_check_s)
                    found += res.found
                T, C = np.array(T), np.array(C)
                print(f"| {name} | {planner.split(':')[1]} | {limit} | {found}/{runs} | {T.max():.3f} ({np.median(T):.3f}) "
                      f"| {C.max():.3f} ({np.median(C):.3f}) | {np.nanmax(L):.3f} | {max(0.0, T.max() - limit):.3f} |",
                      flush=True)
    print(f"load average after: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
