"""The run as the report reads it, from the typed TreatmentResult: the part of summary.json's
structure the page, the figures and the PNG jobs draw (the same keys, units and numbers, as
plain Python values that pickle to the figure workers). The report draws from this view when
it has a result and from summary.json when it reads a folder; tests/python/report/
test_page_typed.py checks that every value here equals the core serialiser's."""
from __future__ import annotations

import math

import numpy as np

from ..io import as_read_back

_DEG = 180.0 / math.pi  # the core's kDegPerRad: the same double, so the same degrees


def _ratio(x, limit):
    return x / limit if limit > 0 else math.nan


def bands(bs) -> list:
    """ActiveJointBands as summary.json's reachable_bands."""
    return [{"active_joint": b.active_joint, "intervals_deg": [[lo * _DEG, hi * _DEG] for lo, hi in b.intervals],
             "note": b.note} for b in bs]


def _member(L, set_a, i) -> dict:
    """One member of set A as the choice saw it (its angle's volume and reach)."""
    m = set_a[i]
    vol, reachable = math.nan, True
    for c in L.candidates:
        if c.angle == L.angles[m.angle_index]:
            vol, reachable = c.volume, c.reachable
    return {"angle_deg": L.angles_deg[m.angle_index], "configuration_deg": [q * _DEG for q in m.q],
            "motion_deg": m.motion * _DEG, "time_s": m.time, "ikpi": m.ikpi, "volume_m3": vol,
            "reachable": reachable, "pareto": m.pareto}


def lock_view(L, reachable_bands=()) -> dict:
    """A LockAngleResult as summary.json's lock_angle (what the report reads of it)."""
    ok = L.ok
    out = {"ok": ok, "message": L.message, "failed_joint": L.failed_joint, "set_a_count": L.set_a_count,
           "set_b_count": L.set_b_count, "set_c_count": L.set_c_count,
           "best_angle_deg": L.best_angle_deg if ok else None,
           "best_configuration_deg": list(L.best_configuration_deg) if ok else None, "best_indices": None}
    set_a = L.set_a if ok else []  # a copy: read once
    if ok:
        ix = set_a[L.best_configuration_index].indices
        out["best_indices"] = {k: getattr(ix, k) for k in ("manipulability", "condition_number", "min_singular_value")}
        out["choice"] = {"rule": L.choose, "reachable_bands_given": L.reachable_bands_given,
                         "chose_unreachable": L.chose_unreachable,
                         "winner": _member(L, set_a, L.best_configuration_index),
                         "other_rule": _member(L, set_a, L.other_rule_configuration_index),
                         "pareto": [_member(L, set_a, m) for m in L.pareto]}
        out["tied_configurations"] = [_member(L, set_a, m) for c in L.candidates if c.tied for m in c.configurations]
    out["candidates"] = [{"angle_deg": c.angle_deg, "volume_m3": c.volume, "volume_std_m3": c.volume_std,
                          "tied": c.tied, "reachable": c.reachable} for c in L.candidates]
    out.update(samples=L.samples, seeds=L.seeds,
               convergence=[{"samples": c.samples, "best_volume_m3": c.best_volume,
                             "best_angle_deg": L.grid_deg(c.best_angle)} for c in L.convergence],
               reachable_bands=bands(reachable_bands))
    return out


