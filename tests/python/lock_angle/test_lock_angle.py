"""The lock-angle study (docs/method.md §3): checked against direct IK/indices calls, brute-force
rasterization, thread-count independence and the CLI's error paths."""
import json
import subprocess
import sys

import numpy as np
import pytest

import freeswing as fs
from freeswing import _core
from freeswing.lock_angle import PAPER_THRESHOLDS, lock_angle_study, sig3

PAPER_Q = np.radians([114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61])
SMALL = dict(samples=4000, seeds=2, step=np.radians(3.0), thresholds=PAPER_THRESHOLDS, cell=0.5)


@pytest.fixture(scope="module")
def bupt():
    return fs.Robot.from_file(str(fs.data_path("robots", "ssrms_bupt.yaml")))


@pytest.fixture(scope="module")
def paper_result(bupt):
    return lock_angle_study(bupt, "J2", q=PAPER_Q, **SMALL)


def test_sets_match_direct_ik_and_indices(bupt, paper_result):
    r = paper_result
    pose = bupt.fk(PAPER_Q)
    angles = np.asarray(r.angles)
    np.testing.assert_allclose(angles, np.radians(np.arange(-180, 180.01, 3.0)), atol=1e-12)
    # Set A = every IK solution at every angle (independent per-angle calls).
    total = 0
    for a in angles:
        total += len(fs.ik_locked(bupt, "J2", a, pose))
    assert r.set_a_count == total
    A = r.set_a
    Q = np.array([c.q for c in A])
    np.testing.assert_allclose(bupt.fk(Q), np.broadcast_to(pose, (len(Q), 4, 4)), atol=1e-9)
    d = fs.degraded_indices(bupt, Q, failed_joint="J2")
    in_b = (d.manipulability > 100) & (d.condition_number < 9) & (d.min_singular_value > 0.85)
    assert np.array_equal(in_b, [c.in_b for c in A]) and r.set_b_count == in_b.sum()
    assert r.set_c_count == len(np.unique(np.array([c.angle_index for c in A])[in_b]))


