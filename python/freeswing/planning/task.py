"""Planning task files: a map, a start/goal pair and the planning parameters, chosen so that the
shortest path crosses low-IKPI cells (the traditional A* passes cells below U_min, the improved
A* does not). Made by tools/make_plan_task.py; JSON:

    {"name": ..., "map": "<path, relative to the task file>", "map_sha256": ..., "start": [x, y, z],
     "goal": [x, y, z], "r": 5, "u_min": 1.2, "observed": {...}}
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from . import PlanRequest, as_map, measure_path, plan


def sha256(path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def load_task(path) -> dict:
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such task file")
    task = json.loads(path.read_text())
    for k in ("map", "start", "goal"):
        if k not in task:
            raise ValueError(f"{path}: task file lacks the field '{k}'")
    mp = Path(task["map"])
    task["map_path"] = str(mp if mp.is_absolute() else (path.parent / mp).resolve())
    return task


def check_pair(vmap, start, goal, r=None, u_min=None) -> dict | None:
    """The task's observations if (start, goal) qualifies, else None: both endpoints meet u_min,
    the straight line crosses cells below u_min, the traditional A* path passes such cells and the
    improved A* finds a path that does not."""
    d = PlanRequest()
    r, u_min = (d.r if r is None else r), (d.u_min if u_min is None else u_min)
    try:
        trad = plan(vmap, start, goal, planner="astar", r=r, u_min=u_min)
        impr = plan(vmap, start, goal, planner="astar-ikpi", r=r, u_min=u_min)
    except ValueError:
        return None
    line = measure_path(vmap, [start, goal], r=r, u_min=u_min)
    if not (trad.found and impr.found and line.cells_below_u_min > 0
            and trad.cells_below_u_min > 0 and impr.cells_below_u_min == 0):
        return None
    return {"straight_line_cells_below_u_min": int(line.cells_below_u_min),
            "straight_line_cells_unreachable": int(line.cells_unreachable),
            "astar_cells_below_u_min": int(trad.cells_below_u_min), "astar_length_m": trad.length_m,
            "astar_ikpi_length_m": impr.length_m, "astar_ikpi_min_ikpi": impr.min_ikpi}


def make_task(map_path, out_path, start=None, goal=None, r=None, u_min=None, seed=0, candidates=300,
              name=None) -> dict:
    """Write a task file for the map. With start/goal given, they are checked; otherwise random
    pairs of cells with U >= u_min are tried (seeded) and the qualifying pair whose traditional A*
    path crosses the most cells below u_min is kept. Raises ValueError if none qualifies."""
    d = PlanRequest()
    r, u_min = (d.r if r is None else r), (d.u_min if u_min is None else u_min)
    vmap = as_map(map_path)
    if start is not None and goal is not None:
        obs = check_pair(vmap, start, goal, r, u_min)
        if obs is None:
            raise ValueError("start/goal: the pair does not qualify (see check_pair)")
        best = (np.asarray(start, float), np.asarray(goal, float), obs)
    else:
        u = vmap.ikpi
        ok = np.argwhere(np.nan_to_num(u, nan=-1.0) >= u_min)
        if len(ok) < 2:
            raise ValueError(f"map: fewer than 2 cells reach u_min = {u_min}")
        rng = np.random.default_rng(seed)
        best = None
        for _ in range(candidates):
            a, b = ok[rng.choice(len(ok), 2, replace=False)]
            s, g = vmap.origin + vmap.cell * (a + 0.5), vmap.origin + vmap.cell * (b + 0.5)
            obs = check_pair(vmap, s, g, r, u_min)
            if obs and (best is None or obs["astar_cells_below_u_min"] > best[2]["astar_cells_below_u_min"]):
                best = (s, g, obs)
        if best is None:
            raise ValueError(f"map: no qualifying start/goal pair among {candidates} random candidates")
    out_path = Path(out_path)
    map_path = Path(map_path).resolve()
    try:
        rel = map_path.relative_to(out_path.parent.resolve())
    except ValueError:
        import os

        rel = Path(os.path.relpath(map_path, out_path.parent.resolve()))
    assert best is not None
    task = {"name": name or out_path.stem, "map": str(rel), "map_sha256": sha256(map_path),
            "start": [float(x) for x in best[0]], "goal": [float(x) for x in best[1]], "r": float(r),
            "u_min": float(u_min), "observed": best[2]}
    from ..io import write_json

    write_json(out_path, task)
    return task
