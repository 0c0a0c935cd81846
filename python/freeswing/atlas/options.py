"""The atlas's options: one dataclass, filled from a scenario-like YAML file and from keyword
arguments (the command line's options), validated with errors that name the file and the field.

The defaults are those of the C++ option structs (``LockAngleOptions``, ``PassiveOptions``,
``MapOptions``, ``PlanRequest``), the one source every command reads, so ``--samples``/``--seed``
etc. mean exactly what they mean for ``freeswing lock-angle`` and ``freeswing adjust``.

YAML (every field optional except where the command line gives it)::

    robot: ../robots/ssrms_bupt.yaml   # relative to this file, or a packaged robot's name; a URDF
                                       # tree: {file: arm.urdf, base_link: …, tip_link: …}
    mission: paper_task.csv            # relative to this file
    joints: [J2, J3]                   # default: every joint
    seed: 1
    lock_angle: {step_deg: 1, range_deg: [-180, 180], samples: 50000, seeds: 3, cell: 0.5,
                 thresholds: {manipulability: 100, condition_number: 9, min_singular_value: 0.85}}
    adjustment: {controller: pd-shooting, omega_n: 0.75, zeta: 1, friction: 120, dt: 0.001,
                 gravity: [0, 0, -9.81]}
    map: {mode: fixed-attitude-branch, cell: 0.5, samples: 200000, box: [x0, y0, z0, x1, y1, z1]}
    planning: {planner: astar-ikpi, r: 5, u_min: 1.2, reduce: true,
               tasks: [{name: paper_goal, goal: [4.5, 2.4, 0.3]}, {name: b, start: [...], goal: [...]}]}
    out: paper_task.parquet            # relative to this file
"""
from __future__ import annotations

import hashlib
import json
import math
import re
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path


def _api_defaults():
    from .._core import LockAngleOptions, MapOptions, PassiveOptions, PlanRequest
    from ..planning import DEFAULT_PLANNER

    la, ad, mp, pl = LockAngleOptions(), PassiveOptions(), MapOptions(), PlanRequest()
    # 0 in the C++ structs = the arm's default (docs/defaults.md), None here.
    return (dict(seed=la.seed, step_deg=math.degrees(la.step), range_deg=None, thresholds=la.thresholds,
                 samples=la.samples or None, seeds=la.seeds, cell=la.cell or None),
            dict(controller=ad.controller, omega_n=ad.omega_n, zeta=ad.zeta, friction=ad.friction, dt=ad.dt,
                 gravity=None),
            dict(cell=mp.cell or None, samples=mp.samples, box=mp.box),
            dict(planner=DEFAULT_PLANNER, r=pl.r, u_min=pl.u_min))


_LA, _AD, _MAP, _PLAN = _api_defaults()


@dataclass
class AtlasOptions:
    robot: str | None = None
    base_link: str | None = None        # URDF trees: the chain's base and tip links (None: the default)
    tip_link: str | None = None
    mission: str | None = None
    joints: list | None = None          # names "J2" or 1-based numbers; None = all
    seed: int = _LA["seed"]
    # lock-angle study (freeswing lock-angle)
    step_deg: float = _LA["step_deg"]
    range_deg: tuple | None = _LA["range_deg"]
    thresholds: tuple | None = _LA["thresholds"]  # None: the best top fraction of set A
    samples: int | None = _LA["samples"]          # None: the arm's default (docs/defaults.md)
    seeds: int = _LA["seeds"]
    cell: float | None = _LA["cell"]              # None: the arm's reach / 25
    # adjustment (freeswing adjust)
    controller: str = _AD["controller"]
    omega_n: float = _AD["omega_n"]
    zeta: float = _AD["zeta"]
    friction: float | None = _AD["friction"]
    dt: float = _AD["dt"]
    gravity: tuple | None = _AD["gravity"]
    # tasks: the DWWIKP map at the lock angle, then a path per task (only when tasks are given).
    # The branch map by default: after the adjustment the path follower continues the IK branch
    # the arm is on and cannot change it, so a goal is reachable only on that branch.
    tasks: list = field(default_factory=list)   # [{"name", "goal": [x, y, z], "start": [..] | None}]
    map_mode: str = "fixed-attitude-branch"
    map_cell: float | None = _MAP["cell"]
    map_samples: int = _MAP["samples"]
    map_box: tuple | None = _MAP["box"]
    planner: str = _PLAN["planner"]
    r: float = _PLAN["r"]
    u_min: float = _PLAN["u_min"]
    reduce: bool = True
    out: str | None = None

    # The options that decide a row's numbers (a resumed run must use the same).
    ROW_FIELDS = ("seed", "step_deg", "range_deg", "thresholds", "samples", "seeds", "cell",
                  "controller", "omega_n", "zeta", "friction", "dt", "gravity", "tasks", "map_mode",
                  "map_cell", "map_samples", "map_box", "planner", "r", "u_min", "reduce")

    def row_options(self) -> dict:
        d = asdict(self)
        return {k: d[k] for k in self.ROW_FIELDS}

    def row_hash(self) -> str:
        text = json.dumps(self.row_options(), sort_keys=True, default=list)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


