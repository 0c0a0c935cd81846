"""The main job on the built-in reference scenario (the paper's case: ssrms_bupt, J2 failed).

For now it prints the reference arm's end-effector pose and degraded indices at the paper's
locked configuration and checks them against the paper's thresholds (100, 9, 0.85)."""
from __future__ import annotations

HELP = "run the failure treatment on the built-in reference scenario"

PAPER_Q_DEG = [114.46, 92.0, 46.85, 105.59, -75.09, -77.02, -160.61]
PAPER_THRESHOLDS = (100.0, 9.0, 0.85)


def add_arguments(p) -> None:
    p.add_argument("--out", default="freeswing-demo", help="output folder (default ./freeswing-demo)")


def run(args) -> int:
    from .. import Robot, data_path
    from ..io import write_json
    from .info import print_report, report

    robot = Robot.from_file(str(data_path("robots", "ssrms_bupt.yaml")))
    r = report(robot, PAPER_Q_DEG, "J2")
    print("freeswing demo: paper scenario, J2 free-swinging, locked configuration of the paper")
    print_report(r)
    w_min, k_max, s_min = PAPER_THRESHOLDS
    ok = r["manipulability"] > w_min and r["condition_number"] < k_max and r["min_singular_value"] > s_min
    print(f"passes the paper thresholds w > {w_min:g}, kappa < {k_max:g}, s > {s_min:g}: {'yes' if ok else 'NO'}")
    import os
    os.makedirs(args.out, exist_ok=True)
    write_json(os.path.join(args.out, "summary.json"), {**r, "passes_thresholds": ok})
    print(f"wrote {os.path.join(args.out, 'summary.json')}")
    return 0 if ok else 3
