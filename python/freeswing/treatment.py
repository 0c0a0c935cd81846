"""The whole failure treatment of a scenario (issue 8): the C++ pipeline (the same one the
compiled app ``freeswing-treat`` runs), then every file a user wants to look at: summary.json,
CSV series, the map (.npz, .vti), the figures and one HTML report page."""
from __future__ import annotations

import io
import json
import time
from pathlib import Path

import numpy as np

from . import _core
from .data import data_dir
from .io import atomic_write, write_json
from .voxelmap import VoxelMap


def _csv(text: str) -> dict:
    arr = np.genfromtxt(io.StringIO(text), delimiter=",", names=True)
    return {k: np.atleast_1d(arr[k]) for k in arr.dtype.names}


def passive_excursion(text):
    """The ee_excursion_m column of an adjust_passive.csv text (None if absent)."""
    return None if not text else _csv(text)["ee_excursion_m"]


def treat(scenario, out_dir, progress=None, figures: bool = True, choose=None) -> dict:
    """Run the scenario and write everything into ``out_dir``. Returns the summary dict (the
    same numbers the compiled app writes), with the written files listed under ``files``.
    ``choose``: override the scenario's ``lock_angle.choose`` ("nearest" or "ikpi")."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    res = _core.treat(str(scenario), str(data_dir()), progress, choose or "")
    summary = json.loads(res["summary_json"])
    t_pipeline = time.perf_counter() - t0
    files = []

    def write_text(name, text):
        atomic_write(out / name, lambda tmp: Path(tmp).write_text(text))
        files.append(name)

    for name, text in res["csv"].items():
        write_text(name, text)
    vmap = None
    if "map" in res:
        m = res["map"]
        vmap = VoxelMap(origin=m["origin"], cell=m["cell"],
                        layers={k: m[k] for k in ("ikpi", "count", "manipulability", "condition_number",
                                                  "min_singular_value") + tuple(
                                                      k for k in m if k.startswith("branch_q"))},
                        meta={"robot": summary["robot"], "failed_joint": summary["failed_joint"],
                              **{k: v for k, v in summary["map"].items() if k not in ("origin", "cell", "shape")}})
        vmap.save(out / "map.npz")
        files.append("map.npz")
        vmap.save(out / "map.vti")
        vmap.save_meta(out / "map.json")
        files += ["map.vti", "map.json"]
    figs = []
    t1 = time.perf_counter()
    if figures:
        figs = _figures(out, summary, res, vmap)
    summary["stage_times_s"]["figures"] = time.perf_counter() - t1
    summary["stage_times_s"]["pipeline_python_call"] = t_pipeline
    files += [f for _, f in figs]
    write_json(out / "summary.json", summary)
    files.append("summary.json")
    from .report import write_report

    write_report(out, summary, figs)
    files.append("report.html")
    summary["files"] = files
    return summary


def _figures(out: Path, summary: dict, res: dict, vmap) -> list:
    from .lock_angle import LockAngleResult, plot_lock_angle

    figs = []
    plot_lock_angle(LockAngleResult(res["lock"], summary["robot"]), out / "fig3_lock_angle.png")
    figs.append(("Fig. 3 — degraded-workspace volume against the locked angle (spread over seeds)",
                 "fig3_lock_angle.png"))
    csv = res["csv"]
    robot = _core.Robot.from_file(res["robot_path"])
    if "adjust_passive.csv" in csv and "adjust_healthy.csv" in csv:
        from .cli.adjust import plot as plot_adjust

        ad = summary["adjustment"]
        p1, p2 = _csv(csv["adjust_passive.csv"]), _csv(csv["adjust_healthy.csv"])
        s1 = {"t": p1["t_s"], "qa": np.radians(p1["active_deg"]), "qp": np.radians(p1["passive_deg"])}
        s2 = {"t": p2["t_s"], "Q": np.radians(np.column_stack([p2[f"J{i + 1}_deg"] for i in range(robot.n)])),
              "excursion": p2["ee_excursion_m"]}
        plot_adjust(out / "fig4_5_adjustment.png", ad, s1, s2, robot, p1["ee_excursion_m"])
        figs.append(("Figs. 4–5 — underactuated adjustment (active and passive joint), the healthy-joint "
                     "stage, and the end-effector's distance from its pose at failure over both",
                     "fig4_5_adjustment.png"))
    if vmap is not None:
        from .plots.dwwikp import plot_sections, plot_workspace

        plot_workspace(robot, summary["failed_joint"], np.radians(summary["map"]["locked_angle_deg"]),
                       out / "fig6_workspace.png")
        figs.append(("Fig. 6 — degraded workspace: end-effector point cloud and envelope", "fig6_workspace.png"))
        plot_sections(vmap, out / "fig7_sections.png", point=summary["pose_at_failure"]["position_m"])
        figs.append(("Fig. 7 — map sections through the pose at failure, coloured by each index and by IKPI",
                     "fig7_sections.png"))
        from .plots.planning import paper_figures

        for t in summary["tasks"]:
            if not t["path"]["found"]:
                continue
            folder = out / f"task_{t['name']}"
            folder.mkdir(exist_ok=True)
            results = {"improved A*": np.array(t["path_unreduced"]["waypoints"])}
            if t["reduced"]:
                results["improved A*, reduced"] = np.array(t["path"]["waypoints"])
            for c in t["compare"]:
                if c["found"] and c["planner"] == "astar":
                    results["traditional A*"] = np.array(c["waypoints"])
            for p in paper_figures(folder, vmap, t["start"], t["goal"], results, t["r"], t["u_min"]):
                figs.append((f"Task {t['name']}: {p.stem.replace('_', ' ')}", f"task_{t['name']}/{p.name}"))
            name = f"trajectory_{t['name']}.csv"
            if name in csv:
                _plot_trajectory(_csv(csv[name]), t, out / f"task_{t['name']}" / "trajectory.png")
                figs.append((f"Task {t['name']}: joint trajectory of the locked arm", f"task_{t['name']}/trajectory.png"))
    return figs


def _plot_trajectory(tr: dict, task: dict, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = tr["t_s"]
    joints = sorted({k.split("_")[0] for k in tr if k.startswith("J") and k.endswith("_deg")},
                    key=lambda s: int(s[1:]))
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.2))
    for j in joints:
        ax[0].plot(t, tr[f"{j}_deg"], label=j)
        ax[1].plot(t, tr[f"{j}_rate_deg_s"], label=j)
    ax[0].set_xlabel("t (s)"), ax[0].set_ylabel("joint angle (deg)")
    ax[1].set_xlabel("t (s)"), ax[1].set_ylabel("joint rate (deg/s)")
    x = task["trajectory"]
    ax[0].set_title(f"joint trajectory, {x['duration_s']:.1f} s; FK off the path ≤ {x['max_path_error_m']:.1e} m",
                    fontsize=10)
    tq = x.get("max_torque_ratio")
    ax[1].set_title(f"peak speed {x['max_velocity_ratio']:.2f}, acceleration {x['max_acceleration_ratio']:.2f}"
                    + (f", torque {tq:.2f}" if tq is not None else "") + " of the limits", fontsize=10)
    for a in ax:
        a.grid(alpha=0.3)
    ax[0].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    plt.close(fig)
