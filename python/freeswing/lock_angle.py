"""The optimal locked angle of the failed joint (docs/method.md §3, paper §2.2): the Python face
of the C++ study, and the paper's Fig. 3 (degraded-workspace volume against locked angle).

``lock_angle_study`` returns the C++ :class:`freeswing.LockAngleResult` (fields in radians;
``to_json()`` is the text ``freeswing lock-angle --json`` and summary.json carry)."""
from __future__ import annotations

import os
from typing import Any, NamedTuple, Optional

import numpy as np

from . import _core
from .arguments import check_samples, check_seed
from ._core import LockAngleOptions, LockAngleResult
from .plots.lock_angle import plot_lock_pareto
from .io import DEG_PER_RAD as DEG
from .plots.mpl import figure, margins, save

__all__ = ["LockAngleOptions", "LockAngleResult", "lock_angle_study", "plot_lock_angle", "plot_lock_pareto", "sig3"]


PAPER_THRESHOLDS = (100.0, 9.0, 0.85)  # w_min, kappa_max, s_min: the paper's, for its 17 m arm


def lock_angle_study(robot, failed_joint, pose=None, *, q=None, options: Optional[LockAngleOptions] = None,
                     progress=None, collision=None, **overrides: Any) -> LockAngleResult:
    """Run the lock-angle study. ``pose``: the (4, 4) end-effector pose to keep; or give ``q``, the
    configuration at failure (rad), whose FK is the pose.

    ``options``: a :class:`LockAngleOptions` (None: its defaults; radians and metres), e.g.
    ``LockAngleOptions(step=np.radians(5), range=np.radians((60, 120)), samples=20_000)``. Any
    keyword overrides the field of its name (None: not given), checked by the core: an unknown
    name is refused naming the known fields. The fields (docs/lock_angle.md):

    - ``step``, ``range``: the sweep (rad; ``range`` None: the joint's limits).
    - The set-B rule, selected by setting its parameter (as a scenario's ``lock_angle.thresholds``
      does; give one): ``margin`` (the default rule: every member of set A whose three indices
      are each within ``margin``, 0.5, of set A's best; suits any arm), ``top_fraction`` (the best
      fraction of set A on all three indices) or ``thresholds=(w_min, kappa_max, s_min)`` (the
      paper's absolute filter, ``PAPER_THRESHOLDS``); ``threshold_rule`` names it.
    - ``choose``: among the angles tied within noise and their set-B configurations,
      ``"nearest"`` (default) takes the least joint motion from ``q`` (its failed joint at each
      candidate angle; differences the short way within the limits), then the best IKPI;
      ``"ikpi"`` the best IKPI, then the least motion.
    - ``reachable_bands``: [(lo, hi)] rad, the angles the adjustment can bring the passive joint
      to rest at (empty: unknown); the candidates outside are marked and not chosen while a
      reachable angle ties.
    - ``samples`` and ``cell`` default to the arm's size (docs/defaults.md): cells of reach / 25
      and 10 samples per 3 cells of the common grid (400 000 on the reference arm); ``seeds``,
      ``seed``, ``converge``, ``converge_tol``, ``max_samples``, ``ik_multistart_seeds``, ...

    The run's context: ``progress`` (a callable(stage, fraction)) and ``collision``, a
    CollisionWorld of the robot (freeswing.collision): set-A configurations that collide are
    marked (``set_a[i].collides``) and never enter set B."""
    if pose is None and q is None:
        raise ValueError("pose: give the pose to keep, or q (the configuration at failure)")
    q_fail = np.zeros(robot.n) if q is None else np.asarray(q, float)
    if pose is None:
        pose = robot.fk(q_fail)
    kw: dict[str, Any] = {k: v for k, v in overrides.items() if v is not None}
    for name, cap in (("samples", "lock_samples"), ("seeds", "lock_seeds"), ("max_samples", "lock_samples")):
        if name in kw:
            kw[name] = check_samples(kw[name], name, cap)
    if "seed" in kw:
        kw["seed"] = check_seed(kw["seed"])
    rules = [k for k in ("thresholds", "top_fraction", "margin") if k in kw]
    if len(rules) > 1:  # each selects its rule: two would leave the last one's silently
        raise ValueError(f"thresholds: give one of thresholds (absolute), top_fraction or margin (relative), "
                         f"not {' and '.join(rules)}")
    return _core.lock_angle_study(robot, failed_joint, np.asarray(pose, float), q_fail, options,
                                  progress, collision, **kw)


