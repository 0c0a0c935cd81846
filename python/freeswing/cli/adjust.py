"""Treat a free-swinging joint failure: drive the failed (passive) joint to its target angle with
the active joint (underactuated stage, then brake it), and move the healthy joints to the final
configuration (the end-effector returns to its pose at failure). Prints the gains and friction
used; optional JSON summary, CSV time series and figures (paper Figs. 4 and 5)."""
from __future__ import annotations

import sys

import numpy as np

from .robot_args import add_robot_arguments, load_robot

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
    p.add_argument("--active", default="front", choices=["front", "back"],
                   help="active joint: front = J(k-1) (J2 when J1 fails), back = J(k+1)")
    p.add_argument("--omega-n", type=float, default=DEFAULT_OMEGA_N,
                   help=f"PD natural frequency, rad/s (default {DEFAULT_OMEGA_N})")
    p.add_argument("--zeta", type=float, default=DEFAULT_ZETA, help=f"PD damping ratio (default {DEFAULT_ZETA})")
    p.add_argument("--friction", type=float, default=None,
                   help=f"viscous friction of the passive joint, N m s/rad (default M_pp / {DEFAULT_FRICTION_TAU:g} s)")
    p.add_argument("--final-q-deg", type=float, nargs="+", default=None, metavar="DEG",
                   help="final configuration (the lock-angle study's output); default: IK to the pose at failure")
    p.add_argument("--pfl-duration", type=float, default=d.pfl_duration,
                   help=f"pfl reference duration, s (default {d.pfl_duration:g})")
    p.add_argument("--dt", type=float, default=d.dt, help=f"integration step, s (default {d.dt:g})")
    p.add_argument("--gravity", type=float, nargs=3, default=None, metavar="G",
                   help="gravity in the base frame, m/s^2 (default: none, orbit)")
    p.add_argument("--json", default=None, help="write the summary as JSON")
    p.add_argument("--series", default=None, help="write the time series as CSV")
    p.add_argument("--plot", default=None, help="write the figure (PNG): passive/active angles and healthy joints")


def _deg(x):
    return None if x is None else float(np.degrees(x))


def summary(r: dict, robot) -> dict:
    out = {
        "robot": r["robot"],
        "controller": r["controller"],
        "failed_joint": r["failed_joint"],
        "active_joint": r["active_joint"],
        "axis_relation": r["axis_relation"],
        "active_links": r["active_links"],
        "passive_links": r["passive_links"],
        "active_mass_kg": r["active_mass"],
        "passive_mass_kg": r["passive_mass"],
        "omega_n_rad_s": r["omega_n"],
        "zeta": r["zeta"],
        "kp": r["kp"],
        "kd": r["kd"],
        "friction_nms_per_rad": r["friction"],
        "friction_source": r["friction_source"],
        "dt_s": r["dt"],
        "q_failure_deg": np.degrees(r["q_failure"]),
        "dq_failure_deg_s": np.degrees(r["dq_failure"]),
        "active_initial_velocity_deg_s": _deg(r["active_initial_velocity"]),
        "passive_initial_velocity_deg_s": _deg(r["passive_initial_velocity"]),
        "target_deg": _deg(r["target"]),
        "passive_settled": r["passive_settled"],
        "passive_final_deg": _deg(r["passive_final"]),
        "passive_error_deg": _deg(r["passive_error"]),
        "passive_settle_time_s": r["passive_settle_time_s"],
        "active_initial_deg": _deg(r["active_initial"]),
        "active_final_deg": _deg(r["active_final"]),
        "active_setpoint_deg": _deg(r["active_setpoint"]),
        "active_settle_time_s": r["active_settle_time_s"],
        "active_within_limits": r["active_within_limits"],
        "min_coupling": r["min_coupling"],
        "peak_active_torque_nm": r["peak_active_torque_nm"],
        "final_q_deg": np.degrees(r["final_q"]),
        "final_q_source": r["final_q_source"],
        "stage2_settled": r["stage2_settled"],
        "stage2_time_s": r["stage2_time_s"],
        "stage2_final_error_deg": _deg(r["stage2_final_error"]),
        "q_reached_deg": np.degrees(r["q_reached"]),
        "ee_position_error_m": r["ee_position_error_m"],
        "ee_orientation_error_rad": r["ee_orientation_error_rad"],
        "stage2_peak_torque_nm": r["stage2_peak_torque_nm"],
    }
    return out


