"""VoxelMap: a voxel grid with named layers, shared by the DWWIKP maps and the planners.

Layer arrays have the grid's shape and C order (``layer[ix, iy, iz]``, matching the C++
``GridSpec``); cell (ix, iy, iz) spans ``origin + cell * [i, i + 1)`` per axis. The ``ikpi``
layer is float32 with NaN where the cell is unreachable. Files (written atomically, read back
identical):

- ``.npz`` holding ``ikpi``, ``origin`` (3,), ``cell`` (scalar, m), ``shape`` (3,), every other
  layer by name, and ``meta_json`` (a JSON string of the metadata);
- ``.vti``: VTK XML ImageData (ParaView opens it): every layer as cell data, base64 + zlib,
  the metadata JSON as a UInt8 field-data array ``freeswing_meta_json``; written without vtk;
- ``.json`` (``save_meta``): the metadata plus the grid (origin, cell, shape, layer dtypes).
"""
from __future__ import annotations

import base64
import json
import xml.etree.ElementTree as ET
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .io import atomic_write, jsonable, write_json

_RESERVED = {"origin", "cell", "shape", "meta_json"}


@dataclass
class VoxelMap:
    origin: Any                          # (3,) m, min corner of cell (0, 0, 0); stored as an array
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

    def __repr__(self) -> str:
        # One line, like the typed results: the grid, the reachable count and the layer names
        # (the arrays themselves are thousands of characters).
        ik = self.layers.get("ikpi")
        reach = "" if ik is None else f", reachable={int(np.count_nonzero(np.isfinite(ik)))}/{ik.size} cells"
        o = ", ".join(f"{x:.6g}" for x in self.origin)
        mode = f", mode={self.meta['mode']!r}" if isinstance(self.meta.get("mode"), str) else ""
        return (f"VoxelMap(shape={self.shape}, cell={self.cell:g} m, origin=({o}){reach}, "
                f"layers={list(self.layers)}{mode})")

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
        """Write the map as .npz or .vti (chosen by the file's suffix)."""
        path = Path(path)
        if path.suffix == ".vti":
            return self.save_vti(path)
        if path.suffix != ".npz":
            raise ValueError(f"{path}: a voxel map is saved as .npz or .vti")
        arrays: dict[str, Any] = {k: np.ascontiguousarray(v) for k, v in self.layers.items()}
        arrays.update(origin=self.origin, cell=np.float64(self.cell),
                      shape=np.array(self.shape, dtype=np.int64),
                      meta_json=np.array(json.dumps(self.meta)))

        def w(tmp):
            with open(tmp, "wb") as f:
                np.savez_compressed(f, **arrays)

        return atomic_write(path, w)

    @classmethod
    def load(cls, path) -> "VoxelMap":
        """Read a map written by save() (.npz, or .vti by its suffix)."""
        path = Path(path)
        if not path.exists():
            raise FileNotFoundError(f"{path}: no such map file")
        if path.suffix == ".vti":
            return cls.load_vti(path)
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

    # ---- metadata sidecar ------------------------------------------------------------------

    def save_meta(self, path) -> Path:
        """JSON metadata: the map's meta plus its grid and layer dtypes."""
        return write_json(path, {**self.meta, "grid": {
            "origin": self.origin.tolist(), "cell": self.cell, "shape": list(self.shape),
            "layers": {k: str(v.dtype) for k, v in self.layers.items()}}})

    # ---- VTK ImageData (.vti) --------------------------------------------------------------

    def save_vti(self, path) -> Path:
        """VTK XML ImageData: layers as cell data (x fastest, as VTK wants), zlib-compressed."""
        path = Path(path)
        nx, ny, nz = self.shape
        root = ET.Element("VTKFile", type="ImageData", version="1.0", byte_order="LittleEndian",
                          header_type="UInt64", compressor="vtkZLibDataCompressor")
        img = ET.SubElement(root, "ImageData", WholeExtent=f"0 {nx} 0 {ny} 0 {nz}",
                            Origin=" ".join(repr(float(x)) for x in self.origin),
                            Spacing=" ".join([repr(self.cell)] * 3))
        fd = ET.SubElement(img, "FieldData")
        meta = np.frombuffer(json.dumps(jsonable(self.meta)).encode(), dtype=np.uint8)
        _vti_array(fd, "freeswing_meta_json", meta, NumberOfTuples=str(meta.size))
        piece = ET.SubElement(img, "Piece", Extent=f"0 {nx} 0 {ny} 0 {nz}")
        cd = ET.SubElement(piece, "CellData", Scalars="ikpi" if "ikpi" in self.layers else "")
        for name, arr in self.layers.items():
            _vti_array(cd, name, np.asarray(arr).ravel(order="F"))
        tree = ET.ElementTree(root)

        def w(tmp):
            tree.write(tmp, encoding="utf-8", xml_declaration=True)

        return atomic_write(path, w)

    @classmethod
    def load_vti(cls, path) -> "VoxelMap":
        path = Path(path)
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as e:
            raise ValueError(f"{path}: not a readable .vti file ({e})") from None
        img = root.find("ImageData")
        if root.get("type") != "ImageData" or img is None:
            raise ValueError(f"{path}: not a VTK ImageData file")
        ext = [int(x) for x in img.get("WholeExtent", "").split()]
        shape = (ext[1] - ext[0], ext[3] - ext[2], ext[5] - ext[4])
        spacing = [float(x) for x in img.get("Spacing", "").split()]
        if len(set(spacing)) != 1:
            raise ValueError(f"{path}: cells must be cubes (Spacing {spacing})")
        comp = root.get("compressor") == "vtkZLibDataCompressor"
        htype = np.dtype("<u8" if root.get("header_type", "UInt32") == "UInt64" else "<u4")
        meta = {}
        for da in img.iterfind("FieldData/DataArray"):
            if da.get("Name") == "freeswing_meta_json":
                meta = json.loads(_vti_decode(da, comp, htype).tobytes().decode())
        layers = {}
        for da in img.iterfind("Piece/CellData/DataArray"):
            a = _vti_decode(da, comp, htype)
            layers[da.get("Name")] = a.reshape(shape, order="F").copy(order="C")
        if "ikpi" not in layers:
            raise ValueError(f"{path}: map file lacks the cell array 'ikpi'")
        return cls(origin=np.array([float(x) for x in img.get("Origin", "").split()]), cell=spacing[0],
                   layers=layers, meta=meta)


