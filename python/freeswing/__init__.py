"""freeswing — free-swinging joint failure treatment and fault-tolerant path planning for
redundant space manipulators.

Angles are radians everywhere in the API; user-facing joint numbers are 1-based (J1..Jn).
"""
from __future__ import annotations

from . import _core
from ._core import IndexArrays, InputError, Robot, degraded_indices, num_threads, set_num_threads
from .data import data_path
from .dwwikp import build_map, ikpi, ikpi_ranges
from .planning import plan, planners
from ._core import ReducedModel
from .failure_treatment import adjust, controller_specs, controllers, reconfigure
from ._core import IkBatchResult, IkResult, LockedIk, ik_locked, ik_locked_batch, ik_method
from .dwwikp import branch_configurations
from .lock_angle import lock_angle_study
from ._core import joint_path_trajectory, joint_trajectory
from .treatment import Treatment, treat
from ._core import SummaryFile, read_summary  # summary.json read back into a TreatmentResult
# Typed options and results (C++ classes; see their to_dict() / to_json()).
from ._core import (AdjustmentOptions, AdjustmentResult, DwwikpMap, HealthyOptions, HealthyResult,
                    IkpiNormalization, LockAngleOptions,
                    LockAngleResult, MapOptions, PassiveOptions, PassiveResult, PathMeasures, PlannerSpec,
                    PlanRequest, PlanResult, Trajectory, TrajectoryOptions, TreatmentResult)
from .collision import collision_world
from .atlas.run import atlas  # the function; its modules: freeswing.atlas.<name>

__version__ = "0.1.0"

__all__ = [
    "AdjustmentOptions", "AdjustmentResult", "DwwikpMap", "HealthyOptions", "HealthyResult",
    "IkpiNormalization", "LockAngleOptions",
    "LockAngleResult", "MapOptions", "PassiveOptions", "PassiveResult", "PathMeasures", "PlannerSpec",
    "PlanRequest", "PlanResult", "Trajectory", "TrajectoryOptions", "TreatmentResult",
    "collision_world",
    "atlas",
    "joint_path_trajectory",
    "joint_trajectory",
    "lock_angle_study",
    "treat",
    "read_summary",
    "SummaryFile",
    "Treatment",
    "InputError",
    "IkBatchResult",
    "IkResult",
    "LockedIk",
    "ReducedModel",
    "adjust",
    "controller_specs",
    "controllers",
    "reconfigure",
    "Robot",
    "build_map",
    "branch_configurations",
    "data_path",
    "degraded_indices",
    "IndexArrays",
    "ik_locked",
    "ik_locked_batch",
    "ik_method",
    "ikpi",
    "ikpi_ranges",
    "num_threads",
    "plan",
    "planners",
    "set_num_threads",
]