def write_series(path, r: dict, robot) -> None:
    from ..io import atomic_write

    s1, s2 = r["stage1"], r["stage2"]
    k = robot.joint_index(r["failed_joint"])
    a = robot.joint_index(r["active_joint"])
    n = robot.n
    t1_end = s1["t"][-1]
    # One table: stage-1 rows then stage-2 rows (time continues), all joints in degrees.
    Q1 = np.tile(r["q_failure"], (len(s1["t"]), 1))
    Q1[:, a] = s1["qa"]
    Q1[:, k] = s1["qp"]
    rows = np.vstack([
        np.column_stack([np.full(len(s1["t"]), 1), s1["t"], np.degrees(Q1), s1["tau"]]),
        np.column_stack([np.full(len(s2["t"]), 2), t1_end + s2["t"], np.degrees(s2["Q"]),
                         np.full(len(s2["t"]), np.nan)]),
    ])
    header = ",".join(["stage", "t_s"] + [f"{robot.joint_names[i]}_deg" for i in range(n)] +
                      ["tau_active_nm"])

    def w(tmp):
        np.savetxt(tmp, rows, delimiter=",", header=header, comments="", fmt="%.9g")

    atomic_write(path, w)


def plot(path, r: dict, robot) -> None:
    from ..plots.dynamics import plot_adjustment_stages

    plot_adjustment_stages(path, r, robot)


def print_summary(s: dict) -> None:
    print(f"robot {s['robot']}: {s['failed_joint']} free-swinging, active {s['active_joint']} "
          f"({s['axis_relation']} axes), controller {s['controller']}")
    print(f"gains       omega_n = {s['omega_n_rad_s']:g} rad/s, zeta = {s['zeta']:g} "
          f"(Kp = {s['kp']:.4g}, Kd = {s['kd']:.4g}); dt = {s['dt_s']:g} s")
    print(f"friction    {s['friction_nms_per_rad']:.4g} N m s/rad ({s['friction_source']})")
    print(f"passive     {s['failed_joint']} -> {s['passive_final_deg']:.3f} deg (target {s['target_deg']:g}, "
          f"error {s['passive_error_deg']:+.3f}), braked at {s['passive_settle_time_s']:.2f} s"
          + ("" if s["passive_settled"] else "  [NOT SETTLED]"))
    print(f"active      {s['active_joint']} {s['active_initial_deg']:.2f} -> {s['active_final_deg']:.2f} deg, "
          f"at rest after {s['active_settle_time_s']:.2f} s, peak torque {s['peak_active_torque_nm']:.4g} N m")
    print(f"healthy     to final_q ({s['final_q_source']}) in {s['stage2_time_s']:.2f} s, "
          f"max error {s['stage2_final_error_deg']:.4f} deg" + ("" if s["stage2_settled"] else "  [NOT SETTLED]"))
    print(f"end-effector back at the pose at failure within {s['ee_position_error_m']:.3g} m, "
          f"{s['ee_orientation_error_rad']:.3g} rad")
    if not s["active_within_limits"]:
        print(f"warning: the active joint {s['active_joint']} left its joint limits during the adjustment",
              file=sys.stderr)


def run(args) -> int:
    from ..failure_treatment import adjust
    from ..io import write_json
    from ..progress import Progress

    robot = load_robot(args)
    q = np.radians(np.asarray(args.q_deg, dtype=float))
    if q.shape != (robot.n,):
        raise ValueError(f"--q-deg: expected {robot.n} angles, got {q.size}")
    fq = None
    if args.final_q_deg is not None:
        fq = np.radians(np.asarray(args.final_q_deg, dtype=float))
        if fq.shape != (robot.n,):
            raise ValueError(f"--final-q-deg: expected {robot.n} angles, got {fq.size}")
    dq = None
    if args.dq_deg_s is not None:
        dq = np.radians(np.asarray(args.dq_deg_s, dtype=float))
        if dq.shape != (robot.n,):
            raise ValueError(f"--dq-deg-s: expected {robot.n} velocities, got {dq.size}")
    fj = int(args.failed_joint) if str(args.failed_joint).isdigit() else args.failed_joint
    with Progress("adjust") as bar:
        bar("both stages (simulating)", 0.0)
        r = adjust(robot, fj, q, np.radians(args.target_deg), args.controller, omega_n=args.omega_n,
                   zeta=args.zeta, friction=args.friction, final_q=fq, active=args.active,
                   gravity=args.gravity, dt=args.dt, pfl_duration=args.pfl_duration, dq=dq)
        bar("both stages (simulating)", 1.0)
    s = summary(r, robot)
    print_summary(s)
    if args.json:
        write_json(args.json, s)
    if args.series:
        write_series(args.series, r, robot)
    if args.plot:
        plot(args.plot, r, robot)
    return 0 if (s["passive_settled"] and s["stage2_settled"]) else 1
