"""One self-contained HTML page for a treatment run: the key numbers and every figure."""
from __future__ import annotations

import html
import os
from pathlib import Path

from .io import atomic_write


def _fmt(x, nd=3):
    if x is None:
        return "–"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, float):
        return f"{x:.{nd}f}"
    return html.escape(str(x))


def _table(rows) -> str:
    body = "".join(f"<tr><th>{html.escape(k)}</th><td>{v}</td></tr>" for k, v in rows)
    return f"<table>{body}</table>"


def write_report(out_dir, summary: dict, figures: list[tuple[str, str]]) -> Path:
    """figures: (caption, file name inside out_dir)."""
    s = summary
    la = s.get("lock_angle", {})
    ad = s.get("adjustment", {})
    mp = s.get("map", {})
    parts = [f"<h1>freeswing — {html.escape(s.get('scenario', ''))}</h1>",
             f"<p>Robot <b>{html.escape(s.get('robot', ''))}</b>, failed joint <b>{s.get('failed_joint')}</b>; "
             f"status <b>{html.escape(s.get('status', ''))}</b> {html.escape(s.get('message', ''))}</p>"]
    parts.append("<h2>1. Optimal locked angle</h2>")
    ch = la.get("choice") or {}

    def member(m):
        if not m:
            return "–"
        return (f"{_fmt(m.get('angle_deg'), 1)}°: [{', '.join(f'{x:.2f}' for x in m.get('configuration_deg', []))}]°, "
                f"joint motion {_fmt(m.get('motion_deg'), 2)}°, IKPI {_fmt(m.get('ikpi'))}, volume "
                f"{_fmt(m.get('volume_m3'), 1)} m³")

    other = "IKPI first" if ch.get("rule") == "nearest" else "least joint motion first"
    parts.append(_table([
        ("sets A / B / C", f"{la.get('set_a_count')} / {la.get('set_b_count')} / {la.get('set_c_count')} "
                           "(paper: 2384 / 119 / 79)"),
        ("best locked angle", f"{_fmt(la.get('best_angle_deg'), 2)}° (paper: 92°)"),
        ("configuration", ", ".join(f"{x:.2f}" for x in (la.get("best_configuration_deg") or [])) + " °"),
        ("indices w / κ / s", " / ".join(_fmt((la.get("best_indices") or {}).get(k)) for k in
                                          ("manipulability", "condition_number", "min_singular_value"))),
        ("Monte Carlo samples per angle", la.get("samples")),
        (f"chosen ({html.escape(str(ch.get('rule', '')))})", member(ch.get("winner"))),
        (f"the other rule would take ({other})", member(ch.get("other_rule"))),
    ]))
    if ad:
        parts.append("<h2>2. Underactuated and healthy-joint adjustment</h2>")
        parts.append(_table([
            ("controller", f"{html.escape(ad.get('controller', ''))} (ω<sub>n</sub> = {_fmt(ad.get('omega_n'))} rad/s, "
                           f"ζ = {_fmt(ad.get('zeta'))}, friction μ = {_fmt(ad.get('friction'))} N·m·s/rad)"),
            ("active joint, axes", f"{ad.get('active_joint')}, {ad.get('axis_relation')}"),
            ("passive joint", f"settles at {_fmt(ad.get('passive_final_deg'))}° after {_fmt(ad.get('passive_settle_time_s'), 1)} s "
                              "(paper: 92° after 35 s)"),
            ("active joint", f"stops at {_fmt(ad.get('active_final_deg'))}° after {_fmt(ad.get('active_settle_time_s'), 1)} s "
                             "(paper: 19.94° after 8 s)"),
            ("peak active torque", f"{_fmt(ad.get('peak_active_torque_nm'), 1)} N·m"),
            ("active joint against its limits", "peak speed {} and acceleration {} of the limits".format(
                _fmt((ad.get("passive_stage") or {}).get("peak_velocity_ratio"), 2),
                _fmt((ad.get("passive_stage") or {}).get("peak_acceleration_ratio"), 2))),
            ("limit stop", "none" if not ((ad.get("passive_stage") or {}).get("limit_stop") or {}).get("hits") else
             f"{ad['failed_joint']} hit its stop at {_fmt(ad['passive_stage']['limit_stop']['angle_deg'], 2)}°"),
            ("healthy stage", "synchronised motion of {} s (joint motion {}°), peak speed {} / acceleration {} / "
                              "torque {} of the limits; final error {}°, end-effector back within {} m".format(
                _fmt((ad.get("healthy_stage") or {}).get("duration_s"), 1),
                _fmt((ad.get("healthy_stage") or {}).get("motion_norm_deg"), 2),
                _fmt((ad.get("healthy_stage") or {}).get("peak_velocity_ratio"), 2),
                _fmt((ad.get("healthy_stage") or {}).get("peak_acceleration_ratio"), 2),
                _fmt((ad.get("healthy_stage") or {}).get("peak_torque_ratio"), 2),
                _fmt(ad.get("stage2_final_error_deg"), 4), _fmt(ad.get("ee_position_error_m"), 6))),
            ("end-effector excursion from the pose at failure",
             f"≤ {_fmt(ad.get('passive_max_ee_excursion_m'), 3)} m (passive stage), "
             f"≤ {_fmt(ad.get('healthy_max_ee_excursion_m'), 3)} m (healthy-joint stage)"),
        ]))
    if mp:
        parts.append("<h2>3. Degraded workspace with IKPI (DWWIKP)</h2>")
        parts.append(_table([
            ("mode", mp.get("mode")), ("cell", f"{_fmt(mp.get('cell'), 2)} m"),
            ("grid", " × ".join(map(str, mp.get("shape", [])))),
            ("reachable cells", f"{mp.get('reachable_cells')} of {mp.get('cells')}"),
        ]))
    for t in s.get("tasks", []):
        p = t.get("path", {})
        rows = [("start → goal", f"{[round(x, 2) for x in t['start']]} → {[round(x, 2) for x in t['goal']]} m"),
                (p.get("planner", "path"), f"found {_fmt(p.get('found'))}, length {_fmt(p.get('length_m'), 2)} m, "
                 f"{len(p.get('waypoints', []))} waypoints, IKPI min {_fmt(p.get('min_ikpi'))} / mean {_fmt(p.get('mean_ikpi'))}, "
                 f"cells below U_min {p.get('cells_below_u_min')}")]
        for c in t.get("compare", []):
            rows.append((c["planner"], f"found {_fmt(c.get('found'))}, length {_fmt(c.get('length_m'), 2)} m, IKPI min "
                         f"{_fmt(c.get('min_ikpi'))}, cells below U_min {c.get('cells_below_u_min')}"))
        tr = t.get("trajectory", {})
        rows.append(("joint trajectory", f"{_fmt(tr.get('ok'))}: {_fmt(tr.get('duration_s'), 1)} s, FK off the path ≤ "
                     f"{_fmt(tr.get('max_path_error_m'), 6)} m (tolerance {_fmt(tr.get('path_tolerance_m'), 4)} m), "
                     f"peak speed {_fmt(tr.get('max_velocity_ratio'), 2)}, acceleration "
                     f"{_fmt(tr.get('max_acceleration_ratio'), 2)} and torque "
                     f"{_fmt(tr.get('max_torque_ratio'), 2)} of the limits"))
        parts.append(f"<h2>4. Task {html.escape(t['name'])}</h2>" + _table(rows))
    st = s.get("stage_times_s", {})
    parts.append("<h2>Stage times</h2>" + _table([(k, f"{v:.3f} s") for k, v in st.items()]))
    parts.append("<h2>Figures</h2>")
    for cap, f in figures:
        parts.append(f"<figure><img src='{html.escape(f)}' alt='{html.escape(cap)}'>"
                     f"<figcaption>{html.escape(cap)}</figcaption></figure>")
    css = ("body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}"
           "table{border-collapse:collapse;margin:.5em 0}th,td{border:1px solid #ccc;padding:4px 8px;text-align:left}"
           "th{background:#f4f4f4;font-weight:normal;color:#555}img{max-width:100%;border:1px solid #ddd}"
           "figure{margin:1.5em 0}figcaption{color:#555;font-size:90%}")
    page = (f"<!doctype html><html><head><meta charset='utf-8'><title>freeswing report</title>"
            f"<style>{css}</style></head><body>{''.join(parts)}</body></html>\n")
    path = Path(out_dir) / "report.html"

    def w(tmp):
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(page)

    return atomic_write(path, w)
