"""The report of a treatment run: report.html with interactive figures (plotly.js, rendered by
the browser, offline) and/or static PNG figures (matplotlib, in a process pool).

    from freeswing.report import build_report, RunData
    files = build_report(folder, RunData(result, series, vmap, robot_path), figures="both")

(``result``: the typed TreatmentResult of a run just made, or fs.read_summary(path).result of one
written; ``RunData.of_result(r, series, vmap)`` and ``RunData.from_folder(folder, robot)``.)

``figures``: "html" (interactive, the default), "png" (static images only), "both", or "none"
(the page with the numbers only). See docs/report.md.
"""
from __future__ import annotations

from .data import RunData, parse_csv
from .files import ReportFiles

FIGURE_MODES = ("html", "png", "both", "none")
DEFAULT_FIGURES = "html"


def check_mode(figures) -> str:
    """The figure mode, accepting the former booleans (True = the default, False = none)."""
    if figures is True:
        return DEFAULT_FIGURES
    if figures is False or figures is None:
        return "none"
    if figures not in FIGURE_MODES:
        raise ValueError(f"figures: expected one of {', '.join(FIGURE_MODES)}, got {figures!r}")
    return figures


def build_report(folder, data: RunData, figures: str = DEFAULT_FIGURES, progress=None,
                 workers: int | None = None) -> list:
    """Write the figures and report.html into ``folder``; returns the files written (relative
    names, in order). ``workers``: processes for the PNG figures (None = one per core, at most
    4; 0 or 1 = in this process). ``progress``: a Progress (or None)."""
    from .page import render_page
    from .static import StaticRender, static_jobs

    mode = check_mode(figures)
    files = ReportFiles(folder)
    render = None
    if mode in ("png", "both"):
        render = StaticRender(folder, static_jobs(data), workers)
    interactive = []
    try:
        if mode in ("html", "both"):
            from .interactive import interactive_figures

            if progress:
                progress("figures (interactive)", 0.0)
            interactive = interactive_figures(data)
            if progress:
                progress("figures (interactive)", 1.0)
        static = render.wait(progress) if render else {}
    except BaseException:
        if render is not None:
            render.close()
        raise
    for images in static.values():
        for _, name in images:
            files.record(name)
    js = files.plotly_js() if interactive else None
    files.text("report.html", render_page(data.result, interactive, static, js))
    return files.written


__all__ = ["FIGURE_MODES", "DEFAULT_FIGURES", "RunData", "ReportFiles", "build_report", "check_mode", "parse_csv"]