def adjustment_view(a, max_ee_excursion) -> dict:
    """An AdjustmentResult as summary.json's adjustment (what the report reads of it)."""
    P, H, g = a.passive, a.healthy, a.passive_options.gains
    lim = P.limits
    out = {"failed_joint": a.failed_joint, "controller": P.controller, "active_joint": a.active_joint,
           "axis_relation": a.axis_relation, "reachable_bands": bands(a.bands), "omega_n": g.omega_n, "zeta": g.zeta,
           "friction": P.friction, "settled": P.settled, "target_deg": a.target * _DEG,
           "passive_final_deg": P.passive_final * _DEG, "passive_settle_time_s": P.passive_settle_time,
           "active_final_deg": P.active_final * _DEG, "active_settle_time_s": P.active_settle_time,
           "peak_active_torque_nm": P.peak_torque,
           "passive_stage": {"duration_s": P.t_end, "peak_velocity_ratio": _ratio(P.peak_active_speed, lim.velocity),
                             "peak_acceleration_ratio": _ratio(P.peak_active_acceleration, lim.acceleration),
                             "peak_torque_ratio": _ratio(P.peak_torque, lim.torque),
                             "limit_stop": {"hits": P.stop_hits, "first_time_s": P.first_stop_time,
                                            "angle_deg": P.stop_angle * _DEG},
                             "max_ee_excursion_m": a.passive_max_ee_excursion},
           "passive_max_ee_excursion_m": a.passive_max_ee_excursion,
           "stage2_final_error_deg": H.final_error * _DEG if a.healthy_done else math.nan,
           "healthy_stage": None, "healthy_max_ee_excursion_m": H.max_ee_excursion if a.healthy_done else math.nan,
           "max_ee_excursion_bound_m": max_ee_excursion, "ee_position_error_m": a.ee_position_error,
           "brake_hold": {"brake_torque_nm": a.brake_torque if a.brake_torque > 0 else None,
                          "brake_torque_source": a.brake_torque_source,
                          "peak_holding_torque_nm": a.peak_holding_torque, "peak_stage": a.peak_holding_stage,
                          "peak_time_s": a.peak_holding_time, "ratio": a.holding_torque_ratio}}
    if a.healthy_done:
        out["healthy_stage"] = {"duration_s": H.duration, "peak_velocity_ratio": H.peak_velocity_ratio,
                                "peak_acceleration_ratio": H.peak_acceleration_ratio,
                                "peak_torque_ratio": H.peak_torque_ratio, "max_ee_excursion_m": H.max_ee_excursion}
    return out


def plan_view(p) -> dict:
    """A PlanResult as summary.json's path entries (what the report reads of them)."""
    return {"planner": p.planner, "found": p.found, "waypoints": np.asarray(p.waypoints).tolist(),
            "length_m": p.length_m, "min_ikpi": p.min_ikpi, "mean_ikpi": p.mean_ikpi,
            "cells_below_u_min": p.cells_below_u_min}


def task_view(T, r) -> dict:
    """A TaskResult as summary.json's tasks entry (r: the TreatmentResult, for the planning
    options every task shares)."""
    x = T.trajectory
    return {"name": T.name, "ok": T.ok, "message": T.message, "start": list(T.start), "goal": list(T.goal),
            "r": r.planning_r, "u_min": r.u_min, "reduced": r.reduce, "path": plan_view(T.main),
            "path_unreduced": plan_view(T.main_raw), "compare": [plan_view(c) for c in T.compare],
            "trajectory": {"ok": x.ok, "message": x.message, "duration_s": x.duration,
                           "max_path_error_m": x.max_path_error, "path_tolerance_m": x.options.path_tolerance,
                           "max_velocity_ratio": x.max_velocity_ratio, "max_acceleration_ratio": x.max_acceleration_ratio,
                           "time_law_s": x.time_law_duration,
                           "ratio_to_time_law": x.duration / x.time_law_duration if x.time_law_duration > 0 else 1.0,
                           "rest_to_rest_lower_bound_s": x.lower_bound,
                           "corners": "blend" if x.corners_blended else "stop"}}


def run_view(r) -> dict:
    """A TreatmentResult as the part of summary.json the report reads."""
    L, a = r.lock, r.adjustment
    out = {"scenario": r.scenario_name, "robot": r.robot_name, "failed_joint": r.failed_joint,
           "status": r.outcome.name, "exit_code": r.status, "message": r.message,
           "q_at_failure_deg": [q * _DEG for q in r.q_at_failure],
           "pose_at_failure": {"position_m": list(np.asarray(r.pose_at_failure)[:3, 3])},
           "collision": {"obstacles": r.collision.obstacle_shapes},
           "lock_angle": lock_view(L, a.bands)}
    if L.ok and a.passive.controller:  # as the serialiser: an adjustment once a controller ran
        out["adjustment"] = adjustment_view(a, r.max_ee_excursion)
    if r.map.grid.size > 0:
        g = r.map.grid
        out["map"] = {"mode": r.map.mode, "cell": g.cell, "shape": list(g.shape), "cells": g.size,
                      "reachable_cells": r.map.reachable_cells, "locked_angle_deg": L.grid_deg(r.lock_angle)}
    out["tasks"] = [task_view(T, r) for T in r.tasks]
    times = dict(r.stage_times)
    times["total"] = sum(t for _, t in r.stage_times)  # in the serialiser's order
    out["stage_times_s"] = times
    return as_read_back(out)
