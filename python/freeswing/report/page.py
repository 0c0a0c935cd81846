"""The report page: the run's key numbers by stage, its interactive figures (plotly.js, loaded
from the file beside the page: no network) and its static PNG figures."""
from __future__ import annotations

import html

from .encode import figure_json

CSS = """
body{font-family:Helvetica,Arial,sans-serif;max-width:1200px;margin:1.5em auto;padding:0 1em;color:#222}
h1{font-size:1.6em;margin-bottom:.2em}h2{margin-top:1.8em;border-bottom:1px solid #ddd;padding-bottom:.2em}
table{border-collapse:collapse;margin:.5em 0}th,td{border:1px solid #ccc;padding:4px 8px;text-align:left;vertical-align:top}
th{background:#f4f4f4;font-weight:normal;color:#555}img{max-width:100%;border:1px solid #ddd}
figure{margin:1.2em 0}figcaption{color:#555;font-size:90%;margin-top:.3em}
.fs-plot{width:100%;min-height:200px;border:1px solid #eee}
details{margin:1em 0}summary{cursor:pointer;color:#1f5fa8}
.fs-missing{background:#fff3cd;border:1px solid #e0c36a;padding:.6em 1em}
nav a{margin-right:1em}
"""

# Renders every figure once plotly.js is there; window.freeswingReport tells a test (or a
# curious user) how many rendered and what failed.
LOADER = """
(function(){
  var nodes = document.querySelectorAll('.fs-plot');
  var st = window.freeswingReport = {total: nodes.length, rendered: 0, errors: [], done: false};
  function finish(){ if (st.rendered + st.errors.length === st.total) st.done = true; }
  if (typeof Plotly === 'undefined') {
    var p = document.createElement('p'); p.className = 'fs-missing';
    p.textContent = 'The interactive figures need plotly.min.js beside this page (the folder the report was written to).';
    document.body.insertBefore(p, document.body.firstChild);
    st.errors.push('plotly.min.js not loaded'); st.done = true; return;
  }
  if (!nodes.length) st.done = true;
  nodes.forEach(function(div){
    var spec;
    try { spec = JSON.parse(document.getElementById(div.id + '-spec').textContent); }
    catch (e) { st.errors.push(div.id + ': ' + e); console.error(e); finish(); return; }
    Plotly.newPlot(div, spec.data, spec.layout, {responsive: true, displaylogo: false, scrollZoom: true})
      .then(function(gd){ return spec.frames ? Plotly.addFrames(gd, spec.frames) : gd; })
      .then(function(){ div.setAttribute('data-rendered', '1'); st.rendered++; finish(); },
            function(e){ st.errors.push(div.id + ': ' + e); console.error(e); finish(); });
  });
})();
"""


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


def plot_html(fig) -> str:
    """An interactive figure as HTML: its div, its spec (JSON) and its caption."""
    did = f"fig-{html.escape(fig.key)}"
    return (f"<figure><div class='fs-plot' id='{did}'></div>"
            f"<script type='application/json' id='{did}-spec'>{figure_json(fig.spec)}</script>"
            f"<figcaption>{html.escape(fig.caption)}</figcaption></figure>")


def _images(images, open_: bool) -> str:
    if not images:
        return ""
    body = "".join(f"<figure><img src='{html.escape(f)}' alt='{html.escape(c)}' loading='lazy'>"
                   f"<figcaption>{html.escape(c)}</figcaption></figure>" for c, f in images)
    if open_:
        return body
    return f"<details><summary>Static figures (PNG, {len(images)})</summary>{body}</details>"


def _lock_rows(la):
    """la: the summary's lock_angle (or the view of the typed result's, report/view.py)."""
    return [
        ("sets A / B / C", f"{la.get('set_a_count')} / {la.get('set_b_count')} / {la.get('set_c_count')} "
                           "(paper: 2384 / 119 / 79)"),
        ("best locked angle", f"{_fmt(la.get('best_angle_deg'), 2)}° (paper: 92°)"),
        ("configuration", ", ".join(f"{x:.2f}" for x in (la.get("best_configuration_deg") or [])) + " °"),
        ("indices w / κ / s", " / ".join(_fmt((la.get("best_indices") or {}).get(k)) for k in
                                          ("manipulability", "condition_number", "min_singular_value"))),
        ("Monte Carlo samples per angle", _fmt(la.get("samples"))),
    ] + _reach_rows(la) + _choice_rows(la.get("choice"))


