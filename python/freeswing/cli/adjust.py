"""Treat a free-swinging joint failure: drive the failed (passive) joint to its target angle with
the active joint (underactuated stage, then brake it), and move the healthy joints to the final
configuration along a limit-respecting motion (the end-effector returns to its pose at failure).
The same C++ adjustment as `freeswing treat`: --json writes the keys of its summary.json
"adjustment" object, --series DIR its adjust_passive.csv and adjust_healthy.csv, --plot the
paper's Figs. 4 and 5 with the end-effector excursion."""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

from .robot_args import add_robot_arguments, load_robot

_DEG = 180.0 / math.pi

HELP = "underactuated adjustment of a free-swinging joint, then the healthy joints"


def add_arguments(p) -> None:
    from .._core import PassiveOptions

    d = PassiveOptions()
    DEFAULT_OMEGA_N, DEFAULT_ZETA, DEFAULT_FRICTION_TAU = d.omega_n, d.zeta, d.friction_tau

    add_robot_arguments(p)
    p.add_argument("--failed-joint", required=True, help="the free-swinging joint: J1..Jn")
    p.add_argument("--q-deg", type=float, nargs="+", required=True, metavar="DEG",
                   help="configuration at failure, degrees, J1..Jn")
    p.add_argument("--dq-deg-s", type=float, nargs="+", default=None, metavar="DEG_S",
                   help="joint velocities at failure, deg/s, J1..Jn (default: at rest)")
    p.add_argument("--target-deg", type=float, required=True, help="lock angle of the failed joint (deg)")
    p.add_argument("--controller", default=PassiveOptions().controller,
                   help=f"a registered controller (default {PassiveOptions().controller}; see freeswing.controllers())")
    p.add_argument("--active", default="auto",
                   help="active joint: auto (default: the paper's neighbour if it reaches, else the healthy "
                        "joint that brakes the passive one soonest), front = J(k-1) (J2 when J1 fails), "
                        "back = J(k+1), or a joint J3")
    p.add_argument("--brake", default=d.brake, choices=["auto", "settled", "in-motion"],
                   help="when the passive joint may be braked: auto (default: rest to rest where it reaches, "
                        "else in motion), settled, in-motion (the active joint still moving)")
    p.add_argument("--omega-n", type=float, default=DEFAULT_OMEGA_N,
                   help=f"PD natural frequency, rad/s (default {DEFAULT_OMEGA_N})")
    p.add_argument("--zeta", type=float, default=DEFAULT_ZETA, help=f"PD damping ratio (default {DEFAULT_ZETA})")
    p.add_argument("--friction", type=float, default=None,
                   help=f"viscous friction of the passive joint, N m s/rad (default M_pp / {DEFAULT_FRICTION_TAU:g} s)")
    p.add_argument("--final-q-deg", type=float, nargs="+", default=None, metavar="DEG",
                   help="final configuration (the lock-angle study's output); default: the IK solution "
                        "nearest the post-brake configuration")
    p.add_argument("--pfl-duration", type=float, default=d.pfl_duration,
                   help=f"pfl reference duration, s (default {d.pfl_duration:g})")
    p.add_argument("--dt", type=float, default=d.dt, help=f"integration step, s (default {d.dt:g})")
    p.add_argument("--t-max", type=float, default=d.t_max, help=f"time limit of each stage, s (default {d.t_max:g})")
    p.add_argument("--gravity", type=float, nargs=3, default=None, metavar="G",
                   help="gravity in the base frame, m/s^2 (default: none, orbit)")
    p.add_argument("--max-velocity-deg-s", type=float, nargs="+", default=None, metavar="V",
                   help="speed limit, one value (all joints) or J1..Jn; tightens the robot file's")
    p.add_argument("--max-acceleration-deg-s2", type=float, nargs="+", default=None, metavar="A",
                   help="acceleration limit, one value (all joints) or J1..Jn; tightens the robot file's")
    p.add_argument("--brake-torque-nm", type=float, nargs="+", default=None, metavar="T",
                   help="the brakes' holding torques, N m, one value (all joints) or J1..Jn (0: none); a motion "
                        "whose braked joint needs more is refused (the scenario's limits.brake_torque_nm)")
    p.add_argument("--max-ee-excursion-m", type=float, default=None,
                   help="infeasible (exit 3) if the healthy-joint motion takes the end-effector farther "
                        "than this from its pose at failure")
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="a parameter of the controller (repeatable; e.g. --param intervals=16 for ocp; "
                        "the scenario's adjustment.params; the names: `freeswing info --controllers`)")
    p.add_argument("--json", default=None, help="write the summary as JSON (summary.json's 'adjustment' keys)")
    p.add_argument("--series", default=None, metavar="DIR",
                   help="write adjust_passive.csv and adjust_healthy.csv into DIR")
    p.add_argument("--plot", default=None, help="write the figure (PNG): Figs. 4 and 5 and the excursion")


