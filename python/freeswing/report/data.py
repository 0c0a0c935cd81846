"""What a report is drawn from: the run's typed result, its CSV series, its map and its robot (the
files a treatment writes), plus the motions of the arm rebuilt from the series."""
from __future__ import annotations

import io
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .._core import TreatmentResult


def parse_csv(text: str) -> dict:
    """A CSV with a header row → {column: float array}."""
    f = io.StringIO(text)
    names = f.readline().strip().split(",")
    a = np.loadtxt(f, delimiter=",", ndmin=2) if text.count("\n") > 1 else np.zeros((0, len(names)))
    if a.shape[1] != len(names):
        raise ValueError(f"CSV: {a.shape[1]} columns for {len(names)} names")
    return {k: a[:, i] for i, k in enumerate(names)}


def table_columns(tables) -> dict:
    """SeriesTables (``TreatmentResult.tables()``) → {file name: {column: (rows,) array}}, the
    form ``parse_csv`` gives a run's CSV files: the report draws from either source alike."""
    return {t.name: {c: t.column(c) for c in t.columns} for t in tables}


@dataclass
class RunData:
    """result: the run's typed TreatmentResult (a run just made, or its summary.json read back by
    fs.read_summary: the report draws from its fields either way); series: CSV name → columns;
    vmap: the DWWIKP VoxelMap or None; robot_path (and for URDF trees robot_base_link /
    robot_tip_link): the robot of the run; obstacles: obstacle dicts (see
    plots.interactive.obstacles), default the run's ``collision.obstacle_shapes``."""
    result: TreatmentResult
    series: dict
    vmap: object = None
    robot_path: str = ""
    obstacles: list | None = None
    robot_base_link: str | None = None
    robot_tip_link: str | None = None

    def __post_init__(self):
        if self.obstacles is None:
            self.obstacles = list(self.result.collision.obstacle_shapes)

    @classmethod
    def of_result(cls, result, series: dict, vmap=None) -> "RunData":
        """A run just made, drawn from its typed TreatmentResult (nothing read back from a file)."""
        return cls(result, series, vmap, result.robot_path, robot_base_link=result.robot_base_link,
                   robot_tip_link=result.robot_tip_link)

    @classmethod
    def from_folder(cls, folder, robot_path, base_link=None, tip_link=None) -> "RunData":
        """What a treatment wrote into ``folder`` (summary.json read back into a TreatmentResult by
        fs.read_summary, the CSV series, map.npz), with the run's robot file (the compiled app and
        ``treat`` write the same files)."""
        from pathlib import Path

        from .. import _core
        from ..voxelmap import VoxelMap

        folder = Path(folder)
        sp = folder / "summary.json"
        if not sp.is_file():
            raise FileNotFoundError(f"{sp}: no summary.json (not a treatment output folder?)")
        result = _core.read_summary(str(sp)).result
        series = {p.name: parse_csv(p.read_text()) for p in sorted(folder.glob("*.csv"))}
        vmap = VoxelMap.load(folder / "map.npz") if (folder / "map.npz").is_file() else None
        return cls(result, series, vmap, str(robot_path), robot_base_link=base_link, robot_tip_link=tip_link)

    @property
    def robot_spec(self) -> tuple:
        """(file, base link, tip link): what a worker process needs to load the robot."""
        return (str(self.robot_path), self.robot_base_link, self.robot_tip_link)

    @cached_property
    def robot(self):
        from .. import _core

        return _core.Robot.from_file(*self.robot_spec)

    def joint(self, name: str) -> int:
        return self.robot.joint_index(name)

    # -- motions -------------------------------------------------------------------------------
    def adjustment_motions(self) -> list:
        """The underactuated stage (active and passive joints move, the others braked at the
        configuration at failure) and the healthy-joint stage, on one clock."""
        from ..plots.interactive.arm import Motion
        from .page import has_adjustment

        r = self.result
        out: list = []
        p1, p2 = self.series.get("adjust_passive.csv"), self.series.get("adjust_healthy.csv")
        if not has_adjustment(r) or p1 is None or not len(p1["t_s"]):
            return out
        q0 = np.radians(np.degrees(r.q_at_failure))  # as summary.json's degrees read back
        Q = np.repeat(q0[None], len(p1["t_s"]), 0)
        Q[:, self.joint(r.adjustment.active_joint)] = np.radians(p1["active_deg"])
        Q[:, self.joint(r.failed_joint)] = np.radians(p1["passive_deg"])
        out.append(Motion("underactuated stage", p1["t_s"], Q))
        if p2 is not None and len(p2["t_s"]):
            n = self.robot.n
            Q2 = np.radians(np.column_stack([p2[f"J{i + 1}_deg"] for i in range(n)]))
            out.append(Motion("healthy-joint stage", p1["t_s"][-1] + p2["t_s"], Q2))
        return out

    def trajectory(self, task: str):
        return self.series.get(f"trajectory_{task}.csv")

    def trajectory_motion(self, task: str):
        from ..plots.interactive.arm import Motion

        tr = self.trajectory(task)
        if tr is None or not len(tr["t_s"]):
            return None
        Q = np.radians(np.column_stack([tr[f"J{i + 1}_deg"] for i in range(self.robot.n)]))
        return Motion(f"task {task}", tr["t_s"], Q)

    # -- paths ---------------------------------------------------------------------------------
    @staticmethod
    def planner_label(name: str) -> str:
        """The paper's names for its two planners; other planners keep their registry name."""
        from ..plots.planner_style import planner_label

        return planner_label(name)

    def task_paths(self, task) -> dict:
        """label → (waypoints (k, 3), the planner's PlanResult or None) of every planner that
        found a path, after the straight line from start to goal (task: a TaskResult)."""
        paths = {"straight line": (np.array([task.start, task.goal], float), None)}
        main, raw, reduced = task.main, task.main_raw, self.result.reduce
        label = self.planner_label(main.planner)
        if reduced and raw.found:
            paths[label] = (np.asarray(raw.waypoints, float).reshape(-1, 3), raw)
        if main.found:
            paths[f"{label}, reduced" if reduced else label] = (np.asarray(main.waypoints, float).reshape(-1, 3), main)
        for c in task.compare:
            if c.found:
                paths.setdefault(self.planner_label(c.planner), (np.asarray(c.waypoints, float).reshape(-1, 3), c))
        return paths
