"""Numba kernels of the sphere layer: forward kinematics of sphere centres and
"certainly free" tests against bounded obstacle shapes, over many states at once.

Arrays, all float64 unless said (J joints incl. the universe, L links, G groups, S spheres):
  chain:   parent (J,) int, placement (J, 4, 4), axis (J, 3), prismatic (J,) bool;
           joint j moves q[j - 1].
  links:   joint (L,) int, local (L, 3) centre in the joint frame, radius (L,) of a sphere
           around the link's spheres; gfirst, glast (L,) int: its groups.
  groups:  local (G, 3), radius (G,): a sphere around a few neighbouring spheres of one
           link; first, last (G,) int: its spheres.
  spheres: local (S, 3) in the joint frame, radius (S,).
  sweep:   (G, J) bound on the distance from joint j's axis to any point of group g's
           spheres (1 for prismatic joints).
  world:   boxes: center (B, 3), rot (B, 3, 3), half (B, 3); capsules: a (C, 3), b (C, 3),
           radius (C,); halfspaces: normal (H, 3), offset (H,) (inside: n.x <= d);
           each box and capsule also has a bounding sphere (center, radius) for culling;
           skip (L, B + C + H) uint8: link l never checked against that obstacle.
  pairs:   (P, 3) int: link pairs checked for self collision and the deepest joint both hang
           from; motion of that joint and its ancestors moves the pair rigidly, so a pair's
           spheres are grown only by the motion of the joints deeper than c.
A state is "free" when every sphere, grown by its inflation, clears every obstacle
and every checked pair; anything else is "uncertain" and goes to the exact layer.
Tests descend link -> group -> sphere, and centres are computed only where a test needs them.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
def _joint_transforms(q, parent, placement, axis, prismatic, out, motion, tmp):
    """out[j] = pose of joint j's frame in the world at q (out[0]: identity); motion and
    tmp are (4, 4) scratch."""
    for i in range(4):
        for k in range(4):
            out[0, i, k] = 1.0 if i == k else 0.0
            motion[i, k] = 1.0 if i == k else 0.0
    for j in range(1, parent.shape[0]):
        x = q[j - 1]
        ax, ay, az = axis[j, 0], axis[j, 1], axis[j, 2]
        if prismatic[j]:
            for i in range(3):
                for k in range(3):
                    motion[i, k] = 1.0 if i == k else 0.0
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


@njit(cache=True, inline="always")
def _box_distance(p, center, rot, half):
    """Distance from point p to an oriented box (0 inside)."""
    d2 = 0.0
    for k in range(3):
        v = (p[0] - center[0]) * rot[0, k] + (p[1] - center[1]) * rot[1, k] + (p[2] - center[2]) * rot[2, k]
        e = abs(v) - half[k]
        if e > 0:
            d2 += e * e
    return np.sqrt(d2)


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
def _dist(a, b):
    return np.sqrt((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 + (a[2] - b[2]) ** 2)


@njit(cache=True, inline="always")
def _place(T, j, local, out):
    x, y, z = local[0], local[1], local[2]
    for k in range(3):
        out[k] = T[j, k, 0] * x + T[j, k, 1] * y + T[j, k, 2] * z + T[j, k, 3]


@njit(cache=True, inline="always")
def _place_groups(l, T, l_joint, l_gfirst, l_glast, g_local, gcenters, placed):
    """World centres of link l's groups, once per state (placed[l] marks them)."""
    if placed[l]:
        return
    placed[l] = 1
    for g in range(l_gfirst[l], l_glast[l]):
        _place(T, l_joint[l], g_local[g], gcenters[g])


@njit(cache=True, inline="always")
def _place_spheres(l, g, T, l_joint, g_first, g_last, s_local, centers, gplaced):
    """World centres of group g's spheres (g a group of link l), once per state."""
    if gplaced[g]:
        return
    gplaced[g] = 1
    for s in range(g_first[g], g_last[g]):
        _place(T, l_joint[l], s_local[s], centers[s])