def _num(x, fmt=".3f"):
    return "n/a" if x is None or not math.isfinite(x) else format(x, fmt)


def _ratio(x, limit):
    return x / limit if limit > 0 else math.nan


def print_summary(r) -> None:
    """The run in a few lines, from the typed AdjustmentResult (the numbers its to_json() holds)."""
    deg = _DEG.__mul__  # x * 180/pi, the core's kDegPerRad (the same degrees as to_json())
    P, o = r.passive, r.passive_options
    g, lim = o.gains, P.limits
    print(f"{r.failed_joint} free-swinging, active {r.active_joint} ({r.axis_relation} axes), "
          f"controller {P.controller}")
    print(f"gains       omega_n = {g.omega_n:g} rad/s, zeta = {g.zeta:g} (Kp = {g.kp:.4g}, "
          f"Kd = {g.kd:.4g}); dt = {o.dt:g} s; friction {P.friction:.4g} N m s/rad")
    print(f"passive     {r.failed_joint} -> {_num(deg(P.passive_final))} deg (target {deg(r.target):g}), "
          f"braked at {_num(P.passive_settle_time, '.2f')} s" + ("" if P.settled else "  [NOT SETTLED]"))
    print(f"active      {r.active_joint} {deg(r.q_failure[r.active_index]):.2f} -> {_num(deg(P.active_final), '.2f')} deg, "
          f"peak {_num(_ratio(P.peak_active_speed, lim.velocity), '.2f')} of {deg(lim.velocity):g} deg/s and "
          f"{_num(_ratio(P.peak_active_acceleration, lim.acceleration), '.2f')} of {deg(lim.acceleration):g} deg/s^2, "
          f"peak torque {P.peak_torque:.4g} N m")
    if r.decision:
        print(f"decision    {r.decision}")
    if P.stop_hits:
        print(f"limit stop  {r.failed_joint} hit its stop at {deg(P.stop_angle):.2f} deg "
              f"(t = {P.first_stop_time:.2f} s, {P.stop_hits} contact(s))")
    if np.isfinite(r.peak_holding_torque):
        print(f"brake       {r.failed_joint} holds at most {r.peak_holding_torque:.4g} N m ({r.peak_holding_stage} "
              f"stage, t = {r.peak_holding_time:.2f} s)"
              + (f" of its {r.brake_torque:.4g} N m ({r.brake_torque_source}): {r.holding_torque_ratio:.3f}"
                 if r.brake_torque > 0 else "; no brake torque given (not checked)"))
    if r.healthy_done:
        H = r.healthy
        print(f"healthy     to the final configuration ({r.final_q_source}) in "
              f"{_num(H.duration, '.2f')} s, joint motion {deg(float(np.linalg.norm(H.motion))):.2f} deg, peak "
              f"{H.peak_velocity_ratio:.2f} / {H.peak_acceleration_ratio:.2f} of the speed / acceleration "
              f"limits" + ("" if H.settled else "  [NOT SETTLED]"))
        print(f"excursion   end-effector at most {r.passive_max_ee_excursion:.3f} m (passive stage), "
              f"{H.max_ee_excursion:.3f} m (healthy stage) from its pose at failure")
        print(f"end-effector back at the pose at failure within {r.ee_position_error:.3g} m, "
              f"{r.ee_attitude_error:.3g} rad")


