"""2-D interactive figures: the lock-angle curve with its spread and tied band, joint series
with their limits drawn as bands, and the IKPI along each planned path."""
from __future__ import annotations

import numpy as np

from ...io import as_read_back
from .style import (BAND_FILL, LIMIT_FILL, PALETTE, PLANNER_STYLE, TIED_FILL, axis_name, axis_ref,
                    base_layout, panel_grid)


def _runs(mask: np.ndarray):
    """(start, stop) index pairs of the runs of True in ``mask``."""
    m = np.r_[False, np.asarray(mask, bool), False].astype(np.int8)
    d = np.diff(m)
    return list(zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1)))


def lock_angle_figure(lock, failed_joint: str = "", robot_name: str = "") -> dict:
    """``lock``: a LockAngleResult (set C's candidates: angle, volume, spread over seeds, tied)."""
    c = lock.candidates
    a = np.array([x.angle_deg for x in c], float)
    v = np.array([x.volume for x in c], float)
    s = np.array([x.volume_std if np.isfinite(x.volume_std) else 0.0 for x in c], float)
    tied = np.array([bool(x.tied) for x in c])
    order = np.argsort(a)
    a, v, s, tied = a[order], v[order], s[order], tied[order]
    step = float(np.min(np.diff(a))) if len(a) > 1 else 1.0
    # Break the line where angles are missing (they failed the thresholds).
    gap = np.flatnonzero(np.diff(a) > 1.5 * step) + 1 if len(a) > 2 else np.zeros(0, int)
    ag, vg, sg = (np.insert(x, gap, np.nan) for x in (a, v, s))
    data = [{"type": "scatter", "x": np.r_[ag, ag[::-1]], "y": np.r_[vg - sg, (vg + sg)[::-1]],
             "fill": "toself", "fillcolor": BAND_FILL, "line": {"width": 0}, "name": "±1 std over seeds",
             "hoverinfo": "skip"},
            {"type": "scatter", "mode": "lines+markers", "x": ag, "y": vg, "name": "mean volume",
             "line": {"color": PALETTE[0], "width": 1.5}, "marker": {"size": 4},
             "customdata": sg, "hovertemplate": "%{x:.1f}°: %{y:.3g} ± %{customdata:.3g} m³<extra></extra>"}]
    shapes = [{"type": "rect", "xref": "x", "yref": "paper", "x0": a[i] - step / 2, "x1": a[j - 1] + step / 2,
               "y0": 0, "y1": 1, "fillcolor": TIED_FILL, "line": {"width": 0}, "layer": "below"}
              for i, j in _runs(tied)]
    if tied.any():
        data.append({"type": "scatter", "mode": "markers", "x": a[tied], "y": v[tied],
                     "name": "tied within noise (band)",
                     "marker": {"size": 8, "symbol": "circle-open", "color": "#ff7f0e", "line": {"width": 1.5}},
                     "hovertemplate": "tied: %{x:.1f}°<extra></extra>"})
    best = as_read_back(lock.best_angle_deg) if lock.ok else None  # the JSON number summary.json holds
    if best is not None and len(a):
        i = int(np.argmin(np.abs(a - best)))
        rule = lock.choose
        why = "least joint motion" if rule == "nearest" else "best IKPI"
        data.append({"type": "scatter", "mode": "markers", "x": [best], "y": [v[i]],
                     "name": f"chosen {best:.1f}° ({why} among tied)",
                     "marker": {"size": 15, "symbol": "star", "color": "#d62728"},
                     "hovertemplate": "chosen %{x:.1f}°: %{y:.3g} m³<extra></extra>"})
    title = (f"Optimal locked angle — {robot_name}, {failed_joint or lock.failed_joint}: degraded-workspace "
             f"volume of set C ({lock.set_c_count} angles)")
    lay = base_layout(title, height=430, shapes=shapes)
    lay.update({"xaxis": {"title": {"text": "locked angle (deg)"}, "gridcolor": "#eee", "zeroline": False},
                "yaxis": {"title": {"text": "volume (m³)"}, "gridcolor": "#eee", "zeroline": False},
                "legend": {"orientation": "h", "y": -0.18}})
    return {"data": data, "layout": lay}


