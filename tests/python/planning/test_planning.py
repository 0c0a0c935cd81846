"""Planners against independent references: Dijkstra written here (heapq), dense sampling of
segments, and the path invariants the method promises (docs/method.md §7)."""
import heapq
import itertools
import math
import re

import numpy as np
import pytest

import freeswing as fs
from freeswing import _core
from freeswing.planning import grid_of, measure_path, planner_specs, reduce_path
from plan_maps import SHELL_GOAL, SHELL_START, random_map, shell_map

MOVES = [d for d in itertools.product((-1, 0, 1), repeat=3) if d != (0, 0, 0)]


def block_clear(u, c, m, passable):
    """Every cell of the block spanned by c and c + m (those sharing the edge/corner) passable."""
    for e in itertools.product(*[(0, d) if d else (0,) for d in m]):
        if not passable(u[c[0] + e[0], c[1] + e[1], c[2] + e[2]]):
            return False
    return True


def dijkstra(u, cell, s, t, passable, enter_cost, corner_cutting=False):
    """Optimal cost from cell s to cell t over 26-connected moves: step length + enter_cost.
    Without corner cutting a diagonal move needs the whole block of the two cells passable."""
    shape = u.shape
    dist = {s: 0.0}
    pq = [(0.0, s)]
    done = set()
    while pq:
        d, c = heapq.heappop(pq)
        if c in done:
            continue
        done.add(c)
        if c == t:
            return d
        for m in MOVES:
            n = (c[0] + m[0], c[1] + m[1], c[2] + m[2])
            if not all(0 <= n[a] < shape[a] for a in range(3)) or not passable(u[n]):
                continue
            if not corner_cutting and not block_clear(u, c, m, passable):
                continue
            nd = d + cell * math.sqrt(m[0] ** 2 + m[1] ** 2 + m[2] ** 2) + enter_cost(u[n])
            if nd < dist.get(n, math.inf):
                dist[n] = nd
                heapq.heappush(pq, (nd, n))
    return None


def center(vmap, idx):
    return vmap.origin + vmap.cell * (np.asarray(idx) + 0.5)


def random_point_in(vmap, idx, rng):
    return vmap.origin + vmap.cell * (np.asarray(idx) + rng.uniform(0.05, 0.95, 3))


def passable_cells(u, lo):
    ok = ~np.isnan(u) & (np.nan_to_num(u, nan=-1) >= lo)
    return [tuple(int(v) for v in i) for i in np.argwhere(ok)]


def cells_of_path(vmap, waypoints):
    """Cell centres of a grid path's interior waypoints → indices (checks they are centres)."""
    idx = []
    for p in waypoints[1:-1]:
        i = np.floor((p - vmap.origin) / vmap.cell).astype(int)
        np.testing.assert_allclose(p, center(vmap, i), atol=1e-9)
        idx.append(tuple(i))
    return idx


def dense_cells(vmap, a, b, n=None):
    """Cells hit by dense samples of segment a→b (independent of the voxel traversal)."""
    L = np.linalg.norm(b - a)
    n = n or max(2, int(L / vmap.cell * 400))
    t = np.linspace(0, 1, n)
    p = a[None] + t[:, None] * (b - a)[None]
    i = np.floor((p - vmap.origin) / vmap.cell).astype(int)
    i = np.clip(i, 0, np.array(vmap.shape) - 1)
    return t, i


def touched_cells(vmap, a, b, eps=1e-9):
    """Brute force, independent of the voxel traversal: every cell whose closed box (grown by
    eps cells) meets the segment a→b, by intersecting the slab intervals of t within [0, 1]."""
    shape = np.array(vmap.shape)
    idx = np.stack(np.meshgrid(*[np.arange(n) for n in shape], indexing="ij"), -1).reshape(-1, 3)
    u0 = (np.asarray(a, float) - vmap.origin) / vmap.cell
    d = (np.asarray(b, float) - np.asarray(a, float)) / vmap.cell
    lo, hi = np.zeros(len(idx)), np.ones(len(idx))
    for k in range(3):
        b0, b1 = idx[:, k] - eps, idx[:, k] + 1 + eps
        if d[k] == 0:
            out = (u0[k] < b0) | (u0[k] > b1)
            hi[out] = -1
            continue
        t0, t1 = (b0 - u0[k]) / d[k], (b1 - u0[k]) / d[k]
        lo, hi = np.maximum(lo, np.minimum(t0, t1)), np.minimum(hi, np.maximum(t0, t1))
    return {tuple(int(v) for v in c) for c in idx[lo <= hi]}


