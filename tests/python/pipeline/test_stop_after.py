"""treat()'s stage selector and its one outcome type: stopped after a stage, a treatment has the
same study, adjustment, map and paths as the whole run (the stages before the stop are not
changed by it); the outcome says which stage decided."""
import numpy as np
import pytest

import freeswing as fs
from freeswing import _core
from freeswing._core import Outcome, Stage, StopAfter


@pytest.fixture(scope="module")
def whole(tiny_result):
    return tiny_result


def _same_study(a, b):
    assert (a.lock.set_a_count, a.lock.set_b_count, a.lock.set_c_count) == \
        (b.lock.set_a_count, b.lock.set_b_count, b.lock.set_c_count)
    # The study's own choice (the adjustment may re-choose the angle afterwards: lock.best_angle).
    assert a.unrestricted_best_angle == b.unrestricted_best_angle
    assert [c.volume for c in a.lock.candidates] == [c.volume for c in b.lock.candidates]


def _same_adjustment(a, b):
    assert a.lock.best_angle == b.lock.best_angle
    assert a.adjustment.passive.passive_final == b.adjustment.passive.passive_final
    np.testing.assert_array_equal(a.adjustment.passive.series.qp, b.adjustment.passive.series.qp)
    np.testing.assert_array_equal(a.q_final, b.q_final)


def test_the_enums_are_bound():
    assert {o.name for o in Outcome.__members__.values()} == {"done", "infeasible"}
    assert list(Stage.__members__) == ["state_at_failure", "lock_angle", "adjustment", "healthy", "map",
                                       "planning", "trajectory"]
    assert list(StopAfter.__members__) == ["study", "adjustment", "plan", "trajectory"]


def test_stopped_runs_equal_the_whole_run_up_to_their_stage(tiny_scenario, whole):
    assert whole.outcome == Outcome.done and whole.status == 0 and whole.stage == Stage.trajectory
    assert all(t.trajectory.ok for t in whole.tasks)
    study = _core.treat(str(tiny_scenario), str(fs.data_path()), stop_after=StopAfter.study)
    assert (study.outcome, study.stage) == (Outcome.done, Stage.lock_angle)
    _same_study(study, whole)
    assert study.lock.best_angle == study.unrestricted_best_angle
    assert len(study.adjustment.passive.series.t) == 0 and not study.tasks  # nothing after the study ran
    adj = _core.treat(str(tiny_scenario), str(fs.data_path()), stop_after=StopAfter.adjustment)
    assert (adj.outcome, adj.stage) == (Outcome.done, Stage.healthy)
    _same_study(adj, whole)
    _same_adjustment(adj, whole)
    assert adj.map.grid.size == 0 and not adj.tasks
    plan = _core.treat(str(tiny_scenario), str(fs.data_path()), stop_after=StopAfter.plan)
    assert (plan.outcome, plan.stage) == (Outcome.done, Stage.planning)
    _same_study(plan, whole)
    _same_adjustment(plan, whole)
    np.testing.assert_array_equal(plan.map.ikpi, whole.map.ikpi)
    for p, w in zip(plan.tasks, whole.tasks, strict=True):
        np.testing.assert_array_equal(p.main.waypoints, w.main.waypoints)
        assert p.main.length_m == w.main.length_m and p.ok
        assert len(p.trajectory.t) == 0 and len(w.trajectory.t) > 0  # the trajectory is the whole run's only


def test_the_outcome_names_the_stage_that_decided(tiny_scenario, tmp_path):
    # Thresholds no configuration meets: the study finds no angle (lock.ok is False), and the
    # outcome says so; no later stage ran.
    p = tmp_path / "none.yaml"
    p.write_text(tiny_scenario.read_text().replace("manipulability: 100", "manipulability: 1e12"))
    r = _core.treat(str(p), str(fs.data_path()))
    assert not r.lock.ok and r.status == 3
    assert (r.outcome, r.stage) == (Outcome.infeasible, Stage.lock_angle)
    assert [n for n, _ in r.stage_times] == ["lock_angle"]
