"""Failure treatment after a free-swinging joint failure (docs/method.md §4–5, paper §3): the underactuated
stage (the passive joint is brought to its target by the active joint and braked) and the
healthy-joint stage (the other joints go to the final configuration; the end-effector returns to
its pose at failure when that configuration has the same forward kinematics).

Angles in radians. Defaults: PD gains omega_n = 0.75 rad/s, zeta = 1 (critically damped: the
active joint settles in ~8 s, the paper's figure); viscous friction on the passive joint
mu = M_pp / 5 s (a 5 s coast time constant) unless given; 1 ms RK4.
"""
from __future__ import annotations

import numpy as np

from . import _core

_D = _core.PassiveOptions()  # the defaults live in the C++ option structs
DEFAULT_OMEGA_N = _D.omega_n
DEFAULT_ZETA = _D.zeta
DEFAULT_FRICTION_TAU = _D.friction_tau


def reconfigure(robot, failed_joint, q, active: str = "front", gravity=None, dq=None):
    """The 2-DOF active/passive model (a ``ReducedModel``) of ``robot`` at ``q`` with
    ``failed_joint`` free-swinging: active joint J(k-1) (``active='front'``; J2 when J1 fails)
    or J(k+1) (``'back'``). ``gravity``: None (orbit) or a base-frame 3-vector (m/s²).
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


def _ee_errors(T, T0) -> tuple[float, float]:
    """Position (m) and attitude (rad) error of T against T0 (the core's rotation error)."""
    return (float(np.linalg.norm(T[:3, 3] - T0[:3, 3])),
            float(np.linalg.norm(_core.rotation_error(T[:3, :3], T0[:3, :3]))))


def adjust(robot, failed_joint, q, target, controller: str = _D.controller, *,
           omega_n: float = DEFAULT_OMEGA_N, zeta: float = DEFAULT_ZETA, friction=None,
           friction_tau: float = DEFAULT_FRICTION_TAU, final_q=None, active: str = "front",
           gravity=None, dt: float = _D.dt, tol_q: float = _D.tol_q,
           tol_v: float = _D.tol_v, t_max: float = _D.t_max, record_dt: float = _D.record_dt,
           pfl_duration: float = _D.pfl_duration, min_coupling: float = _D.min_coupling,
           stage2_omega_n=None, stage2_zeta=None, dq=None,
           max_active_speed: float = _D.max_active_speed,
           enforce_active_limits: bool = _D.enforce_active_limits) -> dict:
    """Both stages of the failure treatment. ``final_q``: the final configuration (the lock-angle
    study's output); None: solved here by IK so that the end-effector returns to its pose at
    failure with the failed joint at ``target``. Returns a dict (angles in rad) with the keys of
    the ``adjust`` command and the time series ``stage1`` and ``stage2``. ``dq``: the joint
    velocities at failure (rad/s; None = at rest). The active joint is kept within its limits
    (refusal otherwise) unless ``enforce_active_limits`` is False."""
    q = np.asarray(q, dtype=float)
    model = reconfigure(robot, failed_joint, q, active, gravity, dq)
    k = model.passive_index
    if not np.isfinite(target):
        raise _core.InputError("target: must be finite")
    lo, hi = robot.lower[k], robot.upper[k]
    if not lo <= target <= hi:
        raise _core.InputError(f"target: {np.degrees(target):.3f} deg is outside the limits of "
                               f"{model.passive_joint} [{np.degrees(lo):.1f}, {np.degrees(hi):.1f}] deg")
    p1 = _core.adjust_passive(model, target, controller=controller, omega_n=omega_n, zeta=zeta,
                              friction=friction, friction_tau=friction_tau, dt=dt, tol_q=tol_q,
                              tol_v=tol_v, t_max=t_max, record_dt=record_dt, pfl_duration=pfl_duration,
                              min_coupling=min_coupling, max_active_speed=max_active_speed,
                              enforce_active_limits=enforce_active_limits)
    T0 = robot.fk(q)
    out = {
        "robot": robot.name,
        "controller": p1.controller,
        "failed_joint": model.passive_joint,
        "active_joint": model.active_joint,
        "axis_relation": model.axis_relation,
        "active_links": model.active_links,
        "passive_links": model.passive_links,
        "active_mass": model.active_mass,
        "passive_mass": model.passive_mass,
        "omega_n": omega_n,
        "zeta": zeta,
        "kp": omega_n ** 2,
        "kd": 2 * zeta * omega_n,
        "friction": p1.friction,
        "friction_source": "argument" if friction is not None else f"M_pp / {friction_tau:g} s",
        "dt": dt,
        "q_failure": q,
        "dq_failure": np.asarray(model.dq),
        "active_initial_velocity": model.dqa0,
        "passive_initial_velocity": model.dqp0,
        "target": target,
        "passive_settled": p1.settled,
        "passive_final": p1.passive_final,
        "passive_error": p1.passive_error,
        "passive_settle_time_s": p1.passive_settle_time,
        "active_initial": model.qa0,
        "active_final": p1.active_final,
        "active_settle_time_s": p1.active_settle_time,
        "active_setpoint": p1.qa_star,
        "min_coupling": p1.min_coupling,
        "peak_active_torque_nm": p1.peak_torque,
        "stage1": p1.series.to_dict(),
    }
    a = model.active_index
    out["active_within_limits"] = bool(np.all((p1.series.qa >= robot.lower[a]) &
                                              (p1.series.qa <= robot.upper[a])))
    # Stage 2 starts where stage 1 ended: the passive joint braked, the active one at rest.
    q_start = q.copy()
    q_start[k] = p1.passive_final
    q_start[a] = p1.active_final
    # The final configuration at the angle the brake caught: without final_q, the IK solution
    # (all of them, the core's locked IK) nearest to where stage 1 left the arm; with it, final_q
    # re-solved there by the treatment's Newton solve.
    if final_q is None:
        S = _core.ik_locked(robot, k + 1, p1.passive_final, T0)
        out["final_q_source"] = "ik"
        if len(S) == 0:
            raise _core.InputError(
                f"final_q: no configuration with {model.passive_joint} at "
                f"{np.degrees(p1.passive_final):.3f} deg reaches the pose at failure; give --final-q-deg")
        final_q = S[int(np.argmin(np.abs(S - q_start).max(axis=1)))]
    else:
        final_q = np.asarray(final_q, dtype=float)
        if final_q.shape != (robot.n,) or not np.all(np.isfinite(final_q)):
            raise _core.InputError(f"final_q: expected {robot.n} finite joint angles")
        if abs(final_q[k] - target) > np.radians(0.01):
            raise _core.InputError(
                f"final_q: its {model.passive_joint} entry {np.degrees(final_q[k]):.4f} deg is not "
                f"the target {np.degrees(target):.4f} deg")
        out["final_q_source"] = "argument"
        braked = final_q.copy()
        braked[k] = p1.passive_final
        solved = _core.track_pose(robot, k + 1, braked, T0)
        final_q = braked if solved is None else solved
    # The other tolerances are HealthyOptions' (the treatment's).
    p2 = _core.adjust_healthy(robot, k + 1, p1.passive_final, q_start, final_q,
                              omega_n=stage2_omega_n or omega_n, zeta=stage2_zeta or zeta, dt=dt, t_max=t_max,
                              **({} if gravity is None else {"gravity": np.asarray(gravity, float)}))
    pos_err, att_err = _ee_errors(robot.fk(p2.q_reached), T0)
    out.update({
        "final_q": final_q,
        "stage2_omega_n": stage2_omega_n or omega_n,
        "stage2_zeta": stage2_zeta or zeta,
        "stage2_settled": p2.settled,
        "stage2_time_s": p2.settle_time,
        "stage2_final_error": p2.final_error,
        "q_reached": p2.q_reached,
        "ee_position_error_m": pos_err,
        "ee_orientation_error_rad": att_err,
        "stage2_peak_torque_nm": p2.peak_torque,
        "stage2": {"t": p2.t, "Q": p2.Q},
    })
    return out
