"""The interactive figures of a run, by report section: plotly specs built from RunData."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..io import as_read_back
from .page import DEG, has_adjustment
from ..plots.interactive.arm import arm_animation
from ..plots.interactive.obstacles import obstacle_traces
from ..plots.interactive.series import bands_figure, excursion_figure, ikpi_profile_figure, joint_panels, lock_angle_figure
from ..plots.interactive.style import PALETTE, PLANNER_STYLE
from ..plots.interactive.workspace import workspace_figure


@dataclass
class Interactive:
    section: str       # "lock", "adjust", "arm", "map" or "task:<name>"
    key: str           # unique, used in the page's element ids
    caption: str
    spec: dict


def _deg(x):
    return np.degrees(np.asarray(x, float))


def _limits(robot, i):
    """(angle, rate, acceleration) limits of joint i in deg, deg/s, deg/s² (None when not given)."""
    v, a = float(robot.max_velocity[i]), float(robot.max_acceleration[i])
    return ((float(_deg(robot.lower[i])), float(_deg(robot.upper[i]))),
            (-float(_deg(v)), float(_deg(v))) if v > 0 else None,
            (-float(_deg(a)), float(_deg(a))) if a > 0 else None)


def _joint_label(robot, i, failed=None, active=None):
    tag = " (locked)" if i == failed else (" (active)" if i == active else "")
    return f"{robot.joint_names[i]}{tag}"


def _num(x):
    """A number as summary.json reads back (None when not finite, 94.0 as 94): the figure
    specs hold the same JSON either way."""
    return as_read_back(x)


def adjustment_figures(d) -> list:
    r, robot = d.result, d.robot
    a = r.adjustment
    p1, p2 = d.series.get("adjust_passive.csv"), d.series.get("adjust_healthy.csv")
    out: list = []
    if not has_adjustment(r) or p1 is None:
        return out
    ia, ip = d.joint(a.active_joint), d.joint(r.failed_joint)
    cols = [("angle", "deg", False), ("rate", "deg/s", True)]
    rows = []
    for i, y, dy, col in ((ia, p1["active_deg"], p1["active_rate_deg_s"], PALETTE[3]),
                          (ip, p1["passive_deg"], p1["passive_rate_deg_s"], PALETTE[1])):
        lim_q, lim_v, _ = _limits(robot, i)
        rows.append((f"{robot.joint_names[i]} ({'active' if i == ia else 'passive'})", col,
                     [(y, lim_q), (dy, lim_v)]))
    out.append(Interactive("adjust", "stage1", "Underactuated stage: the active joint drives the free-swinging "
                           "(passive) joint to its locked angle; shaded: beyond the joint's limits",
                           joint_panels(p1["t_s"], rows, cols, "Underactuated stage: active and passive joints",
                                        height_per_row=170)))
    if p2 is not None and len(p2["t_s"]) > 1:
        t = p2["t_s"]
        rows = []
        for i in range(robot.n):
            q = p2[f"J{i + 1}_deg"]
            lim_q, lim_v, _ = _limits(robot, i)
            rows.append((_joint_label(robot, i, failed=ip), PALETTE[i % len(PALETTE)],
                         [(q, lim_q), (np.gradient(q, t), lim_v)]))
        out.append(Interactive("adjust", "stage2", "Healthy-joint stage: every other joint goes to the final "
                               "configuration (rates by finite differences of the angles); shaded: beyond the "
                               "limits", joint_panels(t, rows, cols, "Healthy-joint stage: all joints")))
    f = excursion_interactive(p1, p2, r.max_ee_excursion, a.healthy.max_ee_excursion if a.healthy_done else None)
    if f is not None:
        out.append(f)
    if a.bands:
        bands = [{"active_joint": b.active_joint, "intervals_deg": _num([[lo * DEG, hi * DEG] for lo, hi in b.intervals]),
                  "note": b.note} for b in a.bands]
        out.append(Interactive("adjust", "bands", "The lock angles each healthy joint, as the active joint, can "
                               "bring the failed joint to rest at within its limits (summary.json's "
                               "adjustment.reachable_bands; rest to rest or braked in motion), and the chosen angle",
                               bands_figure(bands, _num(a.target * DEG), a.active_joint,
                                            f"Reachable lock angles of {r.failed_joint} by active joint")))
    return out


def excursion_interactive(p1, p2, bound, healthy_max) -> Interactive | None:
    """The end-effector's distance from its pose at failure through both stages (one clock),
    with the scenario's bound on the healthy-joint stage when it sets one (bound: m, inf = none;
    healthy_max: the healthy-joint stage's largest distance, m, or None)."""
    stages = []
    t_end = float(p1["t_s"][-1]) if len(p1["t_s"]) else 0.0
    if "ee_excursion_m" in p1 and len(p1["t_s"]):
        stages.append(("underactuated stage", p1["t_s"], p1["ee_excursion_m"], PALETTE[0]))
    if p2 is not None and "ee_excursion_m" in p2 and len(p2["t_s"]):
        stages.append(("healthy-joint stage", t_end + np.asarray(p2["t_s"], float), p2["ee_excursion_m"], PALETTE[2]))
    if not stages:
        return None
    bound, hs = _num(bound), _num(healthy_max)
    title = ("End-effector excursion: at most "
             + (f"{hs:.3f} m in the healthy-joint stage" if hs is not None else "n/a")
             + (f" (bound {bound:g} m)" if bound is not None else " (no bound set)"))
    return Interactive("adjust", "excursion", "How far the end-effector strays from its pose at failure while "
                       "the arm is brought to the locked configuration (the scenario's "
                       "adjustment.max_ee_excursion_m bounds the healthy-joint stage, dashed when set)",
                       excursion_figure(stages, bound, title))


