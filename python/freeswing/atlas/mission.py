"""A mission: the states the arm passes through during a manoeuvre, read from CSV.

Columns: ``t_s``, ``J1_deg`` … ``Jn_deg`` and optionally ``J1_rate_deg_s`` … ``Jn_rate_deg_s``
(all of them or none; without them the arm is taken at rest at every state, as ``freeswing
adjust`` does without ``--dq-deg-s``). Other columns (the ``segment`` of a trajectory CSV) are
ignored; an angle or rate column of a joint the robot does not have is an error.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

_JOINT_COL = re.compile(r"^J\d+_(deg|rate_deg_s)$")


@dataclass(frozen=True)
class Mission:
    path: str
    t_s: np.ndarray        # (m,), sorted, unique
    q_deg: np.ndarray      # (m, n)
    rate_deg_s: np.ndarray | None  # (m, n) or None (at rest)

    def __len__(self) -> int:
        return len(self.t_s)


def read_mission(path, robot) -> Mission:
    """Read and check a mission CSV against ``robot`` (joint count and limits). Errors name the
    file, the column and the row (1-based data rows)."""
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such mission file")
    try:
        df = pd.read_csv(path, skipinitialspace=True, comment="#")
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as e:
        raise ValueError(f"{path}: not a readable CSV file ({e})") from None
    df.columns = [str(c).strip() for c in df.columns]
    n = robot.n
    angle_cols = [f"J{i + 1}_deg" for i in range(n)]
    rate_cols = [f"J{i + 1}_rate_deg_s" for i in range(n)]
    known = {"t_s", *angle_cols, *rate_cols}
    for c in df.columns:
        if c not in known and _JOINT_COL.match(c):
            raise ValueError(f"{path}: column '{c}' is not a joint column of robot '{robot.name}' "
                             f"(expected J1_deg … J{n}_deg and optionally J1_rate_deg_s … J{n}_rate_deg_s)")
    for c in ["t_s", *angle_cols]:
        if c not in df.columns:
            raise ValueError(f"{path}: missing column '{c}' (robot '{robot.name}' has {n} joints)")
    if len(df) == 0:
        raise ValueError(f"{path}: no states (the file has a header only)")
    have_rates = [c for c in rate_cols if c in df.columns]
    if have_rates and len(have_rates) != n:
        missing = [c for c in rate_cols if c not in df.columns]
        raise ValueError(f"{path}: rate columns are all or none; missing '{missing[0]}'")

    def numbers(cols):
        out = np.empty((len(df), len(cols)))
        for j, c in enumerate(cols):
            v = pd.to_numeric(df[c], errors="coerce").to_numpy(float)
            bad = np.flatnonzero(~np.isfinite(v))
            if bad.size:
                raise ValueError(f"{path}: column '{c}', row {bad[0] + 1}: "
                                 f"{df[c].iloc[bad[0]]!r} is not a finite number")
            out[:, j] = v
        return out

    t = numbers(["t_s"])[:, 0]
    q = numbers(angle_cols)
    rates = numbers(rate_cols) if have_rates else None
    lo, hi = np.degrees(robot.lower), np.degrees(robot.upper)
    out_lo, out_hi = q < lo - 1e-9, q > hi + 1e-9
    if (out_lo | out_hi).any():
        i, j = np.argwhere(out_lo | out_hi)[0]
        raise ValueError(f"{path}: column '{angle_cols[j]}', row {i + 1}: {q[i, j]:g} deg is outside "
                         f"the joint's limits [{lo[j]:g}, {hi[j]:g}] deg")
    order = np.argsort(t, kind="stable")
    ts = t[order]
    dup = np.flatnonzero(np.diff(ts) == 0)
    if dup.size:
        rows = np.flatnonzero(t == ts[dup[0]]) + 1
        raise ValueError(f"{path}: column 't_s': rows {rows[0]} and {rows[1]} have the same time {ts[dup[0]]:g} s")
    return Mission(str(path), ts, q[order], None if rates is None else rates[order])


def write_mission(path, t_s, q_deg, rate_deg_s=None) -> Path:
    """Write a mission CSV (whole or not at all)."""
    from ..io import atomic_write

    t_s = np.asarray(t_s, float)
    q_deg = np.atleast_2d(np.asarray(q_deg, float))
    n = q_deg.shape[1]
    cols = ["t_s"] + [f"J{i + 1}_deg" for i in range(n)]
    data = [t_s[:, None], q_deg]
    if rate_deg_s is not None:
        cols += [f"J{i + 1}_rate_deg_s" for i in range(n)]
        data.append(np.atleast_2d(np.asarray(rate_deg_s, float)))
    rows = np.hstack(data)
    atomic_write(path, lambda tmp: np.savetxt(tmp, rows, delimiter=",", header=",".join(cols),
                                             comments="", fmt="%.10g"))
    return Path(path)
