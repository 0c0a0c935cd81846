#!/usr/bin/env python3
"""Make a packaged mission for `freeswing atlas`: states evenly spaced in time along the joint
trajectory a scenario's treatment computes for one of its tasks (the file
trajectory_<task>.csv of `freeswing treat`), with their joint rates.

    tools/make_mission.py [--scenario paper_j2] [--task paper_goal] [--states 20] \
        [--out data/missions/paper_task.csv]
"""
import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "python"))

import freeswing as fs  # noqa: E402
from freeswing.atlas.mission import write_mission  # noqa: E402


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--scenario", default="paper_j2")
    p.add_argument("--task", default="paper_goal")
    p.add_argument("--states", type=int, default=20)
    p.add_argument("--out", default=str(Path(__file__).resolve().parent.parent / "data/missions/paper_task.csv"))
    a = p.parse_args(argv)
    scen = Path(a.scenario) if Path(a.scenario).is_file() else fs.data_path("scenarios", f"{a.scenario}.yaml")
    with tempfile.TemporaryDirectory() as tmp:
        r = fs.treat(scen, tmp, figures=False).result
        f = Path(tmp) / f"trajectory_{a.task}.csv"
        if not f.exists():
            print(f"make_mission: the treatment of {scen} wrote no trajectory for task '{a.task}' "
                  f"({r.outcome.name}: {r.message})", file=sys.stderr)
            return 3
        tr = np.genfromtxt(f, delimiter=",", names=True)
    n = sum(1 for c in tr.dtype.names if c.endswith("_deg") and c[1:-4].isdigit())
    idx = np.unique(np.round(np.linspace(0, len(tr) - 1, a.states)).astype(int))
    q = np.column_stack([tr[f"J{i + 1}_deg"] for i in range(n)])[idx]
    rate = np.column_stack([tr[f"J{i + 1}_rate_deg_s"] for i in range(n)])[idx]
    write_mission(a.out, tr["t_s"][idx], q, rate)
    print(f"wrote {a.out}: {len(idx)} states over {tr['t_s'][-1]:.2f} s of task '{a.task}' of {scen.name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
