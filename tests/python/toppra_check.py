"""An independent time law for the trajectory tests: pip `toppra` (Pham & Pham 2018, TOPP-RA)
times a written joint series along the same geometric path, rest to rest, under the same limits;
and the finite-difference rates of written positions (the project's law for every series)."""
from __future__ import annotations

import numpy as np


def written_pieces(t, q, segment):
    """The written series split where it comes to rest by construction (a corner of the path: the
    segment number changes): [(t, q)] pieces sharing their end samples."""
    t, q, segment = np.asarray(t), np.asarray(q), np.asarray(segment)
    cuts = [0] + [m for m in range(1, len(t)) if segment[m] != segment[m - 1]] + [len(t)]
    pieces = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        lo = max(0, a - 1)  # the junction sample closes the previous piece and opens this one
        pieces.append((t[lo:b], q[lo:b]))
    return pieces


def toppra_time(q, vmax, amax, torque=None, grid=1000):
    """TOPP-RA's rest-to-rest duration along the joint path through the rows of q (a cubic spline
    in the cumulative joint-space chord length; joints that do not move are dropped).
    torque: (tau_fn(q, qd, qdd) -> (n,), tau_max (n,)) for toppra's JointTorqueConstraint."""
    import toppra as ta
    import toppra.algorithm as algo
    import toppra.constraint as constraint

    q = np.asarray(q, float)
    step = np.linalg.norm(np.diff(q, axis=0), axis=1)
    keep = np.concatenate([[True], step > 1e-12])
    q = q[keep]
    ss = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(q, axis=0), axis=1))])
    if len(ss) < 2 or ss[-1] <= 0:
        return 0.0
    path = ta.SplineInterpolator(ss / ss[-1], q)
    cons = [constraint.JointVelocityConstraint(np.column_stack([-vmax, vmax])),
            constraint.JointAccelerationConstraint(np.column_stack([-amax, amax]))]
    if torque is not None:
        fn, tmax = torque
        cons.append(constraint.JointTorqueConstraint(fn, np.column_stack([-tmax, tmax]), np.zeros(len(tmax))))
    inst = algo.TOPPRA(cons, path, gridpoints=np.linspace(0, 1, grid + 1), parametrizer="ParametrizeConstAccel")
    traj = inst.compute_trajectory(0, 0)
    assert traj is not None, "toppra found no parametrization"
    return float(traj.duration)


def toppra_written_time(t, q, segment, vmax, amax, torque=None):
    """toppra's duration of the written path, its pieces rest to rest (summed)."""
    return sum(toppra_time(qp, vmax, amax, torque) for _, qp in written_pieces(t, q, segment))


def fd_ratios(t, q, vmax, amax, moving=None):
    """Largest |rate| / limit of the written positions by finite differences: each interval's
    speed, central speeds and accelerations, and the accelerations from rest at both ends."""
    t, q = np.asarray(t), np.asarray(q)
    h = np.diff(t)
    v_int = np.diff(q, axis=0) / h[:, None]
    h1, h2 = h[:-1, None], h[1:, None]
    acc = 2 * ((q[2:] - q[1:-1]) / h2 - (q[1:-1] - q[:-2]) / h1) / (h1 + h2)
    a0 = 2 * (q[1] - q[0]) / h[0] ** 2
    a1 = 2 * (q[-2] - q[-1]) / h[-1] ** 2
    rv = np.max(np.abs(v_int) / vmax)
    ra = max(np.max(np.abs(acc) / amax) if len(acc) else 0.0,
             np.max(np.abs(a0) / amax), np.max(np.abs(a1) / amax))
    return rv, ra, acc
