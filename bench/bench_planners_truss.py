"""The Cartesian planners on the map against the joint-space OMPL planners, on the packaged
obstacle example data/scenarios/paper_j2_truss.yaml (docs/collision.md, "Planners beside the
truss"). The treatment is run once (the map, the arm after the adjustment stages, the A*
paths and their trajectories); the joint-space planners then plan from that configuration to
each task's goal with the attitude at failure.

    PYTHONPATH=python python bench/bench_planners_truss.py [RUNS] [--summary DIR/summary.json]

Per planner and task: end-effector path length, planning time, joint motion (Σ over the free
joints of |Δq| along the path), the duration of the executable trajectory (the A*: the
treatment's trajectory; the joint-space planners: their joint path timed by
joint_path_trajectory within the robot file's limits, what the treatment flies) and the minimum
clearance of the arm's motion. The clearance is
measured the same way for every planner: the joint motion (the A* trajectory's samples, the
OMPL joint path) resampled at steps of at most 0.25° per joint, FCL's distance at every sample
(obstacles and self pairs). OMPL planners: median and range over RUNS runs (default 5; one
process, so the runs draw successive random streams from the first seed).
"""
import csv
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import freeswing as fs
from freeswing.collision import scenario_world
from freeswing.voxelmap import VoxelMap

SCENARIO = fs.data_path("scenarios", "paper_j2_truss.yaml")
JOINT_PLANNERS = [("ompl-joint:RRTConnect", 1.0), ("ompl-joint:RRTstar", 5.0)]


def dense(Q, step=np.radians(0.25)):
    out = [Q[:1]]
    for a, b in zip(Q[:-1], Q[1:]):
        k = max(1, int(np.ceil(np.abs(b - a).max() / step)))
        out.append(a + np.linspace(0, 1, k + 1)[1:, None] * (b - a))
    return np.concatenate(out)


def motion_measures(world, Q, locked):
    free = [i for i in range(Q.shape[1]) if i != locked]
    return {"joint_motion_deg": float(np.degrees(np.abs(np.diff(Q[:, free], axis=0)).sum())),
            "min_clearance_m": float(world.distance(dense(Q)).min())}


def trajectory_q(path):
    """(t, Q) of a written trajectory."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    cols = [k for k in rows[0] if k.startswith("J") and k.endswith("_deg") and "_rate" not in k]
    return (np.array([float(r["t_s"]) for r in rows]),
            np.radians(np.array([[float(r[c]) for c in cols] for r in rows])))


def main():
    args = sys.argv[1:]
    summary_path = None
    if "--summary" in args:
        i = args.index("--summary")
        summary_path = Path(args[i + 1])
        del args[i:i + 2]
    runs = int(args[0]) if args else 5
    uptime = Path("/proc/loadavg").read_text().split()[:3]
    if summary_path is None:
        out = Path(tempfile.mkdtemp()) / "truss"
        t0 = time.perf_counter()
        fs.treat(SCENARIO, out, figures="none")
        print(f"treatment of {SCENARIO.name}: {time.perf_counter() - t0:.1f} s")
        summary_path = out / "summary.json"
    folder = summary_path.parent
    s = json.loads(summary_path.read_text())
    robot = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
    world = scenario_world(SCENARIO)
    locked = int(s["failed_joint"][1:]) - 1  # "J2" -> 1
    q_final = np.radians(s["adjustment"]["final_configuration_deg"])
    F = robot.fk(q_final)
    open_map = VoxelMap(origin=[-20] * 3, cell=1.0, layers={"ikpi": np.ones((40, 40, 40), np.float32)})
    print(f"load average {' '.join(uptime)}; ompl runs per planner: {runs}")
    rows = []
    for t in s["tasks"]:
        traj = folder / f"trajectory_{t['name']}.csv"
        tq = trajectory_q(traj) if traj.exists() else None
        m = motion_measures(world, tq[1], locked) if tq else {}
        dur = f"{tq[0][-1]:.1f}" if tq else "-"
        p = t["path"]
        rows.append((t["name"], f"{p['planner']} (reduced)", f"{p['length_m']:.2f}", f"{p['time_s'] * 1e3:.1f} ms",
                     f"{m.get('joint_motion_deg', np.nan):.0f}", dur, f"{m.get('min_clearance_m', np.nan):.3f}"))
        for c in t["compare"]:
            rows.append((t["name"], c["planner"], f"{c['length_m']:.2f}", f"{c['time_s'] * 1e3:.1f} ms", "-", "-", "-"))
        for name, limit in JOINT_PLANNERS:
            L, T, J, D, C, found = [], [], [], [], [], 0
            for _ in range(runs):
                r = fs.plan(open_map, F[:3, 3], t["goal"], planner=name, seed=1, time_limit=limit,
                            arm=(robot, locked + 1, q_final, F[:3, :3], world))
                if not r.found:
                    continue
                found += 1
                # What the arm flies: the joint path timed within the limits (as the treatment).
                tr = fs.joint_path_trajectory(robot, locked + 1, r.joint_path, t["goal"], F[:3, :3],
                                              dt=s["trajectory_options"]["dt_s"] if "trajectory_options" in s else 0.05)
                assert tr.ok, tr.message
                mm = motion_measures(world, tr.q, locked)
                ee = robot.fk(dense(tr.q))[:, :3, 3]
                L.append(float(np.linalg.norm(np.diff(ee, axis=0), axis=1).sum())), T.append(r.time_s)
                J.append(mm["joint_motion_deg"]), D.append(tr.duration), C.append(mm["min_clearance_m"])
            if not found:
                rows.append((t["name"], name, "no path", "", "", "", ""))
                continue
            fmt = lambda x, f: f"{np.median(x):{f}} [{np.min(x):{f}}, {np.max(x):{f}}]"  # noqa: E731
            rows.append((t["name"], f"{name} ({found}/{runs})", fmt(L, ".2f"), fmt(np.array(T) * 1e3, ".0f") + " ms",
                         fmt(J, ".0f"), fmt(D, ".1f"), fmt(C, ".3f")))
    head = ("task", "planner", "path length [m]", "planning time", "joint motion [deg]", "duration [s]",
            "min clearance [m]")
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for r in rows:
        print("| " + " | ".join(r) + " |")


if __name__ == "__main__":
    main()
