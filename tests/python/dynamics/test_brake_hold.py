"""The brake's holding torque (docs/dynamics.md, "The brake's holding torque"): once the failed
joint is braked, its brake must supply the joint's row of the whole arm's inverse dynamics,
tau_p = [M(q) qdd + h(q, qd)]_p with its own rate and acceleration zero, while the other joints
still move (the active joint stopping after a brake in motion, then the healthy-joint stage).

The core reports the peak of |tau_p| over both stages. Checked here independently of it, on the
series it writes (second differences of the written positions): Pinocchio's rnea on xArm7's URDF,
and a numpy model of ssrms_bupt written from its DH file. A brake torque just below the peak
refuses that attempt (the next one is tried, or exit 3 naming the joint, the stage, the time and
both torques); just above, the same motion is chosen."""
import csv
import io
import json
import re

import numpy as np
import pinocchio as pin
import pytest
import yaml

import freeswing as fs
from freeswing.cli import main
from freeswing.report import page
from dh_numpy import dh_mass_matrix
from third_party_arms import erd_path, in_orbit, sized_scenario

XARM = "xarm_description/urdf/xarm7.urdf"
XARM_Q_J4 = [0, 20, 0, 76.4, 0, 40, 0]  # J4 failing at 76.4 deg, the case


def read(text):
    rows = list(csv.DictReader(io.StringIO(text)))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def written(res, robot):
    """The written series: passive stage (10 ms) and healthy-joint stage (50 ms), every joint (rad)."""
    files = dict(res.series_csv())
    P, H = read(files["adjust_passive.csv"]), read(files["adjust_healthy.csv"])
    Q1 = np.radians(np.column_stack([P[f"J{i + 1}_deg"] for i in range(robot.n)]))
    Q2 = np.radians(np.column_stack([H[f"J{i + 1}_deg"] for i in range(robot.n)]))
    return (P["t_s"], Q1), (H["t_s"], Q2)


def second_differences(t, Q, k):
    """Rates and accelerations by finite differences of the positions, the braked joint's zero."""
    V = np.gradient(Q, t, axis=0)
    A = np.gradient(V, t, axis=0)
    V[:, k] = A[:, k] = 0
    return V, A


def pin_holding(model, robot, t, Q, k):
    """|tau_k| along (t, Q) by Pinocchio's rnea on the whole URDF tree (other joints at zero)."""
    data = model.createData()
    vidx = [model.joints[model.getJointId(lb)].idx_v for lb in robot.joint_labels]
    qidx = [model.joints[model.getJointId(lb)].idx_q for lb in robot.joint_labels]
    V, A = second_differences(t, Q, k)
    out = np.empty(len(t))
    for m in range(len(t)):
        qp, v, a = pin.neutral(model), np.zeros(model.nv), np.zeros(model.nv)
        qp[qidx], v[vidx], a[vidx] = Q[m], V[m], A[m]
        out[m] = pin.rnea(model, data, qp, v, a)[vidx[k]]
    return np.abs(out)


def peaks(res, robot, holding):
    """The peak |tau_p| on the written passive series after the brake, and on the healthy one."""
    (t1, Q1), (t2, Q2) = written(res, robot)
    k = robot.joint_index(res.failed_joint)
    # From the brake on; the one-sided differences at the brake instant still see the passive
    # joint's last rate, so from the second sample after it (and one sample before, for the
    # central differences).
    b = np.flatnonzero(t1 >= res.passive.passive_settle_time - 1e-9)[0]
    p1 = holding(t1[b:], Q1[b:], k)[2:].max() if b + 3 < len(t1) else 0.0
    return p1, holding(t2, Q2, k)[1:-1].max()


@pytest.fixture(scope="module")
def xarm():
    return in_orbit("xarm7")


def xarm_case(brake_nm=None, active="J6"):
    # The healthy-joint stage written at every 2 ms step (its default is 50 ms), so that second
    # differences resolve its 0.9 s acceleration ramps.
    o = fs.AdjustmentOptions(passive=fs.PassiveOptions(controller="pd-shooting", brake="in-motion", dt=0.002),
                             active=active, band_samples=0, healthy_record_dt=0.002)
    if brake_nm is not None:
        o.limits = {"brake_torque_nm": [0, 0, 0, brake_nm, 0, 0, 0]}
    return o


@pytest.fixture(scope="module")
def xarm_free(xarm):
    """J4 (76.4 deg) braked at 80 deg in motion by J6, no brake torque given."""
    robot, _ = xarm
    return fs.adjust(robot, "J4", np.radians(XARM_Q_J4), np.radians(80.0), xarm_case())


