"""Run the whole failure treatment of a scenario file: lock-angle study, underactuated and
healthy-joint adjustment, DWWIKP map, fault-tolerant planning and the joint trajectory.

Writes DIR/summary.json, CSV series, map.npz/.vti and DIR/report.html with its figures
(interactive by default; --figures png|html|both|none), and DIR/manifest.json: the folder is
written as one unit (staged beside DIR, then swapped into place).
Exit codes: 0 done, 2 bad input (the message names the field), 3 infeasible."""
from __future__ import annotations

import sys

HELP = "the whole failure treatment of a scenario (report, figures, trajectory)"


def add_arguments(p) -> None:
    p.add_argument("scenario", help="scenario YAML file (see data/scenarios/)")
    p.add_argument("--out", required=True, help="output folder")
    add_figure_arguments(p)
    p.add_argument("--choose", default=None, choices=["nearest", "ikpi"],
                   help="override the scenario's lock_angle.choose (least joint motion first, or IKPI first)")
    p.add_argument("--memory-cap-mb", type=float, default=None,
                   help="the run's memory budget (MiB; default 2048 or half the physical memory)")


def add_figure_arguments(p) -> None:
    from ..report import DEFAULT_FIGURES, FIGURE_MODES

    p.add_argument("--figures", choices=FIGURE_MODES, default=None,
                   help=f"html: interactive report.html (plotly, offline; default {DEFAULT_FIGURES}); png: static "
                        "figures only; both; none: the report page with the numbers only")
    p.add_argument("--no-figures", action="store_true", help="the same as --figures none")
    p.add_argument("--figure-workers", type=int, default=None, metavar="N",
                   help="processes rendering the PNG figures, this one included (default: one per core, at most 4; 1 = no pool)")


def figure_mode(args) -> str:
    from ..report import DEFAULT_FIGURES

    if args.no_figures:
        if args.figures not in (None, "none"):
            raise ValueError(f"--no-figures: contradicts --figures {args.figures}")
        return "none"
    return args.figures or DEFAULT_FIGURES


def print_summary(t, out) -> None:
    """The run in a few lines, from the typed result (t: the Treatment treat() returns)."""
    import numpy as np

    r = t.result
    L, a = r.lock, r.adjustment
    deg = np.degrees
    print(f"scenario {r.scenario_name}: {r.robot_name}, {r.failed_joint} free-swinging -> {r.outcome.name}")
    print(f"  lock angle   sets A/B/C = {L.set_a_count}/{L.set_b_count}/{L.set_c_count}, "
          f"best {L.best_angle_deg:.1f} deg" if L.ok else f"  lock angle   {L.message}")
    P = a.passive
    adjusted = L.ok and bool(P.controller)  # summary.json has an adjustment once a controller ran
    if adjusted and P.settled:
        print(f"  adjustment   {P.controller}: {deg(P.passive_final):.3f} deg after {P.passive_settle_time:.1f} s "
              f"({a.active_joint} at {deg(P.active_final):.2f} deg)")
        if a.healthy_done:
            H = a.healthy
            # The written series' duration (adjust_healthy.csv), the reference's plus the settling.
            series_s = float(H.t[-1]) if len(H.t) else 0.0
            print(f"  healthy      {series_s:.1f} s, joint motion {deg(np.linalg.norm(H.motion)):.1f} deg, end-effector "
                  f"at most {H.max_ee_excursion:.2f} m from its pose; back within "
                  f"{a.ee_position_error:.2e} m")
    elif adjusted:
        print(f"  adjustment   {P.controller}: not settled at {deg(a.target):.2f} deg "
              f"(ended at {deg(P.passive_final):.2f} deg)")
    mp = r.map
    if mp.grid.size > 0:
        hit = mp.collision  # cells emptied only by collisions (None: nothing checked)
        n_hit = int(((hit > 0) & np.isnan(mp.ikpi)).sum()) if hit is not None else 0
        col = f", {n_hit} emptied by collisions" if n_hit else ""
        print(f"  map          {mp.mode}: {mp.reachable_cells} of {mp.grid.size} cells reachable{col}")
    for w in r.collision.warnings:
        print(f"  collision    warning: {w}")
    for T in r.tasks:
        p, tr = T.main, T.trajectory
        msg = (f"{p.length_m:.2f} m, {len(p.waypoints)} waypoints, IKPI >= {p.min_ikpi:.2f}"
               if p.found else "no path")
        tmsg = f"; trajectory {tr.duration:.1f} s" if tr.ok else (f"; trajectory: {tr.message}" if p.found else "")
        print(f"  task {T.name:<10} {msg}{tmsg}")
    print("  times [s]    " + ", ".join(f"{k} {v:.2f}" for k, v in t.stage_times.items()))
    print(f"wrote {out}/summary.json and {out}/report.html")


def run(args) -> int:
    from ..progress import Progress
    from ..treatment import treat

    with Progress("treat") as bar:
        t = treat(args.scenario, args.out, progress=bar, figures=figure_mode(args), workers=args.figure_workers,
                  choose=getattr(args, "choose", None), memory_cap_mb=args.memory_cap_mb)
    print_summary(t, args.out)
    if t.result.outcome.name != "done":
        print(f"freeswing treat: {t.result.message}", file=sys.stderr)
    return int(t.result.status)
