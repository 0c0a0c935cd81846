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

import math

import numpy as np

from . import _core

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


def adjust(robot, failed_joint, q, target, controller: str = _D.controller, *,
           omega_n: float = DEFAULT_OMEGA_N, zeta: float = DEFAULT_ZETA, friction=None,
           friction_tau: float = DEFAULT_FRICTION_TAU, final_q=None, active="auto",
           gravity=None, dt: float = _D.dt, dq=None, pfl_duration: float = _D.pfl_duration,
           min_coupling: float = _D.min_coupling, enforce_active_limits: bool = _D.enforce_active_limits, limits=None,
           max_ee_excursion_m=None, t_max: float = _D.t_max, brake: str = _D.brake,
           band_samples: int = 25, params=None) -> _core.AdjustmentResult:
    """Both stages of the failure treatment from the configuration ``q`` (rad) and velocities
    ``dq`` (rad/s; None = at rest) at failure, the passive joint driven to ``target`` (rad).

    ``active``: ``"auto"`` (the paper's neighbour if it reaches the target, else the single
    healthy joint that brakes the passive one soonest; then the other registered controllers),
    ``"front"``, ``"back"``, a joint ``"J3"``, or several at once, ``["J3", "J5"]`` / ``"all"``
    (the ``ocp`` controller; auto, once no single one reaches, tries every healthy joint at once:
    ``cruise``, braked in motion together, then ``ocp``; for a cyclic joint only within its
    momentum bound, docs/dynamics.md "When auto tries several joints").
    The result's ``decision``, ``attempts`` and ``reachable_bands`` say what was tried and what
    each healthy joint can reach. ``params``: the controller's own parameters by name (e.g.
    ``{"intervals": 16}`` for ocp; ``freeswing.controllers()``).

    ``brake``: ``"auto"`` (rest to rest where it reaches, else braked in motion: the passive joint
    braked at rest while the active joint still moves, which then stops within its limits),
    ``"settled"`` or ``"in-motion"``. ``band_samples``: set-points per healthy joint for
    ``reachable_bands`` (0: none computed).

    ``final_q``: the final configuration (the lock-angle study's); None: the IK solution with the
    passive joint at its brake angle that reaches the pose at failure with the least joint
    motion. ``limits``: ``{"max_velocity_deg_s": x or [n], "max_acceleration_deg_s2": x or [n]}``
    (as a scenario's ``limits``). ``max_ee_excursion_m``: a healthy-joint motion that takes the
    end-effector farther from its pose at failure makes the result infeasible (``status`` 3).

    Returns an ``AdjustmentResult`` (radians, seconds, metres): ``passive`` (the underactuated
    stage, its ``series``: t, qa, qp, dqa, dqp, tau), ``healthy`` (t, Q, excursion), ``status``,
    ``message``, the configurations and errors; ``passive_excursion`` per passive sample;
    ``to_json()``: the "adjustment" object of ``treat``'s summary.json (degrees as labelled);
    ``tables()`` / ``series_csv()``: adjust_passive.csv and adjust_healthy.csv."""
    return _core.adjust(robot, failed_joint, np.asarray(q, float), _number(target, "target"), controller,
                        omega_n=omega_n, zeta=zeta, friction=friction, friction_tau=friction_tau,
                        final_q=None if final_q is None else np.asarray(final_q, float),
                        active=active if isinstance(active, str) else "[" + ", ".join(map(str, active)) + "]",
                        gravity=gravity, dt=dt, dq=None if dq is None else np.asarray(dq, float),
                        pfl_duration=pfl_duration, min_coupling=min_coupling,
                        enforce_active_limits=enforce_active_limits, limits=limits,
                        max_ee_excursion=math.nan if max_ee_excursion_m is None else float(max_ee_excursion_m),
                        t_max=t_max, brake=brake, band_samples=band_samples, params=dict(params or {}))
