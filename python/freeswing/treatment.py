"""The whole failure treatment of a scenario: the C++ pipeline (the same one the compiled app
``freeswing-treat`` runs), then every file a user wants to look at: summary.json, the CSV series,
the map (.npz, .vti), the figures and one HTML report page. The summary and the CSV series are
written by the core's serialisers; the figures are drawn from the result's arrays."""
from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Any, Callable, Optional

from . import _core
from .data import data_dir
from .io import atomic_write, write_json
from .voxelmap import VoxelMap


def treat(scenario: str | os.PathLike, out_dir: str | os.PathLike,
          progress: Optional[Callable[[str, float], None]] = None, figures: bool = True) -> dict:
    """Run the scenario and write everything into ``out_dir``. Returns the summary dict (the
    same numbers the compiled app writes), with the written files listed under ``files``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    res = _core.treat(os.fspath(scenario), str(data_dir()), progress)
    summary = json.loads(res.summary_json())
    t_pipeline = time.perf_counter() - t0
    files = []

    def write_text(name, text):
        atomic_write(out / name, lambda tmp: Path(tmp).write_text(text))
        files.append(name)

    for name, text in res.series_csv():
        write_text(name, text)
    robot = res.robot()
    vmap = None
    if res.map.grid.size > 0:
        from .dwwikp import map_to_voxelmap

        vmap = map_to_voxelmap(res.map, robot, res.failed_joint, res.lock_angle)
        vmap.save(out / "map.npz")
        vmap.save(out / "map.vti")
        vmap.save_meta(out / "map.json")
        files += ["map.npz", "map.vti", "map.json"]
    figs = []
    t1 = time.perf_counter()
    if figures:
        figs = _figures(out, res, robot, vmap)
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


def _figures(out: Path, res: Any, robot: Any, vmap: Optional[VoxelMap]) -> list:
    from .lock_angle import plot_lock_angle
    from .plots.dynamics import plot_adjustment, plot_trajectory

    figs = []
    plot_lock_angle(res.lock, out / "fig3_lock_angle.png", res.robot_name)
    figs.append(("Fig. 3 — degraded-workspace volume against the locked angle (spread over seeds)",
                 "fig3_lock_angle.png"))
    p, h = res.passive, res.healthy
    if len(p.series.t) and len(h.t):
        s = p.series
        plot_adjustment(out / "fig4_5_adjustment.png", robot, failed_joint=res.failed_joint,
                        active_joint=res.active_joint, controller=p.controller, target=res.lock.best_angle,
                        stage1_t=s.t, stage1_qa=s.qa, stage1_qp=s.qp, brake_time=p.passive_settle_time,
                        stage2_t=h.t, stage2_Q=h.Q, lock_angle=res.lock_angle)
        figs.append(("Figs. 4–5 — underactuated adjustment (active and passive joint) and the healthy-joint "
                     "stage", "fig4_5_adjustment.png"))
    if vmap is not None:
        from .plots.dwwikp import plot_sections, plot_workspace
        from .plots.planning import paper_figures

        plot_workspace(robot, res.failed_joint, res.lock_angle, out / "fig6_workspace.png")
        figs.append(("Fig. 6 — degraded workspace: end-effector point cloud and envelope", "fig6_workspace.png"))
        plot_sections(vmap, out / "fig7_sections.png", point=res.pose_at_failure[:3, 3])
        figs.append(("Fig. 7 — map sections through the pose at failure, coloured by each index and by IKPI",
                     "fig7_sections.png"))
        for t in res.tasks:
            if not t.main.found:
                continue
            folder = out / f"task_{t.name}"
            folder.mkdir(exist_ok=True)
            req = t.main.request
            results = {"improved A*": t.main_raw.waypoints}
            if req.reduce:
                results["improved A*, reduced"] = t.main.waypoints
            for c in t.compare:
                if c.found and c.planner == "astar":
                    results["traditional A*"] = c.waypoints
            for f in paper_figures(folder, vmap, t.start, t.goal, results, req.r, req.u_min):
                figs.append((f"Task {t.name}: {f.stem.replace('_', ' ')}", f"task_{t.name}/{f.name}"))
            if len(t.trajectory.t):
                plot_trajectory(folder / "trajectory.png", robot, t.trajectory)
                figs.append((f"Task {t.name}: joint trajectory of the locked arm", f"task_{t.name}/trajectory.png"))
    return figs
