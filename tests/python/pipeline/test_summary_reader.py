"""summary.json read back into a TreatmentResult (fs.read_summary, C++ summary_reader): writing
the read result again gives the serialiser's text, character for character, on the test-sized
run (tasks, paths, trajectories, the map), its infeasible variant (the study alone), a URDF arm
(Panda, up to the adjustment); a malformed file is an InputError naming the file and the field."""
import json
import re

import numpy as np
import pytest

import freeswing as fs
from freeswing import _core

TIMES = [("figures", 1.25), ("pipeline_python_call", 0.5)]


def _round_trip(r, tmp_path):
    text = r.summary_json(TIMES)
    p = tmp_path / "summary.json"
    p.write_text(text)
    f = fs.read_summary(p)
    assert f.result.summary_json(f.after_total) == text
    assert f.after_total == TIMES
    return f


@pytest.fixture(scope="module")
def infeasible(tiny_scenario, tmp_path_factory):
    p = tmp_path_factory.mktemp("inf") / "infeasible.yaml"  # 0.2 s: stops after the study
    p.write_text(tiny_scenario.read_text().replace("manipulability: 100,", "manipulability: 1.0e12,"))
    r = _core.treat(str(p), str(fs.data_path()))
    assert r.outcome.name == "infeasible"
    return r


def test_test_sized_run_reads_back_to_the_same_text(tiny_result, tmp_path):
    f = _round_trip(tiny_result, tmp_path)
    r, r0 = f.result, tiny_result
    assert "adjustment" not in f.absent and "map" not in f.absent and "map layers (map.npz)" in f.absent
    # The typed fields hold the run's own numbers, not just the same text: radians to within one
    # rounding (two doubles a rounding apart can print as the same degrees), the rest exactly.
    assert r.scenario_name == r0.scenario_name and r.failed_joint == r0.failed_joint and r.stage == r0.stage
    np.testing.assert_allclose(r.q_at_failure, r0.q_at_failure, rtol=4e-16, atol=0)
    assert abs(r.lock.best_angle - r0.lock.best_angle) <= 4e-16 * abs(r0.lock.best_angle)
    assert abs(r.lock_angle - r0.lock_angle) <= np.radians(1e-10)  # written rounded to 1e-10° (grid_deg)
    assert r.adjustment.target == r0.adjustment.target and r.adjustment.passive.peak_torque == r0.adjustment.passive.peak_torque
    assert r.map.reachable_cells == r0.map.reachable_cells and r.map.grid.shape == r0.map.grid.shape
    assert [t.name for t in r.tasks] == [t.name for t in r0.tasks] and len(r.tasks) == 2
    for t, t0 in zip(r.tasks, r0.tasks):
        np.testing.assert_array_equal(np.asarray(t.main.waypoints), np.asarray(t0.main.waypoints))
        assert t.trajectory.duration == t0.trajectory.duration and t.trajectory.ok == t0.trajectory.ok
    assert r.stage_times == r0.stage_times


def test_infeasible_run_reads_back_to_the_same_text(infeasible, tmp_path):
    f = _round_trip(infeasible, tmp_path)
    assert {"adjustment", "map"} <= set(f.absent)
    assert f.result.outcome.name == "infeasible" and f.result.status == 3 and f.result.message == infeasible.message
    assert f.result.stage == infeasible.stage == _core.Stage.lock_angle
    assert not f.result.lock.ok and f.result.tasks == [] or len(f.result.tasks) == len(infeasible.tasks)


def test_urdf_arm_reads_back_to_the_same_text(tmp_path):
    from third_party_arms import erd_path

    urdf = erd_path("panda_description/urdf/panda.urdf")
    if not urdf.is_file():
        pytest.skip("example-robot-data's Panda is not installed")
    p = tmp_path / "panda.yaml"
    q = [0, -45, 0, -135, 0, 90, 45]
    goal = fs.Robot.from_file(str(urdf)).fk(np.radians(q))[:3, 3] + [0, 0.2, 0]
    p.write_text(f"robot: {{file: '{urdf}'}}\nfailed_joint: J4\nq_at_failure_deg: {q}\n"
                 f"planning: {{tasks: [{{name: reach, goal: [{', '.join(f'{x:.6f}' for x in goal)}]}}]}}\n"
                 "lock_angle: {step_deg: 10, samples: 2000, seeds: 1}\nik: {multistart_seeds: 20}\n"
                 "adjustment: {dt: 0.01}\ncollision: {self: false}\n")
    r = _core.treat(str(p), str(fs.data_path()), stop_after=_core.StopAfter.adjustment)
    f = _round_trip(r, tmp_path)
    assert f.result.robot_name == r.robot_name and f.result.limits.velocity.tolist() == r.limits.velocity.tolist()