def _reach_rows(la):
    """The candidate angles outside the adjustment's reachable bands (when bands were given)."""
    if not (la.get("choice") or {}).get("reachable_bands_given"):
        return []
    out = [c["angle_deg"] for c in la.get("candidates", []) if not c.get("reachable", True)]
    note = " — no reachable angle tied: the chosen one is unreachable" if la["choice"].get("chose_unreachable") else ""
    return [("unreachable angles (outside the reachable bands)",
             (", ".join(f"{a:g}°" for a in out) or "none") + note)]


def _choice_rows(ch):
    """The configuration chosen by the rule and the runner-up the other rule would take."""
    if not ch:
        return []

    from ..lock_angle import sig3

    def one(c):
        return (f"{_fmt(c.get('angle_deg'), 2)}°: joint motion {_fmt(c.get('motion_deg'), 1)}°, IKPI "
                f"{_fmt(c.get('ikpi'))}, volume {sig3(c.get('volume_m3'))} m³")

    rule = html.escape(str(ch.get("rule", "")))
    other = "ikpi" if rule == "nearest" else "nearest"
    rows = [(f"chosen ({rule})", one(ch["winner"]))] if ch.get("winner") else []
    if ch.get("other_rule"):
        rows.append((f"runner-up ({other} first)", one(ch["other_rule"])))
    if ch.get("pareto"):
        rows.append((f"Pareto set ({len(ch['pareto'])}: volume, IKPI, motion, time)",
                     "<br>".join(one(m) + f", {_fmt(m.get('time_s'), 1)} s"
                                 + ("" if m.get("reachable", True) else " (unreachable)") for m in ch["pareto"])))
    return rows


def _adjust_rows(ad):
    return [
        ("controller", f"{html.escape(str(ad.get('controller', '')))} (ω<sub>n</sub> = {_fmt(ad.get('omega_n'))} rad/s, "
                       f"ζ = {_fmt(ad.get('zeta'))}, friction μ = {_fmt(ad.get('friction'))} N·m·s/rad)"),
        ("active joint, axes", f"{_fmt(ad.get('active_joint'))}, {_fmt(ad.get('axis_relation'))}"),
        ("passive joint", f"settles at {_fmt(ad.get('passive_final_deg'))}° after {_fmt(ad.get('passive_settle_time_s'), 1)} s "
                          "(paper: 92° after 35 s)"),
        ("active joint", f"stops at {_fmt(ad.get('active_final_deg'))}° after {_fmt(ad.get('active_settle_time_s'), 1)} s "
                         "(paper: 19.94° after 8 s)"),
        ("peak active torque", f"{_fmt(ad.get('peak_active_torque_nm'), 1)} N·m"),
        _brake_row(ad.get("brake_hold") or {}),
        ("healthy stage", f"final error {_fmt(ad.get('stage2_final_error_deg'), 4)}°, end-effector back within "
                          f"{_fmt(ad.get('ee_position_error_m'), 6)} m"),
    ] + _stage_limit_rows(ad)


def _brake_row(b):
    """The failed joint's brake: the peak torque it holds once engaged, against its brake torque."""
    def nm(x):  # 4 significant digits: brakes range from a wrist's mN m to a boom's kN m
        return f"{x:.4g} N·m" if isinstance(x, (int, float)) else "–"
    need = f"peak {nm(b.get('peak_holding_torque_nm'))} ({_fmt(b.get('peak_stage'))} stage, t = {_fmt(b.get('peak_time_s'), 2)} s)"
    if b.get("brake_torque_nm") is None:
        return ("brake holding torque", need + "; no brake torque given (not checked)")
    return ("brake holding torque", need + f" of its {nm(b.get('brake_torque_nm'))} "
            f"({_fmt(b.get('brake_torque_source'))}): {_fmt(b.get('ratio'), 3)}")


