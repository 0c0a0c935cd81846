"""The report page: the run's key numbers by stage, its interactive figures (plotly.js, loaded
from the file beside the page: no network) and its static PNG figures."""
from __future__ import annotations

import html
import math

from ..io import DEG_PER_RAD as DEG, as_read_back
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
    // The div holds the figure's height: plotly.js 4 sizes a responsive figure from its
    // container on every redraw, and an empty div would shrink it to 200 px at the first restyle.
    if (spec.layout && spec.layout.height) div.style.height = spec.layout.height + 'px';
    Plotly.newPlot(div, spec.data, spec.layout, {responsive: true, displaylogo: false, scrollZoom: true})
      .then(function(gd){ return spec.frames ? Plotly.addFrames(gd, spec.frames) : gd; })
      .then(function(){ div.setAttribute('data-rendered', '1'); st.rendered++; finish(); },
            function(e){ st.errors.push(div.id + ': ' + e); console.error(e); finish(); });
  });
})();
"""


def _fmt(x, nd=3):
    """A number as the page prints it: a non-finite one as "–", an integral one without decimals
    (as summary.json writes it: 94.0 is "94"), the rest with nd decimals."""
    x = as_read_back(x)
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


def _lock_rows(L, bands):
    """L: the LockAngleResult; bands: the healthy joints' reachable bands it was given."""
    ok = L.ok
    ix = L.set_a[L.best_configuration_index].indices if ok else None
    return [
        ("sets A / B / C", f"{L.set_a_count} / {L.set_b_count} / {L.set_c_count} (paper: 2384 / 119 / 79)"),
        ("best locked angle", f"{_fmt(L.best_angle_deg if ok else None, 2)}° (paper: 92°)"),
        ("configuration", ", ".join(f"{x:.2f}" for x in (L.best_configuration_deg if ok else [])) + " °"),
        ("indices w / κ / s", " / ".join(_fmt(getattr(ix, k) if ix else None) for k in
                                          ("manipulability", "condition_number", "min_singular_value"))),
        ("Monte Carlo samples per angle", _fmt(L.samples)),
    ] + (_reach_rows(L) + _choice_rows(L) if ok else [])


def _reach_rows(L):
    """The candidate angles outside the adjustment's reachable bands (when bands were given)."""
    if not L.reachable_bands_given:
        return []
    out = [c.angle_deg for c in L.candidates if not c.reachable]
    note = " — no reachable angle tied: the chosen one is unreachable" if L.chose_unreachable else ""
    return [("unreachable angles (outside the reachable bands)",
             (", ".join(f"{a:g}°" for a in out) or "none") + note)]


def _choice_rows(L):
    """The configuration chosen by the rule and the runner-up the other rule would take."""
    from ..lock_angle import member, sig3

    def one(m):
        return (f"{_fmt(m.angle_deg, 2)}°: joint motion {_fmt(m.motion_deg, 1)}°, IKPI {_fmt(m.ikpi)}, volume "
                f"{sig3(as_read_back(m.volume_m3))} m³")

    rule = html.escape(L.choose)
    other = "ikpi" if rule == "nearest" else "nearest"
    rows = [(f"chosen ({rule})", one(member(L, L.best_configuration_index))),
            (f"runner-up ({other} first)", one(member(L, L.other_rule_configuration_index)))]
    pareto = [member(L, i) for i in L.pareto]
    if pareto:
        rows.append((f"Pareto set ({len(pareto)}: volume, IKPI, motion, time)",
                     "<br>".join(one(m) + f", {_fmt(m.time_s, 1)} s" + ("" if m.reachable else " (unreachable)")
                                 for m in pareto)))
    return rows


def _ratio(x, limit):
    return x / limit if limit > 0 else math.nan


def _adjust_rows(a):
    """a: the AdjustmentResult."""
    P, H, g = a.passive, a.healthy, a.passive_options.gains
    return [
        ("controller", f"{html.escape(P.controller)} (ω<sub>n</sub> = {_fmt(g.omega_n)} rad/s, "
                       f"ζ = {_fmt(g.zeta)}, friction μ = {_fmt(P.friction)} N·m·s/rad)"),
        ("active joint, axes", f"{_fmt(a.active_joint)}, {_fmt(a.axis_relation)}"),
        ("passive joint", f"settles at {_fmt(P.passive_final * DEG)}° after {_fmt(P.passive_settle_time, 1)} s "
                          "(paper: 92° after 35 s)"),
        ("active joint", f"stops at {_fmt(P.active_final * DEG)}° after {_fmt(P.active_settle_time, 1)} s "
                         "(paper: 19.94° after 8 s)"),
        ("peak active torque", f"{_fmt(P.peak_torque, 1)} N·m"),
        _brake_row(a),
        ("healthy stage", f"final error {_fmt(H.final_error * DEG if a.healthy_done else None, 4)}°, end-effector "
                          f"back within {_fmt(a.ee_position_error, 6)} m"),
    ] + _stage_limit_rows(a)


