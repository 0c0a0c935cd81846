"""Obstacles in the workspace and path figures (matplotlib, 3-D axes and 2-D sections).

An obstacle is a dict as ``summary.json["collision"]["obstacles"]`` lists them (``kind``,
``center``, ``rotation``, ``size`` / ``radius`` / ``length``, ``bounds``) or as
``CollisionWorld.obstacles`` gives them (``pose`` 4×4 instead of center/rotation, and a mesh's
``vertices`` / ``triangles``)."""
from __future__ import annotations

import numpy as np

COLOR = "tab:orange"


def _frame(o):
    if "pose" in o:
        T = np.asarray(o["pose"], float)
        return T[:3, :3], T[:3, 3]
    return np.asarray(o["rotation"], float), np.asarray(o["center"], float)


def _box_faces(R, c, size):
    h = np.asarray(size, float) / 2
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
    P = corners @ R.T + c
    idx = [(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)]
    return [P[list(f)] for f in idx]


def _round_surface(R, c, radius, length, caps):
    """Cylinder (caps=False) or capsule (caps=True) along the local z, as a mesh grid."""
    u = np.linspace(0, 2 * np.pi, 24)
    if caps:
        v = np.linspace(-np.pi / 2, np.pi / 2, 13)
        z = np.concatenate([length / 2 * -np.ones(7) + radius * np.sin(v[:7]),
                            length / 2 + radius * np.sin(v[6:])])
        r = np.concatenate([radius * np.cos(v[:7]), radius * np.cos(v[6:])])
    else:
        z, r = np.array([-length / 2, length / 2]), np.array([radius, radius])
    X = np.outer(r, np.cos(u))
    Y = np.outer(r, np.sin(u))
    Z = np.outer(z, np.ones_like(u))
    P = np.stack([X, Y, Z], -1) @ R.T + c
    return P[..., 0], P[..., 1], P[..., 2]


def draw_obstacles(ax, obstacles, label: bool = True) -> None:
    """Draw each obstacle on a 3-D axis (translucent orange) with its name."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    for k, o in enumerate(obstacles or ()):
        R, c = _frame(o)
        kind = o["kind"]
        lab = "obstacles" if label and k == 0 else None
        if kind == "box":
            ax.add_collection3d(Poly3DCollection(_box_faces(R, c, o["size"]), facecolor=COLOR, alpha=0.35,
                                                 edgecolor="0.3", linewidths=0.5))
        elif kind in ("sphere", "cylinder", "capsule"):
            if kind == "sphere":
                X, Y, Z = _round_surface(R, c, o["radius"], 0.0, True)
            else:
                X, Y, Z = _round_surface(R, c, o["radius"], o["length"], kind == "capsule")
            ax.plot_surface(X, Y, Z, color=COLOR, alpha=0.35, linewidth=0)
        elif "vertices" in o:
            V = np.asarray(o["vertices"], float) @ R.T + c
            tri = np.asarray(o["triangles"])
            if len(tri) > 4000:
                tri = tri[np.linspace(0, len(tri) - 1, 4000).astype(int)]
            ax.add_collection3d(Poly3DCollection(V[tri], facecolor=COLOR, alpha=0.3, edgecolor="none"))
        else:  # a mesh known by its bounds only
            b = np.asarray(o["bounds"], float)
            ax.add_collection3d(Poly3DCollection(_box_faces(np.eye(3), (b[:3] + b[3:]) / 2, b[3:] - b[:3]),
                                                 facecolor=COLOR, alpha=0.2, edgecolor="0.3", linewidths=0.5))
        ax.text(*c, o.get("name", ""), fontsize=7, color="0.2")
        if lab:  # a proxy artist for the legend
            ax.plot([], [], [], color=COLOR, lw=6, alpha=0.5, label=lab)


def draw_obstacle_sections(ax, obstacles, axes=(0, 1), at=0.0, normal_axis=2) -> None:
    """On a 2-D section (plane ``coord[normal_axis] = at``), outline each obstacle whose bounds
    the plane cuts (its bounding rectangle, hatched)."""
    from matplotlib.patches import Rectangle

    for o in obstacles or ():
        b = np.asarray(o["bounds"], float)
        if not (b[normal_axis] <= at <= b[3 + normal_axis]):
            continue
        i, j = axes
        ax.add_patch(Rectangle((b[i], b[j]), b[3 + i] - b[i], b[3 + j] - b[j], fill=False, hatch="//",
                               edgecolor=COLOR, lw=1.2))
        ax.text(b[i], b[3 + j], o.get("name", ""), fontsize=7, color=COLOR, va="bottom")
