"""Shared look of the interactive figures: colours, fonts, and the axes of a grid of panels."""
from __future__ import annotations

from ..planner_style import PATH_STYLE

FONT = {"family": "Helvetica, Arial, sans-serif", "size": 12}
COLORSCALE = "Viridis"           # IKPI colour scale (also the static figures' cmap)
IKPI_RANGE = (0.0, 3.0)          # U_e = N(w) + N(s) + 1 - N(kappa) lies in [0, 3]
PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2",
           "#17becf", "#bcbd22", "#7f7f7f"]
PLANNER_STYLE = PATH_STYLE  # path label -> (colour, dash): planner_style.py, shared with the static figures
LIMIT_FILL = "rgba(214, 39, 40, 0.13)"   # beyond a limit
BAND_FILL = "rgba(31, 119, 180, 0.18)"   # spread bands (std over seeds)
TIED_FILL = "rgba(255, 127, 14, 0.18)"   # tied lock angles


def base_layout(title: str, height: int = 520, **kw) -> dict:
    lay = {"title": {"text": title, "x": 0.01, "xanchor": "left", "font": {"size": 15}},
           "font": FONT, "height": height, "margin": {"l": 60, "r": 20, "t": 60, "b": 50},
           "template": {"layout": {"paper_bgcolor": "white", "plot_bgcolor": "white"}},
           "hovermode": "closest", "legend": {"font": {"size": 11}}}
    lay.update(kw)
    return lay


def axis_name(k: int, letter: str) -> str:
    """Layout key of the k-th (0-based) x or y axis: xaxis, xaxis2, ..."""
    return f"{letter}axis" + ("" if k == 0 else str(k + 1))


def axis_ref(k: int, letter: str) -> str:
    """Trace reference of the k-th axis: x, x2, ..."""
    return letter + ("" if k == 0 else str(k + 1))


def panel_grid(rows: int, cols: int, hgap: float = 0.06, vgap: float = 0.045,
               shared_x: bool = True) -> dict:
    """Layout axes for a rows × cols grid of 2-D panels, numbered row-major; panel k uses
    axes x{k+1}/y{k+1}. With ``shared_x`` every x axis follows the first (zooming one zooms all)."""
    lay = {}
    w = (1 - hgap * (cols - 1)) / cols
    h = (1 - vgap * (rows - 1)) / rows
    for r in range(rows):
        for c in range(cols):
            k = r * cols + c
            x0 = c * (w + hgap)
            y1 = 1 - r * (h + vgap)
            xa = {"domain": [x0, x0 + w], "anchor": axis_ref(k, "y"), "showgrid": True,
                  "gridcolor": "#eee", "zeroline": False, "showticklabels": r == rows - 1}
            if shared_x and k > 0:
                xa["matches"] = "x"
            lay[axis_name(k, "x")] = xa
            lay[axis_name(k, "y")] = {"domain": [y1 - h, y1], "anchor": axis_ref(k, "x"),
                                      "showgrid": True, "gridcolor": "#eee", "zeroline": False}
    return lay
