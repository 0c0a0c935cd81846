"""Results are read-only in Python: every field of every result class refuses assignment with
AttributeError (the stage wrote it; a caller that wants another value makes its own). So does
every field of the options (and grids) a result holds as the record of what it was run with: a
result gives them as read-only views, nested objects included, and copy.copy() of a view is a
writable options object of its own. The instances are the real ones of a treatment of the
test-sized scenario and of the stage functions, reached by walking their fields; the options
classes stay writable where they are built (they are how input is made), which the last tests
check so that the checks can tell the two apart."""
import copy

import numpy as np
import pytest

import freeswing as fs
from freeswing import _core
from freeswing.planning import measure_path
from freeswing.voxelmap import VoxelMap

# The result classes; each must be met by the walk below.
RESULTS = {"TreatmentResult", "TaskResult", "TreatmentCollision", "LockAngleResult", "LockCandidate",
           "LockConfiguration", "ConvergencePoint", "DegradedIndices", "AdjustmentResult", "PassiveResult",
           "HealthyResult", "ActiveLimits", "Series", "DwwikpMap", "BranchInfo", "PlanResult", "Trajectory",
           "PathMeasures", "ActiveJointBand", "SeriesTable", "ControllerSpec", "SummaryFile"}
# The options (and grids) results hold, each met through a result as a read-only view.
HELD = {"MotionLimits", "TrajectoryOptions", "PlanRequest", "GridSpec", "IkpiNormalization", "IndexRange",
        "PassiveOptions", "PdGains"}
# Inputs, held by a result as the record of what it was run with: writable by design.
OPTIONS = {"PassiveOptions", "HealthyOptions", "LockAngleOptions", "MapOptions", "PlanRequest",
           "TrajectoryOptions", "MotionLimits", "PdGains", "IkpiNormalization", "IndexRange", "BodyInertia",
           "GridSpec", "Robot", "AdjustmentOptions"}


def _type(obj):
    """The class of obj, or of what obj views when it is a read-only view."""
    return obj.viewed_type if type(obj).__name__ == "ReadOnlyView" else type(obj)


def fields(obj):
    t = _type(obj)
    return [n for n in dir(t) if not n.startswith("_") and isinstance(getattr(t, n), property)]


def walk(*roots):
    """{class name: [instances]} of the _core objects reachable through fields and lists."""
    seen, kept, out, todo = set(), [], {}, list(roots)
    while todo:
        o = todo.pop()
        if id(o) in seen:
            continue
        seen.add(id(o))
        kept.append(o)  # alive until the walk ends: a freed object's id may be given to a new one
        if isinstance(o, (list, tuple)):
            todo.extend(o[:2])
            continue
        if type(o).__module__ != "freeswing._core" or not hasattr(type(o), "__dict__"):
            continue
        view = type(o).__name__ == "ReadOnlyView"
        out.setdefault(f"held {_type(o).__name__}" if view else type(o).__name__, []).append(o)
        if type(o).__name__ in OPTIONS:  # a writable options object (none is reached through a result)
            continue
        for n in fields(o):
            try:
                todo.append(getattr(o, n))
            except Exception:  # a field that is empty for this run (None-able arrays and the like)
                pass
    return out


@pytest.fixture(scope="module")
def found(tiny_result):
    vmap = VoxelMap(origin=(0, 0, 0), cell=1.0, layers={"ikpi": np.full((3, 3, 3), 2.0, np.float32)})
    measures = measure_path(vmap, [(0.5, 0.5, 0.5), (2.5, 2.5, 2.5)])
    # The tables, the controller registry's specs and summary.json read back come from methods and
    # functions, not fields.
    return walk(tiny_result, measures, *tiny_result.adjustment.tables(), *_core.controller_specs(),
                _core.parse_summary(tiny_result.summary_json()))


def test_every_result_class_is_met(found):
    assert RESULTS <= set(found), sorted(RESULTS - set(found))


@pytest.mark.parametrize("name", sorted(RESULTS))
def test_setting_a_field_of_a_result_is_an_attribute_error(found, name):
    obj = found[name][0]
    names = fields(obj)
    assert names, name
    for n in names:
        with pytest.raises(AttributeError):
            setattr(obj, n, getattr(obj, n))


def test_every_held_options_class_is_met(found):
    assert {f"held {n}" for n in HELD} <= set(found), sorted({f"held {n}" for n in HELD} - set(found))
    assert not set(found) & OPTIONS, sorted(set(found) & OPTIONS)  # each one a view, none writable


@pytest.mark.parametrize("name", sorted(HELD))
def test_setting_a_field_of_the_options_a_result_holds_is_an_attribute_error(found, name):
    for obj in found[f"held {name}"][:2]:
        names = fields(obj)
        assert names, name
        for n in names:
            with pytest.raises(AttributeError, match="read-only"):
                setattr(obj, n, getattr(obj, n))


def test_a_copy_of_held_options_is_writable_and_leaves_the_result_alone(tiny_result):
    held = tiny_result.adjustment.passive_options
    dt = held.dt
    mine = copy.copy(held)
    assert type(mine) is _core.PassiveOptions and mine.dt == dt
    mine.dt = dt * 2
    mine.gains.omega_n = 123.0
    assert tiny_result.adjustment.passive_options.dt == dt
    assert tiny_result.adjustment.passive_options.gains.omega_n != 123.0
    with pytest.raises(AttributeError):
        held.gains.omega_n = 123.0


def test_held_options_are_taken_as_arguments(tiny_result):
    """A result's options and limits given back to a stage function are those options (its own
    copy: the result is not changed)."""
    T = tiny_result.tasks[0]
    assert T.main.found
    held = T.trajectory.options
    again = _core.joint_trajectory(tiny_result.robot(), tiny_result.failed_joint, tiny_result.q_final,
                                   T.main.waypoints, options=held, limits=tiny_result.limits, ds=held.ds * 2)
    assert again.options.ds == held.ds * 2 and again.options.path_tolerance == held.path_tolerance
    assert np.array_equal(again.options.limits.velocity, tiny_result.limits.velocity)
    assert T.trajectory.options.ds == held.ds


def test_the_options_stay_writable():
    o = _core.PassiveOptions()
    o.dt = 0.002
    assert o.dt == 0.002
    a = _core.AdjustmentOptions()
    a.passive.dt = 0.002  # the nested options in place, as a result's are not
    a.band_samples = 0
    assert a.passive.dt == 0.002 and a.band_samples == 0


def test_the_reduced_model_is_read_only(tiny_result):
    """The 2-DOF model reconfigure() gives (bind_dynamics, like its results): no field can be set."""
    a = tiny_result.adjustment
    m = fs.reconfigure(tiny_result.robot(), a.failed_joint, a.q_failure)
    names = fields(m)
    assert len(names) > 10
    for n in names:
        with pytest.raises(AttributeError):
            setattr(m, n, getattr(m, n))


@pytest.mark.parametrize("name", sorted(HELD))
def test_every_held_class_copies_to_an_object_of_its_own(found, name):
    """copy.copy() of each held view gives the viewed class itself, with the same field values, so
    that it can be passed on (a GridSpec to plan(), limits to a stage function) or changed."""
    view = found[f"held {name}"][0]
    mine = copy.copy(view)
    assert type(mine) is view.viewed_type
    for n in fields(view):
        a, b = getattr(view, n), getattr(mine, n)
        if type(b).__module__ != "freeswing._core":
            np.testing.assert_array_equal(np.asarray(a), np.asarray(b), err_msg=n)