def _brake_row(a):
    """The failed joint's brake: the peak torque it holds once engaged, against its brake torque."""
    def nm(x):  # 4 significant digits: brakes range from a wrist's mN m to a boom's kN m
        return f"{x:.4g} N·m" if math.isfinite(x) else "–"
    need = (f"peak {nm(a.peak_holding_torque)} ({_fmt(a.peak_holding_stage)} stage, "
            f"t = {_fmt(a.peak_holding_time, 2)} s)")
    if not a.brake_torque > 0:
        return ("brake holding torque", need + "; no brake torque given (not checked)")
    return ("brake holding torque", need + f" of its {nm(a.brake_torque)} "
            f"({_fmt(a.brake_torque_source)}): {_fmt(a.holding_torque_ratio, 3)}")


def _stage_limit_rows(a):
    """Per stage: duration, peak speed / acceleration / torque as ratios to the limits, and the
    end-effector's largest distance from its pose at failure."""
    P, H, lim = a.passive, a.healthy, a.passive.limits
    stages = [("passive stage", (P.t_end, _ratio(P.peak_active_speed, lim.velocity),
                                 _ratio(P.peak_active_acceleration, lim.acceleration), _ratio(P.peak_torque, lim.torque),
                                 a.passive_max_ee_excursion))]
    if a.healthy_done:
        stages.append(("healthy-joint motion", (H.duration, H.peak_velocity_ratio, H.peak_acceleration_ratio,
                                                H.peak_torque_ratio, H.max_ee_excursion)))
    rows = [(name, f"{_fmt(d, 1)} s; peak speed {_fmt(v, 3)}, acceleration {_fmt(ac, 3)}, torque {_fmt(tq, 3)} of the "
                   f"limits; end-effector at most {_fmt(ex, 3)} m from its pose at failure")
            for name, (d, v, ac, tq, ex) in stages]
    if P.stop_hits:
        rows.append(("passive-joint limit stop", f"{_fmt(a.failed_joint)} reached its limit stop at "
                     f"{_fmt(P.stop_angle * DEG, 2)}° (first at t = {_fmt(P.first_stop_time, 2)} s, "
                     f"{P.stop_hits} contact(s))"))
    return rows


def _bands_table(bands, chosen) -> str:
    """Per active joint: the lock angles it can bring the failed joint to rest at (ActiveJointBands),
    whether the chosen angle (deg, or None) is among them, and the band's note."""
    if not bands:
        return ""
    head = "<tr><th>active joint</th><th>reachable lock angles</th><th>chosen angle inside</th><th>note</th></tr>"
    body = ""
    for b in bands:
        ivs = [(lo * DEG, hi * DEG) for lo, hi in b.intervals]
        text = ", ".join(f"[{lo:.2f}, {hi:.2f}]°" for lo, hi in ivs) or "none"
        inside = chosen is not None and any(lo - 1e-9 <= chosen <= hi + 1e-9 for lo, hi in ivs)
        body += (f"<tr><td>{_fmt(b.active_joint)}</td><td>{text}</td><td>{_fmt(inside)}</td>"
                 f"<td>{_fmt(b.note or '')}</td></tr>")
    return f"<table class='fs-bands'>{head}{body}</table>"


def _map_rows(m):
    g = m.grid
    return [("mode", _fmt(m.mode)), ("cell", f"{_fmt(g.cell, 2)} m"), ("grid", " × ".join(map(str, g.shape))),
            ("reachable cells", f"{m.reachable_cells} of {g.size}")]


def _plan_text(p, waypoints: bool) -> str:
    return (f"found {_fmt(p.found)}, length {_fmt(p.length_m, 2)} m, "
            + (f"{len(p.waypoints)} waypoints, IKPI min {_fmt(p.min_ikpi)} / mean {_fmt(p.mean_ikpi)}, " if waypoints
               else f"IKPI min {_fmt(p.min_ikpi)}, ")
            + f"cells below U_min {_fmt(p.cells_below_u_min)}")


def _task_rows(t):
    """t: a TaskResult."""
    def at(v):
        return [round(x, 2) for x in as_read_back(v)]

    x = t.trajectory
    law = x.time_law_duration
    rows = [("start → goal", f"{at(t.start)} → {at(t.goal)} m"), (t.main.planner, _plan_text(t.main, True))]
    rows += [(c.planner, _plan_text(c, False)) for c in t.compare]
    rows.append(("joint trajectory", f"{_fmt(x.ok)}: {_fmt(x.duration, 1)} s, FK off the path ≤ "
                 f"{_fmt(x.max_path_error, 6)} m (tolerance {_fmt(x.options.path_tolerance, 4)} m), "
                 f"peak speed {_fmt(x.max_velocity_ratio, 2)} and acceleration "
                 f"{_fmt(x.max_acceleration_ratio, 2)} of the limits"))
    rows.append(("time law", f"time-optimal (TOPP-RA) {_fmt(law, 2)} s, flown "
                 f"{_fmt(x.duration / law if law > 0 else 1.0, 4)} × that; no rest-to-rest timing below "
                 f"{_fmt(x.lower_bound, 2)} s; corners: {'blend' if x.corners_blended else 'stop'}"))
    if t.message:
        rows.append(("message", _fmt(t.message)))
    return rows


