"""Build the degraded workspace with integrated kinematics performance (DWWIKP, docs/method.md §6) of an
arm with its failed joint locked, and write it as .npz (plus .vti for ParaView, a .json
metadata sidecar and figures like the paper's Figs. 6 and 7)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .robot_args import add_robot_arguments, load_robot

HELP = "DWWIKP voxel map of the arm with its failed joint locked (docs/method.md §6)"


def add_arguments(p) -> None:
    from .._core import MapOptions

    d = MapOptions()  # the defaults live in the C++ option struct
    add_robot_arguments(p)
    p.add_argument("--failed-joint", required=True, help="failed (locked) joint: J1..Jn or a number")
    p.add_argument("--locked-deg", type=float, required=True, help="locked angle of the failed joint (deg)")
    p.add_argument("--q-deg", type=float, nargs="+", metavar="DEG",
                   help="configuration at failure, J1..Jn (deg); its end-effector attitude is kept "
                        "in the fixed-attitude modes (required there); in fixed-attitude-branch "
                        "mode it is also the branch start, so its failed-joint entry must equal "
                        "--locked-deg")
    p.add_argument("--mode", choices=("fixed-attitude", "fixed-attitude-branch", "monte-carlo"),
                   default=d.mode,
                   help=f"(default {d.mode}) fixed-attitude: all IK solutions at each cell centre; "
                        "fixed-attitude-branch: the one IK branch continued from --q-deg (what the "
                        "path follower executes); monte-carlo: per-cell minimum over random "
                        "samples (the paper)")
    p.add_argument("--branch-max-step-deg", type=float, default=float(np.degrees(d.branch_max_step)),
                   help="fixed-attitude-branch: largest joint difference between face-neighbouring "
                        "cells' solutions (deg; sqrt 2, sqrt 3 times it across an edge, a corner); 0 = default (25 deg at a cell of reach / 25.2, in "
                        "proportion to cell / reach)")
    p.add_argument("--box", type=float, nargs=6, metavar=("XMIN", "YMIN", "ZMIN", "XMAX", "YMAX", "ZMAX"),
                   help="map box (m); default: the Monte Carlo workspace bounding box")
    p.add_argument("--cell", type=float, default=d.cell or None,
                   help="cell side (m); default the arm's reach / 25 (0.5 m on ssrms_bupt)")
    p.add_argument("--samples", type=int, default=d.samples,
                   help=f"Monte Carlo samples (the map in monte-carlo mode; ranges and box), default {d.samples}")
    p.add_argument("--seed", type=int, default=d.seed, help=f"random seed (default {d.seed})")
    p.add_argument("--kappa-scale", choices=("log", "linear"), default=d.kappa_scale,
                   help=f"normalize the condition number on a log or linear scale (default {d.kappa_scale})")
    p.add_argument("--ranges", type=float, nargs=6, metavar=("WLO", "WHI", "KLO", "KHI", "SLO", "SHI"),
                   help="fixed normalization ranges of w, kappa, s (default: min/max of the samples)")
    p.add_argument("--memory-cap-mb", type=float, default=d.memory_cap_bytes / 2**20,
                   help="memory cap (MiB), default 2048 or half the physical memory")
    p.add_argument("--threads", type=int, default=0, help="threads (0 = all cores)")
    p.add_argument("--out", required=True, help="output map (.npz)")
    p.add_argument("--vti", help="also write the map as VTK ImageData (.vti) for ParaView")
    p.add_argument("--plot", help="figure of sections coloured by each index and by IKPI (.png); "
                                  "a workspace point-cloud figure is written beside it (*_workspace.png)")


def run(args) -> int:
    from .. import build_map, set_num_threads
    from ..plots.dwwikp import plot_sections, plot_workspace
    from ..progress import Progress

    if not args.out.endswith(".npz"):
        raise ValueError("--out: the map is written as .npz")
    if args.vti and not args.vti.endswith(".vti"):
        raise ValueError("--vti: expected a .vti file name")
    set_num_threads(args.threads)
    robot = load_robot(args)
    q = None
    if args.q_deg is not None:
        if len(args.q_deg) != robot.n:
            raise ValueError(f"--q-deg: expected {robot.n} angles, got {len(args.q_deg)}")
        q = np.radians(args.q_deg)
    elif args.mode != "monte-carlo":
        raise ValueError(f"--q-deg: {args.mode} mode needs the configuration at failure")
    if args.mode == "fixed-attitude-branch":
        k = robot.joint_index(int(args.failed_joint) if args.failed_joint.isdigit() else args.failed_joint)
        if abs(args.q_deg[k] - args.locked_deg) > 1e-6:
            raise ValueError(f"--q-deg: in fixed-attitude-branch mode it is the branch start, so its "
                             f"{robot.joint_names[k]} ({args.q_deg[k]:g}) must equal --locked-deg "
                             f"({args.locked_deg:g})")
    ranges = None
    if args.ranges:
        w0, w1, k0, k1, s0, s1 = args.ranges
        ranges = {"manipulability": [w0, w1], "condition_number": [k0, k1], "min_singular_value": [s0, s1]}
    m = build_map(robot, args.failed_joint, np.radians(args.locked_deg), q, mode=args.mode,
                  box=args.box, cell=args.cell, samples=args.samples, seed=args.seed,
                  ranges=ranges, kappa_scale=args.kappa_scale, memory_cap_mb=args.memory_cap_mb,
                  **({"branch_max_step": np.radians(args.branch_max_step_deg)}
                     if args.mode == "fixed-attitude-branch" else {}))
    out = Path(args.out)
    m.save(out)
    m.save_meta(out.with_suffix(".json"))
    written = [str(out), str(out.with_suffix(".json"))]
    if args.vti:
        m.save_vti(args.vti)
        written.append(args.vti)
    if args.plot:
        plot = Path(args.plot)
        ws = plot.with_name(plot.stem + "_workspace" + plot.suffix)
        with Progress("map", total=2) as bar:
            bar.update(0, stage="figures")
            plot_sections(m, plot, point=None if q is None else robot.fk(q)[:3, 3])
            bar.advance(note=plot.name)
            plot_workspace(robot, args.failed_joint, np.radians(args.locked_deg), ws, seed=args.seed)
            bar.advance(note=ws.name)
        written += [str(plot), str(ws)]
    u = m.ikpi[np.isfinite(m.ikpi)]
    meta = m.meta
    print(f"DWWIKP {meta['mode']}: {meta['robot']}, {meta['failed_joint']} locked at "
          f"{meta['locked_angle_deg']:.2f} deg, grid {m.shape[0]}x{m.shape[1]}x{m.shape[2]} "
          f"cells of {m.cell:g} m, origin {np.array2string(m.origin, precision=3)}")
    print(f"reachable cells {u.size} of {meta['cells']} ({meta['samples']} samples, "
          f"coverage N/N_c = {meta['coverage_ratio']:.3f})")
    if u.size:
        from .._core import PlanRequest

        u_min = PlanRequest().u_min
        print(f"IKPI per cell: min {u.min():.3f}  median {np.median(u):.3f}  max {u.max():.3f}  "
              f"cells >= {u_min:g}: {100 * np.mean(u >= u_min):.1f}%")
    print("wrote " + ", ".join(written))
    return 0
