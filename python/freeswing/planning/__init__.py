"""Fault-tolerant path planning on a DWWIKP map (SPEC §7, paper §4.2).

    res = freeswing.plan(vmap, start, goal, planner="astar-ikpi", r=5, u_min=1.2, reduce=True)
    res["found"], res["waypoints"], res["min_ikpi"], ...

``vmap`` is a :class:`freeswing.voxelmap.VoxelMap` (or a path to its ``.npz``); its ``ikpi`` layer
holds U_e per cell, NaN = unreachable. Every planner is measured the same way along its path (see
docs/planning.md for the keys).
"""
from __future__ import annotations

import os

import numpy as np

from .. import _core
from ..arguments import check_seed
from ..voxelmap import VoxelMap

DEFAULT_PLANNER = "astar-ikpi"


def planners() -> list[str]:
    """Names of the registered planners."""
    return [p["name"] for p in _core.planners()]


def planner_descriptions() -> dict[str, str]:
    return {p["name"]: p["description"] for p in _core.planners()}


def as_map(vmap) -> VoxelMap:
    if isinstance(vmap, VoxelMap):
        return vmap
    if isinstance(vmap, (str, os.PathLike)):
        return VoxelMap.load(vmap)
    raise TypeError("vmap: expected a VoxelMap or the path of a map .npz file")


def grid_of(vmap: VoxelMap):
    """The C++ GridSpec and the float32 IKPI array (no copy if already float32, C order)."""
    u = np.ascontiguousarray(vmap.ikpi, dtype=np.float32)
    return _core.GridSpec(vmap.origin, vmap.cell, u.shape), u


def plan(vmap, start, goal, planner: str = DEFAULT_PLANNER, r: float = 5.0, u_min: float = 1.2,
         reduce: bool = False, seed: int = 0, time_limit: float = 1.0,
         memory_cap: float | None = None, corner_cutting: bool = False, arm=None) -> dict:
    """Plan a path from ``start`` to ``goal`` (m, map frame).

    ``arm``: for the joint-space planners (``ompl-joint:*``), the tuple ``(robot, failed_joint,
    q_start, attitude, collision_world_or_None)``; they plan in the free joints from ``q_start``
    (its end-effector at ``start``) to a collision-free IK solution at ``goal`` with ``attitude``
    (3×3), and return ``joint_path`` (configurations, rad) besides the end-effector's waypoints.

    By default the geometry is conservative: a diagonal move or a reduced segment may pass a
    face, edge or corner only if every cell sharing it is passable, and the measures count every
    cell the path touches. ``corner_cutting=True`` is the paper's variant (only the cells whose
    interior the path crosses), for comparison.

    Raises InputError when start/goal lie outside the map, in an unreachable cell, or (for the
    planners that honour ``u_min``, i.e. all but ``astar``) in a cell below ``u_min``. When no path
    exists the result has ``found=False``. ``time_limit`` (s) bounds the sampling-based planners,
    which use all of it; the grid planners ignore it.
    """
    vmap = as_map(vmap)
    g, u = grid_of(vmap)
    if memory_cap is None:  # the default budget: 2 GiB, or half the physical memory
        memory_cap = _core.default_memory_budget()
    seed = check_seed(seed)
    res = _core.plan(planner, g, u, np.asarray(start, float), np.asarray(goal, float), r=r, u_min=u_min,
                     reduce=reduce, seed=seed, time_limit=time_limit, memory_cap=memory_cap,
                     corner_cutting=corner_cutting, arm=None if arm is None else tuple(arm))
    res.update(start=[float(x) for x in start], goal=[float(x) for x in goal], r=float(r),
               u_min=float(u_min), reduce=bool(reduce), seed=int(seed), time_limit=float(time_limit),
               corner_cutting=bool(corner_cutting))
    return res


def measure_path(vmap, waypoints, r: float = 5.0, u_min: float = 1.2, corner_cutting: bool = False) -> dict:
    """Measures of any polyline (k, 3) on the map, with its per-cell IKPI profile: ``cells``
    (flat indices), ``s0``/``s1`` (arc length at entry/exit, m; equal for a cell the path only
    touches at a face, edge or corner) and ``u`` (NaN = unreachable)."""
    vmap = as_map(vmap)
    g, u = grid_of(vmap)
    return _core.measure_path(g, u, np.asarray(waypoints, float).reshape(-1, 3), r=r, u_min=u_min,
                              corner_cutting=corner_cutting)


def reduce_path(vmap, waypoints, u_min: float = 1.2, reachable_only: bool = False,
                corner_cutting: bool = False) -> np.ndarray:
    """Point reduction (paper §4.2.3) of any polyline; see _core.reduce_path."""
    vmap = as_map(vmap)
    g, u = grid_of(vmap)
    return _core.reduce_path(g, u, np.asarray(waypoints, float).reshape(-1, 3), u_min=u_min,
                             reachable_only=reachable_only, corner_cutting=corner_cutting)


RESULT_KEYS = ["planner", "found", "status", "length_m", "cost", "search_cost", "min_ikpi", "mean_ikpi",
               "cells_passed", "cells_below_u_min", "cells_unreachable", "expansions", "time_s",
               "reduce_time_s", "raw_waypoints"]


def to_json(res: dict) -> dict:
    """A JSON-able copy of a plan result (waypoints as lists; NaN/inf become null on writing)."""
    out = dict(res)
    out["waypoints"] = np.asarray(res["waypoints"]).tolist()
    out["num_waypoints"] = len(out["waypoints"])
    return out
