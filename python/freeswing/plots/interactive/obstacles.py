"""Obstacles (boxes, spheres, cylinders, capsules; meshes as their bounding boxes) as plotly
mesh3d traces.

An obstacle is a dict in the base frame (metres), as the treatment's summary lists them under
``collision.obstacles``::

    {"name": "truss", "kind": "box", "size": [lx, ly, lz], "center": [x, y, z], "rotation": R}
    {"name": "tank", "kind": "sphere", "radius": r, "center": [...]}
    {"name": "boom", "kind": "cylinder", "radius": r, "length": l, "center": [...]}
    {"name": "module", "kind": "mesh", "bounds": [xmin, ymin, zmin, xmax, ymax, zmax]}

``kind`` may also be given as ``shape`` or ``type``; a box's ``size`` holds full side lengths;
cylinders and capsules lie along their local z axis, centred on ``center`` (a capsule's length
excludes its caps). The orientation is ``rotation`` (3×3), ``rpy_deg`` / ``rpy`` (roll-pitch-yaw
about fixed x, y, z) or a 4×4 ``pose`` (which also gives the centre). The scenario file's form
``{"name": ..., "box": {"center": ..., "size": ...}}`` is accepted too (capsules by ``from`` /
``to``, cylinders by ``axis``). A bad entry raises ValueError naming its index and field.
"""
from __future__ import annotations

import numpy as np

OBSTACLE_COLOR = "#8c8c8c"


def _rpy(r, p, y) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def _vec(o, key, n, what):
    try:
        v = np.asarray(o[key], float).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"{what}.{key}: expected {n} numbers") from None
    if v.size != n or not np.all(np.isfinite(v)):
        raise ValueError(f"{what}.{key}: expected {n} finite numbers, got {o[key]!r}")
    return v


def _positive(o, key, what):
    if key not in o:
        raise ValueError(f"{what}.{key}: missing")
    try:
        x = float(o[key])
    except (TypeError, ValueError):
        raise ValueError(f"{what}.{key}: expected a number, got {o[key]!r}") from None
    if not (np.isfinite(x) and x > 0):
        raise ValueError(f"{what}.{key}: must be > 0 (m), got {o[key]!r}")
    return x


def placement(o: dict, what: str):
    """(R 3×3, centre (3,)) of an obstacle dict."""
    R, c = np.eye(3), np.zeros(3)
    if "pose" in o:
        T = np.asarray(o["pose"], float)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise ValueError(f"{what}.pose: expected a finite 4×4 transform")
        R, c = T[:3, :3], T[:3, 3]
    for key in ("center", "position", "xyz"):
        if key in o:
            c = _vec(o, key, 3, what)
            break
    if "rotation" in o:
        R = np.asarray(o["rotation"], float)
        if R.shape != (3, 3) or not np.all(np.isfinite(R)):
            raise ValueError(f"{what}.rotation: expected a finite 3×3 matrix")
    elif "rpy_deg" in o:
        R = _rpy(*np.radians(_vec(o, "rpy_deg", 3, what)))
    elif "rpy" in o:
        R = _rpy(*_vec(o, "rpy", 3, what))
    return R, c


def _box(size):
    s = np.asarray(size, float) / 2
    v = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float) * s
    # 12 triangles over the 8 corners (index = 4·x + 2·y + z with x, y, z in {0, 1})
    f = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return v, f