def options_of(args, limits: dict, params: dict):
    """The AdjustmentOptions the arguments ask for (checked by the core, naming the field)."""
    from .._core import AdjustmentOptions, PassiveOptions

    passive = PassiveOptions(controller=args.controller, omega_n=args.omega_n, zeta=args.zeta, friction=args.friction,
                             dt=args.dt, pfl_duration=args.pfl_duration, t_max=args.t_max, brake=args.brake,
                             params=params)
    return AdjustmentOptions(passive=passive, active=args.active, gravity=args.gravity, limits=limits or None,
                             max_ee_excursion=args.max_ee_excursion_m)


def run(args) -> int:
    from ..failure_treatment import adjust
    from ..io import atomic_write, write_json_text
    from ..progress import Progress

    robot = load_robot(args)

    def vec(name, v, unit=np.radians):
        if v is None:
            return None
        a = np.asarray(v, dtype=float)
        if a.shape != (robot.n,):
            raise ValueError(f"--{name}: expected {robot.n} values (J1..J{robot.n}), got {a.size}")
        return unit(a)

    q = vec("q-deg", args.q_deg)
    fq = vec("final-q-deg", args.final_q_deg)
    dq = vec("dq-deg-s", args.dq_deg_s)
    limits = {}
    if args.max_velocity_deg_s is not None:
        limits["max_velocity_deg_s"] = args.max_velocity_deg_s
    if args.max_acceleration_deg_s2 is not None:
        limits["max_acceleration_deg_s2"] = args.max_acceleration_deg_s2
    if args.brake_torque_nm is not None:
        limits["brake_torque_nm"] = args.brake_torque_nm
    params = {}
    for kv in args.param:
        k, eq, v = kv.partition("=")
        try:
            if not (eq and k):
                raise ValueError
            params[k] = float(v)
        except ValueError:
            raise ValueError(f"--param: expected NAME=NUMBER, got {kv!r}") from None
    fj = int(args.failed_joint) if str(args.failed_joint).isdigit() else args.failed_joint
    with Progress("adjust") as bar:
        bar("both stages (simulating)", 0.0)
        r = adjust(robot, fj, q, np.radians(args.target_deg), options_of(args, limits, params), dq=dq, final_q=fq)
        bar("both stages (simulating)", 1.0)
    if r.status == 3 and len(r.passive.series.t) == 0:
        # No controller reached the target with any active joint: the message lists every attempt
        # (no motion, so no summary, series or figure is written).
        print(f"freeswing adjust: {r.message}", file=sys.stderr)
        return 3
    print_summary(r)
    if args.json:  # summary.json's "adjustment" object: the one C++ serialiser
        write_json_text(args.json, r.to_json())
    if args.series:
        folder = Path(args.series)
        folder.mkdir(parents=True, exist_ok=True)
        for name, csv_text in r.series_csv():
            def write(tmp, csv_text: str = csv_text) -> None:
                Path(tmp).write_text(csv_text)

            atomic_write(folder / name, write)
    if args.plot:
        from ..plots.dynamics import plot_adjustment

        p, h = r.passive.series, r.healthy
        plot_adjustment(args.plot, r,
                        {"t": p.t, "qa": p.qa, "qp": p.qp},
                        {"t": h.t, "Q": h.Q, "excursion": h.excursion}, robot, r.passive_excursion)
    if r.status != 0:
        print(f"freeswing adjust: {r.message}", file=sys.stderr)
    if r.healthy.refusal:
        return 3  # the healthy-joint motion cannot keep the limits (infeasible, the message says why)
    if not (r.passive.settled and r.healthy_done and r.healthy.settled):
        return 1  # a stage did not settle within t_max
    return r.status  # 0, or 3: the motion exceeds max_ee_excursion_m