def test_volumes_match_brute_force_raster(bupt, paper_result):
    r = paper_result
    g = r.grid
    c = r.candidates[len(r.candidates) // 2]
    Q = _core.sample_configurations(bupt, "J2", c.angle, r.samples, seed=1)  # seed of the 1st run
    P = bupt.positions(Q)
    idx = np.floor((P - np.asarray(g.origin)) / g.cell).astype(int)
    assert np.all(idx >= 0) and np.all(idx < np.asarray(g.shape))
    occupied = len(np.unique(np.ravel_multi_index(idx.T, tuple(g.shape))))
    assert c.volumes[0] == pytest.approx(occupied * g.cell ** 3)
    assert c.volume == pytest.approx(np.mean(c.volumes))


def test_chosen_configuration_passes_thresholds_and_keeps_pose(bupt, paper_result):
    r = paper_result
    assert r.ok
    q = np.asarray(r.best_configuration)
    np.testing.assert_allclose(bupt.fk(q), bupt.fk(PAPER_Q), atol=1e-9)
    assert q[1] == pytest.approx(r.best_angle)
    d = fs.degraded_indices(bupt, q, failed_joint=2)
    assert d.manipulability > 100 and d.condition_number < 9 and d.min_singular_value > 0.85
    best = r.candidates[r.best]
    assert best.tied
    vmax = max(c.volume for c in r.candidates)
    assert best.volume >= vmax - 2 * max(c.volume_std for c in r.candidates)


def test_deterministic_for_seed_and_threads(bupt):
    kw = dict(samples=3000, seeds=2, step=np.radians(10.0))
    old = fs.num_threads()
    try:
        fs.set_num_threads(1)
        a = json.loads(lock_angle_study(bupt, "J2", q=PAPER_Q, **kw).to_json())
        fs.set_num_threads(2)
        b = json.loads(lock_angle_study(bupt, "J2", q=PAPER_Q, **kw).to_json())
    finally:
        fs.set_num_threads(old)
    for d in (a, b):
        d.pop("timings_s")
    assert a == b


def test_convergence_grows_samples_and_volume(bupt):
    r = lock_angle_study(bupt, "J2", q=PAPER_Q, samples=2000, seeds=1, step=np.radians(30.0),
                         converge=True, converge_tol=1e-9, max_samples=16000)
    conv = r.convergence
    assert [c.samples for c in conv] == [2000, 4000, 8000, 16000]
    assert all(b.best_volume >= a.best_volume for a, b in zip(conv, conv[1:]))  # occupancy only grows
    assert r.samples == 16000


def test_a_misnamed_option_is_refused_naming_it_and_every_field(bupt):
    """The study's options are LockAngleOptions' fields (radians): a keyword of another name, the
    former degree keywords among them, is an InputError naming it and the options' fields (read
    here from the class itself), before any work; so is a misnamed field of the options object
    and of build_map's MapOptions."""
    fields = lambda cls: {k for k, v in vars(cls).items() if isinstance(v, property)}  # noqa: E731
    known = lambda msg: set(msg.split("(known: ", 1)[1].rstrip(")").split(", "))  # noqa: E731
    for bad in ("step_deg", "range_deg", "sampels"):
        with pytest.raises(fs.InputError, match=rf"^lock_angle_study: unknown option '{bad}' \(known: ") as e:
            lock_angle_study(bupt, "J2", q=PAPER_Q, **{bad: 1.0})
        assert known(str(e.value)) == fields(fs.LockAngleOptions)
    with pytest.raises(fs.InputError, match=r"^LockAngleOptions: unknown option 'cel' \(known: ") as e:
        fs.LockAngleOptions(cel=0.5)
    assert known(str(e.value)) == fields(fs.LockAngleOptions)
    with pytest.raises(fs.InputError, match=r"^MapOptions: unknown option 'cel' \(known: ") as e:
        fs.build_map(bupt, "J2", 1.6, PAPER_Q, cel=0.5)
    assert known(str(e.value)) == fields(fs.MapOptions)


def test_a_set_b_rule_is_selected_by_setting_its_parameter(bupt):
    """As a scenario's lock_angle.thresholds: margin selects the relative rule, top_fraction its
    own, thresholds the absolute one (the default: relative); giving two is refused."""
    assert fs.LockAngleOptions().threshold_rule == "relative"
    assert fs.LockAngleOptions(top_fraction=0.2).threshold_rule == "top_fraction"
    assert fs.LockAngleOptions(thresholds=PAPER_THRESHOLDS).threshold_rule == "absolute"
    o = fs.LockAngleOptions(top_fraction=0.2)
    o.margin = 0.3
    assert (o.threshold_rule, o.margin, o.top_fraction) == ("relative", 0.3, 0.2)
    with pytest.raises(ValueError, match="give one of thresholds .* not top_fraction and margin"):
        lock_angle_study(bupt, "J2", q=PAPER_Q, top_fraction=0.2, margin=0.3)


def test_errors(bupt):
    with pytest.raises(ValueError, match="failed_joint"):
        lock_angle_study(bupt, 9, q=PAPER_Q)
    with pytest.raises(ValueError, match="q"):
        lock_angle_study(bupt, 2, q=np.r_[PAPER_Q[:6], np.nan])
    far = bupt.fk(PAPER_Q)
    far[:3, 3] = [40.0, 0, 0]
    r = lock_angle_study(bupt, 2, pose=far, **SMALL)
    assert not r.ok and "set A is empty" in r.message
    r = lock_angle_study(bupt, 2, q=PAPER_Q, **{**SMALL, "thresholds": (1e6, 9, 0.85)})
    assert not r.ok and "set B is empty" in r.message
    # The message gives each index's best value over set A against its threshold.
    A = r.set_a
    assert f"manipulability {A[r.best_by_w].indices.manipulability:.6g} (fails)" in r.message
    assert f"condition number {A[r.best_by_kappa].indices.condition_number:.6g} (passes)" in r.message
    assert f"min singular value {A[r.best_by_s].indices.min_singular_value:.6g} (passes)" in r.message


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "freeswing.cli", "lock-angle", "--robot",
                           str(fs.data_path("robots", "ssrms_bupt.yaml")), *args],
                          capture_output=True, text=True)


