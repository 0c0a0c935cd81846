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


def print_summary(s: dict, out) -> None:
    la = s["lock_angle"]
    print(f"scenario {s['scenario']}: {s['robot']}, {s['failed_joint']} free-swinging -> {s['status']}")
    print(f"  lock angle   sets A/B/C = {la['set_a_count']}/{la['set_b_count']}/{la['set_c_count']}, "
          f"best {la['best_angle_deg']:.1f} deg" if la["ok"] else f"  lock angle   {la['message']}")
    ad = s.get("adjustment")
    if ad and ad["settled"]:
        print(f"  adjustment   {ad['controller']}: {ad['passive_final_deg']:.3f} deg after {ad['passive_settle_time_s']:.1f} s "
              f"({ad['active_joint']} at {ad['active_final_deg']:.2f} deg)")
        if ad.get("healthy_stage"):
            hs = ad["healthy_stage"]
            # The written series' duration (adjust_healthy.csv), the reference's plus the settling.
            print(f"  healthy      {hs.get('series_duration_s', hs['duration_s']):.1f} s, joint motion {hs['motion_norm_deg']:.1f} deg, end-effector "
                  f"at most {ad['healthy_max_ee_excursion_m']:.2f} m from its pose; back within "
                  f"{ad['ee_position_error_m']:.2e} m")
    elif ad:
        print(f"  adjustment   {ad['controller']}: not settled at {ad['target_deg']:.2f} deg "
              f"(ended at {ad['passive_final_deg']:.2f} deg)")
    mp = s.get("map")
    if mp:
        col = f", {mp['collision_cells']} emptied by collisions" if mp.get("collision_cells") else ""
        print(f"  map          {mp['mode']}: {mp['reachable_cells']} of {mp['cells']} cells reachable{col}")
    for w in (s.get("collision") or {}).get("warnings", []):
        print(f"  collision    warning: {w}")
    for t in s["tasks"]:
        p = t["path"]
        msg = (f"{p['length_m']:.2f} m, {len(p['waypoints'])} waypoints, IKPI >= {p['min_ikpi']:.2f}"
               if p["found"] else "no path")
        tr = t["trajectory"]
        tmsg = f"; trajectory {tr['duration_s']:.1f} s" if tr["ok"] else (f"; trajectory: {tr['message']}" if p["found"] else "")
        print(f"  task {t['name']:<10} {msg}{tmsg}")
    st = s["stage_times_s"]
    print("  times [s]    " + ", ".join(f"{k} {v:.2f}" for k, v in st.items()))
    print(f"wrote {out}/summary.json and {out}/report.html")


def run(args) -> int:
    from ..progress import Progress
    from ..treatment import treat

    with Progress("treat") as bar:
        s = treat(args.scenario, args.out, progress=bar, figures=figure_mode(args), workers=args.figure_workers,
                  choose=getattr(args, "choose", None), memory_cap_mb=args.memory_cap_mb)
    print_summary(s, args.out)
    if s["status"] != "done":
        print(f"freeswing treat: {s['message']}", file=sys.stderr)
    return int(s["exit_code"])
