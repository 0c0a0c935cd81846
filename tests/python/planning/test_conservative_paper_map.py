"""The paper case on a monte-carlo map (200 000 samples, J2 at 92°): improved A* paths after point
reduction, checked by a brute-force cell walk written in the test (every cell whose closed box a
segment meets). With the paper's corner cutting the paths touch unreachable cells at edges and
corners while reporting min U >= u_min; the conservative default never touches a cell below
u_min, and its reported measures are those of the walk."""
import numpy as np
import pytest

import freeswing as fs
from test_planning import path_touched_cells

PAPER_Q = np.radians([114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61])


@pytest.mark.slow
def test_paper_map_paths_touch_no_cell_below_u_min(bupt):
    vmap = fs.build_map(bupt, "J2", np.radians(92), PAPER_Q, mode="monte-carlo", samples=200_000, seed=1,
                        progress=False)
    u = vmap.ikpi
    good = np.argwhere(np.nan_to_num(u, nan=-1) >= 1.5)
    centres = vmap.origin + vmap.cell * (good + 0.5)
    ee = bupt.fk(PAPER_Q)[:3, 3]
    start = centres[np.argmin(np.linalg.norm(centres - ee, axis=1))] + 0.1  # next to the EE at failure
    far = centres[np.abs(np.linalg.norm(centres - start, axis=1) - 16) < 2]
    goals = far[np.random.default_rng(0).choice(len(far), 12, replace=False)]
    cut_touching_bad = conservative_found = 0
    for g in goals:
        cut = fs.plan(vmap, start, g, reduce=True, corner_cutting=True)
        cons = fs.plan(vmap, start, g, reduce=True)
        assert cut.found
        walk = [u[c] for c in path_touched_cells(vmap, cut.waypoints)]
        if np.any(np.isnan(walk)) or np.nanmin(walk) < 1.2:
            cut_touching_bad += 1
        if not cons.found:
            continue  # connected to the start only through corners of unsafe cells
        conservative_found += 1
        walk = np.array([u[c] for c in path_touched_cells(vmap, cons.waypoints)])
        assert not np.any(np.isnan(walk)) and walk.min() >= 1.2
        assert cons.min_ikpi == pytest.approx(float(walk.min()))
        assert cons.cells_below_u_min == 0 and cons.cells_unreachable == 0
        assert cons.cells_passed >= len(walk)  # a cell left and re-entered counts again
    assert cut_touching_bad >= 6       # the paper's geometry: most of these paths cut corners
    assert conservative_found >= 3
