"""The 3-D workspace figure: the DWWIKP cloud coloured by IKPI, a slider for the U_min floor,
x / y / z section planes, the planned paths of every planner with start and goal, obstacles."""
from __future__ import annotations

import numpy as np

from .cloud import MAX_CLOUD_POINTS, coarsen, floor_levels, section_steps
from .obstacles import obstacle_traces
from .style import COLORSCALE, IKPI_RANGE, PLANNER_STYLE, PALETTE, base_layout

_HOVER_CELL = "IKPI %{marker.color:.2f}<br>(%{x:.2f}, %{y:.2f}, %{z:.2f}) m<extra></extra>"


def cloud_traces(cloud, levels):
    """One scatter3d trace per non-empty floor bin [levels[i], levels[i+1]), colours on the
    shared colour axis, and each trace's bin floor; the floor slider hides the bins below it."""
    p, v = cloud.points()
    traces, floors = [], []
    edges = np.r_[levels, np.inf]
    marker_px = 2.5 if len(v) > 8000 else 3.5
    for i in range(len(levels)):
        sel = (v >= edges[i]) & (v < edges[i + 1])
        if i == 0:
            sel |= v < edges[0]
        if not sel.any():
            continue
        traces.append({"type": "scatter3d", "mode": "markers", "name": "DWWIKP cells",
                       "legendgroup": "cloud", "showlegend": not traces,
                       "x": p[sel, 0], "y": p[sel, 1], "z": p[sel, 2],
                       "marker": {"size": marker_px, "color": v[sel], "coloraxis": "coloraxis",
                                  "opacity": 0.55, "line": {"width": 0}},
                       "hovertemplate": _HOVER_CELL})
        floors.append(float(edges[i]))
    return traces, floors


def _section(cloud, axis: int):
    """The surface trace of a section plane normal to ``axis`` and its slider steps' restyle
    values: the plane's varying coordinate (NaN where the blocks are unreachable, so holes
    show) and its IKPI."""
    ax = cloud.axes()
    others = [a for a in range(3) if a != axis]
    u, w = others
    # plotly surfaces: 2-D arrays with rows along the second in-plane axis
    A, B = np.meshgrid(ax[u], ax[w], indexing="xy")
    steps = section_steps(cloud.values.shape[axis])
    planes = []
    for s in steps:
        c = np.take(cloud.values, s, axis=axis).T.astype(np.float32)  # (len w, len u)
        h = np.where(np.isfinite(c), np.float32(ax[axis][s]), np.float32(np.nan))
        planes.append((float(ax[axis][s]), h, c))
    coords: list = [None, None, None]
    coords[u], coords[w] = A.astype(np.float32), B.astype(np.float32)
    key = "xyz"[axis]
    coords[axis] = planes[0][1]
    trace = {"type": "surface", "name": f"section {key}", "showlegend": False, "visible": False,
             "x": coords[0], "y": coords[1], "z": coords[2], "surfacecolor": planes[0][2],
             "coloraxis": "coloraxis", "opacity": 0.95, "hoverinfo": "skip",
             "contours": {"x": {"highlight": False}, "y": {"highlight": False}, "z": {"highlight": False}}}
    return trace, key, planes


