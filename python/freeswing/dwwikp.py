"""The integrated kinematics performance index (IKPI) and the DWWIKP map (docs/method.md §6,
paper §4.1).

``ikpi`` scores configurations, ``build_map`` builds the voxel map of the degraded workspace
(C++ core, parallel, deterministic for a seed and any thread count) and returns a VoxelMap.
"""
from __future__ import annotations

import copy
import math
from typing import Any, Optional

import numpy as np

from .arguments import check_samples, check_seed
from . import _core
from ._core import IkpiNormalization, MapOptions
from .io import as_read_back
from .progress import Progress
from .voxelmap import VoxelMap

MODES = ("fixed-attitude", "fixed-attitude-branch", "monte-carlo")
INDEX_KEYS = ("manipulability", "condition_number", "min_singular_value")


def _index_arrays(indices) -> list:
    get = (lambda k: indices[k]) if isinstance(indices, dict) else (lambda k: getattr(indices, k))
    try:
        return [np.asarray(get(k), float) for k in INDEX_KEYS]
    except (KeyError, AttributeError):
        raise ValueError(f"indices: expected {', '.join(INDEX_KEYS)}") from None


def ikpi_ranges(indices, kappa_scale: str = "log") -> IkpiNormalization:
    """Normalization ranges [min, max] of a sample set's indices (κ over its finite values)."""
    w, k, s = _index_arrays(indices)
    return _core.ikpi_ranges(w, k, s, kappa_scale)


def ikpi(robot_or_indices, Q=None, failed_joint=None, *, ranges=None, kappa_scale="log",
         characteristic_length=0.0):
    """IKPI u = N(w) + N(s) + 1 − N(κ) ∈ [0, 3] (docs/method.md §6); higher is better.

    Either ``ikpi(indices)`` with what ``degraded_indices`` returns (an ``IndexArrays``, or a
    dict of the same three arrays), or
    ``ikpi(robot, Q, failed_joint)`` for configurations Q ((n,) or (N, n), rad).
    ``ranges``: an :class:`IkpiNormalization` or its dict form ``{"manipulability": [lo, hi],
    "condition_number": [lo, hi], "min_singular_value": [lo, hi]}`` (κ's range in κ units also on
    the log scale; a map's ``meta["ranges"]``); None = the min and max of the given set itself.
    ``kappa_scale``: "log" (default) or "linear".
    """
    if isinstance(robot_or_indices, _core.Robot):
        if Q is None:
            raise ValueError("Q: configurations are required with a robot")
        indices = _core.degraded_indices(robot_or_indices, Q, failed_joint, characteristic_length)
    else:
        indices = robot_or_indices
        if Q is not None or failed_joint is not None:
            raise ValueError("Q, failed_joint: only with a robot as first argument")
    arrs = _index_arrays(indices)
    if ranges is None:
        ranges = _core.ikpi_ranges(*arrs, kappa_scale)
    u = _core.ikpi_from_indices(*arrs, ranges, kappa_scale)
    return float(u) if np.ndim(u) == 0 else u


def _pose_from(robot, pose_or_q, mode):
    """(4×4 pose, q or None) from a pose, a configuration, or None (monte-carlo only)."""
    if pose_or_q is None:
        if mode != "monte-carlo":
            raise ValueError("pose_or_q: fixed-attitude mode needs the pose (4×4) or the "
                             "configuration (n,) at failure")
        return None, None
    a = np.asarray(pose_or_q, dtype=float)
    if a.shape == (4, 4):
        if not np.all(np.isfinite(a)):
            raise ValueError("pose: must be finite")
        return a, None
    if a.shape == (robot.n,):
        return robot.fk(a), a
    raise ValueError(f"pose_or_q: expected a 4×4 pose or {robot.n} joint angles (rad), got shape {a.shape}")


def branch_configurations(m: VoxelMap) -> np.ndarray:
    """The branch configuration of every cell of a fixed-attitude-branch map, shape
    (nx, ny, nz, n) float32 (rad, NaN = not on the branch)."""
    names = sorted((k for k in m.layers if k.startswith("branch_q")), key=lambda k: int(k[8:]))
    if not names:
        raise ValueError("map: not a fixed-attitude-branch map (no branch_q layers)")
    return np.stack([m.layers[k] for k in names], axis=-1)


