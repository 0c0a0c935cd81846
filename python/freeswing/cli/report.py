"""(Re)write the report of a treatment output folder: report.html and its figures, from the
files the treatment wrote (summary.json, the CSV series, map.npz). Works on the folders of
``freeswing treat`` and of the compiled app ``freeswing-treat`` (which draws no figures)."""
from __future__ import annotations

HELP = "write report.html and the figures of a treatment output folder"


def add_arguments(p) -> None:
    from .treat import add_figure_arguments

    p.add_argument("folder", help="output folder of a treatment (holds summary.json)")
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--scenario", help="the scenario file of the run (its robot is used)")
    src.add_argument("--robot", help="the robot file of the run")
    p.add_argument("--base-link", help="with --robot: URDF base link of the chain")
    p.add_argument("--tip-link", help="with --robot: URDF tip link of the chain")
    add_figure_arguments(p)


def run(args) -> int:
    from .. import _core
    from ..progress import Progress
    from ..report import RunData, build_report
    from .treat import figure_mode

    if args.robot:
        robot = (args.robot, args.base_link, args.tip_link)
    else:
        if args.base_link or args.tip_link:
            raise ValueError("--base-link/--tip-link: only with --robot (a scenario names its own chain)")
        sc = _core.load_scenario(args.scenario)
        robot = (sc["robot_path"], sc.get("robot_base_link"), sc.get("robot_tip_link"))
    data = RunData.from_folder(args.folder, *robot)
    with Progress("report") as bar:
        files = build_report(args.folder, data, figure_mode(args), progress=bar, workers=args.figure_workers)
    print(f"wrote {len(files)} files in {args.folder}: " + ", ".join(files[-3:]))
    return 0
