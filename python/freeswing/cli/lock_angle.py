"""Find the optimal locked angle of a free-swinging joint (docs/method.md §3, paper §2.2).

The pose to keep is the end-effector pose of --q-deg, the configuration at the moment of failure.
Exit codes: 0 done, 2 bad input, 3 no angle qualifies (set B empty: the message gives the best
angles by each index)."""
from __future__ import annotations

import math
import sys

import numpy as np

from .._core import LockAngleOptions, redundancy_refusal
from .robot_args import add_robot_arguments, load_robot

HELP = "optimal locked angle of the failed joint"


def add_arguments(p) -> None:
    add_robot_arguments(p)
    p.add_argument("--failed-joint", required=True, help="J1..Jn or a joint number")
    p.add_argument("--q-deg", type=float, nargs="+", required=True, metavar="DEG",
                   help="configuration at failure (deg); its FK is the pose to keep")
    d = LockAngleOptions()
    p.add_argument("--step-deg", type=float, default=float(np.degrees(d.step)),
                   help=f"sweep step (default {np.degrees(d.step):g})")
    p.add_argument("--range-deg", type=float, nargs=2, default=None, metavar=("LO", "HI"),
                   help="sweep range (default: the joint's limits; one turn of a joint that has more)")
    p.add_argument("--thresholds", type=float, nargs=3, default=d.thresholds,
                   metavar=("W_MIN", "KAPPA_MAX", "S_MIN"),
                   help="absolute set-B filter (the paper's 100 9 0.85, for its space arm); "
                        "default: --top-fraction")
    p.add_argument("--top-fraction", type=float, default=None,
                   help="set B = the best fraction of set A on all three indices (e.g. 0.1)")
    p.add_argument("--margin", type=float, default=None,
                   help=f"set B = every member of set A with each index within this fraction of set A's best "
                        f"(the default rule, margin {d.margin:g})")
    p.add_argument("--reachable-bands-deg", type=float, nargs="+", default=None, metavar="DEG",
                   help="LO1 HI1 [LO2 HI2 ...]: the angles the adjustment can bring the failed joint to rest "
                        "at; others are marked unreachable and not chosen while a reachable angle ties")
    p.add_argument("--samples", type=int, default=d.samples or None,
                   help="Monte Carlo samples per angle (default: 10 per 3 cells of the common grid, "
                        "≈ 400 000 at the default cell; the paper's 50 000 is noise-limited)")
    p.add_argument("--seeds", type=int, default=d.seeds, help=f"seeds for the volume spread (default {d.seeds})")
    p.add_argument("--seed", type=int, default=d.seed)
    p.add_argument("--cell", type=float, default=d.cell or None,
                   help="common grid cell (m, default: the arm's reach / 25, 0.5 m on ssrms_bupt)")
    p.add_argument("--converge", action="store_true",
                   help="double the samples of the leading angles until the best volume is stable")
    p.add_argument("--tol", type=float, default=d.converge_tol,
                   help=f"convergence tolerance (relative, default {d.converge_tol:g})")
    p.add_argument("--max-samples", type=int, default=d.max_samples)
    p.add_argument("--choose", default=d.choose, choices=["nearest", "ikpi"],
                   help=f"among tied angles: least joint motion from --q-deg first (nearest), or best IKPI first "
                        f"(default {d.choose})")
    p.add_argument("--json", default=None, help="write the result as JSON")
    p.add_argument("--plot", default=None, help="write the volume-vs-angle figure (png/pdf/svg)")


_DEG = 180.0 / math.pi  # the core's kDegPerRad: the same degrees as to_json()


def _candidate_of(res, m) -> tuple:
    """(volume m^3, reachable) of the candidate angle of set-A member m (as the serialiser finds it)."""
    vol, reachable = math.nan, True
    for c in res.candidates:
        if c.angle == res.angles[m.angle_index]:
            vol, reachable = c.volume, c.reachable
    return vol, reachable


