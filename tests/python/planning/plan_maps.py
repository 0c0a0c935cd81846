"""Synthetic IKPI maps for the planning tests (no robot involved)."""
from __future__ import annotations

import numpy as np

from freeswing.voxelmap import VoxelMap


def random_map(shape, seed, p_unreachable=0.25, lo=0.4, hi=3.0, cell=0.5, origin=(-1.0, 2.0, 0.5)):
    rng = np.random.default_rng(seed)
    u = rng.uniform(lo, hi, size=shape).astype(np.float32)
    u[rng.random(shape) < p_unreachable] = np.nan
    return VoxelMap(origin=np.array(origin), cell=cell, layers={"ikpi": u})


def shell_map(cell=0.5):
    """The paper's 22 × 22 × 21 m box: reachable in a spherical shell 3 m ≤ ρ ≤ 10.5 m around the
    origin, with a smooth IKPI field and a low-IKPI slab (U = 0.8) across x ∈ [-1, 1] m that has one
    good window near y = -6 m. The straight line between (-6, 3, 0.3) and (4.5, 2.4, 0.3) crosses the
    unreachable core and the slab."""
    lo = np.array([-11.0, -11.0, -10.5])
    shape = tuple(int(round(x)) for x in np.array([22.0, 22.0, 21.0]) / cell)
    axes = [lo[a] + cell * (np.arange(n) + 0.5) for a, n in enumerate(shape)]
    x, y, z = np.meshgrid(*axes, indexing="ij")
    rho = np.sqrt(x**2 + y**2 + z**2)
    u = 1.9 + 0.9 * np.sin(x / 2.3) * np.cos(y / 3.1) * np.cos(z / 2.7)
    slab = (np.abs(x) <= 1.0) & ~((np.abs(y + 6.0) <= 1.5) & (np.abs(z) <= 2.0))
    u = np.where(slab, 0.8, u)
    u = np.where((rho < 3.0) | (rho > 10.5), np.nan, u).astype(np.float32)
    return VoxelMap(origin=lo, cell=cell, layers={"ikpi": u})


SHELL_START = (-6.0, 3.0, 0.3)
SHELL_GOAL = (4.5, 2.4, 0.3)


def center_index(vmap, p):
    return vmap.locate(p)
