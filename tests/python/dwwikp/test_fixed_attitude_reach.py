"""The fixed-attitude map skips the cells its locked chain provably cannot reach (the
wrist-distance bound): checked against the per-cell all-solutions solve of every cell centre
(fs.ik_locked_batch on all of them, no cell skipped) and the IKPI of every solution, on boxes
that reach well past the arm, for the paper arm (J3–J5 failed) and the Panda."""
import numpy as np
import pytest

import freeswing as fs

RANGES = {"manipulability": [2.1e-7, 215.3], "condition_number": [4.43, 7.04e7],
          "min_singular_value": [7.9e-8, 0.99993]}


def per_cell_reference(robot, joint, angle, R, centres, ranges):
    """Solution count and min IKPI at every centre, from one all-solutions solve per centre."""
    P = np.repeat(np.eye(4)[None], len(centres), axis=0)
    P[:, :3, :3] = R
    P[:, :3, 3] = centres
    Q, idx = fs.ik_locked_batch(robot, joint, angle, P)
    count = np.bincount(idx, minlength=len(centres))
    best = np.full(len(centres), np.nan)
    if len(Q):
        u = fs.ikpi(robot, Q, joint, ranges=ranges)
        for k in np.unique(idx):
            best[k] = u[idx == k].min()
    return count, best


def arm(name):
    if name == "panda":
        from third_party_arms import _load
        return _load("panda")
    return fs.Robot.from_file(str(fs.data_path("robots", name + ".yaml")))


@pytest.mark.parametrize("name,joint,half,cell", [
    ("ssrms_bupt", 3, 20.0, 2.5), ("ssrms_bupt", 4, 20.0, 2.5), ("ssrms_bupt", 5, 20.0, 2.5),
    ("panda", 2, 1.6, 0.2)])
def test_skipped_cells_match_the_per_cell_solve(name, joint, half, cell):
    robot = arm(name)
    rng = np.random.default_rng(joint)
    q = rng.uniform(0.8 * robot.lower, 0.8 * robot.upper)
    box = [-half, -half, -half, half, half, half]
    m = fs.build_map(robot, joint, q[joint - 1], q, mode="fixed-attitude", cell=cell, box=box,
                     ranges=RANGES, progress=False)
    centres = m.centers().reshape(-1, 3)
    count, best = per_cell_reference(robot, joint, q[joint - 1], robot.fk(q)[:3, :3], centres,
                                     RANGES)
    got_count = np.asarray(m.layers["count"]).reshape(-1)
    got = np.asarray(m.layers["ikpi"]).reshape(-1)
    assert (count > 0).any() and (count == 0).sum() > len(count) // 4  # both kinds of cell
    np.testing.assert_array_equal(got_count, count)
    np.testing.assert_array_equal(np.isnan(got), np.isnan(best))
    ok = ~np.isnan(best)
    np.testing.assert_allclose(got[ok], best[ok].astype(np.float32), rtol=1e-6, atol=1e-6)
