"""What the rest-to-rest timing of a joint-space path costs. ompl-joint:RRTConnect and RRT* on
ssrms_bupt beside the truss of paper_j2_truss (J2 braked at the paper's configuration, the goal
past the truss); each certified joint path is timed as the treatment flies it
(joint_path_trajectory: every straight segment one synchronised rest-to-rest move within the
robot file's limits) and compared with a lower bound on ANY timing of the same path from rest to
rest, blended corners included: joint j must cover the path's total variation V_j = sum |dq_j|
with |v| <= v_max and |a| <= a_max, which takes at least the trapezoid time
T(V) = V / v_max + v_max / a_max (2 sqrt(V / a_max) when V < v_max^2 / a_max), so no timing is
faster than max_j T(V_j). The gap between the two bounds what a blend could save. Beside it, the
same path flown as the treatment flies it by default (trajectory corners: blend): its corners
blended (blend_fraction 0.5, then 0.25, 0.125 where the blend's motion is not certified
collision-free by world.check_motion, else rest-to-rest) and timed by the time-optimal law.

    PYTHONPATH=python python bench/bench_joint_path_timing.py [RUNS]
"""
import os
import sys

import numpy as np

import freeswing as fs
from freeswing import _core
from freeswing.collision import collision_world
from freeswing.voxelmap import VoxelMap

Q_PAPER = np.radians([115.624920541, 76.0, 45.64160624, 105.431264912, -76.433979715, -82.051102988, -176.106940347])
TRUSS = {"name": "truss", "box": {"center": [5.68, 1.25, -1.70], "size": [0.6, 0.6, 6.0]}}
GOAL = np.array([5.75, 0.25, -3.25])


def trapezoid_time(V, vmax, amax):
    return np.where(V >= vmax ** 2 / amax, V / vmax + vmax / amax, 2 * np.sqrt(V / amax))


def main():
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 5
    bupt = fs.Robot.from_file(fs.data_path("robots", "ssrms_bupt.yaml"))
    F = bupt.fk(Q_PAPER)
    world = collision_world(bupt, [TRUSS])
    vm = VoxelMap(origin=[-20.0] * 3, cell=1.0, layers={"ikpi": np.ones((40,) * 3, np.float32)})
    L = _core.motion_limits(bupt)
    print(f"load average: {os.getloadavg()[0]:.1f}")
    print("| planner | time_limit [s] | vertices | rest-to-rest duration [s] | blended [s] (fraction) "
          "| lower bound, any timing [s] | ratio rest-to-rest | ratio blended |")
    print("|---|---|---|---|---|---|---|---|")
    for planner, limit in (("ompl-joint:RRTConnect", 1.0), ("ompl-joint:RRTstar", 5.0)):
        for seed in range(runs):
            res = fs.plan(vm, F[:3, 3], GOAL, planner=planner, seed=seed, time_limit=limit,
                          arm=(bupt, "J2", Q_PAPER, F[:3, :3], world))
            if not res.found:
                print(f"| {planner.split(':')[1]} | {limit} | no path ({res.status}) | | | |")
                continue
            J = res.joint_path
            T = fs.joint_path_trajectory(bupt, "J2", J, GOAL, F[:3, :3], dt=0.05)
            assert T.ok, T.message
            V = np.abs(np.diff(J, axis=0)).sum(0)
            lower = float(trapezoid_time(V, L.velocity, L.acceleration).max())
            B, frac = T, "stops"
            for f in (0.5, 0.25, 0.125):
                Tb = fs.joint_path_trajectory(bupt, "J2", J, GOAL, F[:3, :3], dt=0.05, corners="blend",
                                              blend_fraction=f)
                if Tb.ok and world.check_motion(Tb.t, Tb.q).ok:
                    B, frac = Tb, f
                    break
            print(f"| {planner.split(':')[1]} | {limit} | {len(J)} | {T.t[-1]:.1f} | {B.t[-1]:.1f} ({frac}) | {lower:.1f} "
                  f"| {T.t[-1] / lower:.2f} | {B.t[-1] / lower:.2f} |", flush=True)


if __name__ == "__main__":
    main()