FIELD_NAMES = {f.name for f in fields(AtlasOptions)}


class _Reader:
    """Typed access to a YAML mapping; errors name the file and the dotted field path."""

    def __init__(self, file: str):
        self.file = file

    def fail(self, f, msg):
        raise ValueError(f"{self.file}: field '{f}': {msg}")

    def keys(self, m, allowed, where):
        if not isinstance(m, dict):
            self.fail(where or "(top level)", "expected a map")
        for k in m:
            if k not in allowed:
                self.fail(f"{where}.{k}" if where else str(k), f"unknown field (expected one of {', '.join(sorted(allowed))})")

    def num(self, v, f):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.fail(f, f"expected a number, got {v!r}")
        if not math.isfinite(v):
            self.fail(f, "must be finite")
        return float(v)

    def positive(self, v, f):
        x = self.num(v, f)
        if not x > 0:
            self.fail(f, "must be > 0")
        return x

    def count(self, v, f, lo=1):
        if isinstance(v, bool) or not isinstance(v, int) or v < lo:
            self.fail(f, f"must be an integer >= {lo}, got {v!r}")
        return int(v)

    def string(self, v, f):
        if not isinstance(v, str):
            self.fail(f, f"expected a string, got {v!r}")
        return v

    def boolean(self, v, f):
        if not isinstance(v, bool):
            self.fail(f, f"expected true or false, got {v!r}")
        return v

    def numbers(self, v, f, n):
        if not isinstance(v, (list, tuple)) or len(v) != n:
            self.fail(f, f"expected a list of {n} numbers, got {v!r}")
        return tuple(self.num(x, f"{f}[{i}]") for i, x in enumerate(v))


def _read_tasks(R: _Reader, v, where: str) -> list:
    if not isinstance(v, list):
        R.fail(where, "expected a list of tasks ({name, goal: [x, y, z], start: [x, y, z] optional})")
    out, names = [], set()
    for i, t in enumerate(v):
        w = f"{where}[{i}]"
        R.keys(t, {"name", "goal", "start"}, w)
        if "name" not in t or "goal" not in t:
            R.fail(w, "a task needs 'name' and 'goal'")
        name = R.string(t["name"], f"{w}.name")
        if not re.fullmatch(r"[A-Za-z0-9_\-]+", name):
            R.fail(f"{w}.name", f"{name!r}: use letters, digits, '_' or '-' (it names columns)")
        if name in names:
            R.fail(f"{w}.name", f"{name!r} is used twice")
        names.add(name)
        start = t.get("start")
        out.append({"name": name, "goal": list(R.numbers(t["goal"], f"{w}.goal", 3)),
                    "start": None if start is None else list(R.numbers(start, f"{w}.start", 3))})
    return out


def _read_planning(R: _Reader, d: dict, out: dict) -> None:
    """The `map:` and `planning:` blocks (shared by atlas files and task files)."""
    if "map" in d:
        m = d["map"]
        R.keys(m, {"mode", "cell", "samples", "box"}, "map")
        if "mode" in m:
            out["map_mode"] = R.string(m["mode"], "map.mode")
        if "cell" in m:
            out["map_cell"] = R.positive(m["cell"], "map.cell")
        if "samples" in m:
            out["map_samples"] = R.count(m["samples"], "map.samples")
        if "box" in m:
            out["map_box"] = None if m["box"] is None else R.numbers(m["box"], "map.box", 6)
    if "planning" in d:
        p = d["planning"]
        R.keys(p, {"planner", "r", "u_min", "reduce", "tasks"}, "planning")
        if "planner" in p:
            out["planner"] = R.string(p["planner"], "planning.planner")
        if "r" in p:
            out["r"] = R.positive(p["r"], "planning.r")
        if "u_min" in p:
            out["u_min"] = R.num(p["u_min"], "planning.u_min")
        if "reduce" in p:
            out["reduce"] = R.boolean(p["reduce"], "planning.reduce")
        if "tasks" in p:
            out["tasks"] = _read_tasks(R, p["tasks"], "planning.tasks")
    if "tasks" in d:
        if "tasks" in out:
            R.fail("tasks", "give the tasks once (top-level 'tasks' or 'planning.tasks')")
        out["tasks"] = _read_tasks(R, d["tasks"], "tasks")


