"""Compare planners on a DWWIKP map: planners × start/goal pairs × seeds. Writes compare.csv,
compare.json (runs and a per-planner summary) and one OMPL benchmark log per pair
(ompl_benchmark_pairK.log, for ompl_benchmark_statistics.py / Planner Arena) to --out, written as
one unit with manifest.json (staged beside it, then swapped into place)."""
from __future__ import annotations

import json

from .._core import PlanRequest

HELP = "compare planners on a DWWIKP map (CSV, JSON, OMPL benchmark logs)"


def add_arguments(p) -> None:
    p.add_argument("--map", help="DWWIKP map (.npz); default: the task file's map")
    p.add_argument("--pair", type=float, nargs=6, action="append", metavar="C",
                   help="start x y z and goal x y z (m); repeatable")
    p.add_argument("--task", default=None, help="a planning task file (JSON with map, start, goal, r, u_min)")
    p.add_argument("--planners", nargs="+", default=None,
                   help="planner names (default: every registered planner)")
    p.add_argument("--seeds", type=int, default=1, help="runs per planner and pair, seeds 0..N-1 (default 1)")
    d = PlanRequest()
    p.add_argument("--r", type=float, default=None, help=f"IKPI cost coefficient (default: task's or {d.r:g})")
    p.add_argument("--u-min", type=float, default=None, help=f"minimum IKPI (default: task's or {d.u_min:g})")
    p.add_argument("--reduce", action="store_true", help="apply point reduction to every path")
    p.add_argument("--corner-cutting", action="store_true",
                   help="the paper's geometry (diagonals may cut past cell edges and corners)")
    p.add_argument("--time-limit", type=float, default=d.time_limit,
                   help=f"time of the planners that use one (s, default {d.time_limit:g})")
    p.add_argument("--out", default="freeswing-compare", help="output folder")


def run(args) -> int:
    import os

    from ..planning.compare import summary, timed_compare, write_csv, write_json_table, write_ompl_logs
    from ..planning.task import load_task
    from ..planning import as_map, planner_specs
    from ..progress import Progress

    d = PlanRequest()
    pairs, r, u_min, map_path = [], d.r, d.u_min, args.map
    if args.task:
        task = load_task(args.task)
        pairs.append((task["start"], task["goal"]))
        r, u_min = task.get("r", r), task.get("u_min", u_min)
        map_path = map_path or task["map_path"]
    pairs += [(p[:3], p[3:]) for p in (args.pair or [])]
    if not pairs:
        raise ValueError("--pair or --task: give at least one start/goal pair")
    if map_path is None:
        raise ValueError("--map: required (or a --task that names its map)")
    r = args.r if args.r is not None else r
    u_min = args.u_min if args.u_min is not None else u_min
    names = args.planners or [n for n, sp in planner_specs().items() if not sp.joint_space]  # map-only planners
    vmap = as_map(map_path)
    from .. import _core

    run = _core.OutputRun(args.out, "freeswing compare")  # one unit; a bad --out is refused first
    try:
        with Progress("compare", total=len(pairs) * len(names) * args.seeds) as bar:
            rows, t = timed_compare(vmap, names, pairs, seeds=range(args.seeds), r=r, u_min=u_min,
                                    reduce=args.reduce, time_limit=args.time_limit,
                                    progress=lambda row: bar.advance(note=str(row["planner"])),
                                    corner_cutting=args.corner_cutting)
    except BaseException:
        run.abort()
        raise
    meta = {"map": str(map_path), "r": r, "u_min": u_min, "reduce": args.reduce,
            "corner_cutting": args.corner_cutting, "time_limit": args.time_limit,
            "seeds": args.seeds, "pairs": [[list(map(float, s)), list(map(float, g))] for s, g in pairs]}
    with run:
        write_csv(os.path.join(run.staging, "compare.csv"), rows)
        write_json_table(os.path.join(run.staging, "compare.json"), rows, meta)
        write_ompl_logs(run.staging, rows, setup=json.dumps(meta), time_limit=args.time_limit, total_time=t)
        run.commit()
    print(f"{'pair':>4s} {'planner':22s} {'success':>7s} {'cost':>9s} {'length':>8s} {'min U':>6s} "
          f"{'mean U':>6s} {'<u_min':>6s} {'points':>6s} {'time ms':>9s}")
    for s in summary(rows):
        print(f"{s['pair']:4d} {s['planner']:22s} {s['success_rate']:7.0%} {s['cost']:9.2f} {s['length_m']:8.2f} "
              f"{s['min_ikpi']:6.2f} {s['mean_ikpi']:6.2f} {s['cells_below_u_min']:6.1f} {s['num_waypoints']:6.1f} "
              f"{s['time_s'] * 1e3:9.2f}")
    print(f"wrote {args.out}/compare.csv, compare.json, ompl_benchmark_pair*.log")
    return 0
