"""Interactive heat maps of a fault-tolerance atlas (plotly specs): failed joint × mission time,
coloured by status, volume and lock angle; hovering a cell shows that row's numbers and message.
The static counterparts are in ``freeswing.plots.atlas``."""
from __future__ import annotations

import html

import numpy as np

from ..atlas import STATUS, STATUS_COLOURS, grid
from .style import base_layout


def _num(x, fmt):
    return "–" if x is None or (isinstance(x, float) and not np.isfinite(x)) else format(x, fmt)


def _hover(df, task_names) -> list:
    """One hover text per row (HTML-escaped, the message shortened)."""
    out = []
    for r in df.itertuples(index=False):
        msg = r.message if len(r.message) <= 160 else r.message[:157] + "…"
        lines = [f"<b>{r.failed_joint} fails at t = {r.t_s:g} s: {r.status}</b>",
                 f"lock angle {_num(r.best_angle_deg, '.1f')}°, volume {_num(r.volume_m3, '.3g')} m³, "
                 f"sets A/B/C {r.set_a_count}/{r.set_b_count}/{r.set_c_count}"]
        if r.adjust_feasible is not None and r.adjust_feasible is not np.nan:
            lines.append(f"adjustment {'feasible' if r.adjust_feasible else 'refused'}; braked after "
                         f"{_num(r.settle_time_s, '.1f')} s, excursion {_num(r.ee_excursion_m, '.2f')} m")
        for n in task_names:
            ok = getattr(r, f"task_{n}_reachable")
            if ok is not None and ok is not np.nan:
                lines.append(f"task {n}: " + (f"path {getattr(r, f'task_{n}_path_length_m'):.2f} m" if ok else "no path"))
        if msg:
            lines.append(html.escape(msg))
        out.append("<br>".join(lines))
    return out


def _heatmap(times, joints, Z, text, **kw) -> dict:
    return {"type": "heatmap", "x": times, "y": joints, "z": Z, "text": text, "xgap": 1, "ygap": 1,
            "hovertemplate": "%{text}<extra></extra>", "hoverongaps": False, **kw}


def _layout(title, joints, height=None):
    lay = base_layout(title, height=height or 140 + 34 * len(joints))
    lay.update({"xaxis": {"title": {"text": "mission time t (s)"}, "zeroline": False},
                "yaxis": {"autorange": "reversed", "type": "category", "title": {"text": "failed joint"}}})
    return lay


def atlas_figures(df, task_names=(), title: str = "") -> list:
    """(key, caption, plotly spec) of the status, volume and lock-angle heat maps."""
    if not len(df):
        return []
    times, joints, S = grid(df, lambda d: [STATUS.index(s) if s in STATUS else np.nan for s in d["status"]])
    _, _, V = grid(df, "volume_m3")
    _, _, A = grid(df, "best_angle_deg")
    hover = np.full(S.shape, "", dtype=object)
    ti = np.searchsorted(times, df["t_s"].to_numpy(float))
    ji = np.array([joints.index(j) for j in df["failed_joint"]])
    hover[ji, ti] = _hover(df, task_names)
    text = hover.tolist()
    n = len(STATUS)
    scale = []
    for i, c in enumerate(STATUS_COLOURS):  # discrete: one flat band per status
        scale += [[i / n, c], [(i + 1) / n, c]]
    pre = f"{title}: " if title else ""
    status = {"data": [_heatmap(times, joints, S, text, colorscale=scale, zmin=-0.5, zmax=n - 0.5,
                                colorbar={"tickvals": list(range(n)), "ticktext": list(STATUS), "len": 0.9})],
              "layout": _layout(pre + "what happens if the joint fails then (hover a cell for the row)", joints)}
    volume = {"data": [_heatmap(times, joints, V, text, colorscale="Viridis",
                                colorbar={"title": {"text": "m³"}, "len": 0.9})],
              "layout": _layout(pre + "degraded-workspace volume at the chosen lock angle (blank: none)", joints)}
    angle = {"data": [_heatmap(times, joints, A, text, colorscale="Twilight", zmin=-180, zmax=180,
                               colorbar={"title": {"text": "deg"}, "len": 0.9})],
             "layout": _layout(pre + "chosen lock angle (blank: none qualifies)", joints)}
    return [("atlas-status", "Status of every row: done, infeasible (the message says at which stage), error", status),
            ("atlas-volume", "Degraded-workspace volume at the chosen lock angle", volume),
            ("atlas-angle", "Chosen lock angle", angle)]
