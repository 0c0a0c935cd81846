"""Monte Carlo workspace volume on a common grid, against an analytic area and invariances."""
import numpy as np
import pytest

import freeswing as fs
from freeswing import _core

PLANAR = """name: planar
joints:
  - {offset_deg: 0, d: 0, a: 1.5, alpha_deg: 0, limits_deg: [-180, 180]}
  - {offset_deg: 0, d: 0, a: 0.5, alpha_deg: 0, limits_deg: [-180, 180]}
  - {offset_deg: 0, d: 0, a: 0.0, alpha_deg: 0, limits_deg: [-180, 180]}
"""


def test_planar_annulus_area_within_2_percent(tmp_path):
    """A 2-link planar arm (1.5 m, 0.5 m) reaches the annulus 1 ≤ r ≤ 2: area 3π. On a grid one
    cell thick in z, occupied cells · cell² estimates it."""
    p = tmp_path / "planar.yaml"
    p.write_text(PLANAR)
    r = fs.Robot.from_file(str(p))
    cell = 0.01
    grid = _core.GridSpec([-2.0, -2.0, -cell / 2], cell, (400, 400, 1))
    w = _core.WorkspaceOccupancy(r, "J3", [0.0], grid, seed=3)
    w.add_samples(2_000_000)
    assert w.outside() == [0]
    area = w.occupied()[0] * cell ** 2
    assert area == pytest.approx(3 * np.pi, rel=0.02)


@pytest.fixture(scope="module")
def bupt():
    return fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))


def test_counts_do_not_depend_on_candidate_order_or_threads(bupt):
    ang = list(np.radians([30.0, 92.0, 150.0, -45.0]))
    grid = _core.WorkspaceOccupancy.common_grid(bupt, 2, ang, 0.5)
    a = _core.WorkspaceOccupancy(bupt, 2, ang, grid, seed=5)
    a.add_samples(30000)
    perm = [2, 0, 3, 1]
    old = fs.num_threads()
    try:
        fs.set_num_threads(1)
        b = _core.WorkspaceOccupancy(bupt, 2, [ang[i] for i in perm], grid, seed=5)
        b.add_samples(30000)
    finally:
        fs.set_num_threads(old)
    assert [a.occupied()[i] for i in perm] == b.occupied()
    for j, i in enumerate(perm):
        assert np.array_equal(a.cells(i), b.cells(j))


def test_incremental_equals_one_shot_and_matches_numpy_raster(bupt):
    ang = [np.radians(92.0)]
    grid = _core.WorkspaceOccupancy.common_grid(bupt, "J2", ang, 0.5)
    a = _core.WorkspaceOccupancy(bupt, "J2", ang, grid, seed=9)
    a.add_samples(10000)
    a.add_samples(15000)
    b = _core.WorkspaceOccupancy(bupt, "J2", ang, grid, seed=9)
    b.add_samples(25000)
    assert a.occupied() == b.occupied() and a.samples == 25000
    # Independent rasterization in numpy of the same samples.
    Q = _core.sample_configurations(bupt, "J2", ang[0], 25000, seed=9)
    P = bupt.positions(Q)
    idx = np.floor((P - np.array(grid.origin)) / grid.cell).astype(int)
    occ = np.zeros(grid.shape, bool)
    occ[idx[:, 0], idx[:, 1], idx[:, 2]] = True
    assert np.array_equal(occ, b.cells(0))


def test_paper_volume_symmetry(bupt):
    """docs/method.md §3: the volume is symmetric, V(θ) = V(180° − θ) for J2 (here within noise)."""
    ang = list(np.radians([60.0, 120.0]))
    grid = _core.WorkspaceOccupancy.common_grid(bupt, 2, ang, 0.5)
    w = _core.WorkspaceOccupancy(bupt, 2, ang, grid, seed=1)
    w.add_samples(200_000)
    v = np.array(w.occupied()) * 0.125
    assert v[0] == pytest.approx(v[1], rel=0.02)


def test_memory_cap_and_bad_input(bupt):
    grid = _core.GridSpec([0, 0, 0], 0.001, (2000, 2000, 2000))
    with pytest.raises(ValueError, match="memory cap"):
        _core.WorkspaceOccupancy(bupt, 2, [0.0], grid)
    g = _core.GridSpec([0, 0, 0], 0.5, (2, 2, 2))
    with pytest.raises(ValueError, match="failed_joint"):
        _core.WorkspaceOccupancy(bupt, 9, [0.0], g)
    with pytest.raises(ValueError, match="angles"):
        _core.WorkspaceOccupancy(bupt, 2, [float("nan")], g)