@njit(cache=True, inline="always")
def _obstacle_gap(p, o, B, C, box_c, box_r, box_h, cap_a, cap_b, cap_r, hs_n, hs_d):
    """Lower bound on the distance from point p to bounded obstacle o (box, capsule or
    halfspace, by index in that order); <= 0 inside."""
    if o < B:
        return _box_distance(p, box_c[o], box_r[o], box_h[o])
    if o < B + C:
        k = o - B
        return _segment_distance(p, cap_a[k], cap_b[k]) - cap_r[k]
    k = o - B - C
    n = hs_n[k]
    return p[0] * n[0] + p[1] * n[1] + p[2] * n[2] - hs_d[k]


@njit(cache=True)
def _state_check(T, w, g_below, l_below, l_joint, l_local, l_radius, l_gfirst, l_glast,
                 g_local, g_radius, g_first, g_last, s_local, s_radius, box_c, box_r, box_h,
                 box_bc, box_br, cap_a, cap_b, cap_r, cap_bc, cap_br, hs_n, hs_d, skip, pairs,
                 lcenters, gcenters, centers, placed, gplaced, flags, all_failures):
    """True if the state with joint transforms T is certainly free with every sphere grown
    by w * g_below[g, c], g its group (the farthest the group moves within a piece through
    joints deeper than c; c = 0 against the world), links likewise by w * l_below[l, c]. With all_failures, marks every
    link (flags[l]) that may touch the world and every pair (flags[L + p]) that may touch,
    instead of stopping at the first.

    One function on purpose: numba passes every array argument field by field, so helper
    calls with many arrays in these loops cost more than the tests themselves."""
    L = l_joint.shape[0]
    B, C = box_c.shape[0], cap_a.shape[0]
    O = B + C + hs_n.shape[0]
    for l in range(L):
        _place(T, l_joint[l], l_local[l], lcenters[l])
    placed[:] = 0
    gplaced[:] = 0
    free = True
    for l in range(L):
        if all_failures:
            flags[l] = 0
        lc = lcenters[l]
        lr = l_radius[l] + w * l_below[l, 0]
        touch = False
        for o in range(O):
            if skip[l, o]:
                continue
            if o < B and _dist(lc, box_bc[o]) > lr + box_br[o]:
                continue
            if B <= o < B + C and _dist(lc, cap_bc[o - B]) > lr + cap_br[o - B]:
                continue
            if _obstacle_gap(lc, o, B, C, box_c, box_r, box_h, cap_a, cap_b, cap_r, hs_n, hs_d) > lr:
                continue
            _place_groups(l, T, l_joint, l_gfirst, l_glast, g_local, gcenters, placed)
            for g in range(l_gfirst[l], l_glast[l]):
                if _obstacle_gap(gcenters[g], o, B, C, box_c, box_r, box_h, cap_a, cap_b, cap_r,
                                 hs_n, hs_d) > g_radius[g] + w * g_below[g, 0]:
                    continue
                _place_spheres(l, g, T, l_joint, g_first, g_last, s_local, centers, gplaced)
                for s in range(g_first[g], g_last[g]):
                    if _obstacle_gap(centers[s], o, B, C, box_c, box_r, box_h, cap_a, cap_b,
                                     cap_r, hs_n, hs_d) <= s_radius[s] + w * g_below[g, 0]:
                        touch = True
                        break
                if touch:
                    break
            if touch:
                break
        if touch:
            if not all_failures:
                return False
            free = False
            flags[l] = 1
    for p in range(pairs.shape[0]):
        la, lb, c = pairs[p, 0], pairs[p, 1], pairs[p, 2]
        if all_failures:
            flags[L + p] = 0
        reach_b = l_radius[lb] + w * l_below[lb, c]
        if _dist(lcenters[la], lcenters[lb]) > l_radius[la] + w * l_below[la, c] + reach_b:
            continue
        _place_groups(la, T, l_joint, l_gfirst, l_glast, g_local, gcenters, placed)
        _place_groups(lb, T, l_joint, l_gfirst, l_glast, g_local, gcenters, placed)
        touch = False
        for ga in range(l_gfirst[la], l_glast[la]):
            rga = g_radius[ga] + w * g_below[ga, c]
            if _dist(gcenters[ga], lcenters[lb]) > rga + reach_b:
                continue
            for gb in range(l_gfirst[lb], l_glast[lb]):
                rgb = g_radius[gb] + w * g_below[gb, c]
                if _dist(gcenters[ga], gcenters[gb]) > rga + rgb:
                    continue
                _place_spheres(la, ga, T, l_joint, g_first, g_last, s_local, centers, gplaced)
                _place_spheres(lb, gb, T, l_joint, g_first, g_last, s_local, centers, gplaced)
                grow = w * (g_below[ga, c] + g_below[gb, c])
                for sa in range(g_first[ga], g_last[ga]):
                    if _dist(centers[sa], gcenters[gb]) > s_radius[sa] + w * g_below[ga, c] + rgb:
                        continue
                    for sb in range(g_first[gb], g_last[gb]):
                        if _dist(centers[sa], centers[sb]) <= s_radius[sa] + s_radius[sb] + grow:
                            touch = True
                            break
                    if touch:
                        break
                if touch:
                    break
            if touch:
                break
        if touch:
            if not all_failures:
                return False
            free = False
            flags[L + p] = 1
    return free


