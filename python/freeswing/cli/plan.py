"""Plan a fault-tolerant path on a DWWIKP map (docs/method.md §7): the improved A* by default, or any
registered planner (`freeswing plan --list`). Prints the path measures; --json writes the result,
--plot one figure (workspace + IKPI profile, with the traditional A* and the straight line for
comparison), --figures DIR the paper-like Figs. 8-10."""
from __future__ import annotations

import sys

from .._core import InputError, PlanRequest

HELP = "plan a fault-tolerant path on a DWWIKP map"


def add_arguments(p) -> None:
    p.add_argument("--map", help="DWWIKP map (.npz, layer 'ikpi')")
    p.add_argument("--start", type=float, nargs=3, metavar=("X", "Y", "Z"), help="start point (m)")
    p.add_argument("--goal", type=float, nargs=3, metavar=("X", "Y", "Z"), help="goal point (m)")
    d = PlanRequest()
    from .._core import DEFAULT_PLANNER

    p.add_argument("--planner", default=DEFAULT_PLANNER, help=f"planner name (default {DEFAULT_PLANNER}; see --list)")
    p.add_argument("--r", type=float, default=d.r, help=f"IKPI cost coefficient r (default {d.r:g})")
    p.add_argument("--u-min", type=float, default=d.u_min, help=f"minimum admissible IKPI (default {d.u_min:g})")
    p.add_argument("--reduce", action="store_true", help="apply point reduction (paper §4.2.3)")
    p.add_argument("--corner-cutting", action="store_true",
                   help="the paper's geometry: let diagonal moves and reduced segments cut past edges and "
                        "corners of cells below u_min (default: every touched cell must be passable)")
    p.add_argument("--seed", type=int, default=d.seed, help="seed of sampling-based planners")
    p.add_argument("--time-limit", type=float, default=d.time_limit,
                   help=f"time of the planners that use one (s, default {d.time_limit:g})")
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="a parameter of the planner's own (see --list), repeatable")
    p.add_argument("--json", default=None, help="write the result as JSON to this file")
    p.add_argument("--plot", default=None, help="write a figure (png/pdf/svg) of the path")
    p.add_argument("--figures", default=None, metavar="DIR", help="write the paper-like Figs. 8-10 to DIR")
    p.add_argument("--list", action="store_true", help="list the planners and exit")


def print_result(res, out=None) -> None:
    out = out or sys.stdout  # looked up at call time (tests capture stdout)
    f = lambda x, n=3: "n/a" if x is None or x != x else f"{x:.{n}f}"
    print(f"planner {res.planner}: {res.status}", file=out)
    if not res.found:
        return
    print(f"  waypoints {len(res.waypoints)} (before reduction {res.raw_waypoints}), "
          f"length {f(res.length_m)} m, cost {f(res.cost)} (own objective {f(res.search_cost)})",
          file=out)
    print(f"  IKPI along the path: min {f(res.min_ikpi)}, mean {f(res.mean_ikpi)}; cells "
          f"{'crossed' if res.request.corner_cutting else 'touched'} "
          f"{res.cells_passed}, below u_min {res.cells_below_u_min}, unreachable {res.cells_unreachable}",
          file=out)
    print(f"  expansions {res.expansions}, time {f(res.time_s * 1e3, 2)} ms", file=out)


def run(args) -> int:
    from ..io import object_text, write_json_text
    from ..planning import as_map, plan, planner_specs
    from ..progress import Progress

    if args.list:
        for name, s in planner_specs().items():
            kind = ", ".join(k for k in ("honours_u_min", "uses_time_limit", "proves_infeasibility") if getattr(s, k))
            print(f"{name:22s} {s.description}\n{'':22s} [{kind}]")
            for p in s.params:
                print(f"{'':24s}--param {p.name}={p.default_value}" + (f"  (range {p.range})" if p.range else ""))
        return 0
    params = {}
    for kv in args.param:
        if "=" not in kv:
            raise ValueError(f"--param: expected NAME=VALUE, got {kv!r}")
        k, v = kv.split("=", 1)
        params[k] = v
    for k in ("map", "start", "goal"):
        if getattr(args, k) is None:
            raise ValueError(f"--{k}: required")
    vmap = as_map(args.map)
    kw = dict(r=args.r, u_min=args.u_min, seed=args.seed, time_limit=args.time_limit,
              corner_cutting=args.corner_cutting)
    with Progress("plan") as bar:
        bar("planning", 0.0)
        res = plan(vmap, args.start, args.goal, planner=args.planner, reduce=args.reduce, params=params, **kw)
        bar("planning", 1.0)
    if res.infeasible:  # the command line's start/goal: the user's to change (exit 2, as before)
        raise InputError(res.infeasible)
    print_result(res)
    if args.json:  # the core's serialiser, then the map it planned on
        write_json_text(args.json, object_text(res.to_json(), last={"map": str(args.map)}))
        print(f"wrote {args.json}")
    if args.plot or args.figures:
        from ..plots.planning import paper_figures, plot_plan

        paths = {"straight line": [args.start, args.goal]}
        labelled = {}
        try:
            trad = plan(vmap, args.start, args.goal, planner="astar", **kw)
            if trad.found:
                labelled["traditional A*"] = trad.waypoints
        except ValueError:
            pass
        if res.found:
            from ..plots.planner_style import planner_label

            label = planner_label(args.planner)
            if args.reduce and args.planner == "astar-ikpi":
                raw = plan(vmap, args.start, args.goal, planner=args.planner, **kw)
                labelled["improved A*"] = raw.waypoints
                label = "improved A*, reduced"
            labelled[label] = res.waypoints
        written = []
        with Progress("plan") as bar:
            bar("figures", 0.0)
            if args.plot:
                plot_plan(args.plot, vmap, {**paths, **labelled}, r=args.r, u_min=args.u_min)
                written.append(args.plot)
                bar("figures", 0.25 if args.figures else 1.0)
            if args.figures:
                written += paper_figures(args.figures, vmap, args.start, args.goal, labelled, r=args.r,
                                         u_min=args.u_min)
                bar("figures", 1.0)
        for p in written:
            print(f"wrote {p}")
    return 0 if res.found else 1
