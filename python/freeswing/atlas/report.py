"""The atlas's report: the heat maps (PNG) and one self-contained HTML page with the counts per
joint, the reasons rows are infeasible, and the options the table was made with."""
from __future__ import annotations

import html
from pathlib import Path

from ..io import atomic_write

FIGURES = (("atlas_status_volume.png", "Status and degraded-workspace volume, failed joint × mission time"),
           ("atlas_lock_angle.png", "Chosen lock angle, failed joint × mission time"))


def _table(header, rows) -> str:
    h = "".join(f"<th>{html.escape(str(x))}</th>" for x in header)
    b = "".join("<tr>" + "".join(f"<td>{html.escape(str(x))}</td>" for x in r) + "</tr>" for r in rows)
    return f"<table><tr>{h}</tr>{b}</table>"


def write_report(df, folder, info: dict, opts) -> Path:
    """Write the figures and report.html into ``folder``; returns the page's path."""
    from ..plots.atlas import plot_lock_angle, plot_status_volume

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    title = f"{info['robot']}, {Path(opts.mission).name}"
    if len(df):
        plot_status_volume(df, folder / FIGURES[0][0], title)
        plot_lock_angle(df, folder / FIGURES[1][0], title)
    parts = [f"<h1>Fault-tolerance atlas: {html.escape(title)}</h1>",
             f"<p>{len(df)} rows: {len(set(df['t_s']))} states × {len(info['joints'])} failed joints; "
             f"computed {info['computed']} ({info['skipped']} already written) on {info['workers']} "
             f"workers in {info['wall_s']:.1f} s. Table: <code>{html.escape(str(info['out']))}</code></p>"]
    rows = []
    for j in info["joints"]:
        d = df[df["failed_joint"] == j]
        vc = d["status"].value_counts()
        rows.append([j, *(int(vc.get(s, 0)) for s in ("done", "infeasible", "error")),
                     f"{d['best_angle_deg'].min():.1f} … {d['best_angle_deg'].max():.1f}" if d["best_angle_deg"].notna().any() else "–",
                     f"{d['time_s'].mean():.2f}" if len(d) else "–"])
    parts.append("<h2>Per failed joint</h2>" + _table(
        ["joint", "done", "infeasible", "error", "lock angle range (deg)", "mean time per row (s)"], rows))
    bad = df[df["status"] != "done"]
    if len(bad):
        # Messages carry numbers of their state; group by the text before the first number.
        import re

        key = bad["message"].map(lambda m: re.split(r"[-+]?\d", m, maxsplit=1)[0].strip() or m)
        top = key.value_counts().head(12)
        parts.append("<h2>Why rows are not done</h2>" + _table(
            ["rows", "reason (first example's text up to its first number)"], [[int(n), k] for k, n in top.items()]))
    for f, cap in FIGURES:
        if (folder / f).exists():
            parts.append(f"<figure><img src='{html.escape(f)}' alt='{html.escape(cap)}'>"
                         f"<figcaption>{html.escape(cap)}</figcaption></figure>")
    parts.append("<h2>Options</h2>" + _table(["option", "value"], [[k, v] for k, v in opts.row_options().items()]))
    css = ("body{font-family:sans-serif;max-width:1200px;margin:2em auto;color:#222}"
           "table{border-collapse:collapse;margin:.5em 0}th,td{border:1px solid #ccc;padding:3px 8px;text-align:left}"
           "th{background:#f4f4f4;font-weight:normal;color:#555}img{max-width:100%;border:1px solid #ddd}"
           "figure{margin:1.5em 0}figcaption{color:#555;font-size:90%}")
    page = (f"<!doctype html><html><head><meta charset='utf-8'><title>freeswing atlas</title>"
            f"<style>{css}</style></head><body>{''.join(parts)}</body></html>\n")
    path = folder / "report.html"
    atomic_write(path, lambda tmp: Path(tmp).write_text(page, encoding="utf-8"))
    return path
