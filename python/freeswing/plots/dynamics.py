"""Figures of the adjustment, like the paper's Figs. 4 and 5: the active and passive joints during
the underactuated stage, then the healthy joints."""
from __future__ import annotations

import os

import numpy as np

from . import new_figure, save_figure


def plot_adjustment(path: str | os.PathLike, robot, *, failed_joint: str, active_joint: str, controller: str,
                    target: float, stage1_t, stage1_qa, stage1_qp, brake_time: float, stage2_t, stage2_Q,
                    lock_angle: float) -> None:
    """Left: the active and the passive joint (deg) against time, the target and the brake;
    right: every healthy joint during the healthy-joint stage. Angles in rad."""
    k = robot.joint_index(failed_joint)
    fig = new_figure(figsize=(12, 4.5))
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
    save_figure(fig, path)


def plot_trajectory(path: str | os.PathLike, robot, trajectory, title: str = "") -> None:
    """Joint angles and rates of a Trajectory (deg, deg/s) against time."""
    t, Q, Qd = trajectory.t, np.degrees(trajectory.q), np.degrees(trajectory.qd)
    fig = new_figure(figsize=(12, 4.2))
    ax = fig.subplots(1, 2)
    for i in range(Q.shape[1]):
        ax[0].plot(t, Q[:, i], label=robot.joint_names[i])
        ax[1].plot(t, Qd[:, i], label=robot.joint_names[i])
    ax[0].set_xlabel("t (s)"), ax[0].set_ylabel("joint angle (deg)")
    ax[1].set_xlabel("t (s)"), ax[1].set_ylabel("joint rate (deg/s)")
    x = trajectory
    ax[0].set_title(title or f"joint trajectory, {x.duration:.1f} s; FK off the path ≤ {x.max_path_error:.1e} m",
                    fontsize=10)
    ax[1].set_title(f"peak speed {x.max_velocity_ratio:.2f}, acceleration {x.max_acceleration_ratio:.2f} of the limits",
                    fontsize=10)
    for a in ax:
        a.grid(alpha=0.3)
    ax[0].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