def _load_yaml(path: Path) -> dict:
    import yaml

    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such file")
    try:
        d = yaml.safe_load(path.read_text())
    except yaml.YAMLError as e:
        raise ValueError(f"{path}: not valid YAML ({e})") from None
    return {} if d is None else d


def read_tasks_file(path) -> dict:
    """A tasks file: ``tasks: [...]`` (or ``planning: {tasks: [...]}``), with optional
    ``planning`` parameters and ``map`` settings. Returns AtlasOptions field values."""
    path = Path(path)
    d = _load_yaml(path)
    R = _Reader(str(path))
    R.keys(d, {"tasks", "planning", "map", "name", "description"}, "")
    out: dict = {}
    _read_planning(R, d, out)
    if "tasks" not in out:
        R.fail("tasks", "the file gives no tasks")
    return out


def read_atlas_file(path) -> dict:
    """An atlas file (see the module docstring). Returns AtlasOptions field values; paths are
    resolved relative to the file."""
    path = Path(path)
    d = _load_yaml(path)
    R = _Reader(str(path))
    R.keys(d, {"name", "description", "robot", "mission", "joints", "seed", "lock_angle",
               "adjustment", "map", "planning", "tasks", "out"}, "")
    out: dict = {}
    base = path.resolve().parent
    if "robot" in d:
        r = d["robot"]
        if isinstance(r, dict):  # {file, base_link, tip_link}: the chain of a URDF tree
            R.keys(r, {"file", "base_link", "tip_link"}, "robot")
            if "file" not in r:
                R.fail("robot.file", "missing (the URDF file)")
            for k in ("base_link", "tip_link"):
                if k in r:
                    out[k] = R.string(r[k], f"robot.{k}")
            r = r["file"]
            f = "robot.file"
        else:
            f = "robot"
        r = R.string(r, f)
        p = base / r
        out["robot"] = str(p) if (p.exists() or "/" in r or r.endswith((".yaml", ".urdf"))) else r
    if "mission" in d:
        out["mission"] = str(base / R.string(d["mission"], "mission"))
    if "out" in d:
        out["out"] = str(base / R.string(d["out"], "out"))
    if "joints" in d:
        j = d["joints"]
        if not isinstance(j, list) or not j or not all(isinstance(x, (str, int)) and not isinstance(x, bool) for x in j):
            R.fail("joints", "expected a list of joints (J1 … Jn or 1-based numbers)")
        out["joints"] = list(j)
    if "seed" in d:
        out["seed"] = R.count(d["seed"], "seed", 0)
    if "lock_angle" in d:
        la = d["lock_angle"]
        R.keys(la, {"step_deg", "range_deg", "thresholds", "samples", "seeds", "cell"}, "lock_angle")
        if "step_deg" in la:
            out["step_deg"] = R.positive(la["step_deg"], "lock_angle.step_deg")
        if "range_deg" in la:
            out["range_deg"] = None if la["range_deg"] is None else R.numbers(la["range_deg"], "lock_angle.range_deg", 2)
        if "thresholds" in la:
            t = la["thresholds"]
            keys = ("manipulability", "condition_number", "min_singular_value")
            R.keys(t, set(keys), "lock_angle.thresholds")
            if set(t) != set(keys):
                R.fail("lock_angle.thresholds", f"give all of {', '.join(keys)}")
            out["thresholds"] = tuple(R.num(t[k], f"lock_angle.thresholds.{k}") for k in keys)
        if "samples" in la:
            out["samples"] = R.count(la["samples"], "lock_angle.samples")
        if "seeds" in la:
            out["seeds"] = R.count(la["seeds"], "lock_angle.seeds")
        if "cell" in la:
            out["cell"] = R.positive(la["cell"], "lock_angle.cell")
    if "adjustment" in d:
        a = d["adjustment"]
        R.keys(a, {"controller", "omega_n", "zeta", "friction", "dt", "gravity"}, "adjustment")
        if "controller" in a:
            out["controller"] = R.string(a["controller"], "adjustment.controller")
        for k in ("omega_n", "zeta", "dt"):
            if k in a:
                out[k] = R.positive(a[k], f"adjustment.{k}")
        if "friction" in a:
            out["friction"] = None if a["friction"] is None else R.num(a["friction"], "adjustment.friction")
        if "gravity" in a:
            out["gravity"] = None if a["gravity"] is None else R.numbers(a["gravity"], "adjustment.gravity", 3)
    _read_planning(R, d, out)
    return out


