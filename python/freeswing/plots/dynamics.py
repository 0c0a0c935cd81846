"""Figure of the adjustment, like the paper's Figs. 4 and 5: the active and passive joints during
the underactuated stage, then the healthy joints."""
from __future__ import annotations

import os

import numpy as np

from .mpl import figure, save


def plot_adjustment(path: str | os.PathLike, robot, *, failed_joint: str, active_joint: str, controller: str,
                    target: float, stage1_t, stage1_qa, stage1_qp, brake_time: float, stage2_t, stage2_Q,
                    lock_angle: float) -> None:
    """Left: the active and the passive joint (deg) against time, the target and the brake;
    right: every healthy joint during the healthy-joint stage. Angles in rad."""
    k = robot.joint_index(failed_joint)
    fig = figure(figsize=(12, 4.5))
    ax1, ax2 = fig.subplots(1, 2)
    ax1.plot(stage1_t, np.degrees(stage1_qa), label=f"{active_joint} (active)")
    ax1.plot(stage1_t, np.degrees(stage1_qp), label=f"{failed_joint} (passive)")
    ax1.axhline(np.degrees(target), color="gray", ls=":", lw=1)
    if np.isfinite(brake_time):
        ax1.axvline(brake_time, color="gray", ls="--", lw=1, label="brake")
    ax1.set_xlabel("time (s)")
    ax1.set_ylabel("joint angle (deg)")
    ax1.set_title(f"Passive-joint adjustment ({controller})")
    ax1.legend()
    Q = np.asarray(stage2_Q)
    for i in range(robot.n):
        if i != k:
            ax2.plot(stage2_t, np.degrees(Q[:, i]), label=robot.joint_names[i])
    ax2.set_xlabel("time (s)")
    ax2.set_ylabel("joint angle (deg)")
    ax2.set_title(f"Healthy joints ({failed_joint} locked at {np.degrees(lock_angle):.2f} deg)")
    ax2.legend(ncol=2)
    fig.tight_layout()
    save(fig, path)



def plot_adjustment_stages(path: str | os.PathLike, r: dict, robot) -> None:
    """plot_adjustment from a dict of the two stages: ``stage1`` {t, qa, qp}, ``stage2`` {t, Q}
    (rad), ``failed_joint``, ``active_joint``, ``controller``, ``target``,
    ``passive_settle_time_s`` and ``passive_final`` (rad)."""
    plot_adjustment(path, robot, failed_joint=r["failed_joint"], active_joint=r["active_joint"],
                    controller=r["controller"], target=r["target"], stage1_t=r["stage1"]["t"],
                    stage1_qa=r["stage1"]["qa"], stage1_qp=r["stage1"]["qp"],
                    brake_time=r["passive_settle_time_s"], stage2_t=r["stage2"]["t"], stage2_Q=r["stage2"]["Q"],
                    lock_angle=r["passive_final"])