def sig3(x) -> str:
    """A volume (or any magnitude) as printed: 3 significant digits, no exponent between 1e-4 and
    1e7 (5622.4 -> '5620', 0.0123456 -> '0.0123'); '–' for None or NaN."""
    if x is None or not np.isfinite(x):
        return "–"
    x = float(f"{float(x):.3g}")
    if x == 0 or not 1e-4 <= abs(x) < 1e7:
        return f"{x:.3g}"
    decimals = max(0, 2 - int(np.floor(np.log10(abs(x)))))
    return f"{x:.{decimals}f}"


class Member(NamedTuple):
    """A member of set A as the choice saw it (summary.json's winner / pareto / tied entries)."""
    angle_deg: float
    motion_deg: float
    ikpi: float
    volume_m3: float   # its angle's candidate's
    time_s: float
    reachable: bool    # its angle's candidate's
    pareto: bool


def member(L, i: int) -> Member:
    """Set A's member i of a LockAngleResult with its angle's volume and reach."""
    m = L.set_a[i]
    vol, reachable = float("nan"), True
    for c in L.candidates:
        if c.angle == L.angles[m.angle_index]:
            vol, reachable = c.volume, c.reachable
    return Member(L.angles_deg[m.angle_index], m.motion * DEG, m.ikpi, vol, m.time, reachable, m.pareto)


def tied_members(L) -> list:
    """The members at the tied angles (the choice's competitors), in set order."""
    return [member(L, i) for c in L.candidates if c.tied for i in c.configurations]


def plot_lock_angle(result, path: str | os.PathLike, robot_name: str = "") -> None:
    """The paper's Fig. 3: degraded-workspace volume against the locked angle, with the spread
    over seeds; a second panel shows the convergence of the best volume with samples.

    ``result``: a LockAngleResult (a study's, a treatment's ``result.lock``, or one read back by
    fs.read_summary)."""
    r = result
    conv = [(c.samples, c.best_volume, r.grid_deg(c.best_angle)) for c in r.convergence]
    cands = r.candidates
    ncol = 2 if len(conv) > 1 else 1
    fig = figure(figsize=(7.5 * ncol, 4.6))
    axes = fig.subplots(1, ncol, squeeze=False)
    ax = axes[0, 0]
    a = np.array([c.angle_deg for c in cands], float)
    v = np.array([c.volume for c in cands], float)
    s = np.array([c.volume_std if np.isfinite(c.volume_std) else 0.0 for c in cands], float)
    tied = np.array([bool(c.tied) for c in cands], bool)
    best = None
    if r.ok and len(a):
        best = int(np.argmin(np.abs(a - r.best_angle_deg)))
    # Break the line where set C has a gap (angles that failed the thresholds).
    gap = np.r_[False, np.diff(a) > 1.5 * np.min(np.diff(a))] if len(a) > 2 else np.zeros(len(a), bool)
    a, v, s = (np.insert(x, np.flatnonzero(gap), np.nan) for x in (a, v, s))
    tied = np.insert(tied, np.flatnonzero(gap), False)
    ax.fill_between(a, v - s, v + s, color="tab:blue", alpha=0.2, lw=0, label="±1 std over seeds")
    ax.plot(a, v, ".-", color="tab:blue", ms=4, lw=0.8, label="mean volume")
    if tied.any():
        ax.plot(a[tied], v[tied], "o", mfc="none", color="tab:orange", ms=7, label="tied within noise")
    if best is not None:
        b = cands[best]
        rule = r.choose
        ax.axvline(b.angle_deg, color="tab:red", ls="--", lw=1)
        ax.plot([b.angle_deg], [b.volume], "*", color="tab:red", ms=14,
                label=f"chosen {b.angle_deg:.0f}° ("
                      + ("least joint motion" if rule == "nearest" else "best IKPI") + " among tied)")
    ax.set_xlabel(f"locked angle of {r.failed_joint} (deg)")
    ax.set_ylabel("degraded workspace volume (m³)")
    who = f"{robot_name}, " if robot_name else ""
    ax.set_title(f"{who}{r.failed_joint} failed: set C = {r.set_c_count} angles, "
                 f"{r.samples} samples × {r.seeds} seeds", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower center")
    if ncol == 2:
        ax2 = axes[0, 1]
        ax2.semilogx([c[0] for c in conv], [c[1] for c in conv], "o-")
        for n, vol, deg in conv:
            ax2.annotate(f"{deg:.0f}°", (n, vol), textcoords="offset points", xytext=(4, -10), fontsize=8)
        ax2.set_xlabel("Monte Carlo samples per candidate")
        ax2.set_ylabel("best volume (m³)")
        ax2.set_title("convergence of the leading candidate", fontsize=10)
        ax2.grid(alpha=0.3, which="both")
    margins(fig, left=0.8, right=0.2, top=0.35, wspace=0.85)
    save(fig, path, dpi=110)
