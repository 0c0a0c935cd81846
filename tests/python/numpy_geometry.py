"""Independent numpy geometry for the collision tests: segment-to-box and segment-to-segment
distances, ssrms_bupt's capsules (computed from its joint frames, not from the collision code),
and joint paths resampled so that no link point moves more than a given step."""
import numpy as np

R_BOOM = 0.2  # ssrms_bupt / canadarm2 capsule radius


def resample(path, step_m, reach_m):
    """The joint polyline cut so that no link point moves more than step_m between samples: a
    point at most reach_m from every joint axis moves at most Σ|Δq_j|·reach_m."""
    out = [path[:1]]
    for a, b in zip(path[:-1], path[1:]):
        k = max(1, int(np.ceil(np.abs(b - a).sum() * reach_m / step_m)))
        out.append(a + np.linspace(0, 1, k + 1)[1:, None] * (b - a))
    return np.concatenate(out)


def seg_box(A, B, R, c, half, iters=32):
    """(N,) distance from the segments A–B (N, 3) to a box (rotation R, centre c, half sides):
    the point-to-box distance is convex along a segment; golden-section search, ends included."""
    a, d = (A - c) @ R, (B - A) @ R
    dist = lambda t: np.linalg.norm((p := a + t[:, None] * d) - np.clip(p, -half, half), axis=1)  # noqa: E731
    g = (np.sqrt(5) - 1) / 2
    lo, hi = np.zeros(len(A)), np.ones(len(A))
    for _ in range(iters):
        m1, m2 = hi - g * (hi - lo), lo + g * (hi - lo)
        left = dist(m1) < dist(m2)
        hi, lo = np.where(left, m2, hi), np.where(left, lo, m1)
    return np.minimum.reduce([dist(0.5 * (lo + hi)), dist(np.zeros(len(A))), dist(np.ones(len(A)))])


def seg_seg(P1, Q1, P2, Q2):
    """(N,) closest distance between segments P1–Q1 and P2–Q2 (Ericson 5.1.9, clamped)."""
    d1, d2, r = Q1 - P1, Q2 - P2, P1 - P2
    dot = lambda x, y: np.einsum("ij,ij->i", x, y)  # noqa: E731
    a, e, f, c, b = dot(d1, d1), dot(d2, d2), dot(d2, r), dot(d1, r), dot(d1, d2)
    den = a * e - b * b
    s = np.where(den > 1e-15, np.clip((b * f - c * e) / np.where(den > 1e-15, den, 1), 0, 1), 0)
    t = (b * s + f) / e
    s = np.where(t < 0, np.clip(-c / a, 0, 1), np.where(t > 1, np.clip((b - c) / a, 0, 1), s))
    t = np.clip(t, 0, 1)
    return np.linalg.norm(P1 + s[:, None] * d1 - (P2 + t[:, None] * d2), axis=1)


def bupt_distance(robot, Q, box):
    """(N,) numpy distance of ssrms_bupt's capsules (L3, L4, L7: radius 0.2 m between joint frame
    origins) to the box and of its non-adjacent capsule pairs (L3–L7, L4–L7) to each other."""
    O = robot.joint_frames(Q)[:, :, :3, 3]  # (N, 8, 3)
    seg = {i: (O[:, i - 1], O[:, i]) for i in (3, 4, 7)}
    c, size = np.asarray(box["center"], float), np.asarray(box["size"], float)
    d = np.min([seg_box(*seg[i], np.eye(3), c, size / 2) for i in seg], axis=0) - R_BOOM
    d_self = np.min([seg_seg(*seg[i], *seg[j]) for i, j in ((3, 7), (4, 7))], axis=0) - 2 * R_BOOM
    return d, d_self


def chain_length(robot, q):
    """Σ of the distances between consecutive joint frame origins (configuration-independent on a
    DH chain): bounds every link point's distance from every joint axis."""
    O = robot.joint_frames(q)[:, :3, 3]
    return float(np.linalg.norm(np.diff(O, axis=0), axis=1).sum())