def _stage_limit_rows(ad):
    """Per stage: duration, peak speed / acceleration / torque as ratios to the limits, and the
    end-effector's largest distance from its pose at failure."""
    rows = []
    for name, st in (("passive stage", ad.get("passive_stage")), ("healthy-joint motion", ad.get("healthy_stage"))):
        if not st:
            continue
        rows.append((name, f"{_fmt(st.get('duration_s'), 1)} s; peak speed {_fmt(st.get('peak_velocity_ratio'), 3)}, "
                           f"acceleration {_fmt(st.get('peak_acceleration_ratio'), 3)}, torque "
                           f"{_fmt(st.get('peak_torque_ratio'), 3)} of the limits; end-effector at most "
                           f"{_fmt(st.get('max_ee_excursion_m'), 3)} m from its pose at failure"))
    stop = (ad.get("passive_stage") or {}).get("limit_stop") or {}
    if stop.get("hits"):
        rows.append(("passive-joint limit stop", f"{_fmt(ad.get('failed_joint'))} reached its limit stop at "
                     f"{_fmt(stop.get('angle_deg'), 2)}° (first at t = {_fmt(stop.get('first_time_s'), 2)} s, "
                     f"{stop['hits']} contact(s))"))
    return rows


def _bands_table(bands, chosen) -> str:
    """Per active joint: the lock angles it can bring the failed joint to rest at (summary.json's
    reachable_bands), whether the chosen angle is among them, and the band's note."""
    if not bands:
        return ""
    head = "<tr><th>active joint</th><th>reachable lock angles</th><th>chosen angle inside</th><th>note</th></tr>"
    body = ""
    for b in bands:
        ivs = b.get("intervals_deg") or []
        text = ", ".join(f"[{lo:.2f}, {hi:.2f}]°" for lo, hi in ivs) or "none"
        inside = chosen is not None and any(lo - 1e-9 <= chosen <= hi + 1e-9 for lo, hi in ivs)
        body += (f"<tr><td>{_fmt(b.get('active_joint'))}</td><td>{text}</td><td>{_fmt(inside)}</td>"
                 f"<td>{_fmt(b.get('note') or '')}</td></tr>")
    return f"<table class='fs-bands'>{head}{body}</table>"


def _map_rows(mp):
    return [("mode", _fmt(mp.get("mode"))), ("cell", f"{_fmt(mp.get('cell'), 2)} m"),
            ("grid", " × ".join(map(str, mp.get("shape", [])))),
            ("reachable cells", f"{mp.get('reachable_cells')} of {mp.get('cells')}")]


def _task_rows(t):
    p = t.get("path", {})
    rows = [("start → goal", f"{[round(x, 2) for x in t['start']]} → {[round(x, 2) for x in t['goal']]} m"),
            (p.get("planner", "path"), f"found {_fmt(p.get('found'))}, length {_fmt(p.get('length_m'), 2)} m, "
             f"{len(p.get('waypoints', []))} waypoints, IKPI min {_fmt(p.get('min_ikpi'))} / mean {_fmt(p.get('mean_ikpi'))}, "
             f"cells below U_min {_fmt(p.get('cells_below_u_min'))}")]
    for c in t.get("compare", []):
        rows.append((c["planner"], f"found {_fmt(c.get('found'))}, length {_fmt(c.get('length_m'), 2)} m, IKPI min "
                     f"{_fmt(c.get('min_ikpi'))}, cells below U_min {_fmt(c.get('cells_below_u_min'))}"))
    tr = t.get("trajectory", {})
    rows.append(("joint trajectory", f"{_fmt(tr.get('ok'))}: {_fmt(tr.get('duration_s'), 1)} s, FK off the path ≤ "
                 f"{_fmt(tr.get('max_path_error_m'), 6)} m (tolerance {_fmt(tr.get('path_tolerance_m'), 4)} m), "
                 f"peak speed {_fmt(tr.get('max_velocity_ratio'), 2)} and acceleration "
                 f"{_fmt(tr.get('max_acceleration_ratio'), 2)} of the limits"))
    if "time_law_s" in tr:
        rows.append(("time law", f"time-optimal (TOPP-RA) {_fmt(tr.get('time_law_s'), 2)} s, flown "
                     f"{_fmt(tr.get('ratio_to_time_law'), 4)} × that; no rest-to-rest timing below "
                     f"{_fmt(tr.get('rest_to_rest_lower_bound_s'), 2)} s; corners: {_fmt(tr.get('corners'))}"))
    if t.get("message"):
        rows.append(("message", _fmt(t["message"])))
    return rows


