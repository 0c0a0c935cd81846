"""The whole failure treatment of a scenario: the C++ pipeline (the same one the compiled app
``freeswing-treat`` runs), then every file a user wants to look at: summary.json, the CSV series,
the map (.npz, .vti), the figures and one HTML report page. The summary and the series are the
core's serialisers; the report is drawn from the result's arrays (no CSV is parsed back)."""
from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Any, Optional

from . import _core
from .data import data_dir
from .io import atomic_write, write_json


def treat(scenario: str | os.PathLike, out_dir: str | os.PathLike, progress: Any = None,
          figures: Any = "html", workers: Optional[int] = None) -> dict:
    """Run the scenario and write everything into ``out_dir``. Returns the summary dict (the
    same numbers the compiled app writes), with the written files listed under ``files``.

    figures: "html" (interactive report, default), "png" (static figures), "both" or "none"
    (see freeswing.report); workers: processes for the PNG figures (None = one per core)."""
    from .report import RunData, build_report, check_mode

    mode = check_mode(figures)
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
    vmap = None
    if res.map.grid.size > 0:
        from .dwwikp import map_to_voxelmap

        vmap = map_to_voxelmap(res.map, res.robot(), res.failed_joint, res.lock_angle)
        vmap.save(out / "map.npz")
        vmap.save(out / "map.vti")
        vmap.save_meta(out / "map.json")
        files += ["map.npz", "map.vti", "map.json"]
    # Everything from here on is the report: its time is stage_times_s["figures"].
    t1 = time.perf_counter()
    data = RunData(summary, res.series(), vmap, res.robot_path, robot_base_link=res.robot_base_link,
                   robot_tip_link=res.robot_tip_link)
    files += build_report(out, data, mode, progress=progress, workers=workers)
    summary["stage_times_s"]["figures"] = time.perf_counter() - t1
    summary["stage_times_s"]["pipeline_python_call"] = t_pipeline
    write_json(out / "summary.json", summary)
    files.append("summary.json")
    summary["files"] = files
    return summary