def test_cli_json_plot_and_empty_b(tmp_path):
    q = [str(x) for x in np.degrees(PAPER_Q)]
    out = tmp_path / "r.json"
    p = run_cli("--failed-joint", "J2", "--q-deg", *q, "--samples", "3000", "--seeds", "2",
                "--step-deg", "5", "--json", str(out), "--plot", str(tmp_path / "f.png"))
    assert p.returncode == 0, p.stderr
    j = json.loads(out.read_text())
    for k in ("best_angle_deg", "best_configuration_deg", "set_a_count", "set_b_count", "set_c_count",
              "candidates", "grid", "samples"):
        assert k in j
    assert set(j["grid"]) >= {"origin", "cell", "shape"}
    assert set(j["candidates"][0]) >= {"angle_deg", "volume_m3", "volume_std_m3"}
    assert (tmp_path / "f.png").stat().st_size > 10000
    # The printout, from the typed result, says what the --json file (the serialiser's text) says.
    lines, th, ch, bi = p.stdout.splitlines(), j["thresholds"], j["choice"], j["best_indices"]
    assert lines[0] == (f"sets: A = {j['set_a_count']}, B = {j['set_b_count']} (within {th['margin']:g} of set A's "
                        f"best: w >= {th['manipulability']:.4g}, kappa <= {th['condition_number']:.4g}, s >= "
                        f"{th['min_singular_value']:.4g}), C = {j['set_c_count']}; {j['samples']} samples x "
                        f"{j['seeds']} seeds per angle, cells of {j['grid']['cell']:g} m")
    assert lines[1].startswith(f"best locked angle of J2: {j['best_angle_deg']:g} deg")
    assert lines[2] == "configuration [deg]: " + " ".join(f"{x:.2f}" for x in j["best_configuration_deg"])
    for line, m in zip(lines[3:5], (ch["winner"], ch["other_rule"])):
        assert line.endswith(f": {m['angle_deg']:g} deg, joint motion {m['motion_deg']:.2f} deg "
                             f"({m['time_s']:.3g} s), IKPI {m['ikpi']:.3f}, volume {sig3(m['volume_m3'])} m³")
    assert lines[-2] == (f"indices: w = {bi['manipulability']:.4g}, kappa = {bi['condition_number']:.4g}, "
                         f"s = {bi['min_singular_value']:.4g}; {j['timings_s']['total_s']:.2f} s")
    p = run_cli("--failed-joint", "J2", "--q-deg", *q, "--thresholds", "1e6", "9", "0.85", "--step-deg", "5")
    assert p.returncode == 3
    assert "set B is empty" in p.stderr and "best by manipulability" in p.stderr
    assert "Traceback" not in p.stderr
    p = run_cli("--failed-joint", "J0", "--q-deg", *q)
    assert p.returncode == 2 and "failed_joint" in p.stderr and "Traceback" not in p.stderr


def _top_fraction_numpy(w, k, s, f):
    """Set B of the top-fraction rule, computed independently: each member's worst percentile
    within set A over the three indices (the fraction of A it is at least as good as)."""
    M = len(w)
    pct = lambda x: np.array([(x <= v).sum() for v in x]) / M  # noqa: E731 - larger x is better
    score = np.minimum(np.minimum(pct(w), pct(-k)), pct(s))
    cut = np.sort(score)[::-1][max(1, int(np.ceil(f * M - 1e-9))) - 1]
    return score >= cut


