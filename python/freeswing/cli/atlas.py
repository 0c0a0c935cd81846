"""The fault-tolerance atlas of a mission, on Dask: for every state of the mission and every joint
that could fail there, the lock-angle study (as `freeswing lock-angle`), the adjustment (as
`freeswing adjust`) and, per task, whether the goal can still be reached and the path length.

Options come from an atlas YAML file (CONFIG, see data/missions/paper_task.yaml) and the command
line, which overrides it. The table is partitioned Parquet (OUT, a folder): a rerun with the same
options skips the rows already written. By default a local Dask cluster with one worker process
per core runs it; --scheduler runs it on an existing cluster (`dask scheduler` / `dask worker`).
Heat maps and report.html go to --report (default: OUT without .parquet, plus _report).
Exit codes: 0 the table is complete, 1 some rows have status error, 2 bad input, 130 interrupted
(the rows done so far are kept)."""
from __future__ import annotations

import sys
from pathlib import Path

HELP = "fault-tolerance atlas of a whole mission (Dask, Parquet)"


def add_arguments(p) -> None:
    import math

    from .._core import LockAngleOptions, PassiveOptions
    from ..report import FIGURE_MODES

    d = LockAngleOptions()  # the defaults the atlas options read (atlas/options.py)

    p.add_argument("config", nargs="?", default=None, help="atlas YAML file (optional)")
    p.add_argument("--robot", default=None, help="robot file (.yaml DH or .urdf) or a packaged robot's name")
    p.add_argument("--base-link", default=None, help="URDF tree: the chain's base link (default: the root)")
    p.add_argument("--tip-link", default=None,
                   help="URDF tree: the chain's tip link (default: the only leaf a revolute chain ends at)")
    p.add_argument("--mission", default=None, help="mission CSV: t_s, J1_deg … Jn_deg [, J1_rate_deg_s …]")
    p.add_argument("--joints", nargs="+", default=None, metavar="J", help="failed joints (default: all)")
    p.add_argument("--samples", type=int, default=None,
                   help="Monte Carlo samples per angle, as for lock-angle (default: the arm's, docs/defaults.md)")
    p.add_argument("--seed", type=int, default=None,
                   help=f"as for lock-angle (default {d.seed}); row (t, Jk) uses the seed derived from (seed, t, k)")
    p.add_argument("--step-deg", type=float, default=None, help=f"lock-angle sweep step (default {math.degrees(d.step):g})")
    p.add_argument("--seeds", type=int, default=None, help=f"lock-angle seeds for the volume spread (default {d.seeds})")
    p.add_argument("--range-deg", type=float, nargs=2, default=None, metavar=("LO", "HI"),
                   help="lock-angle sweep range, as for lock-angle (default: the joint's limits)")
    p.add_argument("--thresholds", type=float, nargs=3, default=None, metavar=("W_MIN", "KAPPA_MAX", "S_MIN"),
                   help="lock-angle absolute set-B filter, as for lock-angle (default: the top fraction)")
    p.add_argument("--cell", type=float, default=None,
                   help="lock-angle common grid cell (m), as for lock-angle (default: the arm's reach / 25)")
    p.add_argument("--dt", type=float, default=None,
                   help="adjustment integration step (s), as for adjust (default " + f"{PassiveOptions().dt:g})")
    p.add_argument("--tasks", default=None, help="tasks YAML: tasks: [{name, goal: [x, y, z], start: …}]")
    p.add_argument("--out", default=None, help="output Parquet folder (required here or in CONFIG)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="Dask scheduler (tcp://host:8786); default: a local cluster")
    p.add_argument("--workers", type=int, default=None, help="local cluster size (default: one per core)")
    p.add_argument("--threads", type=int, default=None,
                   help="freeswing threads per task (default: the host's cores / its concurrent tasks)")
    p.add_argument("--retry-errors", action="store_true", help="recompute rows written with status error")
    p.add_argument("--report", default=None, help="folder for the heat maps and report.html")
    p.add_argument("--figures", choices=FIGURE_MODES, default="both",
                   help="html: heat maps interactive in report.html; png: matplotlib images; both "
                        "(default); none: the page with the numbers only")
    p.add_argument("--no-report", action="store_true", help="write no report folder at all")


def default_report(out) -> Path:
    out = Path(out)
    stem = out.name[: -len(".parquet")] if out.name.endswith(".parquet") else out.name
    return out.parent / f"{stem}_report"


def run(args) -> int:
    from ..atlas.options import resolve_options
    from ..atlas.run import atlas
    from ..progress import Progress

    opts = resolve_options(args.config, args.tasks, robot=args.robot, base_link=args.base_link,
                           tip_link=args.tip_link, mission=args.mission,
                           joints=args.joints, samples=args.samples, seed=args.seed,
                           step_deg=args.step_deg, seeds=args.seeds, range_deg=args.range_deg,
                           thresholds=args.thresholds, cell=args.cell, dt=args.dt, out=args.out)
    if opts.out is None:
        raise ValueError("--out: give the output Parquet folder (or 'out' in the atlas file)")
    report = None if args.no_report else (args.report or default_report(opts.out))
    bar = Progress("atlas")
    try:
        df = atlas(opts, scheduler=args.scheduler, workers=args.workers, threads=args.threads,
                   retry_errors=args.retry_errors, progress=bar, report=report, figures=args.figures)
    except KeyboardInterrupt:
        bar.close()
        print(f"freeswing atlas: interrupted; the rows done so far are in {opts.out} (rerun to resume)",
              file=sys.stderr)
        return 130
    st = df.attrs["atlas"]
    counts = df["status"].value_counts()
    print(f"atlas of {st['robot']}: {len(df)} rows ({len(set(df['t_s']))} states x {len(st['joints'])} joints): "
          + ", ".join(f"{counts.get(s, 0)} {s}" for s in ("done", "infeasible", "error")))
    print(f"computed {st['computed']} rows ({st['skipped']} already written) on {st['workers']} workers "
          f"in {st['wall_s']:.1f} s; wrote {opts.out}" + (f" and {report}/report.html" if report else ""))
    for s in ("error",):
        bad = df[df["status"] == s]
        for _, r in bad.head(5).iterrows():
            print(f"  {s}: t = {r['t_s']:g} s, {r['failed_joint']}: {r['message']}", file=sys.stderr)
    return 1 if counts.get("error", 0) else 0
