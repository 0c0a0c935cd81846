"""VoxelMap: a voxel grid with named layers, shared by the DWWIKP maps and the planners.

Layer arrays have the grid's shape and C order (``layer[ix, iy, iz]``, matching the C++
``GridSpec``); cell (ix, iy, iz) spans ``origin + cell * [i, i + 1)`` per axis. The ``ikpi``
layer is float32 with NaN where the cell is unreachable. Files: ``.npz`` holding ``ikpi``,
``origin`` (3,), ``cell`` (scalar, m), ``shape`` (3,), every other layer by name, and
``meta_json`` (a JSON string of the metadata). Written atomically.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .io import atomic_write

_RESERVED = {"origin", "cell", "shape", "meta_json"}


@dataclass
class VoxelMap:
    origin: np.ndarray                   # (3,) m, min corner of cell (0, 0, 0)
    cell: float                          # m
    layers: dict = field(default_factory=dict)   # name -> array of the grid's shape
    meta: dict = field(default_factory=dict)     # JSON-able metadata

    def __post_init__(self):
        self.origin = np.asarray(self.origin, dtype=float).reshape(3)
        self.cell = float(self.cell)
        if not np.all(np.isfinite(self.origin)):
            raise ValueError("origin: must be 3 finite numbers (m)")
        if not (np.isfinite(self.cell) and self.cell > 0):
            raise ValueError("cell: must be a positive length (m)")
        shapes = {k: np.shape(v) for k, v in self.layers.items()}
        if len(set(shapes.values())) > 1:
            raise ValueError(f"layers: shapes differ: {shapes}")
        for k in self.layers:
            if k in _RESERVED:
                raise ValueError(f"layers: '{k}' is a reserved name")

    @property
    def shape(self) -> tuple:
        return tuple(next(iter(self.layers.values())).shape) if self.layers else (0, 0, 0)

    @property
    def ikpi(self) -> np.ndarray:
        return self.layers["ikpi"]

    def centers(self) -> np.ndarray:
        """(nx, ny, nz, 3) cell centres."""
        axes = [self.origin[a] + self.cell * (np.arange(n) + 0.5) for a, n in enumerate(self.shape)]
        return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)

    def locate(self, p) -> tuple | None:
        """Index (ix, iy, iz) of the cell holding point p, or None outside the grid."""
        u = np.floor((np.asarray(p, float) - self.origin) / self.cell).astype(np.int64)
        if np.any(u < 0) or np.any(u >= np.array(self.shape)):
            return None
        return tuple(int(x) for x in u)

    def save(self, path) -> Path:
        path = Path(path)
        if path.suffix != ".npz":
            raise ValueError(f"{path}: a voxel map is saved as .npz")
        arrays = {k: np.ascontiguousarray(v) for k, v in self.layers.items()}
        arrays.update(origin=self.origin, cell=np.float64(self.cell),
                      shape=np.array(self.shape, dtype=np.int64),
                      meta_json=np.array(json.dumps(self.meta)))

        def w(tmp):
            with open(tmp, "wb") as f:
                np.savez_compressed(f, **arrays)

        return atomic_write(path, w)

    @classmethod
    def load(cls, path) -> "VoxelMap":
        path = Path(path)
        if not path.exists():
            raise FileNotFoundError(f"{path}: no such map file")
        try:
            z = np.load(path, allow_pickle=False)
        except Exception as e:  # not an npz, truncated, ...
            raise ValueError(f"{path}: not a readable .npz map ({e})") from None
        with z:
            for k in ("ikpi", "origin", "cell"):
                if k not in z.files:
                    raise ValueError(f"{path}: map file lacks the field '{k}'")
            layers = {k: z[k] for k in z.files if k not in _RESERVED}
            meta = json.loads(str(z["meta_json"])) if "meta_json" in z.files else {}
            m = cls(origin=z["origin"], cell=float(z["cell"]), layers=layers, meta=meta)
        if m.ikpi.ndim != 3:
            raise ValueError(f"{path}: field 'ikpi' must be a 3-D array, got shape {m.ikpi.shape}")
        return m
