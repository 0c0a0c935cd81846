"""IKPI and the DWWIKP map through the Python API and the CLI, checked against numpy
re-implementations written here (docs/method.md §6)."""
import base64
import json
import subprocess
import sys
import xml.etree.ElementTree as ET
import zlib

import numpy as np
import pytest

import freeswing as fs
from freeswing import _core
from freeswing.voxelmap import VoxelMap

from conftest import random_q

LOCKED = np.radians(92.0)
PAPER_Q = np.radians([114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61])


def numpy_ikpi(d, ranges, log=True):
    def N(x, lo, hi):
        return np.clip((x - lo) / (hi - lo), 0, 1)
    (w0, w1), (k0, k1), (s0, s1) = (ranges[k] for k in ("manipulability", "condition_number", "min_singular_value"))
    k = d["condition_number"]
    nk = N(np.log(k), np.log(k0), np.log(k1)) if log else N(k, k0, k1)
    return N(d["manipulability"], w0, w1) + N(d["min_singular_value"], s0, s1) + 1 - nk


@pytest.mark.parametrize("scale", ["log", "linear"])
def test_ikpi_matches_numpy_formula(bupt, scale):
    Q = random_q(bupt, 3000, seed=1)
    d = fs.degraded_indices(bupt, Q, failed_joint=2)
    u = fs.ikpi(d, kappa_scale=scale)  # ranges = min/max of this set
    ranges = {k: [float(np.min(v)), float(np.max(v))] for k, v in d.to_dict().items()}
    np.testing.assert_allclose(u, numpy_ikpi(d.to_dict(), ranges, scale == "log"), rtol=0, atol=1e-12)
    assert u.min() >= 0 and u.max() <= 3
    # robot form, given ranges
    u2 = fs.ikpi(bupt, Q, 2, ranges=ranges, kappa_scale=scale)
    np.testing.assert_array_equal(u, u2)


def test_ikpi_errors(bupt):
    d = fs.degraded_indices(bupt, random_q(bupt, 10), failed_joint=2)
    with pytest.raises(fs.InputError, match="condition_number"):
        fs.ikpi(d, ranges={"manipulability": [0, 1], "condition_number": [0, 10], "min_singular_value": [0, 1]})
    with pytest.raises(fs.InputError, match="kappa_scale"):
        fs.ikpi(d, kappa_scale="cubic")
    with pytest.raises(fs.InputError, match="ranges"):
        fs.ikpi(d, ranges={"manipulability": [0, 1]})


def numpy_mc_map(robot, samples, seed, cell, ranges):
    """Brute force: the same samples (same counter-based RNG), rasterized by numpy."""
    Q = _core.sample_configurations(robot, "J2", LOCKED, samples, seed=seed)
    P = robot.positions(Q)
    u = numpy_ikpi(fs.degraded_indices(robot, Q, failed_joint=2).to_dict(), ranges)
    lo = np.floor(P.min(0) / cell) * cell
    hi = (np.floor(P.max(0) / cell) + 1) * cell
    shape = tuple(int(x) for x in np.ceil((hi - lo) / cell - 1e-9))
    idx = np.floor((P - lo) / cell).astype(int)
    flat = np.ravel_multi_index(idx.T, shape)
    best = np.full(np.prod(shape), np.inf)
    np.minimum.at(best, flat, u)
    count = np.bincount(flat, minlength=best.size)
    best[count == 0] = np.nan
    return lo, best.reshape(shape), count.reshape(shape)


def test_monte_carlo_map_matches_numpy_raster(bupt):
    m = fs.build_map(bupt, "J2", LOCKED, mode="monte-carlo", samples=20000, seed=3, cell=1.0, progress=False)
    lo, best, count = numpy_mc_map(bupt, 20000, 3, 1.0, m.meta["ranges"])
    np.testing.assert_array_equal(m.origin, lo)
    assert m.shape == best.shape
    np.testing.assert_array_equal(m.layers["count"], count)
    np.testing.assert_allclose(m.ikpi, best.astype(np.float32), rtol=0, atol=1e-6, equal_nan=True)
    assert m.ikpi.dtype == np.float32
    assert m.meta["failed_joint"] == "J2" and m.meta["mode"] == "monte-carlo"
    assert m.meta["coverage_ratio"] == pytest.approx(20000 / best.size)
    # the indices stored per cell give back the cell's IKPI
    ok = np.isfinite(m.ikpi)
    d = {k: m.layers[k][ok].astype(float) for k in fs.dwwikp.INDEX_KEYS}
    np.testing.assert_allclose(numpy_ikpi(d, m.meta["ranges"]), m.ikpi[ok], atol=2e-5)


