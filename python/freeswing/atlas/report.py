"""The atlas's report folder: heat maps (PNG, matplotlib) and report.html with the same maps
interactive (plotly.js written beside the page: no network), the counts per joint, why rows are
not done, and the options the table was made with."""
from __future__ import annotations

import html
import re
from pathlib import Path

PNGS = (("atlas_status_volume.png", "Status and degraded-workspace volume, failed joint × mission time"),
        ("atlas_lock_angle.png", "Chosen lock angle, failed joint × mission time"))


def _table(header, rows) -> str:
    h = "".join(f"<th>{html.escape(str(x))}</th>" for x in header)
    b = "".join("<tr>" + "".join(f"<td>{html.escape(str(x))}</td>" for x in r) + "</tr>" for r in rows)
    return f"<table><tr>{h}</tr>{b}</table>"


def _per_joint(df, joints) -> list:
    rows = []
    for j in joints:
        d = df[df["failed_joint"] == j]
        vc = d["status"].value_counts()
        a = d["best_angle_deg"]
        rows.append([j, *(int(vc.get(s, 0)) for s in ("done", "infeasible", "error")),
                     f"{a.min():.1f} … {a.max():.1f}" if a.notna().any() else "–",
                     f"{d['time_s'].mean():.2f}" if len(d) else "–"])
    return rows


_NUMBER = re.compile(r"[-+]?\d+(\.\d+)?([eE][-+]?\d+)?")


def _reasons(df) -> list:
    """Why rows are not done: their messages with every number replaced by #, counted."""
    bad = df[df["status"] != "done"]
    key = bad["message"].map(lambda m: _NUMBER.sub("#", m)[:200])
    return [[int(n), k] for k, n in key.value_counts().head(12).items()]


def write_report(df, folder, info: dict, opts, figures: str = "both") -> list:
    """Write the report into ``folder`` (figures: html, png, both or none, as for ``treat``).
    Returns the files written."""
    from ..plots.atlas import plot_lock_angle, plot_status_volume
    from ..report import check_mode
    from ..report.files import ReportFiles
    from ..report.interactive import Interactive
    from ..report.page import CSS, LOADER, plot_html

    mode = check_mode(figures)
    files = ReportFiles(folder)
    title = f"{info['robot']}, {Path(opts.mission).name}"
    pngs = []
    if mode in ("png", "both") and len(df):
        for (name, cap), plot in zip(PNGS, (plot_status_volume, plot_lock_angle)):
            plot(df, files._target(name), title)
            files.record(name)
            pngs.append((name, cap))
    figs = []
    if mode in ("html", "both"):
        from ..plots.interactive.atlas import atlas_figures

        figs = [Interactive("atlas", k, c, s) for k, c, s in atlas_figures(df, info["tasks"], title)]
    parts = [f"<h1>Fault-tolerance atlas — {html.escape(title)}</h1>",
             f"<p>{len(df)} rows: {len(set(df['t_s']))} states × {len(info['joints'])} failed joints; "
             f"computed {info['computed']} ({info['skipped']} already written) on {info['workers']} "
             f"workers in {info['wall_s']:.1f} s. Table: <code>{html.escape(str(info['out']))}</code></p>"]
    parts.append("<h2>Per failed joint</h2>" + _table(
        ["joint", "done", "infeasible", "error", "lock angle range (deg)", "mean time per row (s)"],
        _per_joint(df, info["joints"])))
    if (df["status"] != "done").any():
        parts.append("<h2>Why rows are not done</h2>" + _table(
            ["rows", "reason (numbers shown as #)"], _reasons(df)))
    parts.append("<h2>Heat maps</h2>" + "".join(plot_html(f) for f in figs))
    parts.append("".join(f"<figure><img src='{html.escape(n)}' alt='{html.escape(c)}'>"
                         f"<figcaption>{html.escape(c)}</figcaption></figure>" for n, c in pngs))
    parts.append("<h2>Options</h2>" + _table(["option", "value"], [[k, v] for k, v in opts.row_options().items()]))
    scripts = ""
    if figs:
        scripts = f"<script src='{html.escape(files.plotly_js())}' charset='utf-8'></script><script>{LOADER}</script>"
    page = (f"<!doctype html><html lang='en'><head><meta charset='utf-8'><title>freeswing atlas — "
            f"{html.escape(title)}</title><style>{CSS}</style></head><body>{''.join(parts)}{scripts}</body></html>\n")
    files.text("report.html", page)
    return files.written