def render_page(summary: dict, interactive=(), static=None, plotly_js: str | None = None) -> str:
    """The page's HTML. summary: summary.json, or the view of a typed TreatmentResult
    (report/view.py; the page is the same bytes either way, tests/python/report/test_page_typed.py);
    interactive: Interactive figures; static: section → [(caption, file)]; plotly_js: the plotly.js
    file name beside the page (needed when there are interactive figures)."""
    s, static = summary, static or {}
    by_section: dict = {}
    for f in interactive:
        by_section.setdefault(f.section, []).append(f)
    only_png = not interactive

    def figs(section):
        return "".join(plot_html(f) for f in by_section.get(section, [])) + _images(static.get(section), only_png)

    robot, failed, status, message = s.get("robot", ""), s.get("failed_joint"), s.get("status", ""), s.get("message", "")
    parts = [f"<h1>freeswing — {html.escape(str(s.get('scenario', '')))}</h1>",
             f"<p>Robot <b>{html.escape(str(robot))}</b>, failed joint <b>{_fmt(failed)}</b>; "
             f"status <b>{_fmt(status)}</b> {html.escape(str(message))}</p>"]
    nav = [("lock", "Locked angle"), ("adjust", "Adjustment"), ("arm", "Arm motion"), ("map", "Workspace")]
    nav += [(f"task-{t['name']}", f"Task {t['name']}") for t in s.get("tasks", [])]
    parts.append("<nav>" + "".join(f"<a href='#{html.escape(a)}'>{html.escape(b)}</a>" for a, b in nav) + "</nav>")
    la, ad, mp = s.get("lock_angle") or {}, s.get("adjustment") or {}, s.get("map") or {}
    parts.append("<h2 id='lock'>1. Optimal locked angle</h2>" + _table(_lock_rows(la)) + figs("lock"))
    if not ad and la.get("reachable_bands"):  # the study decided: the bands it was given
        parts.append("<h3>Reachable lock angles by active joint</h3>" + _bands_table(la["reachable_bands"], None))
    if ad:
        bands = _bands_table(ad.get("reachable_bands"), ad.get("target_deg"))
        parts.append("<h2 id='adjust'>2. Underactuated and healthy-joint adjustment</h2>" + _table(_adjust_rows(ad))
                     + ("<h3>Reachable lock angles by active joint</h3>" + bands if bands else "") + figs("adjust"))
    if by_section.get("arm"):
        parts.append("<h2 id='arm'>Arm motion: adjustment and trajectories</h2>" + figs("arm"))
    if mp:
        parts.append("<h2 id='map'>3. Degraded workspace with IKPI (DWWIKP)</h2>" + _table(_map_rows(mp)) + figs("map"))
    for t in s.get("tasks", []):
        parts.append(f"<h2 id='task-{html.escape(t['name'])}'>4. Task {html.escape(t['name'])}</h2>"
                     + _table(_task_rows(t)) + figs(f"task:{t['name']}"))
    # The computation's stages (the figures and this page are timed after it is written: see
    # stage_times_s.figures in summary.json).
    times = s.get("stage_times_s") or {}
    st = {k: v for k, v in times.items()
          if v is not None and k not in ("figures", "pipeline_python_call")}
    parts.append("<h2>Stage times</h2>" + _table([(k, f"{v:.3f} s") for k, v in st.items()])
                 + "<p>The figures and this page: <code>stage_times_s.figures</code> in summary.json.</p>")
    scripts = ""
    if interactive:
        if not plotly_js:
            raise ValueError("plotly_js: the page has interactive figures but no plotly.js file")
        scripts = f"<script src='{html.escape(plotly_js)}' charset='utf-8'></script><script>{LOADER}</script>"
    return (f"<!doctype html><html lang='en'><head><meta charset='utf-8'><title>freeswing report — "
            f"{html.escape(str(s.get('scenario', '')))}</title><meta name='viewport' content='width=device-width'>"
            f"<style>{CSS}</style></head><body>{''.join(parts)}{scripts}</body></html>\n")
