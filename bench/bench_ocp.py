"""The ocp controller's multi-joint solve (docs/dynamics.md, "ocp"; target: <= 10 s on one core,
warm start included): a 7-joint arm in orbit, every healthy joint active at once (`active: all`).

Two cases, each timed whole (the single-joint pd-shooting motions that give the warm start, the
NLP's construction by CasADi, IPOPT, the correction re-solves and the simulation on the full KDL
model), as wall and CPU time (process_time) on one thread, with the machine's load:
  - ssrms_bupt, J2 failed at the paper's configuration, target 93.975 deg (pd-shooting with J1
    reaches it: warm-started);
  - xArm7 (example-robot-data), J4 failed at 76.4 deg, target 80 deg, friction 0.002 (J5 reaches
    it alone: warm-started).

    PYTHONPATH=python python bench/bench_ocp.py [--intervals 16]
"""
import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

import freeswing as fs

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))

PAPER_Q_DEG = [114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61]


def case(name, robot, failed, q, target, **kw):  # kw: PassiveOptions fields
    fq = np.array(q, float)
    fq[robot.joint_index(failed)] = target
    w0, c0 = time.perf_counter(), time.process_time()
    res = fs.adjust(robot, failed, q, target, fs.AdjustmentOptions(
        passive=fs.PassiveOptions(controller="ocp", **kw), active="all", band_samples=0), final_q=fq)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    s = json.loads(res.to_json())
    return {"case": name, "status": res.status, "wall_s": round(wall, 2), "cpu_s": round(cpu, 2),
            "ocp": s.get("ocp"), "active_joints": s.get("active_joints"),
            "passive_final_deg": s.get("passive_final_deg"), "message": res.message[:200]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--intervals", type=int, default=16)
    a = ap.parse_args()
    fs.set_num_threads(1)
    out = {"load_avg": os.getloadavg(), "intervals": a.intervals}
    bupt = fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))
    out["ssrms_bupt"] = case("ssrms_bupt J2 -> 93.975 deg", bupt, "J2", np.radians(PAPER_Q_DEG), np.radians(93.975),
                             dt=0.01, params={"intervals": a.intervals})
    try:
        from third_party_arms import erd_robots
        xarm = erd_robots()["xarm7"]
        out["xarm7"] = case("xarm7 J4 76.4 -> 80 deg", xarm, "J4", np.radians([0, 20, 0, 76.4, 0, 40, 0]),
                            np.radians(80.0), dt=0.005, friction=0.002, params={"intervals": a.intervals})
    except RuntimeError as e:  # example-robot-data missing
        out["xarm7"] = str(e)
    out["load_avg_after"] = os.getloadavg()
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
