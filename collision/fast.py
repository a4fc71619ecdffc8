"""Numba kernels of the sphere layer: forward kinematics of sphere centres and
"certainly free" tests against bounded obstacle shapes, over many states at once.

Arrays, all float64 unless said (J joints, S spheres, L links):
  chain:   parent (J+1,) int (joint 0 is the universe), placement (J+1, 4, 4),
           axis (J+1, 3), prismatic (J+1,) bool; joint j moves q[j - 1].
  spheres: joint (S,) int, local (S, 3) centre in the joint frame, radius (S,),
           link (S,) int; sweep (S, J+1): bound on the distance from joint j's axis
           to any point of sphere s (1 for prismatic joints).
  links:   joint (L,) int, local (L, 3), radius (L,): a sphere around each link's spheres.
  world:   boxes: center (B, 3), rot (B, 3, 3), half (B, 3); capsules: a (C, 3), b (C, 3),
           radius (C,); halfspaces: normal (H, 3), offset (H,) (inside: n.x <= d);
           each obstacle also has a bounding sphere (center, radius) for culling;
           skip (L, B + C + H) uint8: link l never checked against that obstacle.
  pairs:   (P, 3) int: link pairs checked for self collision and the deepest joint both hang
           from; motion of that joint and its ancestors moves the pair rigidly, so a pair's
           spheres are grown only by the motion of the joints deeper than c.
A state is "free" when every sphere, grown by its inflation, clears every obstacle
and every checked pair; anything else is "uncertain" and goes to the exact layer.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _compose(A, B, out):
    """out = A @ B for 4x4 rigid transforms (hand-written: numba's @ goes through BLAS)."""
    for i in range(3):
        for j in range(4):
            out[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]
        out[i, 3] += A[i, 3]
    out[3, 0] = 0.0
    out[3, 1] = 0.0
    out[3, 2] = 0.0
    out[3, 3] = 1.0


@njit(cache=True)
def _joint_transforms(q, parent, placement, axis, prismatic, out):
    """out[j] = pose of joint j's frame in the world at q (out[0]: identity)."""
    out[0] = np.eye(4)
    motion = np.eye(4)
    tmp = np.empty((4, 4))
    for j in range(1, parent.shape[0]):
        x = q[j - 1]
        ax, ay, az = axis[j, 0], axis[j, 1], axis[j, 2]
        if prismatic[j]:
            motion[:3, :3] = np.eye(3)
            motion[0, 3] = ax * x
            motion[1, 3] = ay * x
            motion[2, 3] = az * x
        else:
            c, s = np.cos(x), np.sin(x)
            t = 1.0 - c
            motion[0, 0] = c + ax * ax * t
            motion[0, 1] = ax * ay * t - az * s
            motion[0, 2] = ax * az * t + ay * s
            motion[1, 0] = ay * ax * t + az * s
            motion[1, 1] = c + ay * ay * t
            motion[1, 2] = ay * az * t - ax * s
            motion[2, 0] = az * ax * t - ay * s
            motion[2, 1] = az * ay * t + ax * s
            motion[2, 2] = c + az * az * t
            motion[0, 3] = 0.0
            motion[1, 3] = 0.0
            motion[2, 3] = 0.0
        _compose(out[parent[j]], placement[j], tmp)
        _compose(tmp, motion, out[j])


@njit(cache=True)
def _point(T, local, out):
    for k in range(3):
        out[k] = T[k, 0] * local[0] + T[k, 1] * local[1] + T[k, 2] * local[2] + T[k, 3]


@njit(cache=True)
def _place_spheres(T, s_joint, s_local, l_joint, l_local, centers, lcenters):
    """World centres of every sphere and of every link's bounding sphere."""
    for l in range(l_joint.shape[0]):
        _point(T[l_joint[l]], l_local[l], lcenters[l])
    for s in range(s_joint.shape[0]):
        _point(T[s_joint[s]], s_local[s], centers[s])


@njit(cache=True)
def _box_distance(p, center, rot, half):
    """Distance from point p to an oriented box (0 inside)."""
    d2 = 0.0
    for k in range(3):
        v = (p[0] - center[0]) * rot[0, k] + (p[1] - center[1]) * rot[1, k] + (p[2] - center[2]) * rot[2, k]
        e = abs(v) - half[k]
        if e > 0:
            d2 += e * e
    return np.sqrt(d2)


@njit(cache=True)
def _segment_distance(p, a, b):
    ab0, ab1, ab2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    ap0, ap1, ap2 = p[0] - a[0], p[1] - a[1], p[2] - a[2]
    denom = ab0 * ab0 + ab1 * ab1 + ab2 * ab2
    t = 0.0
    if denom > 0:
        t = (ap0 * ab0 + ap1 * ab1 + ap2 * ab2) / denom
        t = min(max(t, 0.0), 1.0)
    d0, d1, d2 = ap0 - t * ab0, ap1 - t * ab1, ap2 - t * ab2
    return np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)