def _yrange(y: np.ndarray, lim, include: bool):
    """Range of a panel: the data padded by 10 %, grown to show a limit when ``include`` or
    when the limit lies within one data span of the data."""
    y = y[np.isfinite(y)]
    if y.size == 0:
        return None
    lo, hi = float(y.min()), float(y.max())
    span = max(hi - lo, 1e-9 + 0.05 * max(abs(lo), abs(hi), 1.0))
    r0, r1 = lo - 0.1 * span, hi + 0.1 * span
    if lim is not None:
        a, b = lim
        if a is not None and np.isfinite(a) and (include or lo - a < span):
            r0 = min(r0, a - 0.08 * span)
        if b is not None and np.isfinite(b) and (include or b - hi < span):
            r1 = max(r1, b + 0.08 * span)
    return [r0, r1]


def joint_panels(t, rows, columns, title: str, height_per_row: int = 120) -> dict:
    """Small multiples: one row per joint, one column per quantity; the region beyond each
    limit is shaded.

    t: (N,) s. columns: [(name, unit, include_limits_in_range)]. rows: [(row label, colour,
    [(y (N,), (lower, upper) or None) per column])]."""
    nr, nc = len(rows), len(columns)
    lay = base_layout(title, height=110 + height_per_row * nr,
                      margin={"l": 70, "r": 20, "t": 70, "b": 45}, showlegend=False)
    lay.update(panel_grid(nr, nc, hgap=0.07, vgap=0.35 / max(nr, 1) if nr > 1 else 0.0))
    data, shapes, notes = [], [], []
    t = np.asarray(t, float)
    for r, (label, color, cells) in enumerate(rows):
        for c, ((name, unit, include), (y, lim)) in enumerate(zip(columns, cells)):
            k = r * nc + c
            xr, yr = axis_ref(k, "x"), axis_ref(k, "y")
            y = np.asarray(y, float)
            data.append({"type": "scatter", "mode": "lines", "x": t, "y": y, "xaxis": xr, "yaxis": yr,
                         "name": f"{label} {name}", "line": {"color": color, "width": 1.6},
                         "hovertemplate": f"{label} {name}: %{{y:.4g}} {unit}<br>t = %{{x:.2f}} s<extra></extra>"})
            rng = _yrange(y, lim, include)
            ya = lay[axis_name(k, "y")]
            if rng is not None:
                ya["range"] = rng
            ya["title"] = {"text": f"{label}" if c == 0 else "", "font": {"size": 11}}
            if lim is not None:
                lo, hi = lim
                big = 1e9
                for y0, y1 in ((hi, big), (-big, lo)):
                    if y0 is None or y1 is None or not (np.isfinite(y0) and np.isfinite(y1)):
                        continue
                    shapes.append({"type": "rect", "xref": f"{xr} domain", "x0": 0, "x1": 1, "yref": yr,
                                   "y0": y0, "y1": y1, "fillcolor": LIMIT_FILL, "line": {"width": 0},
                                   "layer": "below"})
                lim_txt = "/".join(f"{x:.4g}" for x in lim if x is not None and np.isfinite(x))
                data[-1]["hovertemplate"] = data[-1]["hovertemplate"].replace(
                    "<extra>", f"<br>limits {lim_txt} {unit}<extra>")
            if r == 0:
                notes.append({"text": f"<b>{name}</b> ({unit})", "xref": f"{xr} domain", "yref": f"{yr} domain",
                              "x": 0.5, "y": 1.0, "yanchor": "bottom", "showarrow": False, "font": {"size": 12}})
    for c in range(nc):
        lay[axis_name((nr - 1) * nc + c, "x")]["title"] = {"text": "t (s)"}
    lay["shapes"] = shapes
    lay["annotations"] = notes
    return {"data": data, "layout": lay}


def ikpi_profile_figure(profiles, u_min: float, title: str) -> dict:
    """IKPI of each crossed cell against arc length. profiles: [(label, s0, s1, u)] with u NaN
    for unreachable cells (drawn at 0)."""
    data = []
    for i, (label, s0, s1, u) in enumerate(profiles):
        s = np.column_stack([s0, s1]).ravel()
        uu = np.repeat(np.nan_to_num(np.asarray(u, float), nan=0.0), 2)
        col, dash = PLANNER_STYLE.get(label, (PALETTE[i % len(PALETTE)], "solid"))
        data.append({"type": "scatter", "mode": "lines", "x": s, "y": uu, "name": label,
                     "line": {"color": col, "dash": dash, "width": 2},
                     "hovertemplate": f"{label}: U = %{{y:.2f}} at %{{x:.2f}} m<extra></extra>"})
    lay = base_layout(title, height=380,
                      shapes=[{"type": "line", "xref": "paper", "x0": 0, "x1": 1, "yref": "y", "y0": u_min,
                               "y1": u_min, "line": {"color": "black", "dash": "dashdot", "width": 1}}],
                      annotations=[{"text": f"U_min = {u_min:g}", "xref": "paper", "x": 1, "xanchor": "right",
                                    "yref": "y", "y": u_min, "yanchor": "bottom", "showarrow": False}])
    lay.update({"xaxis": {"title": {"text": "arc length along the path (m)"}, "gridcolor": "#eee"},
                "yaxis": {"title": {"text": "IKPI U_e of the crossed cell"}, "rangemode": "tozero",
                          "gridcolor": "#eee"}})
    return {"data": data, "layout": lay}


