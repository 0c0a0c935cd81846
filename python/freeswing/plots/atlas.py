"""Heat maps of a fault-tolerance atlas: failed joint (rows) against mission time (columns).

``plot_status_volume``: what happens if the joint fails then (done / infeasible, with the stage
that decided it, / error) and the degraded-workspace volume at the chosen lock angle.
``plot_lock_angle``: the chosen lock angle, crossed where the neighbour cannot drive the joint there.
Drawn with matplotlib's object API (no pyplot, no backend is forced)."""
from __future__ import annotations

import numpy as np

STATUS = ("done", "infeasible", "error")
STATUS_COLOURS = ("#4caf50", "#ff9800", "#d32f2f")


def grid(df, value):
    """(times, joint names, (joints, times) array of ``value`` per cell, NaN where no row)."""
    times = np.unique(df["t_s"].to_numpy(float))
    joints = sorted(set(df["failed_joint"]), key=lambda s: int(df.loc[df["failed_joint"] == s, "joint"].iloc[0]))
    ti = np.searchsorted(times, df["t_s"].to_numpy(float))
    ji = np.array([joints.index(j) for j in df["failed_joint"]])
    vals = value(df) if callable(value) else df[value].to_numpy()
    A = np.full((len(joints), len(times)), np.nan)
    A[ji, ti] = np.asarray(vals, float)
    return times, joints, A


def _edges(times):
    if len(times) == 1:
        return np.array([times[0] - 0.5, times[0] + 0.5])
    mid = 0.5 * (times[1:] + times[:-1])
    return np.r_[times[0] - (mid[0] - times[0]), mid, times[-1] + (times[-1] - mid[-1])]


def _reason(msg: str) -> str:
    """The stage that made a row infeasible: L lock angle, A adjustment, T a task."""
    if msg.startswith("lock angle"):
        return "L"
    if msg.startswith("adjustment"):
        return "A"
    if msg.startswith("task"):
        return "T"
    return ""


def _axes_setup(ax, times, joints, title):
    ax.set_yticks(np.arange(len(joints)))
    ax.set_yticklabels(joints)
    ax.set_ylim(len(joints) - 0.5, -0.5)
    ax.set_ylabel("failed joint")
    ax.set_title(title, fontsize=10)


def _mesh(ax, times, A, **kw):
    te = _edges(times)
    je = np.arange(A.shape[0] + 1) - 0.5
    return ax.pcolormesh(te, je, np.ma.masked_invalid(A), shading="flat", **kw)


def _width(times) -> float:
    return float(np.clip(3.0 + 0.3 * len(times), 8.0, 16.0))


def _save(fig, path):
    from ..io import atomic_write

    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))


def plot_status_volume(df, path, title: str = "") -> None:
    from matplotlib.colors import ListedColormap
    from matplotlib.figure import Figure

    times, joints, S = grid(df, lambda d: [STATUS.index(s) if s in STATUS else np.nan for s in d["status"]])
    _, _, V = grid(df, "volume_m3")
    fig = Figure(figsize=(_width(times), 1.6 + 0.7 * len(joints)), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    m1 = _mesh(ax1, times, S, cmap=ListedColormap(STATUS_COLOURS), vmin=-0.5, vmax=2.5,
               edgecolors="white", linewidth=0.3)
    cb = fig.colorbar(m1, ax=ax1, ticks=[0, 1, 2], pad=0.01)
    cb.ax.set_yticklabels(STATUS)
    if len(times) <= 60:
        reasons = {(float(t), j): _reason(m) for t, j, m, s in
                   zip(df["t_s"], df["failed_joint"], df["message"], df["status"]) if s == "infeasible"}
        for (t, j), code in reasons.items():
            ax1.text(t, joints.index(j), code, ha="center", va="center", fontsize=7, color="black")
    _axes_setup(ax1, times, joints, "status (infeasible at: L lock angle, A adjustment, T a task)")
    ax2.set_facecolor("#e0e0e0")
    m = _mesh(ax2, times, V, cmap="viridis")
    fig.colorbar(m, ax=ax2, label="volume (m³)", pad=0.01)
    _axes_setup(ax2, times, joints, "degraded-workspace volume at the chosen lock angle (grey: none)")
    ax2.set_xlabel("mission time t (s)")
    if title:
        fig.suptitle(title, fontsize=11)
    _save(fig, path)


def plot_lock_angle(df, path, title: str = "") -> None:
    from matplotlib.figure import Figure

    times, joints, A = grid(df, "best_angle_deg")
    _, _, F = grid(df, lambda d: d["adjust_feasible"].astype("boolean").astype("Float64")
                    .to_numpy(float, na_value=np.nan))
    fig = Figure(figsize=(_width(times), 1.4 + 0.4 * len(joints)), layout="constrained")
    ax = fig.subplots()
    ax.set_facecolor("#e0e0e0")
    m = _mesh(ax, times, A, cmap="twilight", vmin=-180, vmax=180)
    fig.colorbar(m, ax=ax, label="lock angle (deg)", pad=0.01)
    ji, ti = np.nonzero(F == 0)
    if ji.size:
        ax.plot(times[ti], ji, "x", color="black", ms=5, mew=1.0, ls="none")
    _axes_setup(ax, times, joints, "chosen lock angle (grey: none qualifies; ×: the neighbour cannot drive it there)")
    ax.set_xlabel("mission time t (s)")
    if title:
        fig.suptitle(title, fontsize=11)
    _save(fig, path)