def test_reference_arm_matches_spec_figures(bupt):
    """docs/method.md §6: J2 at 92°, 200 000 samples, 0.5 m: median ≈ 1.1, ≈ 43% ≥ 1.2, paper config ≈ 2.6."""
    m = fs.build_map(bupt, "J2", LOCKED, mode="monte-carlo", samples=200_000, seed=0, progress=False)
    u = m.ikpi[np.isfinite(m.ikpi)]
    assert abs(np.median(u) - 1.1) < 0.05
    assert abs(np.mean(u >= 1.2) - 0.43) < 0.03
    assert abs(fs.ikpi(bupt, PAPER_Q, "J2", ranges=m.meta["ranges"]) - 2.6) < 0.05


def test_thread_count_independence(bupt):
    old = fs.num_threads()
    try:
        fs.set_num_threads(1)
        a = fs.build_map(bupt, 2, LOCKED, mode="monte-carlo", samples=15000, cell=1.0, progress=False)
        fs.set_num_threads(2)
        b = fs.build_map(bupt, 2, LOCKED, mode="monte-carlo", samples=15000, cell=1.0, progress=False)
    finally:
        fs.set_num_threads(old)
    for k in a.layers:
        np.testing.assert_array_equal(a.layers[k], b.layers[k])


def parse_vti(path):
    """An independent reader of the .vti written by VoxelMap (zlib blocks, UInt64 headers)."""
    root = ET.parse(path).getroot()
    assert root.get("type") == "ImageData" and root.get("compressor") == "vtkZLibDataCompressor"
    img = root.find("ImageData")
    ext = [int(x) for x in img.get("WholeExtent").split()]
    shape = (ext[1], ext[3], ext[5])
    out = {"origin": [float(x) for x in img.get("Origin").split()],
           "spacing": [float(x) for x in img.get("Spacing").split()], "arrays": {}}
    types = {"Float32": "<f4", "Int32": "<i4", "UInt8": "u1"}
    for da in img.iter("DataArray"):
        text = da.text.strip()
        nb = int(np.frombuffer(base64.b64decode(text[:12])[:8], "<u8")[0])
        hb = 8 * (3 + nb)
        hlen = 4 * -(-hb // 3)
        sizes = np.frombuffer(base64.b64decode(text[:hlen])[:hb], "<u8")[3:]
        data = base64.b64decode(text[hlen:])
        raw, pos = b"", 0
        for s in sizes:
            raw += zlib.decompress(data[pos:pos + int(s)])
            pos += int(s)
        a = np.frombuffer(raw, types[da.get("type")])
        out["arrays"][da.get("Name")] = a if da.get("Name") == "freeswing_meta_json" else a.reshape(shape, order="F")
    return out


def test_npz_vti_json_round_trips(bupt, tmp_path):
    m = fs.build_map(bupt, "J2", LOCKED, PAPER_Q, mode="monte-carlo", samples=10000, cell=1.5, progress=False)
    for ext in (".npz", ".vti"):
        m.save(tmp_path / f"m{ext}")
        b = VoxelMap.load(tmp_path / f"m{ext}")
        assert b.meta == json.loads(json.dumps(m.meta)) and b.cell == m.cell and b.shape == m.shape
        np.testing.assert_array_equal(b.origin, m.origin)
        assert set(b.layers) == set(m.layers)
        for k in m.layers:
            assert b.layers[k].dtype == m.layers[k].dtype
            np.testing.assert_array_equal(b.layers[k], m.layers[k])
    v = parse_vti(tmp_path / "m.vti")
    np.testing.assert_array_equal(v["origin"], m.origin)
    assert v["spacing"] == [1.5] * 3
    np.testing.assert_array_equal(v["arrays"]["ikpi"], m.ikpi)
    np.testing.assert_array_equal(v["arrays"]["count"], m.layers["count"])
    assert json.loads(v["arrays"]["freeswing_meta_json"].tobytes())["robot"] == "ssrms_bupt"
    m.save_meta(tmp_path / "m.json")
    j = json.loads((tmp_path / "m.json").read_text())
    assert j["failed_joint"] == "J2" and j["grid"]["shape"] == list(m.shape)
    assert j["mode"] == "monte-carlo" and j["samples"] == 10000 and "ranges" in j


def test_memory_cap_and_argument_errors(bupt):
    with pytest.raises(fs.InputError, match="memory cap"):
        fs.build_map(bupt, "J2", LOCKED, mode="monte-carlo", box=[-12, -12, -12, 12, 12, 12], cell=0.02,
                     samples=100, progress=False)
    with pytest.raises(ValueError, match="mode"):
        fs.build_map(bupt, "J2", LOCKED, mode="fast")
    with pytest.raises(ValueError, match="pose_or_q"):
        fs.build_map(bupt, "J2", LOCKED, mode="fixed-attitude")
    with pytest.raises(fs.InputError, match="box"):
        fs.build_map(bupt, "J2", LOCKED, mode="monte-carlo", box=[0, 0, 0, 1, 1], progress=False)
    with pytest.raises(fs.InputError, match="failed_joint"):
        fs.build_map(bupt, "J9", LOCKED, mode="monte-carlo", progress=False)


def test_cli_map(tmp_path):
    out = tmp_path / "map.npz"
    r = subprocess.run([sys.executable, "-m", "freeswing.cli", "map", "--robot",
                        str(fs.data_path("robots", "ssrms_bupt.yaml")), "--failed-joint", "J2",
                        "--locked-deg", "92", "--mode", "monte-carlo", "--samples", "5000",
                        "--cell", "2", "--out", str(out), "--vti", str(tmp_path / "map.vti"),
                        "--plot", str(tmp_path / "fig.png")], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    for f in ("map.npz", "map.json", "map.vti", "fig.png", "fig_workspace.png"):
        assert (tmp_path / f).stat().st_size > 0
    m = VoxelMap.load(out)
    assert m.cell == 2 and m.meta["samples"] == 5000
    r = subprocess.run([sys.executable, "-m", "freeswing.cli", "map", "--robot",
                        str(fs.data_path("robots", "ssrms_bupt.yaml")), "--failed-joint", "J2",
                        "--locked-deg", "92", "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 2 and "--q-deg" in r.stderr


# ---- fixed-attitude mode: cells against direct all-solutions IK calls at their centres -------

needs_ik = pytest.mark.skipif(not hasattr(fs, "ik_locked"), reason="locked-joint IK not in this build")


@pytest.fixture(scope="module")
def fa_map(bupt):
    return fs.build_map(bupt, "J2", LOCKED, PAPER_Q, mode="fixed-attitude", cell=2.0, samples=20000,
                        seed=1, progress=False)


@needs_ik
def test_fixed_attitude_cells_agree_with_ik_at_centres(bupt, fa_map):
    m = fa_map
    R = bupt.fk(PAPER_Q)[:3, :3]
    centres = m.centers().reshape(-1, 3)
    flat_u, flat_n = m.ikpi.ravel(), m.layers["count"].ravel()
    rng = np.random.default_rng(0)
    reach = np.flatnonzero(np.isfinite(flat_u))
    unreach = np.flatnonzero(~np.isfinite(flat_u))
    assert reach.size > 50 and unreach.size > 50
    for c in np.concatenate([rng.choice(reach, 40, replace=False), rng.choice(unreach, 40, replace=False)]):
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, centres[c]
        Q = np.asarray(fs.ik_locked(bupt, "J2", LOCKED, T)).reshape(-1, bupt.n)
        assert Q.shape[0] == flat_n[c]
        if Q.shape[0] == 0:
            assert np.isnan(flat_u[c])  # unreachable ⇔ no IK solution at the centre
            continue
        np.testing.assert_allclose(bupt.fk(Q)[:, :3, 3], np.broadcast_to(centres[c], (len(Q), 3)), atol=1e-8)
        u = numpy_ikpi(fs.degraded_indices(bupt, Q, failed_joint=2).to_dict(), m.meta["ranges"])
        assert flat_u[c] == pytest.approx(float(np.float32(u.min())), abs=1e-6)


@needs_ik
def test_fixed_attitude_shares_box_and_ranges_with_monte_carlo(bupt, fa_map):
    assert fa_map.locate(bupt.fk(PAPER_Q)[:3, 3]) is not None and fa_map.meta["mode"] == "fixed-attitude"
    # the map's default box and ranges come from the same Monte Carlo samples as monte-carlo mode
    mc = fs.build_map(bupt, "J2", LOCKED, mode="monte-carlo", cell=2.0, samples=20000, seed=1, progress=False)
    assert fa_map.meta["ranges"] == mc.meta["ranges"]
    np.testing.assert_array_equal(fa_map.origin, mc.origin)


@needs_ik
def test_fixed_attitude_thread_count_independence(bupt):
    old = fs.num_threads()
    maps = []
    try:
        for t in (1, 2):
            fs.set_num_threads(t)
            maps.append(fs.build_map(bupt, "J2", LOCKED, PAPER_Q, cell=3.0, samples=5000, progress=False))
    finally:
        fs.set_num_threads(old)
    for k in maps[0].layers:
        np.testing.assert_array_equal(maps[0].layers[k], maps[1].layers[k])