def path_touched_cells(vmap, waypoints):
    cells = set()
    for a, b in zip(waypoints[:-1], waypoints[1:]):
        if np.linalg.norm(np.asarray(b) - np.asarray(a)) > 0:
            cells |= touched_cells(vmap, a, b)
    return cells


def assert_path_valid(vmap, waypoints, u_min):
    """Every cell any segment touches (faces, edges, corners included) has U >= u_min."""
    u = vmap.ikpi
    for c in path_touched_cells(vmap, waypoints):
        assert u[c] >= u_min, f"the path touches cell {c} with U = {u[c]}"


@pytest.mark.parametrize("corner_cutting", [False, True])
@pytest.mark.parametrize("seed", range(6))
def test_astar_matches_dijkstra(seed, corner_cutting):
    vmap = random_map((7, 8, 6), seed, p_unreachable=0.3)
    u = vmap.ikpi
    rng = np.random.default_rng(100 + seed)
    cells = passable_cells(u, -np.inf)
    for _ in range(4):
        s, t = (cells[k] for k in rng.choice(len(cells), 2, replace=False))
        ref = dijkstra(u, vmap.cell, s, t, lambda v: not np.isnan(v), lambda v: 0.0, corner_cutting)
        res = fs.plan(vmap, random_point_in(vmap, s, rng), random_point_in(vmap, t, rng), planner="astar",
                      corner_cutting=corner_cutting)
        if ref is None:
            assert not res.found and len(res.waypoints) == 0
            continue
        assert res.found
        assert res.search_cost == pytest.approx(ref, rel=1e-5)
        path = cells_of_path(vmap, res.waypoints)
        assert path[0] == s and path[-1] == t
        for c0, c1 in zip(path[:-1], path[1:]):
            assert max(abs(c0[a] - c1[a]) for a in range(3)) == 1
            assert not np.isnan(u[c1])
        if not corner_cutting:  # no touched cell is unreachable
            assert all(not np.isnan(u[c]) for c in path_touched_cells(vmap, res.waypoints))
            assert res.cells_unreachable == 0


@pytest.mark.parametrize("corner_cutting", [False, True])
@pytest.mark.parametrize("seed", range(6))
def test_astar_ikpi_optimal_and_above_u_min(seed, corner_cutting):
    vmap = random_map((8, 7, 6), seed, p_unreachable=0.15)
    u = vmap.ikpi
    r, u_min = 5.0, 1.2
    rng = np.random.default_rng(200 + seed)
    cells = passable_cells(u, u_min)
    some_found = False
    for _ in range(4):
        s, t = (cells[k] for k in rng.choice(len(cells), 2, replace=False))
        ref = dijkstra(u, vmap.cell, s, t, lambda v: v >= u_min, lambda v: r / v, corner_cutting)
        res = fs.plan(vmap, random_point_in(vmap, s, rng), random_point_in(vmap, t, rng),
                      planner="astar-ikpi", r=r, u_min=u_min, corner_cutting=corner_cutting)
        if ref is None:
            assert not res.found
            continue
        some_found = True
        assert res.found
        path = cells_of_path(vmap, res.waypoints)
        assert all(u[c] >= u_min for c in path)
        own = sum(vmap.cell * math.dist(c0, c1) + r / float(u[c1]) for c0, c1 in zip(path[:-1], path[1:]))
        assert own == pytest.approx(ref, rel=1e-5)
        assert res.search_cost == pytest.approx(ref, rel=1e-5)
        if not corner_cutting:
            assert res.cells_below_u_min == 0 and res.min_ikpi >= u_min
            assert_path_valid(vmap, res.waypoints, u_min)
    assert some_found