def trajectory_q(columns):
    """(t, Q rad) of a trajectory the treatment writes, from its columns (TreatmentResult.tables()
    by report.data.table_columns)."""
    cols = sorted((k for k in columns if k.startswith("J") and k.endswith("_deg") and "_rate" not in k),
                  key=lambda k: int(k[1:].split("_")[0]))
    return np.asarray(columns["t_s"]), np.radians(np.column_stack([columns[c] for c in cols]))


def segments_cross_triangles(P, Q, T):
    """Whether any segment P–Q (E, 3) crosses any triangle T (M, 3, 3) (Möller–Trumbore with the
    segment's parameter in [0, 1]; a segment in a triangle's plane counts as not crossing)."""
    if not len(P) or not len(T):
        return False
    A, e1, e2 = T[:, 0], T[:, 1] - T[:, 0], T[:, 2] - T[:, 0]
    chunk = max(1, 200_000 // len(T))  # segment-triangle pairs per vectorized step
    for lo in range(0, len(P), chunk):
        p, d = P[lo:lo + chunk][:, None], (Q - P)[lo:lo + chunk][:, None]
        h = np.cross(d, e2[None])
        a = np.einsum("emi,mi->em", h, e1)
        ok = np.abs(a) > 1e-15
        f = np.where(ok, 1 / np.where(ok, a, 1), 0)
        s = p - A[None]
        u = f * np.einsum("emi,emi->em", s, h)
        qv = np.cross(s, e1[None])
        v = f * np.einsum("emi,emi->em", np.broadcast_to(d, qv.shape), qv)
        t = f * np.einsum("mi,emi->em", e2, qv)
        if np.any(ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t >= 0) & (t <= 1)):
            return True
    return False


def meshes_intersect(TA, TB):
    """Whether the triangle surfaces TA (M, 3, 3) and TB (K, 3, 3) intersect: two triangles that
    meet cross along a segment whose ends lie on edges of one or the other, so every edge of each
    is tested against the other's triangles — after keeping, a few times over, only the triangles
    whose boxes meet the other set's box (the rest cannot meet it)."""
    for _ in range(3):
        lo, hi = np.maximum(TA.min((0, 1)), TB.min((0, 1))), np.minimum(TA.max((0, 1)), TB.max((0, 1)))
        if np.any(lo > hi):
            return False
        TA = TA[np.all((TA.max(1) >= lo) & (TA.min(1) <= hi), axis=1)]
        TB = TB[np.all((TB.max(1) >= lo) & (TB.min(1) <= hi), axis=1)]
        if not len(TA) or not len(TB):
            return False
    for X, Y in ((TA, TB), (TB, TA)):
        P = np.concatenate([X[:, 0], X[:, 1], X[:, 2]])
        Q = np.concatenate([X[:, 1], X[:, 2], X[:, 0]])
        if segments_cross_triangles(P, Q, Y):
            return True
    return False


def point_to_triangles(P, T):
    """(N,) distance from points P (N, 3) to the triangles T (M, 3, 3): the nearest of their
    interiors and edges, vectorized."""
    A, B, C = T[:, 0], T[:, 1], T[:, 2]
    n = np.cross(B - A, C - A)
    keep = np.linalg.norm(n, axis=1) > 1e-15
    A, B, C, n = A[keep], B[keep], C[keep], n[keep] / np.linalg.norm(n[keep], axis=1)[:, None]
    h = np.einsum("nmi,mi->nm", P[:, None, :] - A[None], n)
    proj = P[:, None, :] - h[..., None] * n[None]
    inside = np.ones(h.shape, bool)
    for U, V in ((A, B), (B, C), (C, A)):
        inside &= np.einsum("nmi,mi->nm", np.cross((V - U)[None], proj - U[None]), n) >= -1e-15
    d = np.where(inside, np.abs(h), np.inf)
    for U, V in ((A, B), (B, C), (C, A)):
        e = V - U
        t = np.clip(np.einsum("nmi,mi->nm", P[:, None, :] - U[None], e) / np.einsum("mi,mi->m", e, e), 0, 1)
        d = np.minimum(d, np.linalg.norm(U[None] + t[..., None] * e[None] - P[:, None, :], axis=2))
    return d.min(1)
