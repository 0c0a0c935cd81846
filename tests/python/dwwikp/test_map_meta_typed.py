"""A map's metadata (map.npz / map.json, `freeswing map`, `treat`) is read from the DwwikpMap's
typed fields: every value it shares with the core serialiser's JSON of the map equals that JSON
read back exactly (type and value), for a branch map with a collision world."""
import json

import numpy as np

import freeswing as fs
from freeswing import _core
from freeswing.dwwikp import map_to_voxelmap

LOCKED = np.radians(92.0)
PAPER_Q = np.radians([114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61])
SHARED = ("mode", "ranges", "kappa_scale", "samples", "cell", "box", "cells", "reachable_cells", "continuum_cells",
          "coverage_ratio", "sample_bbox", "collision_cells")


def same(a, b) -> bool:
    if isinstance(a, dict):
        return isinstance(b, dict) and list(a) == list(b) and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return type(a) is type(b) and a == b


def test_map_metadata_equals_the_serialisers_json(bupt):
    p = bupt.fk(PAPER_Q)[:3, 3]
    o = fs.MapOptions(mode="fixed-attitude-branch", box=[*(p - 2.0), *(p + 2.0)], cell=0.5, samples=2000, seed=3)
    o.branch_start = PAPER_Q
    world = fs.collision_world(bupt, [{"name": "block", "box": {"center": list(p + [1.5, 0, 0]), "size": [1.0, 1.0, 1.0]}}])
    d = _core.build_dwwikp(bupt, "J2", LOCKED, bupt.fk(PAPER_Q)[:3, :3], o, None, world)
    own = json.loads(d.to_json())
    meta = map_to_voxelmap(d, bupt, "J2", LOCKED, o, q=PAPER_Q).meta
    assert "collision_cells" in own and "branch" in own
    for k in SHARED:
        assert same(meta[k], own[k]), (k, meta[k], own[k])
    assert same({k: v for k, v in meta["branch"].items() if k != "start_q_deg"}, own["branch"])
    # A value changed by a relative 1e-15 is told apart (the comparison is exact).
    assert not same(own["cell"] * (1 + 1e-15), own["cell"])