def test_reduced_paths_valid_keep_endpoints_fewer_points():
    vmap = shell_map()
    for planner, u_min in (("astar-ikpi", 1.2), ("astar", 0.0)):
        raw = fs.plan(vmap, SHELL_START, SHELL_GOAL, planner=planner)
        red = fs.plan(vmap, SHELL_START, SHELL_GOAL, planner=planner, reduce=True)
        w, wr = raw.waypoints, red.waypoints
        assert raw.found and red.found
        np.testing.assert_array_equal(wr[0], SHELL_START)
        np.testing.assert_array_equal(wr[-1], SHELL_GOAL)
        assert 2 <= len(wr) < len(w)
        # the kept points are a subsequence of the original ones
        pos = [int(np.flatnonzero(np.all(w == p, axis=1))[0]) for p in wr]
        assert pos == sorted(pos)
        if planner == "astar-ikpi":
            assert_path_valid(vmap, wr, u_min)
            assert red.cells_below_u_min == 0
        else:  # reachable only: no sample in an unreachable cell
            assert_path_valid(vmap, wr, -np.inf)
        assert red.length_m <= raw.length_m + 1e-9


def test_reduce_path_keeps_an_invalid_input_segment():
    vmap = shell_map()
    a, b = np.array(SHELL_START), np.array(SHELL_GOAL)
    out = reduce_path(vmap, np.array([a, b]), u_min=1.2)
    np.testing.assert_array_equal(out, [a, b])


def test_paper_like_task_traditional_crosses_low_cells_improved_does_not():
    vmap = shell_map()
    trad = fs.plan(vmap, SHELL_START, SHELL_GOAL, planner="astar")
    impr = fs.plan(vmap, SHELL_START, SHELL_GOAL, planner="astar-ikpi")
    assert trad.cells_below_u_min > 0 and trad.cells_unreachable == 0
    assert impr.cells_below_u_min == 0 and impr.min_ikpi >= 1.2
    assert impr.length_m > trad.length_m
    line = measure_path(vmap, [SHELL_START, SHELL_GOAL])
    assert line.cells_unreachable > 0  # the straight line crosses the unreachable core (Fig. 8)


@pytest.mark.parametrize("seed", range(20))
def test_voxel_traversal_matches_dense_sampling(seed):
    rng = np.random.default_rng(seed)
    shape = (9, 7, 8)
    origin, cell = np.array([-1.3, 0.2, 4.0]), 0.37
    g = _core.GridSpec(origin, cell, shape)
    box = cell * np.array(shape)
    a, b = origin + rng.uniform(0, 1, 3) * box, origin + rng.uniform(0, 1, 3) * box
    if seed % 4 == 0:  # axis-parallel in one or two axes
        b[seed % 3] = a[seed % 3]
    cells, t0, t1, inside = _core.voxel_traversal(g, a, b, corner_cutting=True)
    assert inside
    assert t0[0] == 0 and t1[-1] == 1 and np.all(t1 > t0) and np.all(t0[1:] == t1[:-1])
    assert np.all(np.abs(np.diff(cells, axis=0)).max(axis=1) == 1)
    assert len({tuple(c) for c in cells}) == len(cells)
    t, idx = dense_cells(type("M", (), {"origin": origin, "cell": cell, "shape": shape})(), a, b, n=200001)
    k = np.searchsorted(t1, t, side="left").clip(0, len(cells) - 1)
    # away from the cell boundaries the sample's cell is the traversal's cell for that t
    margin = 1e-7
    away = (t > t0[k] + margin) & (t < t1[k] - margin)
    np.testing.assert_array_equal(idx[away], cells[k[away]])
    # every traversed cell with a non-negligible stretch is seen by the samples
    sampled = {tuple(c) for c in idx}
    for c, s0, s1 in zip(cells, t0, t1):
        if s1 - s0 > 2e-5:
            assert tuple(c) in sampled