_VTK_TYPES = {"float32": "Float32", "float64": "Float64", "int8": "Int8", "uint8": "UInt8",
              "int16": "Int16", "uint16": "UInt16", "int32": "Int32", "uint32": "UInt32",
              "int64": "Int64", "uint64": "UInt64"}
_NP_TYPES = {v: k for k, v in _VTK_TYPES.items()}
_BLOCK = 1 << 15


def _vti_array(parent, name, a, **attrs):
    """A base64, zlib-compressed DataArray (VTK's block header: nblocks, block, last, sizes)."""
    a = np.ascontiguousarray(a)
    if a.dtype == np.bool_:
        a = a.astype(np.uint8)
    if a.dtype.name not in _VTK_TYPES:
        raise ValueError(f"layers['{name}']: dtype {a.dtype} has no VTK type")
    raw = a.astype(a.dtype.newbyteorder("<"), copy=False).tobytes()
    blocks = [zlib.compress(raw[i:i + _BLOCK]) for i in range(0, len(raw), _BLOCK)] or [zlib.compress(b"")]
    last = len(raw) - (len(blocks) - 1) * _BLOCK if raw else 0
    header = np.array([len(blocks), _BLOCK, last, *map(len, blocks)], dtype="<u8")
    el = ET.SubElement(parent, "DataArray", type=_VTK_TYPES[a.dtype.name], Name=name,
                       format="binary", **attrs)
    el.text = base64.b64encode(header.tobytes()).decode() + base64.b64encode(b"".join(blocks)).decode()


def _vti_decode(da, compressed, htype) -> np.ndarray:
    dtype = np.dtype(_NP_TYPES[da.get("type")]).newbyteorder("<")
    if da.get("format") != "binary":
        raise ValueError(f"DataArray {da.get('Name')}: only format='binary' is read")
    text = "".join(da.text.split())
    hs = htype.itemsize
    if not compressed:
        raw = base64.b64decode(text)
        n = int(np.frombuffer(raw[:hs], htype)[0])
        return np.frombuffer(raw[hs:hs + n], dtype)
    def b64len(nbytes):
        return 4 * -(-nbytes // 3)
    nb = int(np.frombuffer(base64.b64decode(text[:b64len(hs)])[:hs], htype)[0])
    hlen = b64len(hs * (3 + nb))
    header = np.frombuffer(base64.b64decode(text[:hlen])[:hs * (3 + nb)], htype)
    data = base64.b64decode(text[hlen:])
    out, pos = [], 0
    for size in header[3:]:
        out.append(zlib.decompress(data[pos:pos + int(size)]))
        pos += int(size)
    return np.frombuffer(b"".join(out), dtype)
