import numpy as np
import pytest

from freeswing.voxelmap import VoxelMap


def test_round_trip_identical(tmp_path):
    rng = np.random.default_rng(0)
    ikpi = rng.uniform(0, 3, (4, 5, 6)).astype(np.float32)
    ikpi[rng.random(ikpi.shape) < 0.3] = np.nan
    m = VoxelMap(origin=[-1, 2, 3.5], cell=0.25, layers={"ikpi": ikpi, "count": rng.integers(0, 9, ikpi.shape)},
                 meta={"robot": "x", "failed_joint": "J2"})
    m.save(tmp_path / "m.npz")
    b = VoxelMap.load(tmp_path / "m.npz")
    assert b.shape == (4, 5, 6) and b.cell == 0.25 and b.meta == m.meta
    np.testing.assert_array_equal(b.origin, m.origin)
    for k in m.layers:
        np.testing.assert_array_equal(b.layers[k], m.layers[k])
        assert b.layers[k].dtype == m.layers[k].dtype


def test_locate_and_centers():
    m = VoxelMap(origin=[0, 0, 0], cell=0.5, layers={"ikpi": np.zeros((2, 3, 4), np.float32)})
    c = m.centers()
    assert c.shape == (2, 3, 4, 3)
    assert m.locate(c[1, 2, 3]) == (1, 2, 3)
    assert m.locate([1.0, 0, 0]) is None and m.locate([-0.01, 0, 0]) is None


def test_bad_files(tmp_path):
    with pytest.raises(FileNotFoundError):
        VoxelMap.load(tmp_path / "none.npz")
    (tmp_path / "junk.npz").write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="npz"):
        VoxelMap.load(tmp_path / "junk.npz")
    np.savez(tmp_path / "partial.npz", origin=np.zeros(3), cell=0.5)
    with pytest.raises(ValueError, match="ikpi"):
        VoxelMap.load(tmp_path / "partial.npz")


def test_repr_is_one_short_line():
    ik = np.full((40, 30, 20), np.nan, np.float32)
    ik[:10] = 1.5
    m = VoxelMap(origin=[-1, -2, -3], cell=0.25, layers={"ikpi": ik, "manipulability": np.zeros(ik.shape)},
                 meta={"mode": "fixed-attitude"})
    r = repr(m)
    assert "\n" not in r and len(r) < 200, r
    assert r == ("VoxelMap(shape=(40, 30, 20), cell=0.25 m, origin=(-1, -2, -3), reachable=6000/24000 cells, "
                 "layers=['ikpi', 'manipulability'], mode='fixed-attitude')")