def trajectory_figure(d, task) -> Interactive | None:
    tr = d.trajectory(task.name)
    if tr is None or len(tr["t_s"]) < 2:
        return None
    robot = d.robot
    ip = d.joint(d.result.failed_joint)
    rows = []
    for i in range(robot.n):
        j = f"J{i + 1}"
        lq, lv, la = _limits(robot, i)
        rows.append((_joint_label(robot, i, failed=ip), PALETTE[i % len(PALETTE)],
                     [(tr[f"{j}_deg"], lq), (tr[f"{j}_rate_deg_s"], lv), (tr[f"{j}_acc_deg_s2"], la)]))
    x = task.trajectory
    cols = [("angle", "deg", False), ("rate", "deg/s", True), ("acceleration", "deg/s²", True)]
    title = (f"Task {task.name}: joint trajectory, {x.duration:.1f} s; peak speed "
             f"{x.max_velocity_ratio:.2f} and acceleration {x.max_acceleration_ratio:.2f} of the limits")
    return Interactive(f"task:{task.name}", f"traj-{task.name}",
                       "Joint angles, rates and accelerations along the path; shaded: beyond each joint's limits",
                       joint_panels(tr["t_s"], rows, cols, title))


def _path_entries(paths_by_task) -> list:
    entries = []
    for name, paths in paths_by_task.items():
        for label, (w, p) in paths.items():
            text = "" if p is None else (
                f"length {p.length_m:.2f} m, IKPI min {p.min_ikpi:.2f} / mean "
                f"{p.mean_ikpi:.2f}, {p.cells_below_u_min} cells below U_min")
            entries.append({"label": label, "points": w, "group": f"task {name}", "text": text})
    return entries