def _broken(tiny_result, tmp_path, edit):
    d = json.loads(tiny_result.summary_json())
    edit(d)
    p = tmp_path / "broken.json"
    p.write_text(json.dumps(d))
    with pytest.raises(fs.InputError) as e:
        fs.read_summary(p)
    return str(e.value), str(p)


def test_a_missing_field_is_named(tiny_result, tmp_path):
    msg, p = _broken(tiny_result, tmp_path, lambda d: d["tasks"][1]["path"].pop("length_m"))
    assert msg == f"{p}: field 'tasks[1].path.length_m': missing"


def test_a_field_of_the_wrong_type_is_named(tiny_result, tmp_path):
    msg, p = _broken(tiny_result, tmp_path, lambda d: d["lock_angle"].update(set_b_count="119"))
    assert msg == f"{p}: field 'lock_angle.set_b_count': expected an integer, got '119'"
    msg, p = _broken(tiny_result, tmp_path, lambda d: d["adjustment"].update(settled=1))
    assert msg == f"{p}: field 'adjustment.settled': expected true or false, got '1'"
    msg, p = _broken(tiny_result, tmp_path, lambda d: d["adjustment"]["reachable_bands"][0].update(active_joint="J2+Jx"))
    assert msg == f"{p}: field 'adjustment.reachable_bands[0].active_joint': expected joints 'J<k>+J<l>...', got 'J2+Jx'"
    # a count that would size an allocation is checked against the file's own counts
    msg, p = _broken(tiny_result, tmp_path, lambda d: d["lock_angle"]["candidates"][0].update(b_configurations=10**15))
    assert msg == f"{p}: field 'lock_angle.candidates[0].b_configurations': not between 0 and set_b_count"


def test_another_version_is_refused(tiny_result, tmp_path):
    msg, p = _broken(tiny_result, tmp_path, lambda d: d.update(summary_version=2))
    assert msg.startswith(f"{p}: field 'summary_version': ") and "version 1" in msg and "version 2" in msg
    msg, p = _broken(tiny_result, tmp_path, lambda d: d.pop("summary_version"))
    assert msg.startswith(f"{p}: field 'summary_version': missing: ") and "treat the scenario again" in msg


def test_not_json_and_no_file(tmp_path):
    p = tmp_path / "summary.json"
    p.write_text('{"summary_version": 1, "scenario": [')
    with pytest.raises(fs.InputError, match="summary.json: not valid JSON"):
        fs.read_summary(p)
    with pytest.raises(fs.InputError, match="no such file"):
        fs.read_summary(tmp_path / "none.json")


@pytest.mark.slow
def test_the_paper_demos_summary_reads_back_to_the_same_text(paper_treated):
    """The full paper scenario of `freeswing demo` (its figures' and Python call's times after the
    total): summary.json as written, character for character."""
    out, _ = paper_treated
    f = fs.read_summary(out / "summary.json")
    assert f.result.summary_json(f.after_total) + "\n" == (out / "summary.json").read_text()
    assert [k for k, _ in f.after_total] == ["figures", "pipeline_python_call"]


@pytest.mark.slow
def test_a_run_among_obstacles_reads_back_to_the_same_text(tmp_path):
    """The packaged truss scenario (obstacles, collision checks of every stage)."""
    r = _core.treat(str(fs.data_path("scenarios", "paper_j2_truss.yaml")), str(fs.data_path()))
    f = _round_trip(r, tmp_path)
    assert len(f.result.collision.obstacles) == len(r.collision.obstacles) > 0


@pytest.mark.slow
def test_every_field_written_is_read(tiny_result, tmp_path):
    """Each field of the test-sized run's summary.json (the first entry of each list), dropped in
    turn, is an InputError naming it: the reader reads every field the serialiser writes (but the
    sections a run may stop before, and the stage times). About 400 files, 4 s of CPU."""
    import copy

    d0 = json.loads(tiny_result.summary_json())
    optional = {"adjustment", "map", "limits", "stage_times_s.", "lock_angle.best_by_index."}

    def fields(x, path=""):
        if isinstance(x, dict):
            for k, v in x.items():
                p = f"{path}.{k}" if path else k
                yield p, (k,)
                yield from ((q, (k, *ks)) for q, ks in fields(v, p))
        elif isinstance(x, list) and x:
            yield from ((q, (0, *ks)) for q, ks in fields(x[0], f"{path}[0]"))

    checked = 0
    for name, keys in fields(d0):
        if name in optional or any(name.startswith(o) for o in optional if o.endswith(".")):
            continue
        d = copy.deepcopy(d0)
        o = d
        for k in keys[:-1]:
            o = o[k]
        del o[keys[-1]]
        with pytest.raises(fs.InputError, match=re.escape(f"field '{name}': missing")):
            _core.parse_summary(json.dumps(d))
        checked += 1
    assert checked > 350
