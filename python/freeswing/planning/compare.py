"""Comparison runner: planners × start/goal pairs × seeds → rows, written as CSV, JSON and OMPL's
benchmark log format (one log per start/goal pair, readable by ompl_benchmark_statistics.py and
Planner Arena)."""
from __future__ import annotations

import csv
import datetime
import io
import json
import math
import socket
import time

import numpy as np

from ..io import atomic_write, write_json
from . import as_map, plan, planner_specs

ROW_KEYS = ["pair", "planner", "seed", "found", "status", "length_m", "cost", "search_cost", "min_ikpi",
            "mean_ikpi", "cells_passed", "cells_below_u_min", "cells_unreachable", "num_waypoints",
            "raw_waypoints", "expansions", "time_s", "reduce_time_s"]

# OMPL's PlannerStatus strings in enum order (1.6+ adds "Infeasible"; we use it for a grid search
# that proved there is no path).
_STATUS = ["Unknown status", "Invalid start", "Invalid goal", "Unrecognized goal type", "Timeout",
           "Approximate solution", "Exact solution", "Crash", "Abort", "Infeasible"]


def compare(vmap, planners, pairs, seeds=(0,), options=None, progress=None, **overrides) -> list[dict]:
    """One row per (pair, planner, seed); ``pairs`` is a list of (start, goal). ``options`` (a
    PlanRequest) and keyword overrides (r, u_min, reduce, time_limit, …) as for ``plan``."""
    vmap = as_map(vmap)
    rows = []
    for k, (start, goal) in enumerate(pairs):
        for name in planners:
            for seed in seeds:
                res = plan(vmap, start, goal, name, options, **{**overrides, "seed": int(seed)})
                out = json.loads(res.to_json())  # the one serialiser of a plan result
                row = {key: out[key] for key in ROW_KEYS if key in out}
                row.update(pair=k, planner=name, seed=int(seed), start=list(map(float, start)),
                           goal=list(map(float, goal)))
                rows.append(row)
                if progress:
                    progress(row)
    return rows


def summary(rows) -> list[dict]:
    """Per (pair, planner): success rate and means over the successful runs."""
    out = []
    keys = sorted({(r["pair"], r["planner"]) for r in rows}, key=lambda x: (x[0], str(x[1])))
    order = {p: i for i, p in enumerate(dict.fromkeys(r["planner"] for r in rows))}
    keys.sort(key=lambda x: (x[0], order[x[1]]))
    for pair, name in keys:
        rs = [r for r in rows if r["pair"] == pair and r["planner"] == name]
        ok = [r for r in rs if r["found"]]
        mean = lambda k: float(np.mean([r[k] for r in ok])) if ok else math.nan
        out.append({"pair": pair, "planner": name, "runs": len(rs), "success_rate": len(ok) / len(rs),
                    "cost": mean("cost"), "length_m": mean("length_m"), "min_ikpi": mean("min_ikpi"),
                    "mean_ikpi": mean("mean_ikpi"), "cells_below_u_min": mean("cells_below_u_min"),
                    "num_waypoints": mean("num_waypoints"), "time_s": float(np.mean([r["time_s"] for r in rs]))})
    return out


def write_csv(path, rows):
    def w(tmp):
        with open(tmp, "w", newline="") as f:
            wr = csv.DictWriter(f, fieldnames=ROW_KEYS + ["start", "goal"], extrasaction="ignore")
            wr.writeheader()
            for r in rows:
                wr.writerow({**r, "start": " ".join(map(str, r["start"])), "goal": " ".join(map(str, r["goal"]))})
    return atomic_write(path, w)


def write_json_table(path, rows, meta=None):
    return write_json(path, {"meta": meta or {}, "summary": summary(rows), "runs": rows})


def _num(x) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return ""
    if isinstance(x, bool):
        return "1" if x else "0"
    if isinstance(x, float) and math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(float(x)) if isinstance(x, float) else str(int(x))


