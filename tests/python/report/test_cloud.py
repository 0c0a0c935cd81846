"""The cloud's downsampling rule against a brute-force reading of it."""
import itertools

import numpy as np
import pytest

from freeswing.plots.interactive.cloud import coarsen, floor_levels, section_steps
from freeswing.voxelmap import VoxelMap


def random_map(shape, frac, seed):
    rng = np.random.default_rng(seed)
    u = rng.uniform(0, 3, shape).astype(np.float32)
    u[rng.random(shape) > frac] = np.nan
    return VoxelMap(origin=[-1.0, 2.0, 0.5], cell=0.25, layers={"ikpi": u})


def brute_blocks(u, k):
    """{block index: lowest IKPI} by looping over every cell."""
    out = {}
    for i, j, l in itertools.product(*map(range, u.shape)):
        if np.isfinite(u[i, j, l]):
            b = (i // k, j // k, l // k)
            out[b] = min(out.get(b, np.inf), float(u[i, j, l]))
    return out


@pytest.mark.parametrize("shape, frac, cap", [((9, 7, 5), 0.6, 1000), ((9, 7, 5), 0.6, 40),
                                             ((10, 10, 10), 0.3, 25), ((5, 6, 7), 1.0, 1)])
def test_smallest_block_that_fits_lowest_value_per_block(shape, frac, cap):
    m = random_map(shape, frac, seed=sum(shape) + cap)
    c = coarsen(m, cap)
    blocks = brute_blocks(m.ikpi, c.k)
    assert len(blocks) <= cap
    if c.k > 1:  # one size smaller would not fit
        assert len(brute_blocks(m.ikpi, c.k - 1)) > cap
    p, v = c.points()
    assert len(v) == len(blocks)
    for (x, y, z), val in zip(p, v):
        b = tuple(int(t) for t in np.floor((np.array([x, y, z]) - m.origin) / (m.cell * c.k)))
        assert val == pytest.approx(blocks[b])
        np.testing.assert_allclose([x, y, z], m.origin + m.cell * c.k * (np.array(b) + 0.5), atol=1e-5)


def test_cloud_is_deterministic_and_keeps_small_maps_whole():
    m = random_map((8, 8, 8), 0.5, 3)
    a, b = coarsen(m, 10_000), coarsen(m, 10_000)
    assert a.k == 1 and np.array_equal(a.values, b.values, equal_nan=True)
    np.testing.assert_array_equal(np.isnan(a.values), np.isnan(m.ikpi))
    with pytest.raises(ValueError, match="max_points"):
        coarsen(m, 0)


def test_floor_levels_and_section_steps():
    lv = floor_levels(np.array([0.2, 2.55, np.nan]), u_min=1.25)
    assert lv[0] == 0 and np.all(np.diff(lv) > 0) and 1.25 in lv and lv[-1] < 2.55
    assert floor_levels(np.array([np.nan]), None).tolist() == [0.0]
    assert section_steps(30).tolist() == list(range(30))
    s = section_steps(101, 40)
    assert len(s) <= 40 and s[0] == 0 and np.all(np.diff(s) == s[1])
