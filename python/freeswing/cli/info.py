"""Print a robot's joints, end-effector pose and degraded indices at a configuration."""
from __future__ import annotations

import json

import numpy as np

from .robot_args import add_robot_arguments, load_robot

HELP = "pose and degraded indices of a robot at a configuration"


def add_arguments(p) -> None:
    add_robot_arguments(p)
    p.add_argument("--q-deg", type=float, nargs="+", required=True, metavar="DEG",
                   help="joint angles in degrees, J1..Jn")
    p.add_argument("--failed-joint", default=None, help="failed joint: J1..Jn or a number")
    p.add_argument("--json", default=None, help="write the result as JSON to this file")


def report(robot, q_deg, failed_joint) -> dict:
    from .. import degraded_indices

    q = np.radians(np.asarray(q_deg, dtype=float))
    if q.shape != (robot.n,):
        raise ValueError(f"--q-deg: expected {robot.n} angles, got {q.size}")
    T = robot.fk(q)
    out = {
        "robot": robot.name,
        "reach_m": float(robot.reach),
        "default_cell_m": float(robot.default_cell),
        "q_deg": [float(x) for x in q_deg],
        "position_m": T[:3, 3].tolist(),
        "rotation": T[:3, :3].tolist(),
    }
    fj = failed_joint
    if fj is not None and str(fj).isdigit():
        fj = int(fj)
    d = degraded_indices(robot, q, failed_joint=fj)
    out["failed_joint"] = None if fj is None else robot.joint_names[robot.joint_index(fj)]
    out.update({k: float(v) for k, v in d.to_dict().items()})
    return out


def print_report(r: dict) -> None:
    print(f"robot            {r['robot']} (reach {r['reach_m']:.4g} m, default cell {r['default_cell_m']:g} m)")
    print(f"q [deg]          {np.array2string(np.array(r['q_deg']), precision=2)}")
    print(f"EE position [m]  {np.array2string(np.array(r['position_m']), precision=4)}")
    print("EE rotation      " + np.array2string(np.array(r["rotation"]), precision=4,
                                                  prefix="EE rotation      "))
    label = f" (J locked: {r['failed_joint']})" if r["failed_joint"] else ""
    print(f"manipulability   {r['manipulability']:.4g}{label}")
    print(f"condition number {r['condition_number']:.4g}")
    print(f"min sing. value  {r['min_singular_value']:.4g}")


def run(args) -> int:

    robot = load_robot(args)
    r = report(robot, args.q_deg, args.failed_joint)
    print_report(r)
    if args.json:
        from ..io import write_json
        write_json(args.json, r)
    return 0
