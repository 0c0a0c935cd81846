"""The arm moving: its links (lines between the frame origins: base, joints, end-effector)
animated along the adjustment stages and each trajectory, with the end-effector's trace.

Frames: each motion is shown at most ``frames_per_motion`` instants (evenly spaced in sample
index, first and last included); the play buttons run one motion or all of them, the slider
scrubs through at most MAX_SLIDER_STEPS of the frames.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .style import PALETTE, base_layout

FRAMES_PER_MOTION = 60
FRAME_MS = 60
MAX_SLIDER_STEPS = 80  # the browser lays out every step's label: more steps load slowly


@dataclass
class Motion:
    """A named joint-space motion: times ``t`` (N,) s and configurations ``Q`` (N, n) rad."""
    name: str
    t: np.ndarray
    Q: np.ndarray


def link_points(robot, Q) -> np.ndarray:
    """(N, n + 2, 3): the base origin, the origins of joint frames 1..n and the end-effector."""
    F = np.asarray(robot.joint_frames(np.atleast_2d(np.asarray(Q, float))))
    P = F[..., :3, 3]
    return np.concatenate([np.zeros((len(P), 1, 3)), P], axis=1)


def _pick(n: int, m: int) -> np.ndarray:
    return np.unique(np.round(np.linspace(0, n - 1, min(m, n))).astype(int)) if n else np.zeros(0, int)


def arm_animation(robot, motions, *, static_traces=(), frames_per_motion: int = FRAMES_PER_MOTION,
                  highlight=None, title: str = "The arm along the treatment") -> dict:
    """motions: ``Motion`` list. static_traces: scatter3d/mesh3d traces drawn behind the arm
    (paths, obstacles). highlight: {joint index (0-based): colour} for the joint markers
    (e.g. the failed joint). Returns the figure spec with frames."""
    motions = [m for m in motions if len(m.t)]
    if not motions:
        raise ValueError("motions: nothing to animate (every motion is empty)")
    picks = [_pick(len(m.t), frames_per_motion) for m in motions]
    P = link_points(robot, np.concatenate([m.Q[k] for m, k in zip(motions, picks)]))
    n_pts = P.shape[1]
    colors = ["#444"] * n_pts
    for j, c in (highlight or {}).items():
        colors[j + 1] = c
    sizes = [7] + [5] * (n_pts - 2) + [6]

    def arm(p):
        return {"type": "scatter3d", "x": p[:, 0], "y": p[:, 1], "z": p[:, 2]}

    frames, steps = [], []
    off = 0
    for mi, (m, k) in enumerate(zip(motions, picks)):
        ee = P[off:off + len(k), -1]
        col = PALETTE[mi % len(PALETTE)]
        for j in range(len(k)):
            name = f"{mi}:{j}"
            frames.append({"name": name, "group": m.name, "traces": [0, 1],
                           "data": [arm(P[off + j]), {**arm(ee[:j + 1]), "line": {"color": col, "width": 4}}]})
            steps.append({"method": "animate", "label": f"{m.name} · t = {m.t[k[j]]:.1f} s",
                          "args": [[name], {"mode": "immediate", "frame": {"duration": 0, "redraw": True},
                                            "transition": {"duration": 0}}]})
        off += len(k)
    steps = steps[::max(1, -(-len(steps) // MAX_SLIDER_STEPS))]
    first = P[0]
    data = [{"type": "scatter3d", "mode": "lines+markers", "name": "arm links",
             "x": first[:, 0], "y": first[:, 1], "z": first[:, 2],
             "line": {"color": "#555", "width": 9},
             "marker": {"size": sizes, "color": colors, "line": {"width": 0}},
             "hovertemplate": "%{text}<extra></extra>",
             "text": ["base"] + list(robot.joint_names) + ["end-effector"]},
            {"type": "scatter3d", "mode": "lines", "name": "end-effector trace",
             "x": first[-1:, 0], "y": first[-1:, 1], "z": first[-1:, 2],
             "line": {"color": PALETTE[0], "width": 4}, "hoverinfo": "skip"}]
    data += list(static_traces)

    # Fixed axes over every frame and the static traces, so the view does not jump.
    pts = [P.reshape(-1, 3)]
    for t in static_traces:
        if "x" in t and t.get("type") in ("scatter3d", "mesh3d"):
            pts.append(np.column_stack([np.asarray(t[c], float).reshape(-1) for c in "xyz"]))
    allp = np.concatenate(pts)
    allp = allp[np.all(np.isfinite(allp), axis=1)]
    lo, hi = allp.min(0), allp.max(0)
    pad = 0.06 * max(float(np.max(hi - lo)), 1e-3)
    lo, hi = lo - pad, hi + pad
    span = hi - lo
    ratio = span / span.max()
    play = {"frame": {"duration": FRAME_MS, "redraw": True}, "transition": {"duration": 0},
            "fromcurrent": False, "mode": "immediate"}
    buttons = [{"label": "▶ all", "method": "animate", "args": [[f["name"] for f in frames], play]}]
    for mi, m in enumerate(motions):
        buttons.append({"label": f"▶ {m.name}", "method": "animate",
                        "args": [[f["name"] for f in frames if f["group"] == m.name], play]})
    buttons.append({"label": "❚❚", "method": "animate",
                    "args": [[None], {"frame": {"duration": 0, "redraw": False}, "mode": "immediate",
                                      "transition": {"duration": 0}}]})
    lay = base_layout(title, height=700, margin={"l": 10, "r": 10, "t": 90, "b": 70})
    lay.update({
        "scene": {"aspectmode": "manual", "aspectratio": dict(zip("xyz", map(float, ratio))),
                  "xaxis": {"title": {"text": "x (m)"}, "range": [lo[0], hi[0]], "autorange": False},
                  "yaxis": {"title": {"text": "y (m)"}, "range": [lo[1], hi[1]], "autorange": False},
                  "zaxis": {"title": {"text": "z (m)"}, "range": [lo[2], hi[2]], "autorange": False}},
        "updatemenus": [{"type": "buttons", "direction": "right", "showactive": False, "x": 0.0,
                         "y": 1.0, "xanchor": "left", "yanchor": "bottom", "pad": {"t": 4, "r": 4},
                         "buttons": buttons}],
        "sliders": [{"active": 0, "steps": steps, "x": 0.0, "len": 1.0, "y": 0.0, "yanchor": "top",
                     "pad": {"t": 5}, "ticklen": 0, "font": {"color": "rgba(0,0,0,0)", "size": 1},
                     "currentvalue": {"prefix": "", "font": {"size": 12}}, "transition": {"duration": 0}}],
        "legend": {"x": 0.0, "y": 0.93, "bgcolor": "rgba(255,255,255,0.7)"},
    })
    return {"data": data, "layout": lay, "frames": frames}