def test_xarm7_peak_holding_torque_is_pinocchios_passive_row_on_the_written_series(xarm, xarm_free):
    robot, model = xarm
    res = xarm_free
    assert res.status == 0, res.message
    assert res.passive.brake_in_motion and abs(res.passive.active_speed_at_brake) > np.radians(0.1)
    assert res.brake_torque == 0 and np.isnan(res.holding_torque_ratio)  # URDF: none, not checked
    p1, p2 = peaks(res, robot, lambda t, Q, k: pin_holding(model, robot, t, Q, k))
    # Both parts load the brake: J6 decelerating after the brake, then the healthy joints.
    assert p1 > 0 and p2 > 0
    # The core's peaks: at the recorded 10 ms samples of the passive stage (the simulation's own
    # accelerations), at every 2 ms step of the healthy one (the accelerations under the torque
    # held over the step). Second differences of the written positions average the acceleration
    # over +-1 sample; the healthy stage's peak lies at the corner of its triangular speed profile
    # (0.89 s of 1.78 s), where the planned acceleration flips from +a_max to -a_max: 1.3 % at
    # 2 ms samples (4 % at 10 ms, 9 % at the default 50 ms). Passive stage: 1.1 %. Bound: 2 %.
    assert res.passive_holding_torque == pytest.approx(p1, rel=0.02)
    assert res.healthy.peak_holding_torque == pytest.approx(p2, rel=0.02)
    assert res.peak_holding_torque == pytest.approx(max(res.passive_holding_torque, res.healthy.peak_holding_torque))
    assert res.peak_holding_stage == ("passive" if p1 > p2 else "healthy")


@pytest.mark.parametrize("factor", [0.98, 1.02])
def test_xarm7_a_brake_torque_just_below_the_peak_refuses_that_motion_just_above_keeps_it(xarm, xarm_free, factor):
    robot, model = xarm
    peak = xarm_free.peak_holding_torque
    res = fs.adjust(robot, "J4", np.radians(XARM_Q_J4), np.radians(80.0), xarm_case(factor * peak))
    assert res.brake_torque == pytest.approx(factor * peak) and res.brake_torque_source == "scenario"
    if factor > 1:
        assert res.status == 0, res.message
        assert res.peak_holding_torque == pytest.approx(peak, rel=1e-9)  # the same motion
        assert res.holding_torque_ratio == pytest.approx(1 / factor, rel=1e-9)
        return
    # J6 alone was asked: its motion is refused, every controller's attempt says why.
    assert res.status == 3
    stage = "the passive stage after the brake" if xarm_free.peak_holding_stage == "passive" else "the healthy-joint stage"
    assert (f"[pd-shooting, active J6, closest 80 deg] the brake of J4 cannot hold it: {stage} needs "
            f"{peak:.6g} N m at t = ") in res.message, res.message
    assert f"above its brake torque {factor * peak:.6g} N m (scenario)" in res.message


