"""Python face of the dynamics reconfiguration and the failure-treatment command."""
import json

import numpy as np
import pytest

import freeswing as fs
from freeswing.cli import main

from conftest import random_q

PAPER_Q_DEG = [114.46, 92, 46.85, 105.59, -75.09, -77.02, -160.61]
STRETCHED_Q_DEG = [114.46, 60, 90, 0, -75.09, -77.02, -160.61]  # J2 reachable by pd-shooting


@pytest.mark.parametrize("arm", ["bupt", "canadarm2"])
def test_reduced_model_is_full_model_with_others_locked(arm, request):
    robot = request.getfixturevalue(arm)
    for q in random_q(robot, 3, seed=4):
        for k in range(1, robot.n + 1):
            m = fs.reconfigure(robot, k, q)
            a, p = m.active_index, m.passive_index
            M = robot.mass_matrix(q)
            np.testing.assert_allclose(m.mass_matrix(q[a], q[p]), M[np.ix_([a, p], [a, p])],
                                       rtol=1e-10, atol=1e-9)
            dq = np.zeros(robot.n)
            dq[a], dq[p] = 0.3, -0.7
            h = fs._core.coriolis_kdl(robot, q, dq)
            np.testing.assert_allclose(m.bias(q[a], q[p], 0.3, -0.7), h[[a, p]], rtol=1e-9, atol=1e-8)
            assert m.passive_mass == pytest.approx(sum(robot.link_masses[[int(s[1:]) - 1 for s in m.passive_links]]))


def test_reconfigure_cases(bupt):
    q = np.radians(PAPER_Q_DEG)
    m = fs.reconfigure(bupt, "J2", q)
    assert (m.active_joint, m.passive_joint, m.axis_relation) == ("J1", "J2", "perpendicular")
    assert m.active_links == ["L1"] and m.passive_links == ["L2", "L3", "L4", "L5", "L6", "L7"]
    assert m.passive_mass == pytest.approx(310.0)
    m4 = fs.reconfigure(bupt, "J4", q)
    assert (m4.active_joint, m4.axis_relation) == ("J3", "parallel")
    m1 = fs.reconfigure(bupt, "J1", q)
    assert m1.active_joint == "J2" and not m1.active_is_proximal
    assert fs.reconfigure(bupt, "J2", q, active="back").active_joint == "J3"
    g = fs.reconfigure(bupt, "J2", q, gravity=[0, 0, -9.81])
    np.testing.assert_allclose(g.gravity_torque(q[0], q[1]), g.gravity_torque_kdl(q[0], q[1]), atol=1e-8)
    with pytest.raises(fs.InputError, match="active"):
        fs.reconfigure(bupt, "J2", q, active="sideways")
    with pytest.raises(fs.InputError, match="failed_joint"):
        fs.reconfigure(bupt, "J9", q)
    assert set(fs.controllers()) - {"ocp"} == {"pd-shooting", "pfl", "cruise"}  # ocp: where built with CasADi


