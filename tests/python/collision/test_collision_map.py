"""The DWWIKP with obstacles: colliding configurations leave their cells, and the `collision`
layer says so, checked against a brute-force pass over the same samples / IK solutions."""
import numpy as np
import pytest

import freeswing as fs
from freeswing import _core
from freeswing.collision import collision_world

Q_FAIL = np.radians([115.62, 76.0, 45.64, 105.43, -76.43, -82.05, -176.11])
TRUSS = [{"name": "truss", "box": {"center": [4.0, 3.0, 0.0], "size": [1.0, 6.0, 1.0]}}]


def test_monte_carlo_drops_colliding_samples(bupt):
    w = collision_world(bupt, TRUSS)
    N, cell, seed = 20000, 1.0, 3
    free = fs.build_map(bupt, 2, Q_FAIL[1], mode="monte-carlo", samples=N, cell=cell, seed=seed, progress=False)
    m = fs.build_map(bupt, 2, Q_FAIL[1], mode="monte-carlo", samples=N, cell=cell, seed=seed, progress=False,
                     collision=w)
    # Brute force over the very same samples.
    Q = _core.sample_configurations(bupt, 2, Q_FAIL[1], N, seed, 0)
    hit = w.collides(Q)
    P = bupt.positions(Q)
    idx = np.floor((P - m.origin) / m.cell).astype(int)
    inside = np.all((idx >= 0) & (idx < np.array(m.shape)), axis=1)
    expect_col = np.zeros(m.shape, np.int32)
    expect_cnt = np.zeros(m.shape, np.int32)
    np.add.at(expect_col, tuple(idx[inside & hit].T), 1)
    np.add.at(expect_cnt, tuple(idx[inside & ~hit].T), 1)
    assert hit.sum() > 100
    assert np.array_equal(m.layers["collision"], expect_col)
    assert np.array_equal(m.layers["count"], expect_cnt)
    assert np.array_equal(m.layers["count"] + m.layers["collision"], free.layers["count"])
    gone = (free.layers["count"] > 0) & (m.layers["count"] == 0)
    assert gone.any() and np.all(np.isnan(m.ikpi[gone])) and np.all(m.layers["collision"][gone] > 0)
    assert m.meta["collision_cells"] == int(gone.sum())


def test_fixed_attitude_cells_keep_only_free_solutions(bupt):
    w = collision_world(bupt, TRUSS)
    pose = bupt.fk(Q_FAIL)
    box = [2.0, 0.0, -2.0, 6.0, 4.0, 2.0]
    kw = dict(mode="fixed-attitude", box=box, cell=1.0, samples=2000, seed=1, progress=False)
    free = fs.build_map(bupt, 2, Q_FAIL[1], pose, **kw)
    m = fs.build_map(bupt, 2, Q_FAIL[1], pose, collision=w, **kw)
    col = m.layers["collision"]
    assert col.sum() > 0 and m.meta["collision_cells"] > 0
    centres = m.centers()
    for i in map(tuple, np.argwhere(col > 0)):
        T = pose.copy()
        T[:3, 3] = centres[i]
        sols = fs.ik_locked(bupt, 2, Q_FAIL[1], T)
        hits = w.collides(np.atleast_2d(sols))
        assert hits.sum() == col[i] and len(sols) == m.layers["count"][i]
        assert np.isnan(m.ikpi[i]) == hits.all()
        if not hits.all():  # the cell's value is the minimum over the free solutions only
            u = fs.ikpi(bupt, np.atleast_2d(sols)[~hits], 2, ranges=m.meta["ranges"])
            assert m.ikpi[i] == pytest.approx(np.min(u), rel=1e-5)
    assert np.array_equal(np.isnan(free.ikpi) | (col > 0) & np.isnan(m.ikpi), np.isnan(m.ikpi))


def test_map_files_keep_the_collision_layer(bupt, tmp_path):
    w = collision_world(bupt, TRUSS)
    m = fs.build_map(bupt, 2, Q_FAIL[1], mode="monte-carlo", samples=5000, cell=1.0, progress=False, collision=w)
    from freeswing.voxelmap import VoxelMap

    for suffix in (".npz", ".vti"):
        m.save(tmp_path / f"m{suffix}")
        back = VoxelMap.load(tmp_path / f"m{suffix}")
        assert np.array_equal(back.layers["collision"], m.layers["collision"])
    m.save_meta(tmp_path / "m.json")
    import json

    meta = json.loads((tmp_path / "m.json").read_text())
    assert meta["grid"]["layers"]["collision"] == "int32" and "collision_cells" in meta