def workspace_figure(vmap, *, u_min: float | None = None, paths=(), markers=(), obstacles=(),
                     max_points: int = MAX_CLOUD_POINTS, title: str = "Degraded workspace with IKPI") -> dict:
    """paths: dicts {"label", "points" (k, 3), "group" (legend group), optional "color",
    "dash", "text"}; markers: dicts {"label", "point" (3,), "symbol", "color"}; obstacles: see
    ``obstacles``. Returns the figure spec."""
    cloud = coarsen(vmap, max_points)
    _, v = cloud.points()
    levels = floor_levels(v, u_min)
    data, floors = cloud_traces(cloud, levels)
    n_cloud = len(data)
    sections = [_section(cloud, a) for a in range(3)] if v.size else []
    first_section = len(data)
    data += [s[0] for s in sections]
    for i, p in enumerate(paths):
        w = np.asarray(p["points"], float).reshape(-1, 3)
        col, dash = PLANNER_STYLE.get(p.get("planner_label", p["label"]), (None, "solid"))
        col = p.get("color") or col or PALETTE[i % len(PALETTE)]
        data.append({"type": "scatter3d", "mode": "lines+markers" if len(w) < 40 else "lines",
                     "name": p["label"], "legendgroup": p.get("group", p["label"]),
                     "legendgrouptitle": {"text": p["group"]} if p.get("group") else None,
                     "x": w[:, 0], "y": w[:, 1], "z": w[:, 2],
                     "line": {"color": col, "width": 6, "dash": p.get("dash", dash)},
                     "marker": {"size": 3, "color": col},
                     "hovertemplate": f"{p['label']}<br>{p.get('text', '')}<br>(%{{x:.2f}}, %{{y:.2f}}, "
                                      "%{z:.2f}) m<extra></extra>"})
    for m in markers:
        q = np.asarray(m["point"], float).reshape(3)
        data.append({"type": "scatter3d", "mode": "markers+text", "name": m["label"],
                     "legendgroup": m.get("group", m["label"]), "showlegend": m.get("showlegend", True),
                     "x": [q[0]], "y": [q[1]], "z": [q[2]], "text": [m.get("text", m["label"])],
                     "textposition": "top center",
                     "marker": {"size": 6, "symbol": m.get("symbol", "diamond"), "color": m.get("color", "black")},
                     "hovertemplate": f"{m['label']}<br>(%{{x:.2f}}, %{{y:.2f}}, %{{z:.2f}}) m<extra></extra>"})
    data += obstacle_traces(obstacles)
    for t in data:
        if t.get("legendgrouptitle") is None:
            t.pop("legendgrouptitle", None)

    sliders = []
    if n_cloud:
        floor_steps = []
        for lv in levels:
            vis = [f >= lv - 1e-9 for f in floors]
            shown = int(np.sum(v >= lv - 1e-9))
            label = f"{lv:.1f}" if abs(lv * 10 - round(lv * 10)) < 1e-6 else f"{lv:g}"
            if u_min is not None and abs(lv - u_min) < 1e-9:
                label += " = U_min"
            floor_steps.append({"method": "restyle", "label": label,
                                "args": [{"visible": vis}, list(range(n_cloud))],
                                "name": f"{shown} cells"})
        sliders.append({"active": 0, "steps": floor_steps, "x": 0.0, "len": 1.0, "y": 0.0,
                        "yanchor": "top", "pad": {"t": 10, "b": 0},
                        "currentvalue": {"prefix": "IKPI floor (cells below are hidden): ",
                                         "font": {"size": 12}}})
    for j, (trace, key, planes) in enumerate(sections):
        idx = first_section + j
        steps = [{"method": "restyle", "label": "off", "args": [{"visible": False}, [idx]]}]
        for pos, h, c in planes:
            steps.append({"method": "restyle", "label": f"{pos:.2f} m",
                          "args": [{"visible": True, key: [h], "surfacecolor": [c]}, [idx]]})
        sliders.append({"active": 0, "steps": steps, "x": 0.0, "len": 1.0, "y": -0.11 * (j + 1),
                        "yanchor": "top", "pad": {"t": 10, "b": 0}, "font": {"size": 9},
                        "currentvalue": {"prefix": f"section plane {key} = ", "font": {"size": 12}}})
    note = (f"{v.size} points" + (f" (blocks of {cloud.k}³ cells, lowest IKPI of each)" if cloud.k > 1 else ""))
    lay = base_layout(f"{title} — {note}", height=640 + 70 * len(sliders),
                      margin={"l": 10, "r": 10, "t": 50, "b": 40 + 62 * len(sliders)})
    lay.update({
        "scene": {"aspectmode": "data", "xaxis": {"title": {"text": "x (m)"}},
                  "yaxis": {"title": {"text": "y (m)"}}, "zaxis": {"title": {"text": "z (m)"}}},
        "coloraxis": {"colorscale": COLORSCALE, "cmin": IKPI_RANGE[0], "cmax": IKPI_RANGE[1],
                      "colorbar": {"title": {"text": "IKPI U_e"}, "len": 0.6, "x": 1.0}},
        "legend": {"x": 0.0, "y": 1.0, "bgcolor": "rgba(255,255,255,0.7)", "font": {"size": 11},
                   "groupclick": "togglegroup"},
        "sliders": sliders,
    })
    return {"data": data, "layout": lay}
