"""The integrated kinematics performance index (IKPI) and the DWWIKP map (SPEC §6, paper §4.1).

``ikpi`` scores configurations, ``build_map`` builds the voxel map of the degraded workspace
(C++ core, parallel, deterministic for a seed and any thread count) and returns a VoxelMap.
"""
from __future__ import annotations

import numpy as np

from .arguments import check_samples, check_seed
from . import _core
from .progress import Progress
from .voxelmap import VoxelMap

MODES = ("fixed-attitude", "fixed-attitude-branch", "monte-carlo")
INDEX_KEYS = ("manipulability", "condition_number", "min_singular_value")


def ikpi_ranges(indices: dict, kappa_scale: str = "log") -> dict:
    """Normalization ranges [min, max] of a sample set's indices (κ over its finite values)."""
    return _core.ikpi_ranges(*(np.asarray(indices[k], float) for k in INDEX_KEYS), kappa_scale)


def ikpi(robot_or_indices, Q=None, failed_joint=None, *, ranges=None, kappa_scale="log",
         characteristic_length=0.0):
    """IKPI u = N(w) + N(s) + 1 − N(κ) ∈ [0, 3] (SPEC §6); higher is better.

    Either ``ikpi(indices)`` with a dict like ``degraded_indices`` returns, or
    ``ikpi(robot, Q, failed_joint)`` for configurations Q ((n,) or (N, n), rad).
    ``ranges``: dict ``{"manipulability": [lo, hi], "condition_number": [lo, hi],
    "min_singular_value": [lo, hi]}`` (κ's range in κ units also on the log scale); None = the
    min and max of the given set itself. ``kappa_scale``: "log" (default) or "linear".
    """
    if isinstance(robot_or_indices, _core.Robot):
        if Q is None:
            raise ValueError("Q: configurations are required with a robot")
        indices = _core.degraded_indices(robot_or_indices, Q, failed_joint, characteristic_length)
    else:
        indices = robot_or_indices
        if Q is not None or failed_joint is not None:
            raise ValueError("Q, failed_joint: only with a robot as first argument")
    for k in INDEX_KEYS:
        if k not in indices:
            raise ValueError(f"indices: missing '{k}'")
    arrs = [np.asarray(indices[k], float) for k in INDEX_KEYS]
    if ranges is None:
        ranges = _core.ikpi_ranges(*arrs, kappa_scale)
    u = _core.ikpi_from_indices(*arrs, dict(ranges), kappa_scale)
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


def build_map(robot, failed_joint, locked_angle, pose_or_q=None, *, mode="fixed-attitude",
              box=None, cell=None, samples=200_000, seed=0, ranges=None, kappa_scale="log",
              characteristic_length=0.0, memory_cap_mb=2048.0, progress=None, branch_start=None,
              branch_max_step=0.0, branch_solver="continuation", collision=None,
              branch_start_step=0.0, ik_multistart_seeds=None, ik_sweep_samples=None) -> VoxelMap:
    """The DWWIKP of ``robot`` with ``failed_joint`` ("J2" or 1-based) locked at ``locked_angle``
    (rad), as a VoxelMap with layers ``ikpi`` (float32, NaN = unreachable), ``count`` (int32:
    samples in the cell, or IK solutions at its centre) and the three indices (float32) of the
    configuration that gave the cell's minimum.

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
    if mode not in MODES:
        raise ValueError(f"mode: expected one of {MODES}, got {mode!r}")
    pose, q = _pose_from(robot, pose_or_q, mode)
    if mode == "fixed-attitude-branch":
        if branch_start is None:
            if q is None:
                raise ValueError("branch_start: fixed-attitude-branch needs the start configuration "
                                 "(give branch_start, or the configuration as pose_or_q)")
            branch_start = q
        branch_start = np.asarray(branch_start, dtype=float)
    elif branch_start is not None:
        raise ValueError("branch_start: only with mode='fixed-attitude-branch'")
    attitude = np.eye(3) if pose is None else pose[:3, :3]
    if isinstance(failed_joint, str) and failed_joint.isdigit():
        failed_joint = int(failed_joint)
    shown = None
    if progress is None or progress is True:
        shown = Progress(f"map {mode}", enabled=True if progress else None)
        cb = shown if shown.enabled else None
    else:
        cb = progress or None
    samples = check_samples(samples, "samples", "map_samples", lo=0)
    seed = check_seed(seed)
    try:
        d = _core.build_dwwikp(robot, failed_joint, float(locked_angle), attitude, mode,
                               int(samples), int(seed), float(cell or 0.0),
                               None if box is None else [float(x) for x in box],
                               None if ranges is None else dict(ranges), kappa_scale,
                               float(characteristic_length), float(memory_cap_mb), cb,
                               branch_start, float(branch_max_step), str(branch_solver),
                               collision, float(branch_start_step), int(ik_multistart_seeds or 0),
                               int(ik_sweep_samples or 0))
    finally:
        if shown is not None:
            shown.close()
    k = robot.joint_index(failed_joint)
    origin = np.asarray(d["origin"], float)
    shape = tuple(int(x) for x in d["shape"])
    meta = {
        "kind": "dwwikp",
        "robot": robot.name,
        "failed_joint": robot.joint_names[k],
        "locked_angle_rad": float(locked_angle),
        "locked_angle_deg": float(np.degrees(locked_angle)),
        "mode": mode,
        "ranges": d["ranges"],
        "kappa_scale": d["ranges"]["kappa_scale"],
        "ranges_from": "given" if ranges is not None else "samples (min, max)",
        "characteristic_length": float(characteristic_length),
        "samples": int(d["samples"]),
        "seed": int(seed),
        "cell": float(d["cell"]),
        "box": [*origin.tolist(), *(origin + d["cell"] * np.array(shape)).tolist()],
        "cells": int(np.prod(shape)),
        "reachable_cells": int(d["reachable_cells"]),
        "coverage_ratio": float(d["coverage_ratio"]),
        "sample_bbox": [*np.asarray(d["sample_lo"]).tolist(), *np.asarray(d["sample_hi"]).tolist()],
        "pose": None if pose is None else pose.tolist(),
        "q_deg": None if q is None else np.degrees(q).tolist(),
    }
    layers = {name: d[name] for name in ("ikpi", "count", *INDEX_KEYS, "collision") if name in d}
    if "collision" in d:
        meta["collision_cells"] = int(np.sum((d["collision"] > 0) & np.isnan(d["ikpi"])))
    if "branch_q" in d:
        bq = d["branch_q"]
        layers.update({f"branch_q{i + 1}": bq[..., i].copy() for i in range(bq.shape[-1])})
        meta["branch"] = {**{k: (list(v) if k == "start_cell" else v) for k, v in d["branch"].items()},
                          "start_q_deg": np.degrees(branch_start).tolist()}
    return VoxelMap(origin=origin, cell=float(d["cell"]), layers=layers, meta=meta)