def summary_lines(s) -> list:
    """freeswing adjust's printout formatted from its --json file (the core serialiser's text): the
    reference the command's printout from the typed result is checked against."""
    ps, hs, lim = s["passive_stage"], s["healthy_stage"], s["passive_stage"]["active_limits"]
    num = lambda x, f=".3f": "n/a" if x is None else format(x, f)  # noqa: E731
    out = [f"{s['failed_joint']} free-swinging, active {s['active_joint']} ({s['axis_relation']} axes), "
           f"controller {s['controller']}",
           f"gains       omega_n = {s['omega_n']:g} rad/s, zeta = {s['zeta']:g} (Kp = {s['kp']:.4g}, "
           f"Kd = {s['kd']:.4g}); dt = {s['dt_s']:g} s; friction {s['friction']:.4g} N m s/rad",
           f"passive     {s['failed_joint']} -> {num(s['passive_final_deg'])} deg (target {s['target_deg']:g}), "
           f"braked at {num(s['passive_settle_time_s'], '.2f')} s" + ("" if s["settled"] else "  [NOT SETTLED]"),
           f"active      {s['active_joint']} {s['active_initial_deg']:.2f} -> {num(s['active_final_deg'], '.2f')} deg, "
           f"peak {num(ps['peak_velocity_ratio'], '.2f')} of {lim['max_velocity_deg_s']:g} deg/s and "
           f"{num(ps['peak_acceleration_ratio'], '.2f')} of {lim['max_acceleration_deg_s2']:g} deg/s^2, "
           f"peak torque {s['peak_active_torque_nm']:.4g} N m"]
    if s["decision"]:
        out.append(f"decision    {s['decision']}")
    if ps["limit_stop"]["hits"]:
        st = ps["limit_stop"]
        out.append(f"limit stop  {s['failed_joint']} hit its stop at {st['angle_deg']:.2f} deg "
                   f"(t = {st['first_time_s']:.2f} s, {st['hits']} contact(s))")
    b = s["brake_hold"]
    if b["peak_holding_torque_nm"] is not None:
        out.append(f"brake       {s['failed_joint']} holds at most {b['peak_holding_torque_nm']:.4g} N m "
                   f"({b['peak_stage']} stage, t = {b['peak_time_s']:.2f} s)"
                   + (f" of its {b['brake_torque_nm']:.4g} N m ({b['brake_torque_source']}): {b['ratio']:.3f}"
                      if b["brake_torque_nm"] is not None else "; no brake torque given (not checked)"))
    if hs:
        out += [f"healthy     to the final configuration ({s['final_configuration_source']}) in "
                f"{num(hs['duration_s'], '.2f')} s, joint motion {hs['motion_norm_deg']:.2f} deg, peak "
                f"{hs['peak_velocity_ratio']:.2f} / {hs['peak_acceleration_ratio']:.2f} of the speed / acceleration "
                "limits" + ("" if s["stage2_settled"] else "  [NOT SETTLED]"),
                f"excursion   end-effector at most {s['passive_max_ee_excursion_m']:.3f} m (passive stage), "
                f"{s['healthy_max_ee_excursion_m']:.3f} m (healthy stage) from its pose at failure",
                f"end-effector back at the pose at failure within {s['ee_position_error_m']:.3g} m, "
                f"{s['ee_attitude_error_rad']:.3g} rad"]
    return out


