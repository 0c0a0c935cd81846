"""Collision checking with FCL (C++ core, docs/collision.md): the robot's link shapes (URDF
``<collision>`` elements, or a capsule per DH link) against the scenario's obstacles and against
itself (non-adjacent links, minus allowed pairs)."""
from __future__ import annotations

import json

from . import _core
from .io import jsonable


def collision_world(robot, obstacles=None, *, self_collision: bool = True, allowed_pairs=(),
                    clearance: float = 0.0, source="obstacles", srdf=None, matrix_samples: int = 10000):
    """A ``CollisionWorld`` of ``robot`` and ``obstacles``.

    obstacles: a list in the scenario's ``obstacles:`` format (dicts such as
        ``{"name": "truss", "box": {"center": [x, y, z], "size": [sx, sy, sz]}}``; also
        ``sphere``, ``cylinder``, ``capsule``, ``mesh``), base frame, metres; or None.
    allowed_pairs: link pairs never checked, e.g. ``[("L1", "L3")]``.
    clearance: m; a configuration closer than this to something it is checked against collides.
    srdf: an SRDF file whose ``<disable_collisions>`` are the allowed link pairs; without one, a
        URDF arm's matrix is sampled over ``matrix_samples`` configurations (0: only adjacent
        links allowed), as MoveIt's setup assistant does, and cached (docs/collision.md).
    source: named in error messages; mesh files are relative to its folder.

    The world's ``collides(Q)``, ``distance(Q)`` take (n,) or (N, n) configurations (rad);
    ``contact(q)`` / ``nearest(q)`` name the pair; ``check_motion(t, Q)`` certifies a motion.
    """
    text = "" if not obstacles else json.dumps(jsonable(list(obstacles)))
    return _core.CollisionWorld(robot, text, str(source), bool(self_collision),
                                [tuple(p) for p in allowed_pairs], float(clearance),
                                "" if srdf is None else str(srdf), int(matrix_samples))


def scenario_world(scenario_path):
    """The CollisionWorld of a scenario file (its robot, ``obstacles:`` and ``collision:``)."""
    from .data import data_dir

    return _core.CollisionWorld.from_scenario(str(scenario_path), str(data_dir()))


def robot_shapes(robot) -> list:
    """The robot's collision shapes per body: [{name, shapes: [{kind, pose (4×4), ...}]}], each
    pose in the body's frame just after Rz(q_i) (body 0: the base frame)."""
    return _core.CollisionWorld(robot, "", "robot", False, [], 0.0, load_shapes=True).bodies
