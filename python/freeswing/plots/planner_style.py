"""The planners' names on the page and the look of their paths: one table for the interactive
figures, the static ones, the report and the command line."""
from __future__ import annotations

# The paper's names for its two planners; the other planners keep their registry name.
LABELS = {"astar-ikpi": "improved A*", "astar": "traditional A*"}

# Path label -> (colour, dash as plotly names it), in the order (and colours) of the paper's Fig. 9.
PATH_STYLE = {
    "straight line": ("#595959", "dot"),
    "traditional A*": ("#d62728", "solid"),
    "improved A*": ("#1f77b4", "solid"),
    "improved A*, reduced": ("#2ca02c", "dash"),
}
MPL_LINESTYLE = {"solid": "-", "dash": "--", "dot": ":"}  # plotly's dash -> matplotlib's linestyle


def planner_label(name: str) -> str:
    return LABELS.get(name, name)


def mpl_path_style() -> dict:
    """PATH_STYLE for matplotlib: label -> (colour, linestyle)."""
    return {k: (c, MPL_LINESTYLE[d]) for k, (c, d) in PATH_STYLE.items()}
