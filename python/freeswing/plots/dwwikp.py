"""Figures of a DWWIKP map, like the paper's Fig. 6 (degraded workspace point cloud and its
envelope) and Fig. 7 (sections coloured by each kinematics index and by the IKPI)."""
from __future__ import annotations

import numpy as np

from .mpl import figure, save



def plot_sections(m, path, point=None, obstacles=None):
    """2 × 4 panels: the XY section through ``point`` (default: the grid centre) and the XZ
    section, coloured by w, κ (log), s of the minimizing configuration, and by U_e (IKPI);
    obstacles (plots/collision.py) cut by a section are outlined."""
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
    # Axes placed by hand (a layout engine measures every text many times over: slow); one
    # colour scale and colour bar per index, shared by both sections.
    from matplotlib.colors import Normalize

    fig = figure(figsize=(17, 8))
    sections = [(lambda a: a[:, :, idx[2]], (lo[0], hi[0], lo[1], hi[1]), ("x [m]", "y [m]"),
                 f"z = {m.origin[2] + m.cell * (idx[2] + 0.5):.2f} m", 1),
                (lambda a: a[:, idx[1], :], (lo[0], hi[0], lo[2], hi[2]), ("x [m]", "z [m]"),
                 f"y = {m.origin[1] + m.cell * (idx[1] + 0.5):.2f} m", 2)]
    for col, (key, title, scale) in enumerate(panels):
        if key not in m.layers:
            continue
        cuts = [np.asarray(cut(m.layers[key]), float).T for cut, *_ in sections]  # rows = second axis
        cuts = [np.where(np.isfinite(a), a, np.nan) for a in cuts]
        vals = np.concatenate([a[np.isfinite(a)] for a in cuts])
        if key == "ikpi":
            norm = Normalize(0, 3)
        elif scale == "log" and (vals > 0).any():
            norm = LogNorm(vmin=vals[vals > 0].min(), vmax=vals.max())
        else:
            norm = Normalize(vals.min(), vals.max()) if vals.size else Normalize(0, 1)
        x0 = 0.04 + col * 0.245
        for row, ((_, extent, labels, where, k2), a) in enumerate(zip(sections, cuts)):
            ax = fig.add_axes([x0, 0.535 - row * 0.475, 0.16, 0.36])
            im = ax.imshow(a, origin="lower", extent=extent, cmap="jet", norm=norm, interpolation="nearest")
            ax.plot(point[0], point[k2], "k+", ms=12, mew=2)
            if obstacles:
                from .collision import draw_obstacle_sections

                centre = m.origin + m.cell * (np.array(idx) + 0.5)
                draw_obstacle_sections(ax, obstacles, (0, k2), centre[3 - k2], 3 - k2)
            ax.set_title(f"{title}\n{where}", fontsize=10)
            ax.set_aspect("equal")
            ax.locator_params(nbins=5)
            # Both rows span the same x range and each row the same second axis: ticks on the
            # outer panels only (ticks and their labels are the costliest artists to draw).
            if row == 1:
                ax.set_xlabel(labels[0])
            else:
                ax.set_xticks([])
            if col == 0:
                ax.set_ylabel(labels[1])
            else:
                ax.set_yticks([])
        cb = fig.colorbar(im, cax=fig.add_axes([x0 + 0.168, 0.14, 0.008, 0.7]))
        if isinstance(norm, LogNorm):
            # plain numbers at the decades and their multiples, no minor labels: the default
            # labels are mathtext (a×10^b), each parsed and laid out as a formula
            from matplotlib.ticker import LogLocator, NullFormatter, StrMethodFormatter

            cb.ax.yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))
            cb.ax.yaxis.set_major_formatter(StrMethodFormatter("{x:g}"))
            cb.ax.yaxis.set_minor_formatter(NullFormatter())
    meta = m.meta
    fig.suptitle(f"DWWIKP ({meta.get('mode', '?')}) of {meta.get('robot', '?')}, "
                 f"{meta.get('failed_joint', '?')} locked at {meta.get('locked_angle_deg', float('nan')):.1f}°"
                 f" — white = unreachable, + = pose at failure")
    return save(fig, path)


def workspace_samples(robot, failed_joint, locked_angle, samples=20000, seed=0):
    """End-effector positions (samples, 3) of random configurations of the locked arm, and the
    figure's title."""
    from .. import _core

    Q = _core.sample_configurations(robot, failed_joint, float(locked_angle), int(samples), seed=seed)
    j = robot.joint_names[robot.joint_index(failed_joint)]
    return robot.positions(Q), f"{robot.name}, {j} locked at {np.degrees(locked_angle):.1f}° (base frame)"


def plot_workspace_points(P, title, path, shown=4000, obstacles=None):
    """Fig. 6 from end-effector positions P (N, 3): the first ``shown`` of them and the convex
    envelope of all (numpy, scipy and matplotlib only: safe in a forked worker); obstacles
    (plots/collision.py) drawn in both."""
    from scipy.spatial import ConvexHull

    P = np.asarray(P, float)
    hull = ConvexHull(P)
    fig = figure(figsize=(13, 6))
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.04, top=0.88, wspace=0.05)
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    S = P[:shown]
    ax.scatter(S[:, 0], S[:, 1], S[:, 2], s=0.5, c=S[:, 2], cmap="viridis", alpha=0.5, depthshade=False)
    ax.set_title(f"degraded workspace: {len(S)} of {len(P)} samples")
    ax2 = fig.add_subplot(1, 2, 2, projection="3d")
    ax2.plot_trisurf(P[:, 0], P[:, 1], P[:, 2], triangles=hull.simplices, color="tab:blue",
                     alpha=0.25, edgecolor="none")
    ax2.set_title(f"envelope (convex hull), volume {hull.volume:.0f} m³")
    if obstacles:
        from .collision import draw_obstacles

        for a in (ax, ax2):
            draw_obstacles(a, obstacles)
    for a in (ax, ax2):
        a.set_xlabel("x [m]")
        a.set_ylabel("y [m]")
        a.set_zlabel("z [m]")
        a.set_box_aspect((1, 1, 1))
        a.locator_params(nbins=4)
    fig.suptitle(title)
    return save(fig, path)


def plot_workspace(robot, failed_joint, locked_angle, path, samples=20000, seed=0, shown=4000,
                   obstacles=None):
    """Fig. 6: end-effector positions of random configurations of the locked arm (the first
    ``shown`` of them) and the convex envelope of all ``samples``; obstacles drawn in both."""
    P, title = workspace_samples(robot, failed_joint, locked_angle, samples, seed)
    return plot_workspace_points(P, title, path, shown, obstacles=obstacles)
