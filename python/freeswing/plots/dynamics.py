"""Figure of the adjustment, like the paper's Figs. 4 and 5: the active and passive joints during
the underactuated stage, the healthy joints, and the end-effector's distance from its pose at
failure over both stages."""
from __future__ import annotations

import math
import os
from typing import Any, Optional

import numpy as np

from ..io import DEG_PER_RAD as DEG
from .mpl import figure, margins, save


def _num(x: Optional[float], fmt: str = ".3f") -> str:
    return "n/a" if x is None or not math.isfinite(x) else format(x, fmt)


def _ratio(x, limit):
    return x / limit if limit > 0 else math.nan


def plot_adjustment(path: str | os.PathLike, a, stage1: dict[str, Any], stage2: dict[str, Any],
                    robot, passive_excursion=None) -> None:
    """Paper Fig. 4 (active and passive joints), Fig. 5 (healthy joints) and the end-effector
    distance from its pose at failure over both stages. ``a``: the AdjustmentResult (typed:
    ``freeswing.adjust``'s, a treatment's ``result.adjustment`` or one read back by
    fs.read_summary); ``stage1``: t, qa, qp (rad); ``stage2``: t, Q (rad), excursion (m);
    ``passive_excursion``: the stage-1 excursion (m) if known."""
    P, H, lim = a.passive, a.healthy, a.passive.limits
    k = robot.joint_index(a.failed_joint)
    fig = figure(figsize=(17, 4.5))
    ax1, ax2, ax3 = fig.subplots(1, 3)
    t1 = np.asarray(stage1["t"])
    ax1.plot(t1, np.degrees(stage1["qa"]), label=f"{a.active_joint} (active)")
    ax1.plot(t1, np.degrees(stage1["qp"]), label=f"{a.failed_joint} (passive)")
    ax1.axhline(a.target * DEG, color="gray", ls=":", lw=1)
    if math.isfinite(P.passive_settle_time):
        ax1.axvline(P.passive_settle_time, color="gray", ls="--", lw=1, label="brake")
    ax1.set_xlabel("time (s)")
    ax1.set_ylabel("joint angle (deg)")
    # Two-line titles: one line is wider than its panel and runs off the image's left edge.
    ax1.set_title(f"Fig. 4: passive-joint adjustment ({P.controller})\n{a.active_joint} peak "
                  f"{_num(_ratio(P.peak_active_speed, lim.velocity), '.2f')} / "
                  f"{_num(_ratio(P.peak_active_acceleration, lim.acceleration), '.2f')} "
                  "of its speed / acceleration limits", fontsize=9)
    ax1.legend(fontsize=8)
    t2 = np.asarray(stage2["t"])
    Q = np.asarray(stage2["Q"])
    for i in range(robot.n):
        if i != k and len(t2):
            ax2.plot(t2, np.degrees(Q[:, i]), label=robot.joint_names[i])
    done = a.healthy_done
    ax2.set_xlabel("time since the brake (s)")
    ax2.set_ylabel("joint angle (deg)")
    ax2.set_title(f"Fig. 5: healthy joints ({a.failed_joint} locked at {_num(P.passive_final * DEG, '.2f')}°)\n"
                  f"{_num(H.duration if done else None, '.1f')} s, peak "
                  f"{_num(H.peak_velocity_ratio if done else None, '.2f')} / "
                  f"{_num(H.peak_acceleration_ratio if done else None, '.2f')} of the limits", fontsize=9)
    ax2.legend(ncol=2, fontsize=8)
    t_end = float(t1[-1]) if len(t1) else 0.0
    if passive_excursion is not None:
        ax3.plot(t1, passive_excursion, color="tab:blue", label="passive stage")
    if len(t2):
        ax3.plot(t_end + t2, stage2["excursion"], color="tab:green", label="healthy-joint stage")
    if math.isfinite(a.max_ee_excursion):
        ax3.axhline(a.max_ee_excursion, color="tab:red", ls="--", lw=1, label="max_ee_excursion_m")
    ax3.set_xlabel("time since the failure (s)")
    ax3.set_ylabel("end-effector distance from its pose at failure (m)")
    ax3.set_title(f"end-effector excursion\n≤ {_num(a.passive_max_ee_excursion, '.2f')} m (passive), "
                  f"≤ {_num(H.max_ee_excursion if done else None, '.2f')} m (healthy)", fontsize=9)
    ax3.legend(fontsize=8)
    for a in (ax1, ax2, ax3):
        a.grid(alpha=0.3)
    margins(fig, left=0.75, right=0.2, bottom=0.55, top=0.6, wspace=0.85)  # not tight_layout: see margins
    save(fig, path, dpi=110)