def test_corner_cutting_diagonal_through_edge_visits_two_cells():
    g = _core.GridSpec([0.3, -0.7, 1.1], 0.5, (4, 4, 4))
    c = lambda i: np.array([0.3, -0.7, 1.1]) + 0.5 * (np.array(i) + 0.5)
    for d in [(1, 1, 0), (1, 0, -1), (1, 1, 1), (-1, 1, -1)]:
        i0 = np.array([1, 1, 1])
        cells, t0, t1, _ = _core.voxel_traversal(g, c(i0), c(i0 + d), corner_cutting=True)
        np.testing.assert_array_equal(cells, [i0, i0 + d])
        assert t1[0] == pytest.approx(0.5)


def test_conservative_diagonal_touches_the_whole_block():
    g = _core.GridSpec([0.3, -0.7, 1.1], 0.5, (4, 4, 4))
    c = lambda i: np.array([0.3, -0.7, 1.1]) + 0.5 * (np.array(i) + 0.5)
    i0 = np.array([1, 1, 1])
    for d in [(1, 1, 0), (1, 0, -1), (1, 1, 1), (-1, 1, -1)]:
        cells, t0, t1, _ = _core.voxel_traversal(g, c(i0), c(i0 + d))
        block = {tuple(int(x) for x in i0 + e) for e in itertools.product(*[(0, v) if v else (0,) for v in d])}
        assert {tuple(x) for x in cells} == block
        crossed = {tuple(x) for x, a, b in zip(cells, t0, t1) if b > a}
        assert crossed == {tuple(i0), tuple(i0 + d)}  # the others are touched at the edge/corner only


@pytest.mark.parametrize("seed", range(12))
def test_conservative_traversal_matches_brute_force(seed):
    rng = np.random.default_rng(50 + seed)
    shape, origin, cell = (6, 5, 7), np.array([-1.3, 0.2, 4.0]), 0.37
    g = _core.GridSpec(origin, cell, shape)
    vm = type("M", (), {"origin": origin, "cell": cell, "shape": shape})()
    for _ in range(10):
        ua, ub = rng.uniform(0, 1, 3) * shape, rng.uniform(0, 1, 3) * shape
        kind = rng.integers(4)
        if kind == 1:   # along a face in one axis
            k = rng.integers(3)
            ua[k] = ub[k] = rng.integers(1, shape[k])
        elif kind == 2:  # cell centre to cell centre (a planner's waypoints)
            ua, ub = np.floor(ua) + 0.5, np.floor(ub) + 0.5
        elif kind == 3:  # through a grid vertex
            ua = np.floor(ua)
        a, b = origin + cell * ua, origin + cell * ub
        cells, t0, t1, inside = _core.voxel_traversal(g, a, b)
        assert inside
        got = [tuple(int(v) for v in x) for x in cells]
        assert len(set(got)) == len(got)
        exact, grown = touched_cells(vm, a, b, 1e-12), touched_cells(vm, a, b, 1e-7)
        assert exact <= set(got) <= grown


def test_voxel_traversal_outside_is_reported():
    g = _core.GridSpec([0, 0, 0], 1.0, (3, 3, 3))
    *_, inside = _core.voxel_traversal(g, [0.5, 0.5, 0.5], [3.5, 0.5, 0.5])
    assert not inside


OMPL = [name for name, s in planner_specs().items() if s.uses_time_limit and not s.joint_space]
MAP_PLANNERS = sorted(name for name, s in planner_specs().items() if not s.joint_space)  # no arm needed


@pytest.mark.parametrize("planner", OMPL)
def test_ompl_paths_are_valid(planner):
    vmap = shell_map(cell=1.0)
    res = fs.plan(vmap, SHELL_START, SHELL_GOAL, planner=planner, time_limit=0.4, seed=1)
    assert res.time_s < 5.0
    if not res.found:  # a time-bounded sampler may fail; it must say so, not fake a path
        assert len(res.waypoints) == 0
        pytest.skip(f"{planner} found no path in 0.4 s")
    w = res.waypoints
    np.testing.assert_allclose(w[0], SHELL_START)
    np.testing.assert_allclose(w[-1], SHELL_GOAL)
    assert_path_valid(vmap, w, 1.2)
    assert res.cells_below_u_min == 0
    # the objective OMPL optimised is the cost we measure along its path
    assert res.search_cost == pytest.approx(res.cost, rel=1e-9)
    # cost ≥ length · (1 + r / U_max)
    assert res.cost >= res.length_m * (1 + 5.0 / np.nanmax(vmap.ikpi)) - 1e-9