def test_auto_passes_over_the_motion_the_brake_cannot_hold_and_chooses_one_it_holds(xarm):
    """xArm7 J5 failing (the torque-limit test's case), auto with pd-shooting only: its neighbour
    J4 reaches, needing a peak holding torque P. With a brake torque of 0.98 P that motion is
    refused (the decision says why) and the next one chosen, whose written series the brake holds
    (Pinocchio, the 2 % of the first test); at 1.02 P, J4 is kept."""
    robot, model = xarm
    q, target = np.radians([0, 20, 0, 60, 0, 40, 0]), np.radians(10)

    def run(brake_nm=None):
        o = fs.AdjustmentOptions(passive=fs.PassiveOptions(dt=0.002), band_samples=0, other_controllers=False,
                                 healthy_record_dt=0.002)
        if brake_nm is not None:
            o.limits = {"brake_torque_nm": [0, 0, 0, 0, brake_nm, 0, 0]}
        return fs.adjust(robot, "J5", q, target, o)

    free = run()
    assert free.status == 0 and free.active_joint == "J4", free.message
    peak = free.peak_holding_torque
    kept = run(1.02 * peak)
    assert kept.status == 0 and kept.active_joint == "J4" and kept.peak_holding_torque == pytest.approx(peak, rel=1e-9)
    # summary.json's adjustment.brake_hold (the same writer as `treat`) and the report's row.
    b = json.loads(kept.to_json())["brake_hold"]
    assert b == {"brake_torque_nm": pytest.approx(1.02 * peak), "brake_torque_source": "scenario",
                 "peak_holding_torque_nm": pytest.approx(peak), "peak_stage": kept.peak_holding_stage,
                 "peak_time_s": pytest.approx(kept.peak_holding_time), "ratio": pytest.approx(1 / 1.02),
                 "passive_stage_nm": pytest.approx(kept.passive_holding_torque),
                 "healthy_stage_nm": pytest.approx(kept.healthy.peak_holding_torque)}
    row = dict(page._adjust_rows(kept))["brake holding torque"]
    assert f"peak {peak:.4g} N·m" in row and f"of its {1.02 * peak:.4g} N·m (scenario): 0.980" in row
    free_row = dict(page._adjust_rows(free))["brake holding torque"]
    assert "no brake torque given (not checked)" in free_row
    res = run(0.98 * peak)
    assert res.status == 0 and res.active_joint != "J4", res.message
    assert res.attempts[0]["active_joint"] == "J4" and not res.attempts[0]["reached"]
    why = res.attempts[0]["message"]
    assert why.startswith("the brake of J5 cannot hold it: ") and f"needs {peak:.6g} N m at t = " in why
    assert f"above its brake torque {0.98 * peak:.6g} N m (scenario)" in why
    assert f"pd-shooting/J4 ({why})" in res.decision
    assert res.peak_holding_torque <= res.brake_torque
    p1, p2 = peaks(res, robot, lambda t, Q, k: pin_holding(model, robot, t, Q, k))
    assert max(p1, p2) == pytest.approx(res.peak_holding_torque, rel=0.02)
    assert max(p1, p2) <= 1.02 * res.brake_torque


# ssrms_bupt: an independent numpy model of its DH file (dh_numpy.dh_mass_matrix); h from M's
# derivatives, h_p = sum_j dM_pj/dt qd_j - 1/2 qd^T dM/dq_p qd, by central differences.
def numpy_holding(joints, t, Q, k, eps=1e-6):
    V, A = second_differences(t, Q, k)
    out = np.empty(len(t))
    for m in range(len(t)):
        q, v = Q[m], V[m]
        Mdot = (dh_mass_matrix(joints, q + eps * v) - dh_mass_matrix(joints, q - eps * v)) / (2 * eps)
        e = np.zeros(len(q))
        e[k] = eps
        dM_k = (dh_mass_matrix(joints, q + e) - dh_mass_matrix(joints, q - e)) / (2 * eps)
        out[m] = dh_mass_matrix(joints, q)[k] @ A[m] + Mdot[k] @ v - 0.5 * v @ dM_k @ v
    return np.abs(out)


def test_ssrms_bupt_peak_holding_torque_matches_a_numpy_model_of_its_dh_file(bupt):
    """J2 failed on the stretched pose (scenario B of docs/dynamics.md), J1 rest to rest by
    pd-shooting: J1 is at rest when J2 is braked, so the healthy-joint stage loads the brake."""
    joints = yaml.safe_load(open(fs.data_path("robots", "ssrms_bupt.yaml")))["joints"]
    q = np.radians([114.46, 60, 90, 0, -75.09, -77.02, -160.61])
    o = fs.AdjustmentOptions(passive=fs.PassiveOptions(dt=0.002), band_samples=0)
    res = fs.adjust(bupt, "J2", q, np.radians(92), o)
    assert res.status == 0, res.message
    p1, p2 = peaks(res, bupt, lambda t, Q, k: numpy_holding(joints, t, Q, k))
    assert res.peak_holding_stage == "healthy" and p2 > 10 * p1
    # The healthy joints' ramps last about 2 s (4 deg/s at 2 deg/s^2), so second differences at the
    # written 50 ms are exact inside them; the peak (1.98 N m at the last corner) agrees to 0.02 %.
    assert res.peak_holding_torque == pytest.approx(p2, rel=0.005)