def run(args) -> int:
    from ..io import object_text, write_json_text
    from ..lock_angle import lock_angle_study, plot_lock_angle, sig3
    from ..progress import Progress

    robot = load_robot(args)
    q = np.radians(np.asarray(args.q_deg, float))
    if q.shape != (robot.n,):
        raise ValueError(f"--q-deg: expected {robot.n} angles (J1..J{robot.n}), got {q.size}")
    bands = None
    if args.reachable_bands_deg is not None:
        b = np.radians(np.asarray(args.reachable_bands_deg, float))
        if b.size % 2:
            raise ValueError("--reachable-bands-deg: expected pairs LO HI, got an odd count")
        bands = b.reshape(-1, 2).tolist()
    fj = int(args.failed_joint) if str(args.failed_joint).isdigit() else args.failed_joint
    # A lock that leaves no 6-DOF pose: refused as treat refuses it, before any sampling.
    why = redundancy_refusal(robot, fj)
    if why:
        print(f"freeswing lock-angle: {why}", file=sys.stderr)
        return 3
    with Progress("lock-angle") as bar:
        res = lock_angle_study(robot, fj, q=q, step=np.radians(args.step_deg),
                               range=None if args.range_deg is None else tuple(np.radians(args.range_deg)),
                               thresholds=args.thresholds, top_fraction=args.top_fraction,
                               samples=args.samples, seeds=args.seeds, seed=args.seed, cell=args.cell,
                               converge=args.converge, converge_tol=args.tol,
                               max_samples=args.max_samples, progress=bar,
                               choose=args.choose, margin=args.margin, reachable_bands=bands)
    if args.json:  # the core's serialiser, between the run's robot and configuration
        write_json_text(args.json, object_text(res.to_json(), first={"robot": robot.name},
                                               last={"q_at_failure_deg": list(map(float, args.q_deg))}))
    A = res.set_a  # a copy: read once
    w, kappa, s_min = res.thresholds
    box = f"w >= {w:.4g}, kappa <= {kappa:.4g}, s >= {s_min:.4g}"
    rule = {"top_fraction": lambda: f"best {res.top_fraction:g} of set A: {box}",
            "relative": lambda: f"within {res.relative_margin:g} of set A's best: {box}"}.get(
        res.threshold_rule, lambda: f"w > {w:g}, kappa < {kappa:g}, s > {s_min:g}")()
    print(f"sets: A = {res.set_a_count}, B = {res.set_b_count} ({rule}), C = {res.set_c_count}; "
          f"{res.samples} samples x {res.seeds} seeds per angle, cells of {res.grid.cell:g} m")
    if not res.ok:
        print(f"freeswing lock-angle: {res.message}", file=sys.stderr)
        if res.best_by_w >= 0:
            for k, i in (("manipulability", res.best_by_w), ("condition_number", res.best_by_kappa),
                         ("min_singular_value", res.best_by_s)):
                ix = A[i].indices
                print(f"  best by {k:<18}: {res.angles_deg[A[i].angle_index]:8.2f} deg (w = {ix.manipulability:.4g}, "
                      f"kappa = {ix.condition_number:.4g}, s = {ix.min_singular_value:.4g})", file=sys.stderr)
        return 3
    b = res.candidates[res.best]
    tied = sum(c.tied for c in res.candidates)
    print(f"best locked angle of {res.failed_joint}: {b.angle_deg:g} deg "
          f"(volume {sig3(b.volume)} ± {sig3(b.volume_std)} m³, {tied} "
          f"{'angle' if tied == 1 else 'angles'} tied within noise, IKPI {b.best_ikpi:.3f})")
    print("configuration [deg]: " + " ".join(f"{x * _DEG:.2f}" for x in res.best_configuration))
    win = res.best_configuration_index
    other = "ikpi" if res.choose == "nearest" else "nearest"
    for label, i in (("chosen", win), (f"the other rule's ({other})", res.other_rule_configuration_index)):
        m, (vol, _) = A[i], _candidate_of(res, A[i])
        print(f"{label}: {res.angles_deg[m.angle_index]:g} deg, joint motion {m.motion * _DEG:.2f} deg ({m.time:.3g} s), "
              f"IKPI {m.ikpi:.3f}, volume {sig3(vol)} m³")
    front = sorted(res.pareto, key=lambda i: A[i].motion)
    show = 10
    print(f"Pareto set of the tied configurations (volume, IKPI, joint motion, time): {len(front)}"
          + (f", the {show} of least motion shown (all in --json: choice.pareto)" if len(front) > show else ""))
    for i in front[:show]:
        m, (vol, reachable) = A[i], _candidate_of(res, A[i])
        mark = "*" if list(m.q) == list(A[win].q) else " "
        print(f" {mark} {res.angles_deg[m.angle_index]:8g} deg  volume {sig3(vol):>8} m³  IKPI {m.ikpi:.3f}  "
              f"motion {m.motion * _DEG:7.2f} deg  time {m.time:6.2f} s" + ("" if reachable else "  (unreachable)"))
    if res.reachable_bands_given:
        n_out = sum(not c.reachable for c in res.candidates)
        print(f"reachable bands: {n_out} of {len(res.candidates)} candidate angles outside"
              + ("; no reachable angle ties, so the choice is unreachable" if res.chose_unreachable else ""))
    bi = A[win].indices
    print(f"indices: w = {bi.manipulability:.4g}, kappa = {bi.condition_number:.4g}, "
          f"s = {bi.min_singular_value:.4g}; {res.time_total:.2f} s")
    if args.plot:
        plot_lock_angle(res, args.plot, robot.name)
        print(f"wrote {args.plot}")
    return 0