@pytest.mark.parametrize("f", [0.1, 0.35])
def test_top_fraction_rule_matches_numpy(bupt, f):
    r = lock_angle_study(bupt, "J2", q=PAPER_Q, samples=2000, seeds=1, step=np.radians(6.0), top_fraction=f)
    set_a = r.set_a
    A = {k: np.array([getattr(c.indices, k) for c in set_a]) for k in ("manipulability", "condition_number",
                                                                       "min_singular_value")}
    in_b = _top_fraction_numpy(A["manipulability"], A["condition_number"], A["min_singular_value"], f)
    assert np.array_equal(in_b, [c.in_b for c in set_a])
    assert in_b.sum() >= np.ceil(f * len(in_b))
    # The reported thresholds are a filter that selects exactly set B.
    assert r.threshold_rule == "top_fraction"
    w_min, kappa_max, s_min = r.thresholds
    again = (A["manipulability"] >= w_min) & (A["condition_number"] <= kappa_max) & (A["min_singular_value"] >= s_min)
    assert np.array_equal(again, in_b)


def test_sweep_stays_inside_whole_degree_limits(tmp_path):
    """Limits written as radians truncated from whole degrees (as many URDFs do): the 1° sweep
    must end on the limit, not a rounding step beyond it (which the IK would refuse)."""
    from third_party_arms import synthetic_7dof_urdf

    u = tmp_path / "srs.urdf"
    u.write_text(synthetic_7dof_urdf(limits_deg=[170, 120, 170, 120, 170, 120, 175], truncate=11))
    r = fs.Robot.from_file(str(u))
    q = np.radians([10, 40, 0, -70, 0, 50, 0])
    # 240 steps of 1° overshoot the truncated limit by 6e-12 rad; test-sized IK (few seeds).
    assert r.lower[3] + 240 * np.radians(1.0) > r.upper[3] + 1e-12
    res = lock_angle_study(r, "J4", q=q, samples=2000, seeds=1, step=np.radians(1.0), ik_multistart_seeds=8)
    a = np.asarray(res.angles)
    assert len(a) == 241 and a.min() >= r.lower[3] and a.max() <= r.upper[3]
    assert a[0] == r.lower[3] and a[-1] == r.upper[3]  # the sweep ends on the limit


def test_sweep_of_more_than_a_turn_covers_one_turn():
    from third_party_arms import erd_robots

    xarm = erd_robots()["xarm7"]  # J1, J3, J5, J7: ±360°
    q = np.radians([0, 20, 0, 60, 0, 40, 0])
    res = lock_angle_study(xarm, "J3", q=q, samples=2000, seeds=1, step=np.radians(10.0))
    a = np.degrees(res.angles)
    np.testing.assert_allclose(a, np.arange(-180, 180.1, 10), atol=1e-9)


def test_cli_prints_this_arms_counts_not_the_papers():
    q = [str(x) for x in np.degrees(PAPER_Q)]
    p = run_cli("--failed-joint", "J2", "--q-deg", *q, "--samples", "3000", "--seeds", "1", "--step-deg", "10")
    assert p.returncode == 0, p.stderr
    assert "2384" not in p.stdout and "paper" not in p.stdout
    assert "within 0.25 of set A's best" in p.stdout and "cells of 0.5 m" in p.stdout


@pytest.mark.parametrize("kw, field", [
    ({"thresholds": (float("nan"), 9.0, 0.85)}, "thresholds"),
    ({"thresholds": (100.0, float("nan"), 0.85)}, "thresholds"),
    ({"characteristic_length": -1.0}, "characteristic_length"),
    ({"characteristic_length": float("nan")}, "characteristic_length"),
    ({"step_deg": 1e-7}, "step_deg"),         # exited 1: "cannot create std::vector larger than max_size()"
    ({"samples": 10**12}, "samples"),          # ran with no end
    ({"seeds": 4294967297}, "seeds"),         # silently became 1
    ({"seed": -1}, "seed"),
])
def test_refused_before_work(bupt, kw, field):
    """NaN thresholds and a negative or NaN characteristic length were accepted silently."""
    with pytest.raises(fs.InputError, match=field):
        lock_angle_study(bupt, 2, q=PAPER_Q, **kw)
