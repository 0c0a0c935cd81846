"""Failure treatment after a free-swinging joint failure (docs/method.md §4–5, paper §3): the underactuated
stage (the passive joint is brought to its target by the active joint and braked) and the
healthy-joint stage (the other joints move to the final configuration along a synchronised
motion within every joint's limits; the end-effector returns to its pose at failure).

One implementation: ``adjust`` calls the C++ adjustment that ``freeswing treat`` runs and returns
its typed ``AdjustmentResult`` (radians; ``to_json()`` is the "adjustment" object of summary.json,
``tables()`` the series as its CSV files hold them).

Defaults: PD gains omega_n = 0.75 rad/s, zeta = 1 (critical damping: the paper's 8 s settling
time); viscous friction on the passive joint mu = M_pp / 5 s (a 5 s coast time constant) unless
given; 1 ms RK4; the joints' speed/acceleration/torque limits of the robot file, with the default
of docs/dynamics.md where the file has none.
"""
from __future__ import annotations

from typing import Optional

import numpy as np

from . import _core
from ._core import AdjustmentOptions, AdjustmentResult, PassiveOptions

__all__ = ["AdjustmentOptions", "PassiveOptions", "adjust", "controller_specs", "controllers", "reconfigure"]

_D = _core.PassiveOptions()  # the defaults live in the C++ option structs
DEFAULT_OMEGA_N = _D.omega_n
DEFAULT_ZETA = _D.zeta
DEFAULT_FRICTION_TAU = _D.friction_tau


def reconfigure(robot, failed_joint, q, active: str = "front", gravity=None, dq=None):
    """The 2-DOF active/passive model (a ``ReducedModel``) of ``robot`` at ``q`` with
    ``failed_joint`` free-swinging: active joint J(k-1) (``active='front'``; J2 when J1 fails),
    J(k+1) (``'back'``) or any healthy joint (``'J3'``; the bodies between the two joints are
    locked into one link). ``gravity``: None (orbit) or a base-frame 3-vector (m/s²).
    ``dq``: the joint velocities at failure (rad/s, all joints; None = at rest). The other
    joints are braked at once and the two free joints keep their generalized momenta, so the
    model starts at ``(qa0, qp0, dqa0, dqp0)``."""
    return _core.reconfigure(robot, failed_joint, q, active, gravity, dq)


def controllers() -> dict[str, str]:
    """Registered passive-joint controllers: {name: description}."""
    return {s.name: s.description for s in _core.controller_specs()}


def controller_specs() -> dict[str, _core.ControllerSpec]:
    """The registered controllers' specs by name (the planners' registry shape): what each needs
    (``needs_friction``) and which ``PassiveOptions`` fields it reads (``options``)."""
    return {s.name: s for s in _core.controller_specs()}


def _number(x, name: str) -> float:
    """``x`` as a float, or InputError naming the argument (float('x') is a plain ValueError)."""
    try:
        return float(x)
    except (TypeError, ValueError):
        raise _core.InputError(f"{name}: expected a number (rad), got {type(x).__name__} {x!r:.40}") from None


def adjust(robot, failed_joint, q, target, options: Optional[AdjustmentOptions] = None, *, dq=None,
           final_q=None) -> AdjustmentResult:
    """Both stages of the failure treatment from the configuration ``q`` (rad) and velocities
    ``dq`` (rad/s; None = at rest) at failure, the passive joint driven to ``target`` (rad).

    ``options``: an :class:`AdjustmentOptions` (None: its defaults), e.g.
    ``AdjustmentOptions(passive=PassiveOptions(controller="pfl", dt=2e-3), active="J3")``; the
    core checks every field and names it in its message. Its fields:

    - ``passive``: the underactuated stage's :class:`PassiveOptions` (``controller``, gains
      ``omega_n``/``zeta``, ``friction`` (None: M_pp / ``friction_tau``), ``dt``, ``t_max``,
      ``pfl_duration``, ``min_coupling``, ``enforce_active_limits``, ``brake``, and ``params``,
      the controller's own parameters by name, e.g. ``{"intervals": 16}`` for ocp;
      ``freeswing.controllers()``). ``brake``: ``"auto"`` (rest to rest where it reaches, else
      braked in motion: the passive joint braked at rest while the active joint still moves,
      which then stops within its limits), ``"settled"`` or ``"in-motion"``.
    - ``active``: ``"auto"`` (the paper's neighbour if it reaches the target, else the single
      healthy joint that brakes the passive one soonest; then the other registered
      controllers), ``"front"``, ``"back"``, a joint ``"J3"``, or several at once,
      ``["J3", "J5"]`` / ``"all"`` (the ``ocp`` controller; auto, once no single one reaches,
      tries every healthy joint at once: ``cruise``, braked in motion together, then ``ocp``;
      for a cyclic joint only within its momentum bound, docs/dynamics.md "When auto tries
      several joints").
    - ``band_samples``: set-points per healthy joint for ``reachable_bands`` (0: none computed).
    - ``gravity``: None (orbit) or a base-frame 3-vector (m/s²).
    - ``limits``: ``{"max_velocity_deg_s": x or [n], "max_acceleration_deg_s2": x or [n]}`` (as a
      scenario's ``limits``).
    - ``max_ee_excursion`` (m): a healthy-joint motion that takes the end-effector farther from
      its pose at failure makes the result infeasible (``status`` 3).

    ``final_q``: the final configuration (the lock-angle study's); None: the IK solution with the
    passive joint at its brake angle that reaches the pose at failure with the least joint
    motion.

    The result's ``decision``, ``attempts`` and ``reachable_bands`` say what was tried and what
    each healthy joint can reach. Returns an ``AdjustmentResult`` (radians, seconds, metres):
    ``passive`` (the underactuated stage, its ``series``: t, qa, qp, dqa, dqp, tau), ``healthy``
    (t, Q, excursion), ``status``, ``message``, the configurations and errors;
    ``passive_excursion`` per passive sample; ``to_json()``: the "adjustment" object of
    ``treat``'s summary.json (degrees as labelled); ``tables()`` / ``series_csv()``:
    adjust_passive.csv and adjust_healthy.csv."""
    return _core.adjust(robot, failed_joint, np.asarray(q, float), _number(target, "target"), options,
                        dq=None if dq is None else np.asarray(dq, float),
                        final_q=None if final_q is None else np.asarray(final_q, float))