# (property name with its type, row key or function of the row)
_RUN_PROPERTIES = [
    ("approximate solution BOOLEAN", lambda r: False),
    ("best cost REAL", "cost"),
    ("cells below u_min INTEGER", "cells_below_u_min"),
    ("cells unreachable INTEGER", "cells_unreachable"),
    ("correct solution BOOLEAN", lambda r: r["cells_unreachable"] == 0 if r["found"] else None),
    ("graph states INTEGER", "expansions"),
    ("mean ikpi REAL", "mean_ikpi"),
    ("min ikpi REAL", "min_ikpi"),
    ("search cost REAL", "search_cost"),
    ("solution length REAL", "length_m"),
    ("solution segments INTEGER", lambda r: max(r["num_waypoints"] - 1, 0) if r["found"] else None),
    ("solved BOOLEAN", "found"),
    ("status ENUM", lambda r: _STATUS.index("Exact solution") if r["found"] else
     _STATUS.index("Infeasible") if planner_specs()[r["planner"]].proves_infeasibility else
     _STATUS.index("Timeout")),
    ("time REAL", "time_s"),
]


def ompl_log_text(rows, pair, experiment="freeswing", setup="", time_limit=1.0, memory_limit_mb=4096.0,
                  total_time=0.0, seed=0) -> str:
    """The OMPL benchmark log of one start/goal pair (the format of ompl::tools::Benchmark)."""
    rs = [r for r in rows if r["pair"] == pair]
    planners = list(dict.fromkeys(r["planner"] for r in rs))
    runs = max((sum(1 for r in rs if r["planner"] == p) for p in planners), default=0)
    out = io.StringIO()
    out.write("freeswing version 0.1.0\n")
    out.write(f"Experiment {experiment}_pair{pair}\n")
    out.write(f"Running on {socket.gethostname() or 'localhost'}\n")
    out.write(f"Starting at {datetime.datetime.now().strftime('%Y-%m-%d %H:%M:%S')}\n")
    out.write("<<<|\n" + setup.rstrip("\n") + "\n|>>>\n")
    out.write("<<<|\n\n|>>>\n")  # cpu info (none)
    out.write(f"{int(seed)} is the random seed\n")
    out.write(f"{float(time_limit)} seconds per run\n")
    out.write(f"{float(memory_limit_mb)} MB per run\n")
    out.write(f"{runs} runs per planner\n")
    out.write(f"{float(total_time)} seconds spent to collect the data\n")
    out.write("1 enum type\n")
    out.write("status|" + "|".join(_STATUS) + "\n")
    out.write(f"{len(planners)} planners\n")
    for p in planners:
        out.write("geometric_" + str(p).replace("ompl:", "").replace("-", "_") + "\n")
        out.write("0 common properties\n")
        out.write(f"{len(_RUN_PROPERTIES)} properties for each run\n")
        for name, _ in _RUN_PROPERTIES:
            out.write(name + "\n")
        prs = [r for r in rs if r["planner"] == p]
        out.write(f"{len(prs)} runs\n")
        for r in prs:
            vals = [(get(r) if callable(get) else r.get(get)) for _, get in _RUN_PROPERTIES]
            out.write("".join(_num(v) + "; " for v in vals) + "\n")
        out.write(".\n")
    return out.getvalue()


def write_ompl_logs(folder, rows, **kw) -> list:
    import pathlib

    folder = pathlib.Path(folder)
    paths = []
    for pair in sorted({r["pair"] for r in rows}):
        text = ompl_log_text(rows, pair, **kw)

        def w(tmp, text=text):
            with open(tmp, "w") as f:
                f.write(text)

        paths.append(atomic_write(folder / f"ompl_benchmark_pair{pair}.log", w))
    return paths


def timed_compare(*a, **kw):
    t0 = time.perf_counter()
    rows = compare(*a, **kw)
    return rows, time.perf_counter() - t0
