"""The lock-angle choice's trade-off (docs/lock_angle.md "The choice"): the configurations that
compete (the set-B members of the angles tied in volume) by joint motion from the configuration
at failure against IKPI and against volume, the Pareto set filled, the winner starred.

``lock``: a LockAngleResult (a study's, a treatment's ``result.lock``, or one read back by
fs.read_summary)."""
from __future__ import annotations

import os

import numpy as np

from .mpl import figure, margins, save


def plot_lock_pareto(lock, path: str | os.PathLike, robot_name: str = "") -> None:
    from ..lock_angle import member, tied_members

    members = tied_members(lock) if lock.ok else []
    if not members:
        raise ValueError("lock: no choice to plot (the study found no angle)")
    motion = np.array([m.motion_deg for m in members], float)
    ikpi = np.array([m.ikpi for m in members], float)
    vol = np.array([m.volume_m3 for m in members], float)
    time = np.array([m.time_s for m in members], float)
    front = np.array([bool(m.pareto) for m in members], bool)
    reach = np.array([m.reachable for m in members], bool)
    win, o, rule = member(lock, lock.best_configuration_index), member(lock, lock.other_rule_configuration_index), lock.choose
    fig = figure(figsize=(11.0, 4.4))
    axes = fig.subplots(1, 2)
    for ax, y, label in ((axes[0], ikpi, "IKPI"), (axes[1], vol, "degraded-workspace volume (m³)")):
        ax.scatter(motion[~front], y[~front], s=14, facecolors="none", edgecolors="0.6", lw=0.8,
                   label="dominated")
        sc = ax.scatter(motion[front], y[front], c=time[front], cmap="viridis", s=36, edgecolors="k", lw=0.5,
                        label="Pareto set (colour: time to reach, s)", zorder=3)
        if (~reach).any():
            ax.scatter(motion[~reach], y[~reach], marker="x", color="tab:red", s=24, lw=1,
                       label="unreachable angle", zorder=4)
        wy = win.ikpi if y is ikpi else win.volume_m3
        ax.plot([win.motion_deg], [wy], "*", color="tab:red", ms=16, mec="k", mew=0.6, zorder=5,
                label=f"chosen: {win.angle_deg:g}° ({rule})")
        oy = o.ikpi if y is ikpi else o.volume_m3
        ax.plot([o.motion_deg], [oy], "D", color="tab:orange", ms=8, mec="k", mew=0.6, zorder=5,
                label=f"the other rule's: {o.angle_deg:g}°")
        ax.set_xlabel("joint motion from the configuration at failure (deg)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    fig.colorbar(sc, ax=axes[1], label="time to reach (s)")
    axes[0].legend(fontsize=7, loc="best")
    who = f"{robot_name}, " if robot_name else ""
    fig.suptitle(f"{who}{lock.failed_joint} failed: {len(members)} configurations at the tied angles, "
                 f"{int(front.sum())} on the Pareto set", fontsize=10)
    margins(fig, left=0.8, right=0.3, top=0.5, wspace=1.2)
    save(fig, path, dpi=110)
