"""The controller registry (the planners' shape): each spec says what the controller does, and
the controller does it: a controller that needs friction refuses a frictionless passive joint,
and an option outside its spec's list does not change its result."""
import numpy as np
import pytest

import freeswing as fs
from freeswing import _core

# The paper's case (ssrms_bupt, J2 free-swinging at 76° and 4°/s), driven to 92°.
Q = np.radians([115.624920541, 76.0, 45.64160624, 105.431264912, -76.433979715, -82.051102988, -176.106940347])
DQ = np.radians([0, 4, 0, 0, 0, 0, 0])
# Within J1's limits (4°/s, 2°/s²) pd-shooting brings J2 to 93.4–102° from this state, pfl to 92°.
TARGETS = {"pd-shooting": np.radians(95.0), "pfl": np.radians(92.0)}
# The controllers of the 2-DOF model (ocp drives several joints on the whole arm: test_ocp.py).
TWO_DOF = sorted(n for n, s in fs.controller_specs().items() if not s.several_joints)
COMMON = {"dt", "tol_q", "tol_v", "t_max", "record_dt", "friction", "friction_tau", "active_max_velocity",
          "active_max_acceleration", "active_max_torque", "limit_margin", "passive_stops"}
OTHER = {"pfl_duration": 12.0, "min_coupling": 0.001, "omega_n": 0.9, "zeta": 0.8, "enforce_active_limits": False}


@pytest.fixture(scope="module")
def model(bupt):
    return fs.reconfigure(bupt, "J2", Q, dq=DQ)


def test_registry_lists_every_controller_once():
    specs = fs.controller_specs()
    assert list(specs) == [s.name for s in _core.controller_specs()] == list(fs.controllers())
    assert {"pd-shooting", "pfl"} <= set(specs)
    assert _core.PassiveOptions().controller in specs
    for s in specs.values():
        assert s.description and set(s.options) <= set(OTHER), s
        assert _core.controller_spec(s.name).name == s.name and len(repr(s)) < 200
    with pytest.raises(fs.InputError, match="choose one of: pd-shooting, pfl"):
        _core.controller_spec("bang-bang")


@pytest.mark.parametrize("name", TWO_DOF)
def test_needs_friction_is_what_the_controller_does(model, name):
    spec = fs.controller_specs()[name]
    r = _core.adjust_passive(model, TARGETS[name], controller=name, friction=0.0, dt=4e-3, t_max=60)
    refused = r.refusal or None  # a refusal is the result's, not an exception
    if spec.needs_friction:
        assert refused is not None and "friction" in refused
    else:
        assert refused is None or "needs friction" not in refused


@pytest.mark.parametrize("name", TWO_DOF)
def test_options_outside_the_spec_change_nothing(model, name):
    spec = fs.controller_specs()[name]
    base = _core.adjust_passive(model, TARGETS[name], controller=name, dt=4e-3)
    assert base.settled and abs(base.passive_final - TARGETS[name]) < _core.PassiveOptions().tol_q
    unused = {k: v for k, v in OTHER.items() if k not in spec.options}
    for k, v in unused.items():
        r = _core.adjust_passive(model, TARGETS[name], controller=name, dt=4e-3, **{k: v})
        np.testing.assert_array_equal(r.series.qa, base.series.qa, err_msg=k)
        np.testing.assert_array_equal(r.series.tau, base.series.tau, err_msg=k)
    # and one it lists does change it (the spec is not merely a superset)
    used = [k for k in spec.options if k in ("omega_n", "pfl_duration")]
    r = _core.adjust_passive(model, TARGETS[name], controller=name, dt=4e-3, **{used[0]: OTHER[used[0]]})
    assert not np.array_equal(r.series.qa[: len(base.series.qa)], base.series.qa[: len(r.series.qa)])


def test_params_are_checked_against_the_controllers_spec(bupt, capsys):
    """A parameter a controller does not have, or out of its spec's range, is refused by name, in
    Python and on the command line (`--param`), as the scenario reader refuses `adjustment.params`
    (fs.adjust ignored params={"nope": 1} for pd-shooting). Refused before any simulation."""
    from freeswing.cli import main

    with pytest.raises(fs.InputError, match=r"params\.nope: controller 'pd-shooting' has no parameter 'nope'"):
        fs.adjust(bupt, "J2", Q, np.radians(92.0),
                  fs.AdjustmentOptions(passive=fs.PassiveOptions(controller="pd-shooting", params={"nope": 1.0})), dq=DQ)
    cli = ["adjust", "--robot", str(fs.data_path("robots", "ssrms_bupt.yaml")), "--failed-joint", "J2",
           "--q-deg", *map(str, np.degrees(Q)), "--target-deg", "92"]
    assert main(cli + ["--param", "nope=1"]) == 2
    assert "params.nope: controller 'pd-shooting' has no parameter 'nope'" in capsys.readouterr().err
    assert main(cli + ["--param", "intervals"]) == 2
    assert "--param: expected NAME=NUMBER, got 'intervals'" in capsys.readouterr().err
    if "ocp" in fs.controllers():  # the value reaches the spec's range check: ocp's intervals >= 2
        assert main(cli + ["--controller", "ocp", "--active", "all", "--param", "intervals=1"]) == 2
        assert "params.intervals: must be in" in capsys.readouterr().err
