"""The DWWIKP map as a point cloud for the browser, and the rule that keeps it small.

Downsampling rule (docs/report.md): the cloud shows at most ``max_points`` points. When the map
has more reachable cells, cells are merged into blocks of k × k × k cells, with k the smallest
integer that leaves at most ``max_points`` reachable blocks. A block sits at its centre, is
reachable when any of its cells is, and shows the LOWEST IKPI of its reachable cells, so raising
the U_min floor never keeps a block that holds a cell below the floor. Section planes use the
same blocks. Nothing is sampled at random: the same map gives the same cloud.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MAX_CLOUD_POINTS = 30_000
MAX_SECTION_STEPS = 40       # section-plane positions per axis (every j-th block layer beyond)


@dataclass
class Cloud:
    """Blocks of a map: ``values`` (bx, by, bz) float32 lowest IKPI, NaN = unreachable;
    ``k`` cells per block side; block (i, j, l) is centred at ``origin + size * (idx + 0.5)``."""
    values: np.ndarray
    origin: np.ndarray
    size: float
    k: int

    def axes(self) -> list:
        """Block-centre coordinates along x, y, z."""
        return [self.origin[a] + self.size * (np.arange(n) + 0.5) for a, n in enumerate(self.values.shape)]

    def points(self):
        """(N, 3) float32 centres and (N,) float32 IKPI of the reachable blocks (C order)."""
        idx = np.argwhere(np.isfinite(self.values))
        return ((self.origin + self.size * (idx + 0.5)).astype(np.float32),
                self.values[tuple(idx.T)].astype(np.float32))


def _block_min(u: np.ndarray, k: int) -> np.ndarray:
    """Lowest finite value of each k×k×k block (NaN where the block has none)."""
    if k == 1:
        return u.astype(np.float32, copy=False)
    pad = [(0, (-s) % k) for s in u.shape]
    v = np.pad(np.where(np.isfinite(u), u, np.inf), pad, constant_values=np.inf)
    b = [s // k for s in v.shape]
    m = v.reshape(b[0], k, b[1], k, b[2], k).min(axis=(1, 3, 5))
    return np.where(np.isfinite(m), m, np.nan).astype(np.float32)


def coarsen(vmap, max_points: int = MAX_CLOUD_POINTS) -> Cloud:
    """The map's IKPI as blocks by the downsampling rule above."""
    if max_points < 1:
        raise ValueError(f"max_points: must be >= 1, got {max_points}")
    u = np.asarray(vmap.ikpi)
    reach = np.isfinite(u)
    n = int(reach.sum())
    k = 1
    if n > max_points:
        # Start from the volume estimate and grow until the reachable blocks fit.
        k = max(2, int(np.floor((n / max_points) ** (1 / 3))))
        while True:
            pad = [(0, (-s) % k) for s in u.shape]
            r = np.pad(reach, pad)
            b = [s // k for s in r.shape]
            if int(r.reshape(b[0], k, b[1], k, b[2], k).any(axis=(1, 3, 5)).sum()) <= max_points:
                break
            k += 1
    return Cloud(values=_block_min(u, k), origin=np.asarray(vmap.origin, float),
                 size=float(vmap.cell) * k, k=k)


def floor_levels(values: np.ndarray, u_min: float | None, step: float = 0.1) -> np.ndarray:
    """Floor positions of the slider: 0, step, 2·step … below the highest IKPI, and U_min."""
    top = float(np.nanmax(values)) if np.isfinite(values).any() else 0.0
    lv = np.round(np.arange(0.0, top, step), 6)
    if u_min is not None and 0 < u_min < top:
        lv = np.unique(np.r_[lv, round(float(u_min), 6)])
    return lv if lv.size else np.zeros(1)


def section_steps(n: int, max_steps: int = MAX_SECTION_STEPS) -> np.ndarray:
    """Block layers a section slider visits: all of them, or every j-th when there are more."""
    j = max(1, int(np.ceil(n / max_steps)))
    return np.arange(0, n, j)