def build_map(robot, failed_joint, locked_angle, pose_or_q=None, *, options: Optional[MapOptions] = None,
              progress=None, collision=None, branch_start=None, memory_cap_mb: Optional[float] = None,
              **overrides: Any) -> VoxelMap:
    """The DWWIKP of ``robot`` with ``failed_joint`` ("J2" or 1-based) locked at ``locked_angle``
    (rad), as a VoxelMap with layers ``ikpi`` (float32, NaN = unreachable), ``count`` (int32:
    samples in the cell, or IK solutions at its centre) and the three indices (float32) of the
    configuration that gave the cell's minimum.

    ``options``: a :class:`MapOptions` (None: its defaults), e.g.
    ``MapOptions(mode="monte-carlo", cell=0.5, samples=200_000)``; any keyword of a field's name
    overrides that field (checked by the core's MapOptions: an unknown name is refused naming the
    known fields; None: not given). ``progress``, ``collision``, ``branch_start`` and
    ``memory_cap_mb`` are the run's context. The arguments, then the fields:

    pose_or_q: the end-effector pose at failure (4×4) or the configuration at failure (n,);
        fixed-attitude mode keeps its attitude. Not needed in monte-carlo mode.
    mode: "fixed-attitude" (default; min over every IK solution at the cell centre),
        "fixed-attitude-branch" (the one solution continuously connected to ``branch_start``:
        what the path follower executes) or "monte-carlo" (the paper).
    box: [xmin, ymin, zmin, xmax, ymax, zmax] (m); None = the Monte Carlo workspace's bounding
        box snapped outwards to multiples of ``cell``.
    cell: cell side (m); None = the arm's reach / 25 (docs/defaults.md; 0.5 m on ssrms_bupt).
    samples, seed: Monte Carlo samples (the map in monte-carlo mode; the normalization ranges
        and default box in both modes).
    ranges: fixed normalization ranges (see ``ikpi``); None = min/max over the samples.
    memory_cap_mb: checked before anything of the grid's or the samples' size is allocated.
    progress: None = a progress line on stderr if it is a terminal; False = silent; or a
        callable(stage, fraction).
    branch_start: fixed-attitude-branch only: the configuration (n,) the arm starts from (its
        failed joint at ``locked_angle``); default ``pose_or_q`` when that is a configuration.
        The map then has layers ``branch_q1`` … ``branch_qn`` (float32, rad, NaN = not on the
        branch) and ``meta["branch"]``.
    branch_max_step: largest joint difference (rad, max over joints) between the branch
        solutions of face-neighbouring cells, per cell width of distance between their centres
        (edge and corner neighbours: √2, √3 times it); 0 = the default (25° at a cell of reach / 25.2, in
        proportion to cell / reach, within [2°, 45°]).
    branch_solver: "continuation" (default: each cell's solution continued by Newton from the
        neighbour it is reached from; ``count`` is 1 on the branch) or "per-cell" (every IK
        solution at every centre, the nearest taken; ``count`` = solutions at the centre). The
        per-cell solve is also the fallback when the start cannot be continued to its centre.
    collision: a ``CollisionWorld`` (``freeswing.collision_world``) or None. A configuration
        that collides makes no cell reachable (monte-carlo: the sample is dropped;
        fixed-attitude: the IK solution; branch: the branch does not enter the cell); the map
        then has an int32 layer ``collision`` counting what was dropped per cell.
    branch_start_step: per-cell solver (and its fallback): Newton step (m) carrying
        ``branch_start`` to its cell's centre; 0 = the default, reach / 600.
    ik_multistart_seeds, ik_sweep_samples: options of the locked-arm IK (None = its defaults).
    """
    given = {k: v for k, v in overrides.items() if v is not None}
    if "samples" in given:
        given["samples"] = check_samples(given["samples"], "samples", "map_samples", lo=0)
    if "seed" in given:
        given["seed"] = check_seed(given["seed"])
    if "box" in given:
        given["box"] = [float(x) for x in given["box"]]
    checked = MapOptions(**given)  # each name and value checked by the core's keyword constructor
    o = MapOptions() if options is None else copy.copy(options)
    for k in given:
        setattr(o, k, getattr(checked, k))
    if memory_cap_mb is not None:  # refused above the physical memory, naming the argument
        o.memory_cap_bytes = _core.memory_budget(float(memory_cap_mb) * 2**20, "memory_cap_mb")
    if o.mode not in MODES:  # the setter checks it; kept for the message's wording
        raise ValueError(f"mode: expected one of {MODES}, got {o.mode!r}")
    pose, q = _pose_from(robot, pose_or_q, o.mode)
    if o.mode == "fixed-attitude-branch":
        if branch_start is None:
            if q is None:
                raise ValueError("branch_start: fixed-attitude-branch needs the start configuration "
                                 "(give branch_start, or the configuration as pose_or_q)")
            branch_start = q
        o.branch_start = np.asarray(branch_start, dtype=float)
    elif branch_start is not None:
        raise ValueError("branch_start: only with mode='fixed-attitude-branch'")
    attitude = np.eye(3) if pose is None else pose[:3, :3]
    if isinstance(failed_joint, str) and failed_joint.isdigit():
        failed_joint = int(failed_joint)
    shown = None
    if progress is None or progress is True:
        shown = Progress(f"map {o.mode}", enabled=True if progress else None)
        cb = shown if shown.enabled else None
    else:
        cb = progress or None
    try:
        d = _core.build_dwwikp(robot, failed_joint, float(locked_angle), attitude, o, cb, collision)
    finally:
        if shown is not None:
            shown.close()
    if d.infeasible:  # the request cannot be mapped (the branch start): the caller's to change
        raise _core.InputError(f"map: {d.infeasible}")
    return map_to_voxelmap(d, robot, failed_joint, float(locked_angle), o, pose=pose, q=q)