def test_brake_torque_fields_are_checked_naming_the_file_and_the_field(tmp_path):
    src = yaml.safe_load(open(fs.data_path("robots", "ssrms_bupt.yaml")))
    src["joints"][1]["brake_torque_nm"] = 5000
    ok = tmp_path / "braked.yaml"
    ok.write_text(yaml.safe_dump(src))
    r = fs.Robot.from_file(str(ok))
    assert list(r.brake_torque) == [0, 5000, 0, 0, 0, 0, 0]
    L = fs._core.motion_limits(r)
    assert L.brake_torque[1] == 5000 and L.brake_torque_source[1] == "file"
    # A scenario's value only lowers the file's; it gives one where the file is silent.
    L = fs._core.motion_limits(r, {"brake_torque_nm": [0, 6000, 100, 0, 0, 0, 0]})
    assert list(L.brake_torque[:3]) == [0, 5000, 100] and L.brake_torque_source[:3] == ["", "file", "scenario"]
    for bad in (0, -1, ".nan"):
        src["joints"][1]["brake_torque_nm"] = bad
        p = tmp_path / "bad.yaml"
        p.write_text(yaml.safe_dump(src).replace("'.nan'", ".nan"))
        with pytest.raises(fs.InputError, match=r"bad\.yaml.*joints\[1\] \(J2\)\.brake_torque_nm"):
            fs.Robot.from_file(str(p))
    with pytest.raises(fs.InputError, match="brake_torque_nm: must be >= 0"):
        fs._core.motion_limits(r, {"brake_torque_nm": [0, -1, 0, 0, 0, 0, 0]})


def _scenario(tmp_path, limits_text):
    text = fs.data_path("scenarios", "paper_j2.yaml").read_text()
    text = text.replace("robot: ../robots/", f"robot: {fs.data_path('robots')}/", 1)
    p = tmp_path / "s.yaml"
    p.write_text(text + f"limits: {limits_text}\n")
    return fs._core.load_scenario(str(p))


def test_scenario_brake_torque_is_one_value_or_one_per_joint(tmp_path):
    assert _scenario(tmp_path, "{brake_torque_nm: 3000}")["limits"]["brake_torque"] == [3000]
    assert _scenario(tmp_path, "{brake_torque_nm: [0, 3000, 0, 0, 0, 0, 0]}")["limits"]["brake_torque"][1] == 3000
    for bad, why in (("0", "must be > 0"), ("[0, -1, 0, 0, 0, 0, 0]", "must be >= 0"), ("[1, 2]", "expected 7 values"),
                     ("abc", "expected a number")):
        with pytest.raises(fs.InputError, match=rf"s\.yaml: field 'limits\.brake_torque_nm': {why}"):
            _scenario(tmp_path, f"{{brake_torque_nm: {bad}}}")


PANDA_Q = [0, -45, 0, -135, 0, 90, 45]


def panda_treatment(tmp_path, name, extra="", adjustment=""):
    """`treat` to the adjustment of Panda J6 failing (test_urdf_arms_treat's test-sized case), in
    orbit, with self-collision: its summary.json. `adjustment`: more adjustment fields (", x: 1")."""
    from freeswing import _core
    from freeswing.data import data_dir

    text, _, _ = sized_scenario("panda", "J6", PANDA_Q)
    assert "adjustment: {dt: 0.005}" in text
    text = text.replace("adjustment: {dt: 0.005}", "adjustment: {dt: 0.005" + adjustment + "}")
    path = tmp_path / name
    path.write_text(text + extra)
    res = _core.treat(str(path), str(data_dir()), stop_after=_core.StopAfter.adjustment)
    return json.loads(res.summary_json())