@njit(cache=True)
def _growth(qa, qb, sweep, l_gfirst, l_glast):
    """Displacement bounds per unit of edge parameter of qa -> qb: g_below[g, c] for group g
    through the joints deeper than c (column 0: every joint), and l_below, their maxima per
    link."""
    G, J = sweep.shape
    L = l_gfirst.shape[0]
    g_below = np.zeros((G, J))
    for g in range(G):
        acc = 0.0
        for j in range(J - 1, 0, -1):
            g_below[g, j] = acc
            acc += abs(qb[j - 1] - qa[j - 1]) * sweep[g, j]
        g_below[g, 0] = acc
    l_below = np.zeros((L, J))
    for l in range(L):
        for g in range(l_gfirst[l], l_glast[l]):
            for c in range(J):
                l_below[l, c] = max(l_below[l, c], g_below[g, c])
    return g_below, l_below


@njit(cache=True)
def link_motion(q, dq, parent, placement, axis, prismatic, l_joint, l_local, l_radius, carried):
    """(L, J): how far any point of each link moves, per unit of edge parameter along the
    joint velocity dq (|qb - qa|) around the state q, through the joints deeper than c
    (column c; column 0: every joint).

    Joint j moves a point by at most |dq_j| times its distance to j's axis; that distance is
    measured at q (the link's bounding sphere) plus what the deeper joints can move the
    point (rotation about j and motion above j keep it). carried (L, J) uint8: joint j
    moves link l. Tighter than the sweep bounds near the start state of the bound.
    """
    J, L = parent.shape[0], l_joint.shape[0]
    T, motion, tmp = np.empty((J, 4, 4)), np.empty((4, 4)), np.empty((4, 4))
    _joint_transforms(q, parent, placement, axis, prismatic, T, motion, tmp)
    center = np.empty(3)
    out = np.zeros((L, J))
    for l in range(L):
        _place(T, l_joint[l], l_local[l], center)
        deeper = 0.0
        for j in range(J - 1, 0, -1):
            out[l, j] = deeper
            if not carried[l, j]:
                continue
            if prismatic[j]:
                reach = 1.0
            else:
                a0 = T[j, 0, 0] * axis[j, 0] + T[j, 0, 1] * axis[j, 1] + T[j, 0, 2] * axis[j, 2]
                a1 = T[j, 1, 0] * axis[j, 0] + T[j, 1, 1] * axis[j, 1] + T[j, 1, 2] * axis[j, 2]
                a2 = T[j, 2, 0] * axis[j, 0] + T[j, 2, 1] * axis[j, 1] + T[j, 2, 2] * axis[j, 2]
                v0, v1, v2 = center[0] - T[j, 0, 3], center[1] - T[j, 1, 3], center[2] - T[j, 2, 3]
                along = v0 * a0 + v1 * a1 + v2 * a2
                r0, r1, r2 = v0 - along * a0, v1 - along * a1, v2 - along * a2
                reach = np.sqrt(r0 * r0 + r1 * r1 + r2 * r2) + l_radius[l] + deeper
            deeper += dq[j - 1] * reach
        out[l, 0] = deeper
    return out