def _ranges(n) -> dict:
    """An IkpiNormalization as the map JSON's "ranges"."""
    return {k: [getattr(n, k).lo, getattr(n, k).hi] for k in INDEX_KEYS} | {"kappa_scale": n.kappa_scale}


def map_to_voxelmap(d: "_core.DwwikpMap", robot, failed_joint, locked_angle: float,
                    options: Optional[MapOptions] = None, pose=None, q=None) -> VoxelMap:
    """A C++ DwwikpMap as a VoxelMap: its layers, and as metadata the map's typed fields (the
    values and units of its JSON form, the serialiser summary.json uses) plus what it was built
    from."""
    k = robot.joint_index(failed_joint)
    g = d.grid
    deg = 180.0 / math.pi  # the core's kDegPerRad
    meta: dict[str, Any] = {
        "kind": "dwwikp",
        "robot": robot.name,
        "failed_joint": robot.joint_names[k],
        "locked_angle_rad": float(locked_angle),
        "locked_angle_deg": float(np.degrees(locked_angle)),
        "mode": d.mode, "ranges": as_read_back(_ranges(d.normalization)), "kappa_scale": d.normalization.kappa_scale,
        "ranges_from": "given" if options is not None and options.ranges is not None else "samples (min, max)",
        "characteristic_length": 0.0 if options is None else float(options.characteristic_length),
        "samples": d.samples,
        "seed": None if options is None else int(options.seed),
        **as_read_back({"cell": g.cell, "box": [*g.origin, *g.max_corner], "cells": g.size,
                        "reachable_cells": d.reachable_cells, "continuum_cells": d.continuum_cells,
                        "coverage_ratio": d.coverage_ratio, "sample_bbox": [*d.sample_lo, *d.sample_hi]}),
        "pose": None if pose is None else np.asarray(pose).tolist(),
        "q_deg": None if q is None else np.degrees(q).tolist(),
    }
    layers = {name: getattr(d, name) for name in ("ikpi", "count", *INDEX_KEYS)}
    if d.collision is not None:
        layers["collision"] = d.collision
        meta["collision_cells"] = int(((d.collision > 0) & np.isnan(d.ikpi)).sum())  # emptied only by collisions
    if d.branch_q is not None:
        bq, B = d.branch_q, d.branch
        layers.update({f"branch_q{i + 1}": bq[..., i].copy() for i in range(bq.shape[-1])})
        start = None if options is None or options.branch_start is None else np.degrees(options.branch_start).tolist()
        meta["branch"] = {**as_read_back({"start_cell": list(g.unflat(B.start_cell)),
                                          "start_distance_deg": B.start_distance * deg,
                                          "start_continued": B.start_continued, "max_step_deg": B.max_step * deg,
                                          "rejected_steps": B.rejected_steps, "rejected_seams": B.rejected_seams,
                                          "solver": B.solver}), "start_q_deg": start}
    return VoxelMap(origin=np.asarray(g.origin), cell=float(g.cell), layers=layers, meta=meta)