@pytest.mark.slow  # four treatments to the adjustment: 0.5 s, 0.5 s, 5 s and 5 s (every motion at the first angle refused) of CPU
def test_treat_passes_over_an_angle_whose_every_motion_its_brake_cannot_hold(tmp_path):
    """The scenario's limits.brake_torque_nm through `treat` (the healthy stage judged within the
    attempts with the collision world): at 1.02 x the peak of the free run's motion it is kept and
    summary.json's brake_hold gives the ratio; at 0.98 x, that motion is refused and here every
    other one at that angle too (each needs more), so the lock angle is chosen again among set C
    (as after a collision): another angle, whose motion the brake holds; the decision lists each
    motion refused at the first angle with its stage and torques. With `adjustment.rechoices: 0`
    no other angle is tried: exit 3, whose message names the angle the default run went on to
    lock at as set C's next one, not tried, and the field that allows it."""
    s0 = panda_treatment(tmp_path, "free.yaml")
    assert s0["exit_code"] == 0, s0["message"]
    b0 = s0["adjustment"]["brake_hold"]
    assert b0["brake_torque_nm"] is None and b0["peak_holding_torque_nm"] > 0
    peak, first = b0["peak_holding_torque_nm"], s0["adjustment"]["active_joint"]
    angle0 = s0["lock_angle"]["best_angle_deg"]
    limits = "limits: {{brake_torque_nm: [0, 0, 0, 0, 0, {:.9g}, 0]}}\n"
    s = panda_treatment(tmp_path, "above.yaml", limits.format(1.02 * peak))
    assert s["exit_code"] == 0 and s["adjustment"]["active_joint"] == first, s["message"]
    assert s["lock_angle"]["best_angle_deg"] == angle0
    assert s["adjustment"]["brake_hold"]["ratio"] == pytest.approx(1 / 1.02, rel=1e-6)
    s = panda_treatment(tmp_path, "below.yaml", limits.format(0.98 * peak))
    assert s["exit_code"] == 0, s["message"]
    assert s["lock_angle"]["best_angle_deg"] != angle0
    bh = s["adjustment"]["brake_hold"]
    assert bh["brake_torque_nm"] == pytest.approx(0.98 * peak, rel=1e-6) and bh["ratio"] < 1
    refusals = re.findall(r"(\S+)/(J\d)\S* at ([0-9.e+-]+) deg \(the brake of J6 cannot hold it: (the [a-z -]+) needs "
                          r"([0-9.e+-]+) N m at t = [0-9.e+-]+ s, above its brake torque ([0-9.e+-]+) N m \(scenario\)\)",
                          s["adjustment"]["decision"])
    assert ("pd-shooting", first) in {(c, j) for c, j, *_ in refusals}, s["adjustment"]["decision"]
    for _, _, at, stage, need, have in refusals:
        assert float(at) == pytest.approx(angle0)
        assert stage in ("the passive stage after the brake", "the healthy-joint stage")
        assert float(need) > float(have) == pytest.approx(0.98 * peak, rel=1e-5)
    capped = panda_treatment(tmp_path, "capped.yaml", limits.format(0.98 * peak), adjustment=", rechoices: 0")
    assert capped["exit_code"] == 3 and capped["lock_angle"]["best_angle_deg"] == angle0, capped["message"]
    m = re.search(r"set C's next angle, ([0-9.e+-]+) deg, was not tried: 0 other angles were tried after the first "
                  r"refusal \(adjustment.rechoices: 0; raise it to try more\)", capped["message"])
    assert m, capped["message"]
    assert float(m.group(1)) == pytest.approx(s["lock_angle"]["best_angle_deg"], abs=1e-4)


@pytest.mark.slow  # 0.5 s of CPU, the refusal of the test above through the command line (the default tier is full)
def test_adjust_command_takes_the_brake_torque(xarm_free, capsys):
    """`freeswing adjust --brake-torque-nm`: J6's motion kept at 1.02 x its peak (the printout gives
    the ratio), refused at 0.98 x with exit 3 naming the joint and both torques."""
    peak = xarm_free.peak_holding_torque
    base = ["adjust", "--robot", str(erd_path(XARM)), "--failed-joint", "J4", "--q-deg", *map(str, XARM_Q_J4),
            "--target-deg", "80", "--dt", "0.002", "--controller", "pd-shooting", "--brake", "in-motion",
            "--active", "J6", "--brake-torque-nm"]
    assert main(base + ["0", "0", "0", f"{1.02 * peak:.9g}", "0", "0", "0"]) == 0
    out = capsys.readouterr().out
    assert f"brake       J4 holds at most {peak:.4g} N m" in out and "(scenario): 0.980" in out
    assert main(base + ["0", "0", "0", f"{0.98 * peak:.9g}", "0", "0", "0"]) == 3
    err = capsys.readouterr().err
    assert "the brake of J4 cannot hold it" in err and f"above its brake torque {0.98 * peak:.6g} N m" in err


