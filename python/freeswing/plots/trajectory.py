"""Static figure of a task's joint trajectory: angles and rates of every joint against time."""
from __future__ import annotations

from .mpl import figure, margins, save


def plot_trajectory(tr: dict, x, path) -> None:
    """tr: the trajectory CSV's columns (t_s, J*_deg, J*_rate_deg_s); x: its Trajectory (the
    typed result: duration, max_path_error, max_velocity_ratio, max_acceleration_ratio)."""
    t = tr["t_s"]
    joints = sorted({k.split("_")[0] for k in tr if k.startswith("J") and k.endswith("_deg")},
                    key=lambda s: int(s[1:]))
    fig = figure(figsize=(11, 3.8))
    ax = fig.subplots(1, 2)
    for j in joints:
        ax[0].plot(t, tr[f"{j}_deg"], label=j, lw=1.2)
        ax[1].plot(t, tr[f"{j}_rate_deg_s"], label=j, lw=1.2)
    ax[0].set_xlabel("t (s)"), ax[0].set_ylabel("joint angle (deg)")
    ax[1].set_xlabel("t (s)"), ax[1].set_ylabel("joint rate (deg/s)")
    ax[0].set_title(f"joint trajectory, {x.duration:.1f} s; FK off the path ≤ {x.max_path_error:.1e} m",
                    fontsize=10)
    ax[1].set_title(f"peak speed {x.max_velocity_ratio:.2f}, acceleration {x.max_acceleration_ratio:.2f} "
                    "of the limits", fontsize=10)
    for a in ax:
        a.grid(alpha=0.3)
    ax[0].legend(fontsize=7, ncol=2)
    margins(fig, left=0.75, right=0.2, top=0.35, wspace=0.85)
    save(fig, path, dpi=100)
