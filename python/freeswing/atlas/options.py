"""The atlas's options: a scenario without the state at failure (the mission gives it, one row per
state and joint), plus the mission, the joints and the output folder.

They are read by the C++ scenario reader (``_core.load_atlas``), the one that reads ``freeswing
treat``'s scenarios: the same fields, caps and messages. It reads layers, each over the one
before: the atlas YAML file, then a tasks file, then the keyword arguments (the command line's
options), which are written as a JSON layer in the scenario's own fields.

An atlas file has every field of a scenario (docs/scenarios.md) except ``failed_joint``,
``q_at_failure_deg`` and ``dq_at_failure_deg_s``, and three of its own::

    robot: ../robots/ssrms_bupt.yaml   # relative to this file, or a packaged robot's name
    mission: paper_task.csv            # relative to this file
    joints: [J2, J3]                   # default: every joint
    out: paper_task.parquet            # relative to this file
    seed: 1
    lock_angle: {step_deg: 1, samples: 50000, ...}
    planning: {planner: astar-ikpi, tasks: [{name: paper_goal, goal: [4.5, 2.4, 0.3]}]}

A tasks file holds ``tasks: [...]`` (or ``planning: {tasks: [...]}``), with optional ``planning``
and ``map`` settings.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

# Keyword arguments (the command line's options) and the scenario fields they set.
_LOCK = {"step_deg": "step_deg", "range_deg": "range_deg", "samples": "samples", "seeds": "seeds", "cell": "cell"}
_ADJUST = {"controller": "controller", "active": "active", "brake": "brake", "omega_n": "omega_n", "zeta": "zeta",
           "friction": "friction", "dt": "dt"}
_MAP = {"map_mode": "mode", "map_cell": "cell", "map_samples": "samples", "map_box": "box"}
_PLAN = {"planner": "planner", "r": "r", "u_min": "u_min", "reduce": "reduce"}
KEYWORDS = {"robot", "base_link", "tip_link", "mission", "joints", "out", "seed", "thresholds", "gravity",
            "tasks", *_LOCK, *_ADJUST, *_MAP, *_PLAN}
COMMAND_LINE = "command line"  # names the keyword arguments' layer in messages

# Keys of load_atlas's dict that are not settings of a row (the robot is in robot_sha256).
_NOT_ROW = ("path", "name", "description", "robot_path", "robot_base_link", "robot_tip_link", "failed_joint",
            "q_at_failure", "dq_at_failure", "mission", "out", "joints")


@dataclass
class AtlasOptions:
    layers: list                       # [(path, text, kind)]: what every worker reads again
    settings: dict                     # the scenario's typed settings: everything a row depends on
    robot: str                         # the robot file
    base_link: str | None = None       # URDF trees: the chain's links (None: the default)
    tip_link: str | None = None
    mission: str | None = None
    joints: list | None = None         # as written ("J2" or "2"); None = all
    out: str | None = None
    seed: int = 1
    tasks: list = field(default_factory=list)  # [{"name", "goal", "start"}]

    def row_options(self) -> dict:
        """The options that decide a row's numbers (a resumed run must use the same)."""
        return self.settings


def _jsonable(v):
    if hasattr(v, "tolist"):
        return v.tolist()
    if isinstance(v, (tuple, list)):
        return [_jsonable(x) for x in v]
    if isinstance(v, dict):
        return {k: _jsonable(x) for k, x in v.items()}
    return v


def _tasks_list(tasks) -> list:
    out = []
    for t in tasks:
        if isinstance(t, dict):
            out.append({k: _jsonable(x) for k, x in t.items() if x is not None})
        else:
            out.append(t)  # the reader names what is wrong with it
    return out


def keyword_layer(kw: dict) -> dict:
    """The keyword arguments (None = not given) in the scenario's fields."""
    unknown = set(kw) - KEYWORDS
    if unknown:
        raise TypeError(f"atlas: unknown option(s) {', '.join(sorted(unknown))}")
    kw = {k: _jsonable(v) for k, v in kw.items() if v is not None}
    d: dict = {}
    if "robot" in kw:
        links = {k: kw[k] for k in ("base_link", "tip_link") if k in kw}
        d["robot"] = {"file": str(kw["robot"]), **links} if links else str(kw["robot"])
    elif "base_link" in kw or "tip_link" in kw:
        raise ValueError("base_link, tip_link: give them with the robot (a URDF tree's chain)")
    for k in ("mission", "out"):
        if k in kw:
            d[k] = str(kw[k])
    if "joints" in kw:
        d["joints"] = [str(j) for j in kw["joints"]]
    for k in ("seed", "gravity"):
        if k in kw:
            d[k] = kw[k]
    for sec, names in (("lock_angle", _LOCK), ("adjustment", _ADJUST), ("map", _MAP), ("planning", _PLAN)):
        part = {names[k]: kw[k] for k in names if k in kw}
        if part:
            d[sec] = part
    if "thresholds" in kw:
        t = kw["thresholds"]
        keys = ("manipulability", "condition_number", "min_singular_value")
        d.setdefault("lock_angle", {})["thresholds"] = (dict(zip(keys, t)) if isinstance(t, list) and len(t) == 3
                                                        else t)
    if "tasks" in kw:
        d.setdefault("planning", {})["tasks"] = _tasks_list(kw["tasks"])
    return d


def _text(d: dict) -> str:
    # JSON is YAML; a non-finite number is written as YAML's own (.nan, .inf), which the reader refuses.
    def fix(v):
        if isinstance(v, float) and not math.isfinite(v):
            return ".nan" if v != v else (".inf" if v > 0 else "-.inf")
        if isinstance(v, list):
            return [fix(x) for x in v]
        if isinstance(v, dict):
            return {k: fix(x) for k, x in v.items()}
        return v

    return json.dumps(fix(d))


def resolve_options(config=None, tasks=None, **kw) -> AtlasOptions:
    """Options from an atlas file (``config``), then a tasks file (``tasks``, a path; or a list of
    task dicts), then keyword arguments (None = not given), read by the C++ scenario reader."""
    from .._core import load_atlas
    from ..data import data_dir

    layers = []
    if config is not None:
        layers.append((str(config), "", "atlas"))
    if tasks is not None:
        if isinstance(tasks, (str, bytes)) or hasattr(tasks, "__fspath__"):
            layers.append((str(tasks), "", "tasks"))
        else:
            layers.append(("tasks", json.dumps({"tasks": _tasks_list(list(tasks))}), "tasks"))
    kl = keyword_layer(kw)
    if kl:
        layers.append((COMMAND_LINE, _text(kl), "atlas"))
    d = load_atlas(layers, str(data_dir()))
    if not d["robot_path"]:
        raise ValueError("robot: give the robot (a .yaml/.urdf file or a packaged robot's name)")
    if d["mission"] is None:
        raise ValueError("mission: give the mission CSV (t_s, J1_deg … Jn_deg)")
    # The workers read the files' texts, as read here (remote workers need not share our files).
    shipped = [(p, Path(p).read_bytes() or b"{}", k) if t == "" else (p, t, k) for p, t, k in layers]
    settings = {k: _jsonable(v) for k, v in d.items() if k not in _NOT_ROW}
    return AtlasOptions(layers=shipped, settings=json.loads(json.dumps(settings)), robot=d["robot_path"],
                        base_link=d["robot_base_link"], tip_link=d["robot_tip_link"], mission=d["mission"],
                        joints=d["joints"], out=d["out"], seed=int(d["seed"]),
                        tasks=[{"name": t["name"], "goal": _jsonable(t["goal"]), "start": _jsonable(t["start"])}
                               for t in d["planning"]["tasks"]])
