"""The whole failure treatment of a scenario: the C++ pipeline (the same one the
compiled app ``freeswing-treat`` runs), then every file a user wants to look at: summary.json,
CSV series, the map (.npz, .vti), the figures and one HTML report page."""
from __future__ import annotations

import json
import time
from pathlib import Path

from . import _core
from .data import data_dir
from .io import atomic_write, write_json
from .voxelmap import VoxelMap


def treat(scenario, out_dir, progress=None, figures="html", workers=None, choose=None) -> dict:
    """Run the scenario and write everything into ``out_dir``. Returns the summary dict (the
    same numbers the compiled app writes), with the written files listed under ``files``.
    ``choose``: override the scenario's ``lock_angle.choose`` ("nearest" or "ikpi").

    figures: "html" (interactive report, default), "png" (static figures), "both" or "none"
    (see freeswing.report); workers: processes for the PNG figures (None = one per core)."""
    from .report import RunData, build_report, check_mode, parse_csv

    mode = check_mode(figures)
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
    # Everything from here on is the report: its time is stage_times_s["figures"].
    t1 = time.perf_counter()
    data = RunData(summary, {name: parse_csv(text) for name, text in res["csv"].items()}, vmap,
                   res["robot_path"], lock_raw=res["lock"], robot_base_link=res.get("robot_base_link"),
                   robot_tip_link=res.get("robot_tip_link"))
    files += build_report(out, data, mode, progress=progress, workers=workers)
    summary["stage_times_s"]["figures"] = time.perf_counter() - t1
    summary["stage_times_s"]["pipeline_python_call"] = t_pipeline
    write_json(out / "summary.json", summary)
    files.append("summary.json")
    summary["files"] = files
    return summary
