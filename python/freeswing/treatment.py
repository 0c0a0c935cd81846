"""The whole failure treatment of a scenario: the C++ pipeline (the same one the compiled app
``freeswing-treat`` runs), then every file a user wants to look at: summary.json, the CSV series,
the map (.npz, .vti), the figures and one HTML report page, written as one run
(freeswing._core.OutputRun: staged, with manifest.json, swapped into place). The summary and the
series are the core's serialisers; the report is drawn from the typed result (no file is parsed
back)."""
from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

from . import _core
from .data import data_dir


@dataclass(frozen=True)
class Treatment:
    """What treat() computed and wrote. result: the typed TreatmentResult (read-only fields;
    ``result.outcome``, ``result.status`` is the exit status); folder: where it was written;
    files: the written files' names, manifest.json last; figures_s and pipeline_python_call_s:
    the two stage times measured outside the pipeline (summary.json's stage_times_s.figures and
    .pipeline_python_call)."""
    result: Any
    folder: Path
    files: tuple
    figures_s: float
    pipeline_python_call_s: float

    @property
    def stage_times(self) -> dict:
        """{stage: s} as summary.json's stage_times_s: the pipeline's stages, their total, then the
        figures and the Python call."""
        times = dict(self.result.stage_times)
        times["total"] = sum(t for _, t in self.result.stage_times)
        times.update(figures=self.figures_s, pipeline_python_call=self.pipeline_python_call_s)
        return times

    def summary(self) -> dict:
        """summary.json as written, read back from the folder (the file's form, for tools)."""
        from .io import read_summary

        return read_summary(self.folder)


def treat(scenario: str | os.PathLike, out_dir: str | os.PathLike, progress: Any = None,
          figures: Any = "html", workers: Optional[int] = None,
          memory_cap_mb: Optional[float] = None, choose: Optional[str] = None) -> Treatment:
    """Run the scenario and write everything into ``out_dir`` as one unit (an OutputRun: built in
    a staging folder beside it, with manifest.json, then swapped into place; a failure or a kill
    leaves the previous run there). Returns a Treatment: the typed result, with the folder and the
    files written (summary.json holds the same numbers the compiled app writes).

    figures: "html" (interactive report, default), "png" (static figures), "both" or "none"
    (see freeswing.report); workers: processes for the PNG figures (None = one per core);
    memory_cap_mb: the run's memory budget (default 2 GiB or half the physical memory; refused
    above the physical memory); choose: override the scenario's ``lock_angle.choose``
    ("nearest": least joint motion first, or "ikpi")."""
    from .report import RunData, build_report, check_mode
    from .report.data import table_columns

    if progress is False:  # as fs.atlas: False = silent (None here too)
        progress = None
    mode = check_mode(figures)
    budget = 0.0 if memory_cap_mb is None else _core.memory_budget(float(memory_cap_mb) * 2**20, "memory_cap_mb")
    run = _core.OutputRun(os.fspath(out_dir), "freeswing treat")  # refuses a file or a foreign folder first
    with run:
        # Every writer writes into the staging folder; commit() lists and swaps it.
        out = Path(run.staging)
        if mode in ("png", "both"):
            # The PNG figures' imports overlap the C++ pipeline (which releases the GIL).
            from .report.static import warm_up_in_background

            warm_up_in_background()
        t0 = time.perf_counter()
        res = _core.treat(os.fspath(scenario), str(data_dir()), progress, choose or "", budget)
        t_pipeline = time.perf_counter() - t0
        for name, text in res.series_csv():
            run.write(name, text)
        vmap = None
        if res.map.grid.size > 0:
            from .dwwikp import map_to_voxelmap

            vmap = map_to_voxelmap(res.map, res.robot(), res.failed_joint, res.lock_angle)
            vmap.save(out / "map.npz")
            vmap.save(out / "map.vti")
            vmap.save_meta(out / "map.json")
        # Everything from here on is the report: its time is stage_times_s["figures"].
        t1 = time.perf_counter()
        data = RunData.of_result(res, table_columns(res.tables()), vmap)
        build_report(out, data, mode, progress=progress, workers=workers)
        t_figures = time.perf_counter() - t1
        times = [("figures", t_figures), ("pipeline_python_call", t_pipeline)]
        run.write("summary.json", res.summary_json(times) + "\n")  # the core's serialiser, as the app
        run.set_scenario(os.fspath(scenario))
        manifest = run.commit()
    return Treatment(res, Path(out_dir), tuple(f.name for f in manifest) + ("manifest.json",), t_figures, t_pipeline)