@njit(cache=True)
def states_flags(Q, parent, placement, axis, prismatic, l_joint, l_local, l_radius, l_gfirst,
                 l_glast, g_local, g_radius, g_first, g_last, s_local, s_radius, box_c,
                 box_r, box_h, box_bc, box_br, cap_a, cap_b, cap_r, cap_bc, cap_br, hs_n, hs_d,
                 skip, pairs, flags):
    """flags[i] (L + P,) for each state Q[i]: links that may touch the world, pairs that may
    touch (all zero: certainly free). Spheres are not grown."""
    J, L, G, S = parent.shape[0], l_joint.shape[0], g_first.shape[0], s_local.shape[0]
    T, motion, tmp = np.empty((J, 4, 4)), np.empty((4, 4)), np.empty((4, 4))
    lcenters, gcenters, centers = np.empty((L, 3)), np.empty((G, 3)), np.empty((S, 3))
    placed, gplaced = np.zeros(L, dtype=np.uint8), np.zeros(G, dtype=np.uint8)
    g_below, l_below = np.zeros((G, J)), np.zeros((L, J))
    for i in range(Q.shape[0]):
        _joint_transforms(Q[i], parent, placement, axis, prismatic, T, motion, tmp)
        flags[i, :] = 0
        if not _state_check(T, 0.0, g_below, l_below, l_joint, l_local, l_radius,
                            l_gfirst, l_glast, g_local, g_radius, g_first, g_last, s_local,
                            s_radius, box_c, box_r, box_h, box_bc, box_br, cap_a, cap_b, cap_r,
                            cap_bc, cap_br, hs_n, hs_d, skip, pairs, lcenters, gcenters, centers,
                            placed, gplaced, flags[i], False):
            _state_check(T, 0.0, g_below, l_below, l_joint, l_local, l_radius,
                         l_gfirst, l_glast, g_local, g_radius, g_first, g_last, s_local,
                         s_radius, box_c, box_r, box_h, box_bc, box_br, cap_a, cap_b, cap_r,
                         cap_bc, cap_br, hs_n, hs_d, skip, pairs, lcenters, gcenters, centers,
                         placed, gplaced, flags[i], True)


@njit(cache=True)
def edge_check(qa, qb, lower, upper, resolution, sweep, parent, placement, axis, prismatic,
               l_joint, l_local, l_radius, l_gfirst, l_glast, g_local, g_radius, g_first, g_last,
               s_local, s_radius, box_c, box_r, box_h, box_bc, box_br, cap_a, cap_b,
               cap_r, cap_bc, cap_br, hs_n, hs_d, skip, pairs, out, out_flags):
    """The sphere pass over the straight motion qa -> qb, in one call.

    The edge is cut into n + 1 pieces centred at s = k / n (edge parameter, 0 at qa) of
    half-width 1 / (2 n), n the fewest making every joint step at most `resolution`. A piece
    is free if the state at its centre is free with every sphere grown by the farthest its
    points can move within the piece (sum over joints of the step times the sphere's sweep
    bound). Writes the pieces it cannot clear to out (rows s, w) with their failure flags
    and returns how many (0: the edge is free); -1 when an end is outside the limits and
    -2 when out has fewer than n + 1 rows.
    """
    max_dq = 0.0
    for k in range(qa.shape[0]):
        if qa[k] < lower[k] or qa[k] > upper[k] or qb[k] < lower[k] or qb[k] > upper[k]:
            return -1
        max_dq = max(max_dq, abs(qb[k] - qa[k]))
    n = max(int(np.ceil(max_dq / resolution)), 1)
    if n + 1 > out.shape[0]:
        return -2
    J, L, G, S = parent.shape[0], l_joint.shape[0], g_first.shape[0], s_local.shape[0]
    g_below, l_below = _growth(qa, qb, sweep, l_gfirst, l_glast)
    T, motion, tmp = np.empty((J, 4, 4)), np.empty((4, 4)), np.empty((4, 4))
    lcenters, gcenters, centers = np.empty((L, 3)), np.empty((G, 3)), np.empty((S, 3))
    placed, gplaced = np.zeros(L, dtype=np.uint8), np.zeros(G, dtype=np.uint8)
    q = np.empty(qa.shape[0])
    w = 0.5 / n
    count = 0
    for i in range(n + 1):
        s_par = i / n
        for k in range(q.shape[0]):
            q[k] = qa[k] + s_par * (qb[k] - qa[k])
        _joint_transforms(q, parent, placement, axis, prismatic, T, motion, tmp)
        if _state_check(T, w, g_below, l_below, l_joint, l_local, l_radius, l_gfirst,
                        l_glast, g_local, g_radius, g_first, g_last, s_local, s_radius, box_c,
                        box_r, box_h, box_bc, box_br, cap_a, cap_b, cap_r, cap_bc, cap_br, hs_n,
                        hs_d, skip, pairs, lcenters, gcenters, centers, placed, gplaced,
                        out_flags[count], False):
            continue
        out[count, 0] = s_par
        out[count, 1] = w
        _state_check(T, w, g_below, l_below, l_joint, l_local, l_radius, l_gfirst,
                     l_glast, g_local, g_radius, g_first, g_last, s_local, s_radius, box_c,
                     box_r, box_h, box_bc, box_br, cap_a, cap_b, cap_r, cap_bc, cap_br, hs_n,
                     hs_d, skip, pairs, lcenters, gcenters, centers, placed, gplaced,
                     out_flags[count], True)
        count += 1
    return count