def has_adjustment(r) -> bool:
    """The run reached the adjustment (as the serialiser decides whether to write it)."""
    return bool(r.lock.ok and r.adjustment.passive.controller)


def stage_times(r) -> dict:
    """{stage: s} of the pipeline's stages and their total (summary.json's stage_times_s without
    the times measured outside the pipeline)."""
    times = dict(r.stage_times)
    times["total"] = sum(t for _, t in r.stage_times)  # in the serialiser's order
    return times


def render_page(r, interactive=(), static=None, plotly_js: str | None = None) -> str:
    """The page's HTML. r: the run's TreatmentResult (a run just made, or summary.json read back
    by fs.read_summary: the same bytes either way, tests/python/report/test_page_typed.py);
    interactive: Interactive figures; static: section → [(caption, file)]; plotly_js: the plotly.js
    file name beside the page (needed when there are interactive figures)."""
    static = static or {}
    by_section: dict = {}
    for f in interactive:
        by_section.setdefault(f.section, []).append(f)
    only_png = not interactive

    def figs(section):
        return "".join(plot_html(f) for f in by_section.get(section, [])) + _images(static.get(section), only_png)

    name = html.escape(r.scenario_name)
    parts = [f"<h1>freeswing — {name}</h1>",
             f"<p>Robot <b>{html.escape(r.robot_name)}</b>, failed joint <b>{_fmt(r.failed_joint)}</b>; "
             f"status <b>{_fmt(r.outcome.name)}</b> {html.escape(r.message)}</p>"]
    nav = [("lock", "Locked angle"), ("adjust", "Adjustment"), ("arm", "Arm motion"), ("map", "Workspace")]
    nav += [(f"task-{t.name}", f"Task {t.name}") for t in r.tasks]
    parts.append("<nav>" + "".join(f"<a href='#{html.escape(a)}'>{html.escape(b)}</a>" for a, b in nav) + "</nav>")
    a, bands = r.adjustment, r.adjustment.bands
    parts.append("<h2 id='lock'>1. Optimal locked angle</h2>" + _table(_lock_rows(r.lock, bands)) + figs("lock"))
    if not has_adjustment(r) and bands:  # the study decided: the bands it was given
        parts.append("<h3>Reachable lock angles by active joint</h3>" + _bands_table(bands, None))
    if has_adjustment(r):
        table = _bands_table(bands, a.target * DEG)
        parts.append("<h2 id='adjust'>2. Underactuated and healthy-joint adjustment</h2>" + _table(_adjust_rows(a))
                     + ("<h3>Reachable lock angles by active joint</h3>" + table if table else "") + figs("adjust"))
    if by_section.get("arm"):
        parts.append("<h2 id='arm'>Arm motion: adjustment and trajectories</h2>" + figs("arm"))
    if r.map.grid.size > 0:
        parts.append("<h2 id='map'>3. Degraded workspace with IKPI (DWWIKP)</h2>" + _table(_map_rows(r.map)) + figs("map"))
    for t in r.tasks:
        parts.append(f"<h2 id='task-{html.escape(t.name)}'>4. Task {html.escape(t.name)}</h2>"
                     + _table(_task_rows(t)) + figs(f"task:{t.name}"))
    # The computation's stages (the figures and this page are timed after it is written: see
    # stage_times_s.figures in summary.json).
    st = {k: v for k, v in stage_times(r).items() if math.isfinite(v)}
    parts.append("<h2>Stage times</h2>" + _table([(k, f"{v:.3f} s") for k, v in st.items()])
                 + "<p>The figures and this page: <code>stage_times_s.figures</code> in summary.json.</p>")
    scripts = ""
    if interactive:
        if not plotly_js:
            raise ValueError("plotly_js: the page has interactive figures but no plotly.js file")
        scripts = f"<script src='{html.escape(plotly_js)}' charset='utf-8'></script><script>{LOADER}</script>"
    return (f"<!doctype html><html lang='en'><head><meta charset='utf-8'><title>freeswing report — "
            f"{name}</title><meta name='viewport' content='width=device-width'>"
            f"<style>{CSS}</style></head><body>{''.join(parts)}{scripts}</body></html>\n")