def test_ompl_planners_registered():
    assert {"astar", "astar-ikpi", "ompl:RRTstar", "ompl:PRMstar", "ompl:BITstar",
            "ompl:InformedRRTstar"} <= set(fs.planners())


def test_measure_path_against_dense_sampling():
    vmap = shell_map()
    res = fs.plan(vmap, SHELL_START, SHELL_GOAL, planner="astar-ikpi", reduce=True)
    m = measure_path(vmap, res.waypoints, r=5.0, u_min=1.2)
    # the length-weighted integral against a fine Riemann sum of (1 + r/U) along the path
    total, length = 0.0, 0.0
    for a, b in zip(res.waypoints[:-1], res.waypoints[1:]):
        t, i = dense_cells(vmap, a, b, n=100000)
        v = vmap.ikpi[i[:, 0], i[:, 1], i[:, 2]].astype(float)
        L = np.linalg.norm(b - a)
        total += L * np.mean(1 + 5.0 / v)
        length += L
    assert m.length_m == pytest.approx(length)
    assert m.cost == pytest.approx(total, rel=2e-3)
    assert m.s1[-1] == pytest.approx(length)
    assert m.min_ikpi == pytest.approx(float(np.min(m.u)))


# --- bad input -------------------------------------------------------------------------------

def test_bad_endpoints_name_the_problem():
    vmap = shell_map()
    # Endpoints the map cannot use: an infeasible result (no search), not an exception.
    for start, goal, why in (((50, 0, 0), SHELL_GOAL, r"start: .* outside the map"),
                             (SHELL_START, (0, 0, 0), r"goal: .* unreachable cell"),  # the unreachable core
                             (SHELL_START, (0.2, 5.0, 5.0), r"goal: .* below u_min")):  # the low slab
        res = fs.plan(vmap, start, goal)
        assert not res.found and res.expansions == 0 and re.search(why, res.infeasible), res.infeasible
    # the traditional A* ignores u_min, so a low start is fine there
    assert fs.plan(vmap, (0.2, 5.0, 5.0), SHELL_GOAL, planner="astar").found
    with pytest.raises(fs.InputError, match=r"start: must be 3"):
        fs.plan(vmap, (np.nan, 0, 0), SHELL_GOAL)
    with pytest.raises(fs.InputError, match="planner: unknown planner 'dijkstra'"):
        fs.plan(vmap, SHELL_START, SHELL_GOAL, planner="dijkstra")
    with pytest.raises(fs.InputError, match="u_min"):
        fs.plan(vmap, SHELL_START, SHELL_GOAL, u_min=-1)
    with pytest.raises(fs.InputError, match="r: "):
        fs.plan(vmap, SHELL_START, SHELL_GOAL, r=float("inf"))
    with pytest.raises(fs.InputError, match="time_limit"):
        fs.plan(vmap, SHELL_START, SHELL_GOAL, planner="ompl:RRTstar", time_limit=0)


def test_bad_map_values_are_rejected():
    vmap = random_map((4, 4, 4), 0)
    vmap.ikpi[1, 2, 3] = -0.5
    with pytest.raises(fs.InputError, match=r"ikpi: cell \(1, 2, 3\) holds -0.5"):
        fs.plan(vmap, [0, 3, 1], [0.5, 3.5, 2])


@pytest.mark.parametrize("planner", ["astar", "astar-ikpi", "ompl:RRTstar", "ompl:BITstar"])
def test_no_path_is_a_result_not_an_error(planner):
    u = np.full((12, 10, 10), 2.0, np.float32)
    u[6, :, :] = np.nan  # a wall splits the map in two
    vmap = fs.voxelmap.VoxelMap(origin=[0, 0, 0], cell=1.0, layers={"ikpi": u})
    res = fs.plan(vmap, [1.5, 5, 5], [10.5, 5, 5], planner=planner, time_limit=0.2)
    assert res.found is False and "no path" in res.status
    assert len(res.waypoints) == 0 and math.isnan(res.length_m)
    assert res.time_s < 3.0