def _lathe(profile_r, profile_z, m=24):
    """A surface of revolution about z: rings of radius profile_r at heights profile_z."""
    a = np.linspace(0, 2 * np.pi, m, endpoint=False)
    r, z = np.asarray(profile_r, float), np.asarray(profile_z, float)
    v = np.stack([np.outer(r, np.cos(a)), np.outer(r, np.sin(a)), np.repeat(z[:, None], m, 1)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(len(r) - 1), np.arange(m), indexing="ij")
    p00, p01 = i * m + j, i * m + (j + 1) % m
    p10, p11 = p00 + m, p01 + m
    f = np.concatenate([np.stack([p00, p10, p11], -1).reshape(-1, 3),
                        np.stack([p00, p11, p01], -1).reshape(-1, 3)])
    return v, f


def _sphere(r, m=24):
    t = np.linspace(0, np.pi, m // 2 + 1)
    return _lathe(r * np.sin(t), -r * np.cos(t), m)


def _cylinder(r, length, m=24):
    h = length / 2
    return _lathe([0, r, r, 0], [-h, -h, h, h], m)


def _capsule(r, length, m=24):
    t = np.linspace(0, np.pi / 2, m // 4 + 1)
    h = length / 2
    pr = np.r_[r * np.sin(t), r * np.cos(t)]
    pz = np.r_[-h - r * np.cos(t), h + r * np.sin(t)]
    return _lathe(pr, pz, m)


_KINDS = ("box", "sphere", "cylinder", "capsule", "mesh")


def _z_to(axis) -> np.ndarray:
    """A rotation taking the z axis to ``axis``."""
    z = np.asarray(axis, float) / np.linalg.norm(axis)
    v, c = np.cross([0.0, 0.0, 1.0], z), z[2]
    if np.linalg.norm(v) < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    K = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + K + K @ K / (1 + c)


def _flatten(o: dict, what: str) -> dict:
    """The scenario file's nested form → the flat one."""
    key = next((k for k in _KINDS if isinstance(o.get(k), dict)), None)
    if key is None:
        return o
    f = {"name": o.get("name"), "kind": key, **o[key]}
    if key == "capsule" and "from" in f and "to" in f:
        a, b = _vec(f, "from", 3, f"{what}.capsule"), _vec(f, "to", 3, f"{what}.capsule")
        f.update(center=(a + b) / 2, length=float(np.linalg.norm(b - a)))
        if f["length"] > 0:
            f["rotation"] = _z_to(b - a)
    if key == "cylinder" and "axis" in f:
        ax = _vec(f, "axis", 3, f"{what}.cylinder")
        if not np.linalg.norm(ax) > 0:
            raise ValueError(f"{what}.cylinder.axis: must not be zero")
        f["rotation"] = _z_to(ax)
    return f


def obstacle_mesh(o: dict, what: str = "obstacle"):
    """(vertices (V, 3) base frame, triangles (F, 3)) of one obstacle dict."""
    if not isinstance(o, dict):
        raise ValueError(f"{what}: expected a dict with a shape, got {type(o).__name__}")
    o = _flatten(o, what)
    kind = str(o.get("shape", o.get("kind", o.get("type", "")))).lower()
    if kind == "mesh":  # drawn as its axis-aligned bounds in the base frame
        b = _vec(o, "bounds", 6, what)
        v, f = _box(b[3:] - b[:3])
        return v + (b[:3] + b[3:]) / 2, f
    if kind == "box":
        size = _vec(o, "size", 3, what)
        if np.any(size <= 0):
            raise ValueError(f"{what}.size: side lengths must be > 0 (m), got {o['size']!r}")
        v, f = _box(size)
    elif kind == "sphere":
        v, f = _sphere(_positive(o, "radius", what))
    elif kind == "cylinder":
        v, f = _cylinder(_positive(o, "radius", what), _positive(o, "length", what))
    elif kind == "capsule":
        v, f = _capsule(_positive(o, "radius", what), float(o.get("length", 0.0)))
    else:
        raise ValueError(f"{what}.kind: expected box, sphere, cylinder, capsule or mesh, got {kind or None!r}")
    # Weld the coincident vertices of a lathe's poles and drop the triangles that collapse.
    v, inv = np.unique(np.round(v, 12), axis=0, return_inverse=True)
    f = inv.reshape(-1)[f]
    f = f[(f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 2] != f[:, 0])]
    R, c = placement(o, what)
    return v @ R.T + c, f


def obstacle_traces(obstacles, color: str = OBSTACLE_COLOR, opacity: float = 0.45) -> list:
    """One mesh3d trace per obstacle, all in the legend group "obstacles"."""
    traces = []
    for i, o in enumerate(obstacles or ()):
        name = str(o.get("name", f"obstacle {i + 1}")) if isinstance(o, dict) else f"obstacle {i + 1}"
        v, f = obstacle_mesh(o, f"obstacles[{i}] ({name})")
        if isinstance(o, dict) and str(o.get("kind", "")).lower() == "mesh":
            name += " (bounds)"
        traces.append({"type": "mesh3d", "name": name, "legendgroup": "obstacles",
                       "showlegend": True, "x": v[:, 0], "y": v[:, 1], "z": v[:, 2],
                       "i": f[:, 0].astype(np.int32), "j": f[:, 1].astype(np.int32),
                       "k": f[:, 2].astype(np.int32), "color": color, "opacity": opacity,
                       "flatshading": True, "hovertemplate": f"obstacle {name}<extra></extra>"})
    return traces
