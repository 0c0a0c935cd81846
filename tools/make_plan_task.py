#!/usr/bin/env python3
"""Make a packaged planning task from a DWWIKP map: a start/goal pair whose straight line and
traditional A* path cross cells below U_min while the improved A* stays above it.

    tools/make_plan_task.py --map data/maps/paper_dwwikp.npz --out data/scenarios/plan_paper.json \
        [--start X Y Z --goal X Y Z] [--r 5] [--u-min 1.2] [--seed 0] [--candidates 300]

With --start/--goal (e.g. the paper's start and [4.50, 2.40, 0.30]) the pair is only checked."""
import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "python"))

from freeswing.planning.task import make_task  # noqa: E402


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--map", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--start", type=float, nargs=3)
    p.add_argument("--goal", type=float, nargs=3)
    p.add_argument("--r", type=float, default=5.0)
    p.add_argument("--u-min", type=float, default=1.2)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--candidates", type=int, default=300)
    p.add_argument("--name", default=None)
    a = p.parse_args(argv)
    if (a.start is None) != (a.goal is None):
        p.error("--start and --goal go together")
    task = make_task(a.map, a.out, start=a.start, goal=a.goal, r=a.r, u_min=a.u_min, seed=a.seed,
                     candidates=a.candidates, name=a.name)
    print(json.dumps(task, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