def test_memory_cap_is_an_input_error():
    vmap = random_map((10, 10, 10), 1, p_unreachable=0.0, lo=1.5)
    with pytest.raises(fs.InputError, match="memory cap"):
        fs.plan(vmap, [0, 3, 1], [3, 6, 4], memory_cap=1000)


# --- the registry's specs, checked against what each planner does ------------------------------

@pytest.mark.parametrize("name", MAP_PLANNERS)
def test_spec_honours_u_min_is_what_the_planner_does(name):
    vmap = shell_map(cell=1.0)
    low = (0.2, 5.0, 5.0)  # inside the low slab (U < 1.2)
    spec = planner_specs()[name]
    if spec.honours_u_min:
        res = fs.plan(vmap, low, SHELL_GOAL, planner=name, time_limit=0.2)
        assert not res.found and "below u_min" in res.infeasible
    else:
        res = fs.plan(vmap, low, SHELL_GOAL, planner=name, time_limit=0.2)
        assert res.found and res.cells_below_u_min > 0


@pytest.mark.parametrize("name", MAP_PLANNERS)
def test_spec_proves_infeasibility_is_what_the_planner_reports(name):
    u = np.full((8, 6, 6), 2.0, np.float32)
    u[4, :, :] = np.nan  # a wall: no path exists
    vmap = fs.voxelmap.VoxelMap(origin=[0, 0, 0], cell=1.0, layers={"ikpi": u})
    res = fs.plan(vmap, [1.5, 3, 3], [6.5, 3, 3], planner=name, time_limit=0.2)
    assert not res.found
    if planner_specs()[name].uses_time_limit:  # an anytime sampler searches for all of it
        assert res.time_s >= 0.2
    # only a complete search may call it a proof
    assert ("within the time limit" in res.status) != planner_specs()[name].proves_infeasibility


def test_planner_params_are_ompls_paramset():
    specs = planner_specs()
    assert specs["astar"].params == [] and specs["astar-ikpi"].params == []
    if "ompl:RRTstar" not in specs:
        pytest.skip("built without OMPL")
    names = {p.name: p for p in specs["ompl:RRTstar"].params}
    assert {"range", "goal_bias", "rewire_factor"} <= set(names)
    vmap = shell_map(cell=1.0)
    res = fs.plan(vmap, SHELL_START, SHELL_GOAL, planner="ompl:RRTstar", time_limit=0.2, params={"range": 0.75})
    assert res.request.params == {"range": "0.75"}
    with pytest.raises(fs.InputError, match=r"params: ompl:RRTstar has no parameter 'speed' \(known: .*range"):
        fs.plan(vmap, SHELL_START, SHELL_GOAL, planner="ompl:RRTstar", params={"speed": 2})
    with pytest.raises(fs.InputError, match="params: astar has no parameter 'range' \\(it takes none\\)"):
        fs.plan(vmap, SHELL_START, SHELL_GOAL, planner="astar", params={"range": 2})
    with pytest.raises(fs.InputError, match=r"params\['goal_bias'\]: .* refuses the value 'lots'"):
        fs.plan(vmap, SHELL_START, SHELL_GOAL, planner="ompl:RRTstar", time_limit=0.1, params={"goal_bias": "lots"})


def test_plan_result_is_typed_and_serialised_once():
    import json

    vmap = shell_map()
    res = fs.plan(vmap, SHELL_START, SHELL_GOAL, planner="astar-ikpi", reduce=True, u_min=1.2)
    assert isinstance(res, fs.PlanResult) and res.waypoints.shape[1] == 3
    assert len(repr(res)) < 300 and repr(res).startswith("PlanResult(planner='astar-ikpi'")
    d = res.to_dict()
    assert d["found"] is True and d["request"]["u_min"] == 1.2 and d["waypoints"].shape == res.waypoints.shape
    j = json.loads(res.to_json())
    assert j["waypoints"] == res.waypoints.tolist() and j["num_waypoints"] == len(res.waypoints)
    assert j["request"]["start"] == list(SHELL_START) and j["request"]["reduce"] is True
    # options: a PlanRequest and keyword overrides, the defaults in one place
    opt = fs.PlanRequest(u_min=1.5, r=2.0)
    assert (opt.u_min, opt.r, opt.reduce) == (1.5, 2.0, fs.PlanRequest().reduce)
    res2 = fs.plan(vmap, SHELL_START, SHELL_GOAL, "astar-ikpi", opt, reduce=True)
    assert (res2.request.u_min, res2.request.r, res2.request.reduce) == (1.5, 2.0, True)
    assert opt.reduce is False  # the caller's options are not changed
    with pytest.raises(fs.InputError, match="plan: unknown option 'umin'"):
        fs.plan(vmap, SHELL_START, SHELL_GOAL, umin=1.0)


