"""Figures of a DWWIKP map, like the paper's Fig. 6 (degraded workspace point cloud and its
envelope) and Fig. 7 (sections coloured by each kinematics index and by the IKPI)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from . import new_figure, save_figure


def plot_sections(m, path, point=None):
    """2 × 4 panels: the XY section through ``point`` (default: the grid centre) and the XZ
    section, coloured by w, κ (log), s of the minimizing configuration, and by U_e (IKPI)."""
    from matplotlib.colors import LogNorm

    point = np.asarray(point if point is not None else m.origin + m.cell * np.array(m.shape) / 2, float)
    idx = m.locate(point)
    if idx is None:
        idx = tuple(min(max(int((point[a] - m.origin[a]) // m.cell), 0), m.shape[a] - 1) for a in range(3))
    lo, hi = m.origin, m.origin + m.cell * np.array(m.shape)
    panels = [("manipulability", "degraded manipulability $w_f$", None),
              ("condition_number", "degraded condition number $\\kappa_f$", "log"),
              ("min_singular_value", "degraded min. singular value $s_f$", None),
              ("ikpi", "IKPI $U_e$", None)]
    fig = new_figure(figsize=(18, 8.5), constrained_layout=True)
    axes = fig.subplots(2, 4)
    sections = [("XY", lambda a: a[:, :, idx[2]], (lo[0], hi[0], lo[1], hi[1]), ("x [m]", "y [m]"),
                 f"z = {m.origin[2] + m.cell * (idx[2] + 0.5):.2f} m"),
                ("XZ", lambda a: a[:, idx[1], :], (lo[0], hi[0], lo[2], hi[2]), ("x [m]", "z [m]"),
                 f"y = {m.origin[1] + m.cell * (idx[1] + 0.5):.2f} m")]
    for row, (_, cut, extent, labels, where) in enumerate(sections):
        for col, (key, title, scale) in enumerate(panels):
            ax = axes[row, col]
            if key not in m.layers:
                ax.set_visible(False)
                continue
            a = np.asarray(cut(m.layers[key]), float).T  # rows = second axis
            a = np.where(np.isfinite(a), a, np.nan)
            norm = None
            if scale == "log":
                ok = a[np.isfinite(a) & (a > 0)]
                norm = LogNorm(vmin=ok.min(), vmax=ok.max()) if ok.size else None
            kw = dict(vmin=0, vmax=3) if key == "ikpi" else {}
            im = ax.imshow(a, origin="lower", extent=extent, cmap="jet", norm=norm,
                           interpolation="nearest", **kw)
            ax.plot(point[0], point[1 if row == 0 else 2], "k+", ms=12, mew=2)
            fig.colorbar(im, ax=ax, shrink=0.8)
            ax.set_title(f"{title}\n{where}", fontsize=10)
            ax.set_xlabel(labels[0])
            ax.set_ylabel(labels[1])
            ax.set_aspect("equal")
    meta = m.meta
    fig.suptitle(f"DWWIKP ({meta.get('mode', '?')}) of {meta.get('robot', '?')}, "
                 f"{meta.get('failed_joint', '?')} locked at {meta.get('locked_angle_deg', float('nan')):.1f}°"
                 f" — white = unreachable, + = pose at failure")
    return save_figure(fig, path)


def plot_workspace(robot, failed_joint, locked_angle, path, samples=20000, seed=0):
    """Fig. 6: end-effector positions of random configurations of the locked arm and the
    convex envelope of the full Monte Carlo cloud."""
    from scipy.spatial import ConvexHull

    from .. import _core

    Q = _core.sample_configurations(robot, failed_joint, float(locked_angle), int(samples), seed=seed)
    P = robot.positions(Q)
    hull = ConvexHull(P)
    fig = new_figure(figsize=(13, 6), constrained_layout=True)
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.scatter(P[:, 0], P[:, 1], P[:, 2], s=0.3, c=P[:, 2], cmap="viridis", alpha=0.5)
    ax.set_title(f"degraded workspace: {samples} samples")
    ax2 = fig.add_subplot(1, 2, 2, projection="3d")
    ax2.plot_trisurf(P[:, 0], P[:, 1], P[:, 2], triangles=hull.simplices, color="tab:blue",
                     alpha=0.25, edgecolor="none")
    ax2.set_title(f"envelope (convex hull), volume {hull.volume:.0f} m³")
    for a in (ax, ax2):
        a.set_xlabel("x [m]")
        a.set_ylabel("y [m]")
        a.set_zlabel("z [m]")
        a.set_box_aspect((1, 1, 1))
    j = robot.joint_names[robot.joint_index(failed_joint)]
    fig.suptitle(f"{robot.name}, {j} locked at {np.degrees(locked_angle):.1f}° (base frame)")
    return save_figure(fig, path)