def resolve_options(config=None, tasks=None, **kw) -> AtlasOptions:
    """Options from an atlas file (``config``), then a tasks file (``tasks``, a path; or a list of
    task dicts), then keyword arguments (None = not given). Checked for consistency."""
    unknown = set(kw) - FIELD_NAMES
    if unknown:
        raise TypeError(f"atlas: unknown option(s) {', '.join(sorted(unknown))}")
    values: dict = {}
    if config is not None:
        values.update(read_atlas_file(config))
    if tasks is not None:
        if isinstance(tasks, (str, bytes)) or hasattr(tasks, "__fspath__"):
            values.update(read_tasks_file(tasks))
        else:
            values["tasks"] = _read_tasks(_Reader("tasks"), list(tasks), "tasks")
    values.update({k: v for k, v in kw.items() if v is not None})
    o = AtlasOptions(**values)
    _check(o)
    return o


def _check(o: AtlasOptions) -> None:
    def bad(name, msg):
        raise ValueError(f"{name}: {msg}")

    if o.robot is None:
        bad("robot", "give the robot (a .yaml/.urdf file or a packaged robot's name)")
    if o.mission is None:
        bad("mission", "give the mission CSV (t_s, J1_deg … Jn_deg)")
    from ..arguments import check_samples, check_seed

    if o.samples is not None:  # None: the arm's default (docs/defaults.md)
        o.samples = check_samples(o.samples, "samples", "lock_samples")
    o.seeds = check_samples(o.seeds, "seeds", "lock_seeds")
    o.map_samples = check_samples(o.map_samples, "map_samples", "map_samples")
    o.seed = check_seed(o.seed)
    for k in ("step_deg", "cell", "omega_n", "zeta", "dt", "map_cell", "r"):
        v = getattr(o, k)
        if v is None and k in ("cell", "map_cell"):
            continue  # the arm's default
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            bad(k, f"must be a finite number > 0, got {v!r}")
    if o.thresholds is not None:
        if len(tuple(o.thresholds)) != 3:
            bad("thresholds", "expected (w_min, kappa_max, s_min)")
        o.thresholds = tuple(float(x) for x in o.thresholds)
    for k, n in (("range_deg", 2), ("gravity", 3), ("map_box", 6)):
        v = getattr(o, k)
        if v is not None:
            v = tuple(float(x) for x in v)
            if len(v) != n or not all(math.isfinite(x) for x in v):
                bad(k, f"expected {n} finite numbers, got {v!r}")
            setattr(o, k, v)
    if o.range_deg is not None and not o.range_deg[0] < o.range_deg[1]:
        bad("range_deg", f"expected lo < hi, got {o.range_deg!r}")
    if o.map_box is not None and not all(a < b for a, b in zip(o.map_box[:3], o.map_box[3:])):
        bad("map_box", f"expected [xmin, ymin, zmin, xmax, ymax, zmax] with min < max, got {o.map_box!r}")
    from ..dwwikp import MODES

    if o.map_mode not in MODES:
        bad("map_mode", f"expected one of {', '.join(MODES)}, got {o.map_mode!r}")
    from ..planning import planners

    if o.tasks and o.planner not in planners():
        bad("planner", f"{o.planner!r} is not a planner (one of {', '.join(planners())})")
    from ..failure_treatment import controllers

    if o.controller not in controllers():
        bad("controller", f"{o.controller!r} is not a controller (one of {', '.join(controllers())})")
