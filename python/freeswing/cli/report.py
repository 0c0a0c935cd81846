"""(Re)write the report of a treatment output folder: report.html and its figures, from the
files the treatment wrote (summary.json, the CSV series, map.npz). Works on the runs of
``freeswing treat`` and of the compiled app ``freeswing-treat`` (which draws no figures). A run
(a folder with manifest.json) is changed as one unit: a copy gets the new report — its former
page, plotly.js and PNG figures removed first, so no stale figure survives — then replaces the
run. A folder without manifest.json is written in place."""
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


def is_report_output(name: str) -> bool:
    """The files a report writes (replaced by a new report); everything else is the run's data."""
    return name in ("report.html", "plotly.min.js") or name.endswith(".png")


def run(args) -> int:
    from pathlib import Path

    from .. import _core
    from ..progress import Progress
    from ..report import RunData, build_report
    from .treat import figure_mode

    folder = Path(args.folder)
    if not (folder / "summary.json").is_file():
        raise FileNotFoundError(f"{folder / 'summary.json'}: no summary.json (not a treatment output folder?)")
    if args.robot:
        robot = (args.robot, args.base_link, args.tip_link)
    else:
        if args.base_link or args.tip_link:
            raise ValueError("--base-link/--tip-link: only with --robot (a scenario names its own chain)")
        sc = _core.load_scenario(args.scenario)
        robot = (sc["robot_path"], sc.get("robot_base_link"), sc.get("robot_tip_link"))
    mode = figure_mode(args)
    data = RunData.from_folder(folder, *robot)
    run = _core.OutputRun(str(folder), "freeswing report", "folder", True) \
        if (folder / "manifest.json").exists() else None
    try:
        target = Path(run.staging) if run else folder
        if run:
            for p in sorted(target.rglob("*")):
                if p.is_file() and is_report_output(p.relative_to(target).as_posix()):
                    p.unlink()
            for p in sorted((p for p in target.rglob("*") if p.is_dir()), reverse=True):
                if not any(p.iterdir()):  # a task folder that only held figures
                    p.rmdir()
        with Progress("report") as bar:
            files = build_report(target, data, mode, progress=bar, workers=args.figure_workers)
        if run:
            run.commit()
    finally:
        if run and not run.committed:
            run.abort()
    print(f"wrote {folder}/report.html ({', '.join(files[:-1]) or 'no figures'})")
    return 0
