"""The optimal locked angle of the failed joint (SPEC §3, paper §2.2): Python face of the C++
study, with JSON output and the paper's Fig. 3 (degraded-workspace volume against locked angle)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _core
from .arguments import check_samples, check_seed


@dataclass
class LockAngleResult:
    raw: dict
    robot_name: str

    def __getattr__(self, k):
        try:
            return self.raw[k]
        except KeyError:
            raise AttributeError(k) from None

    @property
    def best_angle_deg(self) -> float:
        return float(np.degrees(self.raw["best_angle"]))

    @property
    def best_configuration_deg(self) -> list:
        return np.degrees(self.raw["best_configuration"]).tolist()

    def choice(self) -> dict | None:
        """The chosen configuration and the one the other rule would choose, with the trade-off:
        joint motion (deg) from the configuration it is measured from, IKPI and volume."""
        r = self.raw
        if not r["ok"]:
            return None
        A = r["set_a"]

        def member(i):
            a = r["angles"][int(A["angle_index"][i])]
            vol = next(c["volume_m3"] for c in r["candidates"] if c["angle"] == a)
            return {"angle_deg": float(np.degrees(a)), "configuration_deg": np.degrees(A["q"][i]).tolist(),
                    "motion_deg": float(np.degrees(A["motion"][i])), "ikpi": float(A["ikpi"][i]),
                    "volume_m3": float(vol)}

        return {"rule": r["choose"], "motion_from_deg": np.degrees(r["motion_from"]).tolist(),
                "winner": member(r["best_configuration_index"]),
                "other_rule": member(r["other_rule_configuration_index"])}

    def to_json(self) -> dict:
        r = self.raw
        out = {
            "ok": r["ok"],
            "message": r["message"],
            "robot": self.robot_name,
            "failed_joint": r["failed_joint"],
            "best_angle_deg": self.best_angle_deg if r["ok"] else None,
            "best_configuration_deg": self.best_configuration_deg if r["ok"] else None,
            "best_indices": r.get("best_indices"),
            "choice": self.choice(),
            "set_a_count": r["set_a_count"],
            "set_b_count": r["set_b_count"],
            "set_c_count": r["set_c_count"],
            "set_a_colliding": r["set_a_colliding"],
            "set_b_colliding": r["set_b_colliding"],
            "thresholds": r["thresholds"],
            "candidates": [
                {"angle_deg": float(np.degrees(c["angle"])), "volume_m3": c["volume_m3"],
                 "volume_std_m3": c["volume_std_m3"], "volumes_m3": c["volumes_m3"],
                 "b_configurations": len(c["configurations"]), "tied": c["tied"],
                 "best_ikpi": None if not np.isfinite(c["best_ikpi"]) else c["best_ikpi"]}
                for c in r["candidates"]
            ],
            "grid": {"origin": list(map(float, r["grid"]["origin"])), "cell": r["grid"]["cell"],
                     "shape": list(r["grid"]["shape"])},
            "samples": r["samples"],
            "seeds": r["seeds"],
            "convergence": [{"samples": s, "best_volume_m3": v, "best_angle_deg": float(np.degrees(a))}
                            for s, v, a in r["convergence"]],
            "best_by_index": {k: {**v, "angle_deg": float(np.degrees(v["angle"]))}
                              for k, v in r["best_by_index"].items()},
            "timings_s": r["timings"],
        }
        return out


PAPER_THRESHOLDS = (100.0, 9.0, 0.85)  # w_min, kappa_max, s_min: the paper's, for its 17 m arm


def lock_angle_study(robot, failed_joint, pose=None, *, q=None, step_deg=1.0, range_deg=None,
                     thresholds=None, top_fraction=0.1, samples=None, seeds=3, seed=1, cell=None,
                     tie_sigma=2.0, characteristic_length=0.0, converge=False, converge_tol=0.01,
                     max_samples=3_200_000, ik_multistart_seeds=None, ik_sweep_samples=None,
                     progress=None, choose="nearest", collision=None) -> LockAngleResult:
    """Run the lock-angle study. ``pose``: the (4, 4) end-effector pose to keep; or give ``q``, the
    configuration at failure (rad), whose FK is the pose. ``choose``: among the angles tied
    within noise and their set-B configurations, ``"nearest"`` (default) takes the least joint
    motion from ``q`` (its failed joint at each candidate angle; differences the short way within
    the limits), then the best IKPI; ``"ikpi"`` the best IKPI, then the least motion.

    ``thresholds=(w_min, kappa_max, s_min)`` is the paper's absolute filter (``PAPER_THRESHOLDS``);
    the default ``None`` keeps the best ``top_fraction`` of set A on all three indices, a rule
    that suits any arm. ``samples`` and ``cell`` default to the arm's size (docs/defaults.md):
    cells of reach / 25 and 10 samples per 3 cells of the common grid (400 000 on the
    reference arm). ``collision``: a CollisionWorld of the robot (freeswing.collision): set-A
    configurations that collide are marked (``set_a["collides"]``) and never enter set B."""
    if pose is None and q is None:
        raise ValueError("pose: give the pose to keep, or q (the configuration at failure)")
    q_fail = np.zeros(robot.n) if q is None else np.asarray(q, float)
    if pose is None:
        pose = robot.fk(q_fail)
    if thresholds is not None:
        if len(tuple(thresholds)) != 3:
            raise ValueError("thresholds: expected (w_min, kappa_max, s_min)")
        thresholds = tuple(float(x) for x in thresholds)
    if samples is not None:
        samples = check_samples(samples, "samples", "lock_samples")
    seeds = check_samples(seeds, "seeds", "lock_seeds")
    seed = check_seed(seed)
    max_samples = check_samples(max_samples, "max_samples", "lock_samples")
    rng = None if range_deg is None else tuple(np.radians(np.asarray(range_deg, float)))
    raw = _core.lock_angle_study(
        robot, failed_joint, np.asarray(pose, float), q_fail, step=float(np.radians(step_deg)),
        range=rng, thresholds=thresholds, top_fraction=float(top_fraction),
        samples=int(samples or 0), seeds=int(seeds), seed=int(seed), cell=float(cell or 0.0),
        tie_sigma=float(tie_sigma), characteristic_length=float(characteristic_length),
        converge=bool(converge), converge_tol=float(converge_tol), max_samples=int(max_samples),
        progress=progress, ik_multistart_seeds=int(ik_multistart_seeds or 0),
        ik_sweep_samples=int(ik_sweep_samples or 0), choose=choose, collision=collision)
    return LockAngleResult(raw, robot.name)


def plot_lock_angle(result: LockAngleResult, path) -> None:
    """The paper's Fig. 3: degraded-workspace volume against the locked angle, with the spread
    over seeds; a second panel shows the convergence of the best volume with samples."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .plots.mpl import margins, save

    r = result.raw
    conv = r["convergence"]
    ncol = 2 if len(conv) > 1 else 1
    fig, axes = plt.subplots(1, ncol, figsize=(7.5 * ncol, 4.6), squeeze=False)
    ax = axes[0, 0]
    a = np.degrees([c["angle"] for c in r["candidates"]])
    v = np.array([c["volume_m3"] for c in r["candidates"]])
    s = np.array([c["volume_std_m3"] for c in r["candidates"]])
    tied = np.array([c["tied"] for c in r["candidates"]], bool)
    # Break the line where set C has a gap (angles that failed the thresholds).
    gap = np.r_[False, np.diff(a) > 1.5 * np.min(np.diff(a))] if len(a) > 2 else np.zeros(len(a), bool)
    a, v, s = (np.insert(x.astype(float), np.flatnonzero(gap), np.nan) for x in (a, v, s))
    tied = np.insert(tied, np.flatnonzero(gap), False)
    ax.fill_between(a, v - s, v + s, color="tab:blue", alpha=0.2, lw=0, label="±1 std over seeds")
    ax.plot(a, v, ".-", color="tab:blue", ms=4, lw=0.8, label="mean volume")
    if tied.any():
        ax.plot(a[tied], v[tied], "o", mfc="none", color="tab:orange", ms=7, label="tied within noise")
    if r["ok"]:
        b = r["candidates"][r["best"]]
        ax.axvline(np.degrees(b["angle"]), color="tab:red", ls="--", lw=1)
        ax.plot([np.degrees(b["angle"])], [b["volume_m3"]], "*", color="tab:red", ms=14,
                label=f"chosen {np.degrees(b['angle']):.0f}° ("
                      + ("least joint motion" if r.get("choose", "nearest") == "nearest" else "best IKPI")
                      + " among tied)")
    ax.set_xlabel(f"locked angle of {r['failed_joint']} (deg)")
    ax.set_ylabel("degraded workspace volume (m³)")
    ax.set_title(f"{result.robot_name}, {r['failed_joint']} failed: set C = {r['set_c_count']} angles, "
                 f"{r['samples']} samples × {r['seeds']} seeds", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower center")
    if ncol == 2:
        ax2 = axes[0, 1]
        ns = [c[0] for c in conv]
        ax2.semilogx(ns, [c[1] for c in conv], "o-")
        for nn, vv, aa in conv:
            ax2.annotate(f"{np.degrees(aa):.0f}°", (nn, vv), textcoords="offset points", xytext=(4, -10), fontsize=8)
        ax2.set_xlabel("Monte Carlo samples per candidate")
        ax2.set_ylabel("best volume (m³)")
        ax2.set_title("convergence of the leading candidate", fontsize=10)
        ax2.grid(alpha=0.3, which="both")
    margins(fig, left=0.8, right=0.2, top=0.35, wspace=0.85)
    save(fig, path, dpi=110)