def test_adjust_command_end_to_end(tmp_path, bupt, capsys):
    out = tmp_path / "a.json"
    series = tmp_path / "series"
    png = tmp_path / "a.png"
    rc = main(["adjust", "--robot", str(fs.data_path("robots", "ssrms_bupt.yaml")), "--failed-joint", "J2",
               "--q-deg", *map(str, STRETCHED_Q_DEG), "--target-deg", "92", "--dt", "0.002",
               "--json", str(out), "--series", str(series), "--plot", str(png)])
    assert rc == 0
    s = json.loads(out.read_text())
    # The printout, from the typed result, says what the serialiser's text says.
    assert capsys.readouterr().out.splitlines() == summary_lines(s)
    # The keys of treat's summary.json "adjustment" object: one implementation, one layout.
    for key in ["controller", "passive_final_deg", "passive_settle_time_s", "active_final_deg",
                "stage2_final_error_deg", "ee_position_error_m", "peak_active_torque_nm", "omega_n", "zeta",
                "friction", "passive_stage", "healthy_stage", "healthy_max_ee_excursion_m",
                "post_brake_configuration_deg", "final_configuration_deg", "final_configuration_source"]:
        assert key in s
    assert s["controller"] == "pd-shooting" and s["final_configuration_source"] == "ik-nearest"
    assert abs(s["passive_final_deg"] - 92) < 0.1
    assert s["stage2_final_error_deg"] < 0.02
    # Independent check of the end-effector claim from the reported configurations.
    T0 = bupt.fk(np.radians(STRETCHED_Q_DEG))
    T1 = bupt.fk(np.radians(s["final_configuration_deg"]))
    assert np.linalg.norm(T1[:3, 3] - T0[:3, 3]) == pytest.approx(s["ee_position_error_m"], abs=1e-9)
    assert s["ee_position_error_m"] < 5e-3
    # The final configuration without --final-q-deg: of every IK solution at the brake angle, the
    # one nearest the post-brake configuration (differences the short way within ±180°).
    pb = np.radians(s["post_brake_configuration_deg"])
    sols = fs.ik_locked(bupt, "J2", np.radians(s["passive_final_deg"]), T0)
    dist = [np.linalg.norm(np.remainder(q - pb + np.pi, 2 * np.pi) - np.pi) for q in sols]
    np.testing.assert_allclose(np.radians(s["target_configuration_deg"]), sols[int(np.argmin(dist))], atol=1e-6)
    p1 = np.genfromtxt(series / "adjust_passive.csv", delimiter=",", names=True)
    p2 = np.genfromtxt(series / "adjust_healthy.csv", delimiter=",", names=True)
    assert {"t_s", "active_deg", "passive_deg", "ee_excursion_m"} <= set(p1.dtype.names)
    assert {"t_s", "J1_deg", "J7_deg", "ee_excursion_m"} <= set(p2.dtype.names)
    assert png.stat().st_size > 10000
    # Python's face is the same run: the typed result's JSON is the file's, its arrays the columns.
    r = fs.adjust(bupt, "J2", np.radians(STRETCHED_Q_DEG), np.radians(92),
                  fs.AdjustmentOptions(passive=fs.PassiveOptions(dt=0.002)))
    assert json.loads(r.to_json()) == s
    assert np.degrees(r.passive.passive_final) == pytest.approx(s["passive_final_deg"], abs=1e-9)
    np.testing.assert_allclose(np.degrees(r.healthy.Q[:, 0]), p2["J1_deg"], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(r.passive_excursion, p1["ee_excursion_m"], rtol=1e-9, atol=1e-12)
    # Short reprs (arrays by their shape) and plain dicts.
    assert len(repr(r)) < 300 and repr(r).startswith("AdjustmentResult(status=0, failed_joint='J2'")
    d = r.to_dict()
    assert d["passive"]["settled"] and d["healthy"]["Q"].shape == r.healthy.Q.shape


def test_pfl_refuses_weak_coupling_with_the_figure(capsys):
    q = [114.46, 70, 46.85, 105.59, -75.09, -77.02, -160.61]
    rc = main(["adjust", "--robot", str(fs.data_path("robots", "ssrms_bupt.yaml")), "--failed-joint", "J2",
               "--q-deg", *map(str, q), "--target-deg", "92", "--controller", "pfl", "--active", "front"])
    assert rc == 3  # no controller reaches with J1: each one's refusal and closest angle
    err = capsys.readouterr().err
    assert "[pfl, active J1, closest" in err and "|M_pa|/sqrt(M_aa M_pp) = 0.00" in err and "min_coupling" in err
    assert "[pd-shooting, active J1, closest" in err
    rc = main(["adjust", "--robot", str(fs.data_path("robots", "ssrms_bupt.yaml")), "--failed-joint", "J2",
               "--q-deg", *map(str, q), "--target-deg", "92", "--controller", "bang-bang"])
    assert rc == 2
    assert "pd-shooting, pfl" in capsys.readouterr().err
    # --param: the controller's own parameters, checked against what it declares.
    base = ["adjust", "--robot", str(fs.data_path("robots", "ssrms_bupt.yaml")), "--failed-joint", "J2",
            "--q-deg", *map(str, q), "--target-deg", "92", "--controller", "pd-shooting", "--active", "front"]
    assert main(base + ["--param", "intervals"]) == 2
    assert "--param: expected NAME=NUMBER, got 'intervals'" in capsys.readouterr().err
    assert main(base + ["--param", "intervals=8"]) == 2
    assert "params.intervals: controller 'pd-shooting' has no parameter 'intervals'" in capsys.readouterr().err