@njit(cache=True)
def edge_uncertain(qa, qb, piece_s, piece_w, min_step, sweep, parent, placement, axis,
                   prismatic, l_joint, l_local, l_radius, l_gfirst, l_glast, g_local, g_radius,
                   g_first, g_last, s_local, s_radius, box_c, box_r, box_h, box_bc,
                   box_br, cap_a, cap_b, cap_r, cap_bc, cap_br, hs_n, hs_d, skip, pairs):
    """Certify the pieces (piece_s, piece_w) of the straight motion qa -> qb with the sphere
    model, as edge_check does, halving the pieces it cannot clear until their largest joint
    step 2 w max|dq| is below min_step (rad); returns those as (s, w) rows for the exact
    layer, with their failure flags.
    """
    J, L, G, S = parent.shape[0], l_joint.shape[0], g_first.shape[0], s_local.shape[0]
    g_below, l_below = _growth(qa, qb, sweep, l_gfirst, l_glast)
    T, motion, tmp = np.empty((J, 4, 4)), np.empty((4, 4)), np.empty((4, 4))
    lcenters, gcenters, centers = np.empty((L, 3)), np.empty((G, 3)), np.empty((S, 3))
    placed, gplaced = np.zeros(L, dtype=np.uint8), np.zeros(G, dtype=np.uint8)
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
    max_dq = np.abs(qb - qa).max()
    while top > 0:
        top -= 1
        s_par, w = stack_s[top], stack_w[top]
        for k in range(q.shape[0]):
            q[k] = qa[k] + s_par * (qb[k] - qa[k])
        _joint_transforms(q, parent, placement, axis, prismatic, T, motion, tmp)
        if count == out.shape[0]:
            bigger = np.empty((2 * count, 2))
            bigger[:count] = out
            out = bigger
            more = np.zeros((2 * count, flags.shape[1]), dtype=np.uint8)
            more[:count] = flags[:count]
            flags = more
        if _state_check(T, w, g_below, l_below, l_joint, l_local, l_radius, l_gfirst,
                        l_glast, g_local, g_radius, g_first, g_last, s_local, s_radius, box_c,
                        box_r, box_h, box_bc, box_br, cap_a, cap_b, cap_r, cap_bc, cap_br, hs_n,
                        hs_d, skip, pairs, lcenters, gcenters, centers, placed, gplaced,
                        flags[count], False):
            continue
        if 2 * w * max_dq > min_step and top + 2 <= stack_s.shape[0]:
            stack_s[top], stack_w[top] = s_par + w / 2, w / 2
            stack_s[top + 1], stack_w[top + 1] = s_par - w / 2, w / 2
            top += 2
            continue
        out[count, 0] = s_par
        out[count, 1] = w
        _state_check(T, w, g_below, l_below, l_joint, l_local, l_radius, l_gfirst,
                     l_glast, g_local, g_radius, g_first, g_last, s_local, s_radius, box_c,
                     box_r, box_h, box_bc, box_br, cap_a, cap_b, cap_r, cap_bc, cap_br, hs_n,
                     hs_d, skip, pairs, lcenters, gcenters, centers, placed, gplaced,
                     flags[count], True)
        count += 1
    return out[:count], flags[:count]
