"""Figures of the planning results, after the paper's Figs. 8–10: the straight line across
unreachable cells, the improved / reduced / traditional paths in the workspace (3-D), and the IKPI
along each path with the U_min line. matplotlib figures drawn without pyplot (no backend is
chosen or changed)."""
from __future__ import annotations

import numpy as np

from .._core import PlanRequest
from ..planning import measure_path
from .interactive.cloud import coarsen
from .mpl import figure, margins, save

STYLE = {  # label → (colour, line style)
    "straight line": ("0.35", ":"),
    "traditional A*": ("tab:red", "-"),
    "improved A*": ("tab:blue", "-"),
    "improved A*, reduced": ("tab:green", "--"),
}


def _cells_scatter(ax, vmap, u_min, max_points=4000):
    """Reachable cells coloured by IKPI (merged into blocks on big maps, by the rule of
    plots.interactive.cloud: a block shows its lowest IKPI); low cells in grey."""
    p, v = coarsen(vmap, max_points).points()
    low = v < u_min
    ax.scatter(*p[low].T, s=2, c="0.75", alpha=0.25, depthshade=False, label=f"U < {u_min:g}")
    sc = ax.scatter(*p[~low].T, s=2, c=v[~low], cmap="viridis", vmin=u_min, vmax=max(3.0, float(np.nanmax(v))),
                    alpha=0.18, depthshade=False)
    return sc



def workspace_axes(fig, pos, vmap, u_min, title, obstacles=None):
    ax = fig.add_subplot(pos, projection="3d")
    sc = _cells_scatter(ax, vmap, u_min)
    if obstacles:
        from .collision import draw_obstacles

        draw_obstacles(ax, obstacles)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_title(title)
    ax.locator_params(nbins=4)  # fewer ticks: each one is a costly artist to lay out
    return ax, sc


def draw_paths(ax, paths: dict):
    for label, w in paths.items():
        w = np.asarray(w)
        col, ls = STYLE.get(label, (None, "-"))
        ax.plot(*w.T, color=col, ls=ls, lw=2, label=label, marker="o" if len(w) < 15 else None, ms=3)
    first = np.asarray(next(iter(paths.values())))
    ax.scatter(*first[0], c="k", marker="^", s=40, label="start")
    ax.scatter(*first[-1], c="k", marker="*", s=70, label="goal")


def draw_profiles(ax, vmap, paths: dict, r, u_min):
    """IKPI of each crossed cell against arc length (unreachable cells drawn at 0)."""
    for label, w in paths.items():
        m = measure_path(vmap, w, r=r, u_min=u_min)
        s = np.column_stack([m.s0, m.s1]).ravel()
        u = np.repeat(np.nan_to_num(m.u, nan=0.0), 2)
        col, ls = STYLE.get(label, (None, "-"))
        ax.plot(s, u, color=col, ls=ls, lw=1.6, label=label)
    ax.axhline(u_min, color="k", lw=1, ls="-.", label=f"U_min = {u_min:g}")
    ax.set_xlabel("arc length along the path (m)")
    ax.set_ylabel("IKPI U_e of the crossed cell")
    ax.set_ylim(bottom=0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)


def _defaults(r, u_min):
    d = PlanRequest()
    return (d.r if r is None else r), (d.u_min if u_min is None else u_min)


def plot_plan(path, vmap, paths: dict, r=None, u_min=None, title="Fault-tolerant path on the DWWIKP",
              obstacles=None):
    """One figure: the paths in the workspace (left) and the IKPI along each (right); obstacles
    (see plots/collision.py) drawn in the workspace. r, u_min: default those of ``PlanRequest()``."""
    r, u_min = _defaults(r, u_min)
    fig = figure(figsize=(13, 5.5))
    ax, sc = workspace_axes(fig, 121, vmap, u_min, title, obstacles)
    draw_paths(ax, paths)
    ax.legend(fontsize=7, loc="upper left")
    fig.colorbar(sc, ax=ax, shrink=0.6, label="IKPI U_e")
    draw_profiles(fig.add_subplot(122), vmap, paths, r, u_min)
    margins(fig, left=0.3, right=0.2, bottom=0.55, top=0.4, wspace=0.9)
    save(fig, path)


def paper_figures(folder, vmap, start, goal, results: dict, r=None, u_min=None, obstacles=None) -> list:
    """fig8_straight_line.png, fig9_paths.png, fig10_ikpi_profile.png in ``folder``.
    ``results`` maps labels (see STYLE) to plan results or waypoint arrays."""
    import pathlib

    r, u_min = _defaults(r, u_min)
    folder = pathlib.Path(folder)
    line = {"straight line": np.array([start, goal], float)}
    paths = {k: (v.waypoints if hasattr(v, "waypoints") else v) for k, v in results.items()}
    out = []
    fig = figure(figsize=(12, 5.5))
    ax, sc = workspace_axes(fig, 121, vmap, u_min, "Fig. 8: the straight line from start to goal", obstacles)
    draw_paths(ax, line)
    ax.legend(fontsize=7)
    draw_profiles(fig.add_subplot(122), vmap, line, r, u_min)
    margins(fig, left=0.3, right=0.2, bottom=0.55, top=0.4, wspace=0.9)
    save(fig, folder / "fig8_straight_line.png")
    out.append(folder / "fig8_straight_line.png")
    fig = figure(figsize=(8, 7))
    ax, sc = workspace_axes(fig, 111, vmap, u_min, "Fig. 9: improved, reduced and traditional paths", obstacles)
    draw_paths(ax, paths)
    ax.legend(fontsize=7, loc="upper left")
    fig.colorbar(sc, ax=ax, shrink=0.6, label="IKPI U_e")
    margins(fig, left=0.3, right=0.3, bottom=0.3, top=0.4)
    save(fig, folder / "fig9_paths.png")
    out.append(folder / "fig9_paths.png")
    fig = figure(figsize=(8, 4.5))
    ax = fig.subplots()
    draw_profiles(ax, vmap, paths, r, u_min)
    ax.set_title("Fig. 10: IKPI along each path")
    margins(fig, left=0.75, right=0.2, bottom=0.55, top=0.4)
    save(fig, folder / "fig10_ikpi_profile.png")
    out.append(folder / "fig10_ikpi_profile.png")
    return out