@pytest.mark.parametrize("planner", ["astar", "astar-ikpi"])
def test_start_equal_goal_is_the_zero_length_path(planner):
    """A* with start == goal returned a 0.37 m, 3-waypoint detour through the cell centre."""
    vmap = random_map((6, 6, 6), 3, p_unreachable=0.0, lo=1.5)
    p = vmap.origin + np.array([1.1, 1.3, 0.7])
    res = fs.plan(vmap, p, p, planner=planner, reduce=True)
    assert res.found and res.length_m == 0
    np.testing.assert_array_equal(res.waypoints, [p, p])
    # Two points of one cell: the straight line, not via the centre.
    q = p + np.array([0.1, 0.05, 0.0])
    res = fs.plan(vmap, p, q, planner=planner)
    assert len(res.waypoints) == 2
    assert res.length_m == pytest.approx(np.linalg.norm(q - p))


def test_huge_r_is_refused_not_no_path():
    """r = 1e308 overflowed the float search costs and gave "no path"."""
    vmap = random_map((6, 6, 6), 3, p_unreachable=0.0, lo=1.5)
    a, b = vmap.origin + 0.2, vmap.origin + 2.7
    with pytest.raises(fs.InputError, match="r: above the cap"):
        fs.plan(vmap, a, b, r=1e308)
    assert fs.plan(vmap, a, b, r=1e6).found


@pytest.mark.parametrize("name", sorted(n for n, s in planner_specs().items() if s.joint_space))
def test_joint_space_planners_need_the_arm_and_return_its_path(name, bupt):
    """The spec's joint_space: plan() refuses without the arm; with it, the joint path starts at
    q_start, keeps the locked joint, ends at an IK solution of the goal with the start's attitude
    (checked by FK), and the end-effector waypoints are the FK of the joint path's steps."""
    import json

    q = np.radians([115.624920541, 76.0, 45.64160624, 105.431264912, -76.433979715, -82.051102988, -176.106940347])
    T = bupt.fk(q)
    p0, goal = T[:3, 3], T[:3, 3] + np.array([0.3, 0.2, 0.1])
    vmap = fs.voxelmap.VoxelMap(origin=p0 - 2.5, cell=0.5, layers={"ikpi": np.full((10, 10, 10), 2.0, np.float32)})
    with pytest.raises(fs.InputError, match="needs the arm"):
        fs.plan(vmap, p0, goal, planner=name, time_limit=0.2)
    res = fs.plan(vmap, p0, goal, planner=name, time_limit=1.0, seed=1, arm=(bupt, "J2", q, T[:3, :3], None))
    assert res.found, res.status
    J = res.joint_path
    np.testing.assert_allclose(J[0], q, atol=1e-9)
    assert np.all(J[:, 1] == q[1])  # the failed joint stays locked
    Tg = bupt.fk(J[-1])
    assert np.linalg.norm(Tg[:3, 3] - goal) < 1e-6
    assert np.linalg.norm(fs._core.rotation_error(Tg[:3, :3], T[:3, :3])) < 1e-6
    np.testing.assert_allclose(res.waypoints[0], p0, atol=1e-9)
    np.testing.assert_allclose(res.waypoints[-1], Tg[:3, 3], atol=1e-9)
    j = json.loads(res.to_json())
    np.testing.assert_allclose(np.radians(j["joint_path_deg"]), J, atol=1e-12)
