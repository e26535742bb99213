"""Relations between poses (Kuemmerle et al. 2009): the metric of relation_error.

Poses are planar (x, y, yaw) arrays; a relation is a pair of indices (i, j).
"""
import math

import numpy as np


def poses_of(xyz, quat):
    """(N, 3) array of x, y, yaw from TUM columns."""
    x, y, z, w = quat[:, 0], quat[:, 1], quat[:, 2], quat[:, 3]
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return np.column_stack([xyz[:, 0], xyz[:, 1], yaw])


def relative(p, i, j):
    """p_i^-1 p_j for index arrays i, j: (M, 3)."""
    i, j = np.asarray(i, dtype=int), np.asarray(j, dtype=int)
    dx, dy = p[j, 0] - p[i, 0], p[j, 1] - p[i, 1]
    c, s = np.cos(p[i, 2]), np.sin(p[i, 2])
    return np.column_stack([c * dx + s * dy, -s * dx + c * dy, wrap(p[j, 2] - p[i, 2])])


def wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def consecutive_pairs(n):
    return [(i, i + 1) for i in range(n - 1)]


def loop_pairs(ref, min_path, max_dist, stride=1):
    """Pairs (i, j), i < j, at least min_path metres of reference path apart and
    at most max_dist metres apart in the reference."""
    step = np.hypot(np.diff(ref[:, 0]), np.diff(ref[:, 1]))
    s = np.concatenate([[0.0], np.cumsum(step)])
    out = []
    for i in range(0, len(ref), stride):
        far = np.nonzero(s - s[i] >= min_path)[0]
        if len(far) == 0:
            break
        d = np.hypot(ref[far, 0] - ref[i, 0], ref[far, 1] - ref[i, 1])
        out.extend((i, int(j)) for j in far[d <= max_dist])
    return out


def relation_errors(ref, est, pairs):
    """Per relation: translational [m] and absolute rotational [rad] error of
    e_ij^-1 d_ij, with d = reference relation, e = estimated."""
    if not pairs:
        return np.zeros(0), np.zeros(0)
    i = np.array([p[0] for p in pairs])
    j = np.array([p[1] for p in pairs])
    d, e = relative(ref, i, j), relative(est, i, j)
    # e^-1 d: translation R(e_yaw)^T (d_t - e_t), rotation d_yaw - e_yaw
    c, s = np.cos(e[:, 2]), np.sin(e[:, 2])
    tx, ty = d[:, 0] - e[:, 0], d[:, 1] - e[:, 1]
    ex, ey = c * tx + s * ty, -s * tx + c * ty
    return np.hypot(ex, ey), np.abs(wrap(d[:, 2] - e[:, 2]))


def relation_stats(ref, est, pairs):
    t, r = relation_errors(ref, est, pairs)
    if len(t) == 0:
        return {"count": 0}
    rd = np.degrees(r)
    return {"count": int(len(t)),
            "trans_mean_m": float(t.mean()), "trans_std_m": float(t.std()), "trans_max_m": float(t.max()),
            "trans_sq_mean_m2": float((t * t).mean()),
            "rot_mean_deg": float(rd.mean()), "rot_std_deg": float(rd.std()), "rot_max_deg": float(rd.max()),
            "rot_sq_mean_deg2": float((rd * rd).mean())}