def map_figure(d, paths_by_task) -> Interactive | None:
    if d.vmap is None:
        return None
    r = d.result
    u_min = _num(r.u_min) if r.tasks else None
    markers = [{"label": "pose at failure", "point": _num(np.asarray(r.pose_at_failure)[:3, 3]), "symbol": "x",
                "color": "#d62728", "text": "failure", "group": "poses"}]
    for t in r.tasks:
        markers.append({"label": f"goal {t.name}", "point": _num(t.goal), "symbol": "diamond", "color": "black",
                        "text": t.name, "group": f"task {t.name}", "showlegend": False})
    locked = r.lock.grid_deg(r.lock_angle) if r.map.grid.size > 0 else float("nan")
    spec = workspace_figure(d.vmap, u_min=u_min, paths=_path_entries(paths_by_task), markers=markers,
                            obstacles=d.obstacles,
                            title=f"DWWIKP ({r.map.mode if r.map.grid.size > 0 else ''}), {r.failed_joint} locked at "
                                  f"{locked:.2f}°")
    return Interactive("map", "workspace", "The degraded workspace coloured by IKPI with every planned path "
                       "(start = the pose at failure). Drag to turn; the sliders raise the IKPI floor and move "
                       "section planes; click legend entries to hide them.", spec)


def arm_figure(d, paths_by_task) -> Interactive | None:
    r = d.result
    motions = d.adjustment_motions()
    for t in r.tasks:
        m = d.trajectory_motion(t.name)
        if m is not None:
            motions.append(m)
    if not motions:
        return None
    static = []
    for name, paths in paths_by_task.items():
        for label, (w, _) in paths.items():
            if label == "straight line":
                continue
            col, dash = PLANNER_STYLE.get(label, ("#888", "solid"))
            static.append({"type": "scatter3d", "mode": "lines", "name": f"{name}: {label}",
                           "x": w[:, 0], "y": w[:, 1], "z": w[:, 2], "legendgroup": f"path {name}",
                           "line": {"color": col, "width": 3, "dash": dash}, "opacity": 0.7, "hoverinfo": "name"})
    static += obstacle_traces(d.obstacles)
    ip = d.joint(r.failed_joint)
    hl = {ip: "#d62728"}
    if has_adjustment(r) and r.adjustment.active_joint:
        hl[d.joint(r.adjustment.active_joint)] = "#ff7f0e"
    spec = arm_animation(d.robot, motions, static_traces=static, highlight=hl,
                         title=f"{r.robot_name}: the arm through the treatment "
                               f"({r.failed_joint} red, active joint orange)")
    return Interactive("arm", "arm", "The arm's links (lines between the frame origins) along the adjustment "
                       "stages and each trajectory, with the end-effector's trace. ▶ plays a motion; the slider "
                       "scrubs through all of them.", spec)


def profile_figure(d, task, paths) -> Interactive | None:
    if d.vmap is None:
        return None
    from ..planning import measure_path

    r = d.result
    prof = []
    for label, (w, _) in paths.items():
        m = measure_path(d.vmap, w, r=r.planning_r, u_min=r.u_min)
        prof.append((label, m.s0, m.s1, m.u))
    return Interactive(f"task:{task.name}", f"profile-{task.name}",
                       "IKPI of every cell each path crosses (unreachable cells at 0)",
                       ikpi_profile_figure(prof, _num(r.u_min), f"Task {task.name}: IKPI along each path"))


def interactive_figures(d, progress=None) -> list:
    """Every interactive figure of the run, in page order."""
    r = d.result
    paths_by_task = {t.name: d.task_paths(t) for t in r.tasks if t.main.found}
    out = []
    L = r.lock
    if len(L.candidates):
        out.append(Interactive("lock", "lock", "Degraded-workspace volume against the locked angle: band = ±1 "
                               "std over seeds; shaded = angles tied with the best within noise",
                               lock_angle_figure(L, r.failed_joint, r.robot_name)))
    out += adjustment_figures(d)
    for f in (arm_figure(d, paths_by_task), map_figure(d, paths_by_task)):
        if f is not None:
            out.append(f)
    for t in r.tasks:
        if t.name in paths_by_task:
            f = profile_figure(d, t, paths_by_task[t.name])
            if f is not None:
                out.append(f)
        f = trajectory_figure(d, t)
        if f is not None:
            out.append(f)
    return out