@njit(cache=True)
def _dist(a, b):
    return np.sqrt((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 + (a[2] - b[2]) ** 2)


@njit(cache=True)
def _state_free(T, s_joint, s_local, s_radius, s_link, below, w, l_joint, l_local, l_radius,
                l_below, l_first, l_last, box_c, box_r, box_h, box_bc, box_br, cap_a, cap_b,
                cap_r, cap_bc, cap_br, hs_n, hs_d, skip, pairs, centers, lcenters):
    """True if the state with joint transforms T is certainly free. Spheres are grown by
    w * below[s, c]: the farthest they move within a piece through joints deeper than c
    (c = 0, every joint, against the world); links likewise by w * l_below[l, c]."""
    L = l_joint.shape[0]
    _place_spheres(T, s_joint, s_local, l_joint, l_local, centers, lcenters)
    for l in range(L):
        lc = lcenters[l]
        lr = l_radius[l] + w * l_below[l, 0]
        B, C = box_c.shape[0], cap_a.shape[0]
        for o in range(B):
            if skip[l, o] or _dist(lc, box_bc[o]) > lr + box_br[o]:
                continue
            if _box_distance(lc, box_c[o], box_r[o], box_h[o]) > lr:
                continue
            for s in range(l_first[l], l_last[l]):
                r = s_radius[s] + w * below[s, 0]
                if _dist(centers[s], box_bc[o]) <= r + box_br[o] and \
                        _box_distance(centers[s], box_c[o], box_r[o], box_h[o]) <= r:
                    return False
        for o in range(C):
            if skip[l, B + o] or _dist(lc, cap_bc[o]) > lr + cap_br[o]:
                continue
            for s in range(l_first[l], l_last[l]):
                if _segment_distance(centers[s], cap_a[o], cap_b[o]) <= s_radius[s] + w * below[s, 0] + cap_r[o]:
                    return False
        for o in range(hs_n.shape[0]):
            n = hs_n[o]
            if skip[l, B + C + o] or lc[0] * n[0] + lc[1] * n[1] + lc[2] * n[2] - hs_d[o] > lr:
                continue
            for s in range(l_first[l], l_last[l]):
                c = centers[s]
                if c[0] * n[0] + c[1] * n[1] + c[2] * n[2] - hs_d[o] <= s_radius[s] + w * below[s, 0]:
                    return False
    for p in range(pairs.shape[0]):
        if _pair_may_touch(pairs[p, 0], pairs[p, 1], pairs[p, 2], s_radius, below, w, l_radius,
                           l_below, l_first, l_last, centers, lcenters):
            return False
    return True


@njit(cache=True)
def _pair_may_touch(la, lb, c, s_radius, below, w, l_radius, l_below, l_first, l_last, centers,
                    lcenters):
    """True unless links la and lb, grown by their motion relative to joint c, are apart."""
    reach_b = l_radius[lb] + w * l_below[lb, c]
    if _dist(lcenters[la], lcenters[lb]) > l_radius[la] + w * l_below[la, c] + reach_b:
        return False
    for sa in range(l_first[la], l_last[la]):
        ra = s_radius[sa] + w * below[sa, c]
        if _dist(centers[sa], lcenters[lb]) > ra + reach_b:
            continue
        for sb in range(l_first[lb], l_last[lb]):
            if _dist(centers[sa], centers[sb]) <= ra + s_radius[sb] + w * below[sb, c]:
                return True
    return False


@njit(cache=True)
def _state_failures(T, s_joint, s_local, s_radius, s_link, below, w, l_joint, l_local, l_radius,
                    l_below, l_first, l_last, box_c, box_r, box_h, box_bc, box_br, cap_a,
                    cap_b, cap_r, cap_bc, cap_br, hs_n, hs_d, skip, pairs, centers, lcenters, flags):
    """Like _state_free, but marks every link (flags[l]) that may touch the world and every
    pair (flags[L + p]) that may touch, instead of stopping at the first."""
    L = l_joint.shape[0]
    _place_spheres(T, s_joint, s_local, l_joint, l_local, centers, lcenters)
    for l in range(L):
        flags[l] = 0
        for s in range(l_first[l], l_last[l]):
            r = s_radius[s] + w * below[s, 0]
            c = centers[s]
            B, C = box_c.shape[0], cap_a.shape[0]
            for o in range(B):
                if not skip[l, o] and _dist(c, box_bc[o]) <= r + box_br[o] and \
                        _box_distance(c, box_c[o], box_r[o], box_h[o]) <= r:
                    flags[l] = 1
            for o in range(C):
                if not skip[l, B + o] and _segment_distance(c, cap_a[o], cap_b[o]) <= r + cap_r[o]:
                    flags[l] = 1
            for o in range(hs_n.shape[0]):
                n = hs_n[o]
                if not skip[l, B + C + o] and c[0] * n[0] + c[1] * n[1] + c[2] * n[2] - hs_d[o] <= r:
                    flags[l] = 1
            if flags[l]:
                break
    for p in range(pairs.shape[0]):
        flags[L + p] = _pair_may_touch(pairs[p, 0], pairs[p, 1], pairs[p, 2], s_radius, below, w,
                                       l_radius, l_below, l_first, l_last, centers, lcenters)


@njit(cache=True)
def _link_max(values, s_link, out):
    """out[l, c] = max over the spheres s of link l of values[s, c]."""
    out[:] = 0.0
    for s in range(s_link.shape[0]):
        l = s_link[s]
        for c in range(values.shape[1]):
            out[l, c] = max(out[l, c], values[s, c])


@njit(cache=True)
def states_flags(Q, parent, placement, axis, prismatic, s_joint, s_local, s_radius, s_link,
                 l_joint, l_local, l_radius, l_first, l_last, box_c, box_r, box_h, box_bc, box_br,
                 cap_a, cap_b, cap_r, cap_bc, cap_br, hs_n, hs_d, skip, pairs, flags):
    """flags[i] (L + P,) for each state Q[i]: links that may touch the world, pairs that may
    touch (all zero: certainly free). Spheres are not grown."""
    J = parent.shape[0]
    T = np.empty((J, 4, 4))
    S = s_joint.shape[0]
    L = l_joint.shape[0]
    centers = np.empty((S, 3))
    lcenters = np.empty((L, 3))
    below, l_below = np.zeros((S, J)), np.zeros((L, J))
    for i in range(Q.shape[0]):
        _joint_transforms(Q[i], parent, placement, axis, prismatic, T)
        if _state_free(T, s_joint, s_local, s_radius, s_link, below, 0.0, l_joint, l_local,
                       l_radius, l_below, l_first, l_last, box_c, box_r, box_h, box_bc,
                       box_br, cap_a, cap_b, cap_r, cap_bc, cap_br, hs_n, hs_d, skip, pairs, centers,
                       lcenters):
            flags[i, :] = 0
        else:
            _state_failures(T, s_joint, s_local, s_radius, s_link, below, 0.0, l_joint, l_local,
                            l_radius, l_below, l_first, l_last, box_c, box_r, box_h, box_bc,
                            box_br, cap_a, cap_b, cap_r, cap_bc, cap_br, hs_n, hs_d, skip, pairs,
                            centers, lcenters, flags[i])


@njit(cache=True)
def edge_uncertain(qa, qb, piece_s, piece_w, min_step, sweep, parent, placement, axis, prismatic, s_joint, s_local,
                   s_radius, s_link, l_joint, l_local, l_radius, l_first, l_last, box_c, box_r,
                   box_h, box_bc, box_br, cap_a, cap_b, cap_r, cap_bc, cap_br, hs_n, hs_d, skip, pairs):
    """Certify pieces of the straight motion qa -> qb with the sphere model.

    A piece centred at edge parameter s (0 at qa, 1 at qb) with half-width w is free if
    the state there is free with every sphere grown by the farthest its points can move
    within w (sum over joints of |dq_j| w times the sphere's sweep bound). Pieces that
    are not free are halved until their largest joint step 2 w max|dq| is below
    min_step (rad); those are returned as (s, w) rows for the exact layer.
    """
    dq = np.abs(qb - qa)
    S = s_joint.shape[0]
    L = l_joint.shape[0]
    T = np.empty((parent.shape[0], 4, 4))
    centers = np.empty((S, 3))
    lcenters = np.empty((L, 3))
    J = parent.shape[0]
    # displacement per unit of edge parameter: below[s, c] counts only joints deeper than c
    below = np.zeros((S, J))
    for s in range(S):
        acc = 0.0
        for j in range(J - 1, 0, -1):
            below[s, j] = acc
            acc += dq[j - 1] * sweep[s, j]
        below[s, 0] = acc
    l_below = np.empty((L, J))
    _link_max(below, s_link, l_below)
    q = np.empty(qa.shape[0])
    stack_s = np.empty(piece_s.shape[0] + 4096)
    stack_w = np.empty(piece_s.shape[0] + 4096)
    top = 0
    for i in range(piece_s.shape[0] - 1, -1, -1):
        stack_s[top] = piece_s[i]
        stack_w[top] = piece_w[i]
        top += 1
    out = np.empty((256, 2))
    flags = np.zeros((256, L + pairs.shape[0]), dtype=np.uint8)
    count = 0
    max_dq = dq.max()
    while top > 0:
        top -= 1
        s_par, w = stack_s[top], stack_w[top]
        for k in range(q.shape[0]):
            q[k] = qa[k] + s_par * (qb[k] - qa[k])
        _joint_transforms(q, parent, placement, axis, prismatic, T)
        if _state_free(T, s_joint, s_local, s_radius, s_link, below, w, l_joint, l_local,
                       l_radius, l_below, l_first, l_last, box_c, box_r, box_h, box_bc,
                       box_br, cap_a, cap_b, cap_r, cap_bc, cap_br, hs_n, hs_d, skip, pairs, centers,
                       lcenters):
            continue
        if 2 * w * max_dq > min_step and top + 2 <= stack_s.shape[0]:
            stack_s[top], stack_w[top] = s_par + w / 2, w / 2
            stack_s[top + 1], stack_w[top + 1] = s_par - w / 2, w / 2
            top += 2
            continue
        if count == out.shape[0]:
            bigger = np.empty((2 * count, 2))
            bigger[:count] = out
            out = bigger
            more = np.zeros((2 * count, flags.shape[1]), dtype=np.uint8)
            more[:count] = flags[:count]
            flags = more
        out[count, 0] = s_par
        out[count, 1] = w
        _state_failures(T, s_joint, s_local, s_radius, s_link, below, w, l_joint, l_local,
                        l_radius, l_below, l_first, l_last, box_c, box_r, box_h, box_bc,
                        box_br, cap_a, cap_b, cap_r, cap_bc, cap_br, hs_n, hs_d, skip, pairs, centers,
                        lcenters, flags[count])
        count += 1
    return out[:count], flags[:count]