def excursion_figure(stages, bound, title: str) -> dict:
    """The end-effector's distance from its pose at failure against time. stages: [(label, t
    (s), distance (m), colour)] on one clock; bound: the scenario's max_ee_excursion_m (a
    dashed line) or None."""
    data = [{"type": "scatter", "mode": "lines", "x": np.asarray(t, float), "y": np.asarray(e, float),
             "name": label, "line": {"color": col, "width": 2},
             "hovertemplate": f"{label}: %{{y:.3f}} m at t = %{{x:.2f}} s<extra></extra>"}
            for label, t, e, col in stages]
    shapes, notes = [], []
    if bound is not None:
        shapes.append({"type": "line", "xref": "paper", "x0": 0, "x1": 1, "yref": "y", "y0": bound, "y1": bound,
                       "line": {"color": "#d62728", "dash": "dash", "width": 1.5}})
        notes.append({"text": f"max_ee_excursion_m = {bound:g}", "xref": "paper", "x": 1, "xanchor": "right",
                      "yref": "y", "y": bound, "yanchor": "bottom", "showarrow": False,
                      "font": {"color": "#d62728"}})
    lay = base_layout(title, height=360, shapes=shapes, annotations=notes)
    top = max([float(np.nanmax(np.asarray(e, float))) for _, _, e, _ in stages if len(e)] + [bound or 0.0])
    lay.update({"xaxis": {"title": {"text": "time since the failure (s)"}, "gridcolor": "#eee"},
                "yaxis": {"title": {"text": "end-effector excursion (m)"},
                          "range": [0, 1.08 * top if top > 0 else 1], "gridcolor": "#eee"},
                "legend": {"orientation": "h", "y": -0.2}})
    return {"data": data, "layout": lay}


def bands_figure(bands, chosen_deg, decided: str, title: str) -> dict:
    """The lock angles each healthy joint can bring the failed joint to rest at, one row per
    active joint (summary.json's ``reachable_bands``: [{active_joint, intervals_deg, note}]),
    against the chosen angle (a vertical line). decided: the active joint that moved it (drawn
    in the accent colour)."""
    data = []
    for b in bands:
        j = b["active_joint"]
        x, y = [], []
        for lo, hi in b["intervals_deg"]:
            x += [lo, hi, None]
            y += [j, j, None]
        col = PALETTE[1] if j == decided else PALETTE[0]
        data.append({"type": "scatter", "mode": "lines+markers", "x": x, "y": y, "name": j, "showlegend": False,
                     "line": {"color": col, "width": 8}, "marker": {"color": col, "size": 9, "symbol": "line-ns-open"},
                     "hovertemplate": f"{j}: %{{x:.2f}}°<extra></extra>"})
    shapes, notes = [], []
    if chosen_deg is not None and np.isfinite(chosen_deg):
        shapes.append({"type": "line", "xref": "x", "x0": chosen_deg, "x1": chosen_deg, "yref": "paper", "y0": 0,
                       "y1": 1, "line": {"color": "#d62728", "dash": "dash", "width": 1.5}})
        notes.append({"text": f"chosen {chosen_deg:.2f}°", "xref": "x", "x": chosen_deg, "yref": "paper", "y": 1,
                      "yanchor": "bottom", "showarrow": False, "font": {"color": "#d62728"}})
    lay = base_layout(title, height=120 + 32 * max(1, len(bands)), shapes=shapes, annotations=notes)
    lay.update({"xaxis": {"title": {"text": "lock angle of the failed joint (deg)"}, "gridcolor": "#eee"},
                "yaxis": {"title": {"text": "active joint"}, "type": "category", "autorange": "reversed"}})
    return {"data": data, "layout": lay}