@pytest.mark.slow  # two whole treatments (no collision world): about 1.5 s and 5 s of CPU
def test_treat_without_a_collision_world_judges_the_brake_within_the_attempts(tmp_path):
    """No collision world (`collision: {self: false}`, no obstacles): the brake is still judged
    within the attempts (the healthy_final hook), so a brake torque just below the free run's
    peak moves the whole `fs.treat` to another motion or angle rather than to exit 3, and the
    healthy stage judged there is the one written (not refused a second time). Its holding torque
    on the written series, by Pinocchio's rnea passive row, stays within the brake torque; the
    written rates keep the URDF's limits (finite differences) and the last row is at the pose at
    failure (Pinocchio's forward kinematics)."""
    robot, model = in_orbit("panda")
    k = 5  # J6

    def run(name, extra=""):
        text, _, _ = sized_scenario("panda", "J6", PANDA_Q)
        path = tmp_path / f"{name}.yaml"
        path.write_text(text + "collision: {self: false}\n" + extra)
        tr = fs.treat(path, tmp_path / name, figures="none")
        return json.loads((tr.folder / "summary.json").read_text()), tr.folder

    s0, _ = run("free")
    assert s0["exit_code"] == 0, s0["message"]
    peak = s0["adjustment"]["brake_hold"]["peak_holding_torque_nm"]
    brake = 0.98 * peak
    s, folder = run("below", f"limits: {{brake_torque_nm: [0, 0, 0, 0, 0, {brake:.9g}, 0]}}\n")
    assert s["exit_code"] == 0, s["message"]
    a0, a = s0["adjustment"], s["adjustment"]
    assert (a["active_joint"], s["lock_angle"]["best_angle_deg"]) != (a0["active_joint"], s0["lock_angle"]["best_angle_deg"])
    assert "the brake of J6 cannot hold it" in a["decision"], a["decision"]
    assert a["brake_hold"]["ratio"] < 1 and a["brake_hold"]["brake_torque_nm"] == pytest.approx(brake, rel=1e-6)

    P = read((folder / "adjust_passive.csv").read_text())
    H = read((folder / "adjust_healthy.csv").read_text())
    Q1 = np.radians(np.column_stack([P[f"J{i + 1}_deg"] for i in range(robot.n)]))
    Q2 = np.radians(np.column_stack([H[f"J{i + 1}_deg"] for i in range(robot.n)]))
    t1, t2 = P["t_s"], H["t_s"]
    b = np.flatnonzero(t1 >= s["adjustment"]["passive_settle_time_s"] - 1e-9)[0] \
        if "passive_settle_time_s" in s["adjustment"] else len(t1)
    p1 = pin_holding(model, robot, t1[b:], Q1[b:], k)[2:].max() if b + 3 < len(t1) else 0.0
    assert p1 <= brake
    # The healthy stage is written at its default 50 ms, too coarse for second differences at the
    # corners of its speed profiles (20 % low here). The same motion at every 5 ms step: `fs.adjust` of the
    # chosen controller and joint to the chosen angle and configuration (its own healthy stage)
    # gives the written rows at their times, and Pinocchio's peak on it is within the brake torque.
    o = fs.AdjustmentOptions(passive=fs.PassiveOptions(controller=a["controller"], dt=a["dt_s"],
                                                       brake="in-motion" if a["brake_in_motion"] else "settled"),
                             active=a["active_joint"], band_samples=0, healthy_record_dt=a["dt_s"],
                             limits={"brake_torque_nm": [0, 0, 0, 0, 0, brake, 0]})
    fq = np.radians(a["target_configuration_deg"])
    fq[k] = np.radians(a["target_deg"])
    r = fs.adjust(robot, "J6", np.radians(PANDA_Q), np.radians(a["target_deg"]), o, final_q=fq)
    assert r.status == 0, r.message
    (_, _), (tf, Qf) = written(r, robot)
    at = np.searchsorted(tf, t2 - 1e-9)
    assert np.allclose(tf[at], t2) and np.allclose(Qf[at], Q2, atol=1e-7)
    p2 = pin_holding(model, robot, tf, Qf, k)[1:-1].max()
    assert p2 <= brake
    # The core's peak uses each 5 ms step's own acceleration; second differences average it over
    # +-1 step (1.3 % at 2 ms steps on xArm7, above; 4.2 % measured here at 5 ms): bound 5 %.
    assert p2 == pytest.approx(a["brake_hold"]["healthy_stage_nm"], rel=0.05)
    vmax = np.array([model.velocityLimit[model.joints[model.getJointId(lb)].idx_v] for lb in robot.joint_labels])
    for t, Q in ((t1, Q1), (t2, Q2)):
        assert np.all(np.abs(np.diff(Q, axis=0) / np.diff(t)[:, None]) <= vmax * 1.001)
    # The last written row: J6 at the lock angle, the end-effector back at its pose at failure.
    data = model.createData()
    qidx = [model.joints[model.getJointId(lb)].idx_q for lb in robot.joint_labels]

    def ee(q):
        qp = pin.neutral(model)
        qp[qidx] = q
        pin.framesForwardKinematics(model, data, qp)
        return data.oMf[model.getFrameId(robot.link_labels[-1])].translation.copy()

    assert np.degrees(Q2[-1, k]) == pytest.approx(s["lock_angle"]["best_angle_deg"], abs=0.1)
    assert np.linalg.norm(ee(Q2[-1]) - ee(np.radians(PANDA_Q))) < 1e-3
