"""Fault-tolerant path planning on a DWWIKP map (docs/method.md §7, paper §4.2).

    res = freeswing.plan(vmap, start, goal, planner="astar-ikpi", r=5, u_min=1.2, reduce=True)
    res.found, res.waypoints, res.min_ikpi, ...   # a freeswing.PlanResult

``vmap`` is a :class:`freeswing.voxelmap.VoxelMap` (or the path of its ``.npz``); its ``ikpi``
layer holds U_e per cell, NaN = unreachable. Every planner is measured the same way along its path
(see docs/planning.md for the fields). The defaults of every option are those of
``freeswing.PlanRequest()`` (the C++ ``PlanRequest``).
"""
from __future__ import annotations

import os
from typing import Any, Mapping, Optional

import numpy as np

from .. import _core
from .._core import PathMeasures, PlannerSpec, PlanRequest, PlanResult
from ..arguments import check_seed
from ..voxelmap import VoxelMap

DEFAULT_PLANNER: str = _core.DEFAULT_PLANNER  # the C++ default (the treatment's too)


def planners() -> list[str]:
    """Names of the registered planners."""
    return [s.name for s in _core.planner_specs()]


def planner_specs() -> dict[str, PlannerSpec]:
    """The registered planners' specs by name: what each does (``honours_u_min``,
    ``uses_time_limit``, ``proves_infeasibility``) and its own ``params``."""
    return {s.name: s for s in _core.planner_specs()}


def planner_descriptions() -> dict[str, str]:
    return {s.name: s.description for s in _core.planner_specs()}


def as_map(vmap: VoxelMap | str | os.PathLike) -> VoxelMap:
    if isinstance(vmap, VoxelMap):
        return vmap
    if isinstance(vmap, (str, os.PathLike)):
        return VoxelMap.load(vmap)
    raise TypeError("vmap: expected a VoxelMap or the path of a map .npz file")


def grid_of(vmap: VoxelMap) -> tuple[_core.GridSpec, np.ndarray]:
    """The C++ GridSpec and the float32 IKPI array (no copy if already float32, C order)."""
    u = np.ascontiguousarray(vmap.ikpi, dtype=np.float32)
    return _core.GridSpec(vmap.origin, vmap.cell, u.shape), u


def plan(vmap: VoxelMap | str | os.PathLike, start: Any, goal: Any, planner: str = DEFAULT_PLANNER,
         options: Optional[PlanRequest] = None, *, params: Optional[Mapping[str, Any]] = None,
         arm: Optional[tuple] = None, **overrides: Any) -> PlanResult:
    """Plan a path from ``start`` to ``goal`` (m, map frame) with the named planner.

    ``options``: a :class:`PlanRequest` (default ``PlanRequest()``); keyword arguments override
    its fields: ``r``, ``u_min``, ``reduce``, ``corner_cutting``, ``seed``, ``time_limit`` (s),
    ``memory_cap`` (bytes). ``params``: the planner's own parameters
    (``planner_specs()[name].params``), values given as text or numbers.

    ``arm``: for the joint-space planners (spec ``joint_space``: ``ompl-joint:*``), the tuple ``(robot, failed_joint,
    q_start, attitude, collision_world_or_None)``; they plan in the free joints from ``q_start``
    (its end-effector at ``start``) to a collision-free IK solution at ``goal`` with ``attitude``
    (3×3), and return ``joint_path`` (configurations, rad) besides the end-effector's waypoints.

    By default the geometry is conservative: a diagonal move or a reduced segment may pass a
    face, edge or corner only if every cell sharing it is passable, and the measures count every
    cell the path touches. ``corner_cutting=True`` is the paper's variant (only the cells whose
    interior the path crosses), for comparison.

    When start/goal lie outside the map, in an unreachable cell, or (for the planners whose spec
    ``honours_u_min``) in a cell below ``u_min``, no search runs and the result's ``infeasible``
    says why (``found=False``); InputError is for malformed arguments only. When no path exists,
    or none was found in time, the result has ``found=False``. The planners whose spec says
    ``uses_time_limit`` use all of ``time_limit``; the others ignore it.
    """
    vmap = as_map(vmap)
    g, u = grid_of(vmap)
    if params is not None:
        overrides["params"] = {str(k): str(v) for k, v in params.items()}
    if "seed" in overrides:
        overrides["seed"] = check_seed(overrides["seed"])
    return _core.plan(planner, g, u, np.asarray(start, float), np.asarray(goal, float), options,
                      None if arm is None else tuple(arm), **overrides)


def measure_path(vmap: VoxelMap | str | os.PathLike, waypoints: Any, r: Optional[float] = None,
                 u_min: Optional[float] = None, corner_cutting: bool = False) -> PathMeasures:
    """Measures of any polyline (k, 3) on the map, with its per-cell IKPI profile: ``cells``
    (flat indices), ``s0``/``s1`` (arc length at entry/exit, m; equal for a cell the path only
    touches at a face, edge or corner) and ``u`` (NaN = unreachable). r, u_min: default those
    of ``PlanRequest()``."""
    vmap = as_map(vmap)
    g, u = grid_of(vmap)
    d = PlanRequest()
    return _core.measure_path(g, u, np.asarray(waypoints, float).reshape(-1, 3),
                              r=d.r if r is None else r, u_min=d.u_min if u_min is None else u_min,
                              corner_cutting=corner_cutting)


def reduce_path(vmap: VoxelMap | str | os.PathLike, waypoints: Any, u_min: Optional[float] = None,
                reachable_only: bool = False, corner_cutting: bool = False) -> np.ndarray:
    """Point reduction (paper §4.2.3) of any polyline; see _core.reduce_path."""
    vmap = as_map(vmap)
    g, u = grid_of(vmap)
    return _core.reduce_path(g, u, np.asarray(waypoints, float).reshape(-1, 3),
                             u_min=PlanRequest().u_min if u_min is None else u_min,
                             reachable_only=reachable_only, corner_cutting=corner_cutting)
