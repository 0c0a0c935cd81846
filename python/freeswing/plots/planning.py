"""Figures of the planning results, after the paper's Figs. 8–10: the straight line across
unreachable cells, the improved / reduced / traditional paths in the workspace (3-D), and the IKPI
along each path with the U_min line. matplotlib figures drawn without pyplot (no backend is
chosen or changed)."""
from __future__ import annotations

import numpy as np

from .._core import PlanRequest
from ..planning import measure_path
from .interactive.cloud import coarsen
from .mpl import few_ticks, figure, margins, save, write_png
from .planner_style import mpl_path_style

STYLE = mpl_path_style()  # label → (colour, line style): planner_style.py, as in the interactive figures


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
    ``results`` maps labels (see STYLE) to plan results or waypoint arrays.

    One figure makes all three: the workspace (3-D, the map's cells) on the left and the IKPI
    along the straight line and every path on the right. The 3-D axes with the cells - most of
    the drawing - is drawn once; Fig. 8 is that picture with the straight line, its legend and
    title drawn over it (matplotlib blitting), cut to the workspace (as the paper's Fig. 8);
    Fig. 9 is the picture with the paths and the profile panel; Fig. 10 is that panel, cut out
    of Fig. 9's pixels."""
    import pathlib

    from matplotlib.backends.backend_agg import FigureCanvasAgg

    r, u_min = _defaults(r, u_min)
    folder = pathlib.Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    line = {"straight line": np.array([start, goal], float)}
    paths = {k: (v.waypoints if hasattr(v, "waypoints") else v) for k, v in results.items()}
    dpi = 100
    fig = figure(figsize=(13, 5.5), dpi=dpi)
    ax, sc = workspace_axes(fig, 121, vmap, u_min, " ", obstacles)
    ax.set_position([0.0, 0.03, 0.5, 0.87])
    cax = fig.add_axes([0.49, 0.2, 0.01, 0.55])
    fig.colorbar(sc, cax=cax, label="IKPI U_e")
    prof = fig.add_axes([0.6, 0.1, 0.38, 0.8])
    prof.set_visible(False)
    few_ticks(fig)
    canvas = FigureCanvasAgg(fig)
    canvas.draw()                       # the cells, axes and colour bar: once
    background = canvas.copy_from_bbox(fig.bbox)
    renderer = canvas.get_renderer()
    pad = 6

    def png(target, box=None):
        rgb = np.asarray(canvas.buffer_rgba())[..., :3]
        if box is not None:             # a Bbox in pixels from the bottom left, padded
            h, w = rgb.shape[:2]
            x0, y0 = max(0, int(box.x0) - pad), max(0, int(box.y0) - pad)
            x1, y1 = min(w, int(np.ceil(box.x1)) + pad), min(h, int(np.ceil(box.y1)) + pad)
            rgb = rgb[h - y1:h - y0, x0:x1]
        write_png(target, rgb)

    def over_workspace(drawn: dict, title: str):
        """The background with ``drawn``'s paths, the legend and ``title`` over the 3-D axes."""
        canvas.restore_region(background)
        draw_paths(ax, drawn)
        leg = ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(0.02, 0.9))
        ax.set_title(title)
        new = ax.lines[len(ax.lines) - len(drawn):] + ax.collections[-2:]
        for a in new:
            ax.draw_artist(a)
        ax.draw_artist(leg)
        ax.draw_artist(ax.title)
        for a in new:  # taken away again for the next figure
            a.remove()
        leg.remove()

    from matplotlib.transforms import Bbox

    over_workspace(line, "Fig. 8: the straight line from start to goal")
    left = Bbox([[0, 0], [max(cax.get_tightbbox(renderer).x1, ax.bbox.x1), fig.bbox.y1]])
    png(folder / "fig8_straight_line.png", left)
    over_workspace(paths, "Fig. 9: improved, reduced and traditional paths")
    prof.set_visible(True)
    draw_profiles(prof, vmap, {**line, **paths}, r, u_min)
    prof.set_title("Fig. 10: IKPI along the straight line and each path")
    few_ticks(fig)
    fig.draw_artist(prof)
    png(folder / "fig9_paths.png")
    png(folder / "fig10_ikpi_profile.png", prof.get_tightbbox(renderer))
    return [folder / "fig8_straight_line.png", folder / "fig9_paths.png", folder / "fig10_ikpi_profile.png"]
