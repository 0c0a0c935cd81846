"""The atlas on disk: a folder of Parquet partitions (a pyarrow dataset) plus ``_atlas.json``.

Each partition is written whole or not at all (a temporary file renamed into place), so an
interrupted run leaves only complete partitions; a rerun reads the rows already there and
skips them. ``_atlas.json`` records the options that decide a row's numbers and the robot file's
hash: a rerun with other options is refused rather than mixing two atlases in one table. Readers
(pandas, pyarrow, Dask) ignore the files that start with ``_`` or ``.``.
"""
from __future__ import annotations

import json
import uuid
from pathlib import Path

import numpy as np

META = "_atlas.json"
FORMAT = "freeswing-atlas/1"

# (column, pyarrow type name); the per-task columns follow the adjustment's.
_BASE = [
    ("t_s", "float64"), ("failed_joint", "string"), ("joint", "int32"), ("seed", "uint64"),
    ("status", "string"), ("message", "string"),
    ("q_deg", "list<float64>"), ("rate_deg_s", "list<float64>"),
    ("best_angle_deg", "float64"), ("set_a_count", "int64"), ("set_b_count", "int64"),
    ("set_c_count", "int64"), ("volume_m3", "float64"), ("volume_std_m3", "float64"),
    ("best_configuration_deg", "list<float64>"),
    ("adjust_feasible", "bool"), ("locked_at_deg", "float64"), ("settle_time_s", "float64"),
    ("healthy_time_s", "float64"), ("ee_excursion_m", "float64"),
    ("reachable_band_deg", "list<float64>"),
]
_TAIL = [("worker", "string"), ("time_s", "float64"), ("cpu_time_s", "float64")]


def columns(task_names) -> list:
    task_cols = []
    for n in task_names:
        task_cols += [(f"task_{n}_reachable", "bool"), (f"task_{n}_path_length_m", "float64")]
    return _BASE + task_cols + _TAIL


def schema(task_names):
    import pyarrow as pa

    types = {"float64": pa.float64(), "string": pa.string(), "int32": pa.int32(), "int64": pa.int64(),
             "uint64": pa.uint64(), "bool": pa.bool_(), "list<float64>": pa.list_(pa.float64())}
    return pa.schema([(c, types[t]) for c, t in columns(task_names)])


class AtlasStore:
    """The output folder of one atlas. ``meta``: what ``_atlas.json`` must hold (a resumed run
    must match it on ``row_options`` and ``robot_sha256``)."""

    def __init__(self, path, meta: dict):
        self.path = Path(path)
        if self.path.exists() and not self.path.is_dir():
            raise ValueError(f"out: {self.path} exists and is not an atlas folder")
        from ..io import jsonable

        self.meta = meta = json.loads(json.dumps(jsonable(meta)))  # as read back from the file
        self.task_names = [t["name"] for t in meta["row_options"]["planning"]["tasks"]]
        self.schema = schema(self.task_names)
        self.run_id = uuid.uuid4().hex[:8]  # names this run's partitions
        self._part = 0
        mf = self.path / META
        if mf.exists():
            old = json.loads(mf.read_text())
            for k in ("format", "robot_sha256", "row_options"):
                if old.get(k) != meta.get(k):
                    diff = _first_difference(old.get(k), meta.get(k))
                    raise ValueError(f"out: {self.path} holds an atlas made with other options "
                                     f"({k}{diff}); give another --out, or the same options to resume")
        elif self.path.exists() and any(self.path.glob("*.parquet")):
            raise ValueError(f"out: {self.path} holds Parquet files but no {META}: not an atlas folder")

    def open(self) -> None:
        from ..io import write_json

        self.path.mkdir(parents=True, exist_ok=True)
        if not (self.path / META).exists():
            write_json(self.path / META, self.meta)

    def read(self):
        """Every row written so far, as a DataFrame (empty with the columns if none)."""
        import pandas as pd
        import pyarrow.dataset as ds

        if not self.path.is_dir() or not any(self.path.glob("*.parquet")):
            return self.schema.empty_table().to_pandas()
        table = ds.dataset(str(self.path), format="parquet", schema=self.schema).to_table()
        df = table.to_pandas()
        if not len(df):
            return pd.DataFrame(columns=self.schema.names)
        # A row recomputed by --retry-errors is in a later partition than its error: keep it.
        order = np.argsort((df["status"] == "error").to_numpy(), kind="stable")
        return df.iloc[order].drop_duplicates(["t_s", "failed_joint"], keep="first").reset_index(drop=True)

    def write(self, rows: list) -> Path | None:
        """Write rows as one new partition, atomically. Returns its path."""
        if not rows:
            return None
        import pyarrow as pa
        import pyarrow.parquet as pq

        from ..io import atomic_write

        cols = {c: [_clean(r.get(c)) for r in rows] for c in self.schema.names}
        table = pa.Table.from_pydict(cols, schema=self.schema)
        self._part += 1
        path = self.path / f"part-{self.run_id}-{self._part:05d}.parquet"
        atomic_write(path, lambda tmp: pq.write_table(table, tmp))
        return path


def _clean(v):
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    return v


def _first_difference(a, b) -> str:
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if a.get(k) != b.get(k):
                return f".{k}{_first_difference(a.get(k), b.get(k))}"
        return ""
    return f": {a!r} then, {b!r} now"
