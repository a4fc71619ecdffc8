"""Numba kernels of the sphere layer: forward kinematics of sphere centres and
"certainly free" tests against bounded obstacle shapes, over many states at once, and the
witness and separating-plane proofs that spare the exact layer.

Arrays, all float64 unless said (J joints incl. the universe, L links, G groups, S spheres):
  chain:   parent (J,) int, placement (J, 3, 4) rigid transform, axis (J, 3), prismatic (J,)
           int; joint j moves q[j - 1].
  links:   joint (L,) int, local (L, 3) centre in the joint frame, radius (L,) of a sphere
           around the link's spheres; gfirst, glast (L,) int: its groups.
  groups:  local (G, 3), radius (G,): a sphere around a few neighbouring spheres of one
           link; first, last (G,) int: its spheres.
  spheres: local (S, 3) in the joint frame, radius (S,).
  sweep:   (G, J) bound on the distance from joint j's axis to any point of group g's
           spheres (1 for prismatic joints); l_sweep (L, J): its maxima over each link's
           groups.
  world:   boxes: center (B, 3), rot (B, 3, 3), half (B, 3); capsules: a (C, 3), b (C, 3),
           radius (C,); halfspaces: normal (H, 3), offset (H,) (inside: n.x <= d);
           cull (B + C + H, 4): a sphere (centre, radius; inf for halfspaces) around each;
           skip (L, B + C + H) int: link l never checked against that obstacle.
  pairs:   (P, 3) int: link pairs checked for self collision and the deepest joint both hang
           from; motion of that joint and its ancestors moves the pair rigidly, so a pair's
           spheres are grown only by the motion of the joints deeper than c.
  tables:  pair clearance tables (see `pair_table`): meta (P, 8) int (has a table, joint 1,
           nodes 1, joint 2 (0: none), nodes 2, first node, joint 1 periodic, joint 2
           periodic: its nodes span one turn and wrap), grid (P, 6) (first node angle,
           spacing and cell half-width of joint 1, the same of joint 2), nodes (N, 3).
  witness: v_local (V, 3) surface points of the links in their joint frames (mesh hull
           vertices, box corners), in clusters: vc_local (K, 3) and vc_radius (K,) a sphere
           in the joint frame around rows vc_first[k]:vc_last[k], link l's clusters
           l_vcfirst[l]:l_vclast[l]; v_whole (L,) int: their hull contains the link and
           every obstacle it is checked against is listed; w_kind (O,) int, w_pose
           (O, 3, 4), w_size (O, 3): the obstacles FCL holds as padded primitives, exactly
           (`_witness`); w_skip (L, O) int.
A state is "free" when every sphere, grown by its inflation, clears every obstacle
and every checked pair; anything else is "uncertain" and goes to the exact layer.
Tests descend link -> group -> sphere, and centres are computed only where a test needs them.
Two shortcuts answer "free" for a whole link or pair before that descent, each proven where
it is computed: pair clearance tables (`pair_table`) for pairs whose relative pose hangs on
one or two joints (along an edge, a walk through the table's cells proves whole stretches,
`_table_walk`), and, along an edge, gaps carried from state to state (`_run`).
Two more proofs spare the exact layer: a surface point strictly inside an obstacle is a
certain collision (`_witness`; the edge kernel probes a few states, then stops at the
first such piece), and a plane between an obstacle and a link's surface points proves them
apart (`separated`; `certify_world` advances along an edge with such bounds).

The kernels take the model packed into two arrays (`pack`: floats, ints with a header of
offsets and shapes; `_fields` views them by name), since numba unboxes every array argument
of a call from Python one by one (~0.08 us each); every state loop lives in the one function
`_run`, since calls between numba functions that pass many arrays cost more than the tests
themselves.

Compilation (numba, cached on disk; zenplan.compiling says when it happens; the decorators
are zenplan.jit's, so a process with the compiled kernel library takes its kernels from
there without importing numba): each kernel is compiled for one signature, the checker
passing writable C-contiguous float64, int64 and uint8 arrays (the library's kernels take
nothing else). The helpers (names starting with an underscore) are `register_jitable`, so
numba compiles each once per argument types (an `njit` function is compiled once per
constant argument too: `_run(_STATES, ...)` and `_run(_PIECES, ...)` apart), and those on
hot paths are forceinline, so LLVM inlines them where they are called (as `inline="always"`
did at numba's level, which typed them again at every call site). `_run` is a kernel of its
own, which Python calls for states_flags: only state_check and edge_check compile it in,
since every kernel that calls it optimizes and generates its code once more.
"""

from __future__ import annotations

import numpy as np
from zenplan.borrowed import borrowed, keep_alive
from zenplan.jit import intrinsic, njit, register_jitable

# helpers on the kernels' hot paths: compiled once, and inlined by LLVM wherever they are
# called (forceinline: a call passing arrays costs more than most of their bodies)
_inlined = register_jitable(forceinline=True)

# the packed model's fields, in order: (name, number of dimensions)
FLOAT_FIELDS = (("placement", 3), ("axis", 2), ("l_local", 2), ("l_radius", 1), ("g_local", 2),
                ("g_radius", 1), ("s_local", 2), ("s_radius", 1), ("box_c", 2), ("box_r", 3),
                ("box_h", 2), ("cap_a", 2), ("cap_b", 2), ("cap_r", 1), ("hs_n", 2), ("hs_d", 1),
                ("o_cull", 2), ("l_sweep", 2), ("t_grid", 2), ("t_nodes", 2), ("v_local", 2),
                ("w_pose", 3), ("w_size", 2), ("vc_local", 2), ("vc_radius", 1))
INT_FIELDS = (("parent", 1), ("prismatic", 1), ("l_joint", 1), ("l_gfirst", 1), ("l_glast", 1),
              ("g_first", 1), ("g_last", 1), ("skip", 2), ("pairs", 2), ("t_meta", 2),
              ("w_kind", 1), ("w_skip", 2), ("v_whole", 1), ("vc_first", 1), ("vc_last", 1),
              ("l_vcfirst", 1), ("l_vclast", 1))

# the modes of `_run`, numpy ints so that numba types them int64 rather than as constants
# (one compilation of `_run` for both)
_STATES, _PIECES = np.int64(0), np.int64(1)
# edges cut into at least this many pieces are probed for a certain collision first
PROBE_PIECES = 8
# edge_check's answer when probes leave states uncertain: this minus their number
UNCERTAIN_PROBES = -10
# m: `_witness` passes an obstacle whose bounding sphere is farther than this beyond a
# link's bounding sphere (which holds the link's points; the margin only guards rounding)
WITNESS_MARGIN = 1e-3


def pack(arrays: dict) -> tuple[np.ndarray, np.ndarray]:
    """(floats, ints): the arrays named in FLOAT_FIELDS and INT_FIELDS, flattened in that
    order; ints starts with a header of (offset, n0, n1, n2) per field."""
    fields = [(name, ndim, np.float64) for name, ndim in FLOAT_FIELDS] + \
             [(name, ndim, np.int64) for name, ndim in INT_FIELDS]
    header = np.zeros((len(fields), 4), dtype=np.int64)
    data = {np.float64: [], np.int64: []}
    used = {np.float64: 0, np.int64: header.size}
    for k, (name, ndim, dtype) in enumerate(fields):
        a = np.ascontiguousarray(arrays[name], dtype=dtype)
        if a.ndim != ndim:
            raise ValueError(f"packed field {name} must have {ndim} dimensions, not {a.ndim}")
        header[k] = (used[dtype], *a.shape, *(1,) * (3 - ndim))
        data[dtype].append(a.ravel())
        used[dtype] += a.size
    floats = np.concatenate([np.zeros(0)] + data[np.float64])
    ints = np.concatenate([header.ravel()] + data[np.int64])
    return floats, ints


# where each field lives: its row of pack's header, its dimensions, and whether it is an int field
_FIELD_LAYOUT = {name: (k, ndim, k >= len(FLOAT_FIELDS))
                 for k, (name, ndim) in enumerate(FLOAT_FIELDS + INT_FIELDS)}


@intrinsic(prefer_literal=True)
def _fields(typingctx, floats, ints, names):
    """Views of the packed model's fields `names` (one string constant, space-separated),
    as a tuple in that order: C-contiguous arrays in their packed shapes, sharing the data
    of floats (float fields) or ints (int fields), borrowed as zenplan.borrowed's are (no
    owner: the caller holds floats and ints for the kernel's call).

    An intrinsic so that a field costs a few loads from the header and no call: numba
    compiles an ordinary accessor once per constant field index, and `reshape` brings in
    its shape checks and their error formatting."""
    from numba import types
    from numba.core.imputils import impl_ret_borrowed
    from numba.np.arrayobj import make_array, populate_array

    if not isinstance(names, types.StringLiteral):
        return None
    layout = [_FIELD_LAYOUT[name] for name in names.literal_value.split()]
    views = [types.Array(ints.dtype if is_int else floats.dtype, ndim, "C")
             for _, ndim, is_int in layout]
    signature = types.Tuple(views)(floats, ints, names)

    def codegen(context, builder, signature, args):
        floats_type, ints_type, _ = signature.args
        packed = {False: make_array(floats_type)(context, builder, args[0]),
                  True: make_array(ints_type)(context, builder, args[1])}
        intp = context.get_value_type(types.intp)
        out = []
        for (k, ndim, is_int), view_type in zip(layout, views):
            source = packed[is_int]
            # header row k of ints: offset, then the shape
            row = [builder.load(builder.gep(packed[True].data, [intp(4 * k + i)]))
                   for i in range(1 + ndim)]
            shape = row[1:]
            itemsize = context.get_abi_sizeof(context.get_data_type(view_type.dtype))
            strides = [intp(itemsize)]
            for n in reversed(shape[1:]):
                strides.insert(0, builder.mul(strides[0], n))
            view = make_array(view_type)(context, builder)
            populate_array(view, data=builder.gep(source.data, [row[0]]), shape=shape,
                           strides=strides, itemsize=itemsize, meminfo=None)
            out.append(view._getvalue())
        tuple_value = context.make_tuple(builder, signature.return_type, out)
        return impl_ret_borrowed(context, builder, signature.return_type, tuple_value)

    return signature, codegen


@_inlined
def _joint_transforms(q, parent, placement, axis, prismatic, out):
    """out[j] (3, 4) = pose of joint j's frame in the world at q (out[0]: identity)."""
    for i in range(3):
        for k in range(4):
            out[0, i, k] = 1.0 if i == k else 0.0
    for j in range(1, parent.shape[0]):
        A, P, X = out[parent[j]], placement[j], out[j]
        for i in range(3):       # X = A @ P
            a0, a1, a2 = A[i, 0], A[i, 1], A[i, 2]
            for k in range(4):
                X[i, k] = a0 * P[0, k] + a1 * P[1, k] + a2 * P[2, k]
            X[i, 3] += A[i, 3]
        x = q[j - 1]
        ax, ay, az = axis[j, 0], axis[j, 1], axis[j, 2]
        if prismatic[j]:
            for i in range(3):
                X[i, 3] += (X[i, 0] * ax + X[i, 1] * ay + X[i, 2] * az) * x
        elif ax == 0.0 and ay == 0.0:      # about +-z: mixes the first two columns
            c, s = np.cos(x), np.sin(x) * az
            for i in range(3):
                x0, x1 = X[i, 0], X[i, 1]
                X[i, 0] = c * x0 + s * x1
                X[i, 1] = c * x1 - s * x0
        else:                              # X[:, :3] = X[:, :3] @ R(axis, x), Rodrigues
            c, s = np.cos(x), np.sin(x)
            t = 1.0 - c
            r00, r01, r02 = c + ax * ax * t, ax * ay * t - az * s, ax * az * t + ay * s
            r10, r11, r12 = ay * ax * t + az * s, c + ay * ay * t, ay * az * t - ax * s
            r20, r21, r22 = az * ax * t - ay * s, az * ay * t + ax * s, c + az * az * t
            for i in range(3):
                x0, x1, x2 = X[i, 0], X[i, 1], X[i, 2]
                X[i, 0] = x0 * r00 + x1 * r10 + x2 * r20
                X[i, 1] = x0 * r01 + x1 * r11 + x2 * r21
                X[i, 2] = x0 * r02 + x1 * r12 + x2 * r22


@_inlined
def _box_distance(p, center, rot, half):
    """Distance from point p to an oriented box (0 inside)."""
    d2 = 0.0
    for k in range(3):
        v = (p[0] - center[0]) * rot[0, k] + (p[1] - center[1]) * rot[1, k] + (p[2] - center[2]) * rot[2, k]
        e = abs(v) - half[k]
        if e > 0:
            d2 += e * e
    return np.sqrt(d2)


@_inlined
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


@_inlined
def _dist(a, b):
    return np.sqrt((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2 + (a[2] - b[2]) ** 2)


@_inlined
def _apart(a, b, r):
    """|a - b| > r, for r >= 0 (no square root)."""
    d0, d1, d2 = a[0] - b[0], a[1] - b[1], a[2] - b[2]
    return d0 * d0 + d1 * d1 + d2 * d2 > r * r


@_inlined
def _clears(a, b, grown, ra, rb, coherent, near):
    """(apart, near): whether the spheres at a and b are farther apart than grown (their
    grown radii's sum), and near lowered to their gap |a - b| - ra - rb when they are, the
    gap an edge's pieces carry (computed only when coherent; else the square root is
    spared)."""
    if coherent:
        d = _dist(a, b)
        if d > grown:
            return True, min(near, d - ra - rb)
        return False, near
    return _apart(a, b, grown), near


@_inlined
def _place(T, j, local, out):
    x, y, z = local[0], local[1], local[2]
    for k in range(3):
        out[k] = T[j, k, 0] * x + T[j, k, 1] * y + T[j, k, 2] * z + T[j, k, 3]


@_inlined
def _in_frame(P, p):
    """The point p (world) in the frame of pose P (3, 4), as (a, b, c)."""
    x0, x1, x2 = p[0] - P[0, 3], p[1] - P[1, 3], p[2] - P[2, 3]
    return (x0 * P[0, 0] + x1 * P[1, 0] + x2 * P[2, 0], x0 * P[0, 1] + x1 * P[1, 1] + x2 * P[2, 1],
            x0 * P[0, 2] + x1 * P[1, 2] + x2 * P[2, 2])


@_inlined
def _witness(T, row, floats, ints, center, A):
    """True if, at the state of joint transforms T, a surface point of a link flagged in
    row lies strictly inside an obstacle: a certain collision (the link's surface crosses
    the obstacle's), found without the exact layer. Witness points (v_local, in the joint
    frames, link l's in its clusters vc_*) and obstacles (FCL's padded shapes exactly,
    w_pose (O, 3, 4) world poses): w_kind 0 box (w_size half extents), 1 sphere (radius),
    2 cylinder (radius, half length), 3 capsule (radius, half length), 4 halfspace
    (normal w_pose[:, 2], inside where n.p < w_size[0]); w_skip (L, O) pairs never checked.

    Obstacle by obstacle: one whose bounding sphere the link's (l_local, l_radius; its
    points lie within) stays apart from (by WITNESS_MARGIN) holds none of its points and is
    passed; another is brought into the link's joint frame once, so that a point costs one
    affine map (the points are not placed in the world), and the link's points are tested
    cluster by cluster (vc_*), a cluster whose sphere holds no point inside the obstacle
    passed whole: its centre farther than its radius from the (shrunk) obstacle. center (3,)
    and A (3, 4): scratch."""
    l_joint, l_local, l_radius = _fields(floats, ints, "l_joint l_local l_radius")
    v_local, w_pose, w_size, w_kind, w_skip = _fields(
        floats, ints, "v_local w_pose w_size w_kind w_skip")
    vc_local, vc_radius, vc_first, vc_last, l_vcfirst, l_vclast = _fields(
        floats, ints, "vc_local vc_radius vc_first vc_last l_vcfirst l_vclast")
    inside = 1e-9
    for l in range(l_vcfirst.shape[0]):
        if not row[l]:
            continue
        j = l_joint[l]
        _place(T, j, l_local[l], center)
        reach = l_radius[l] + WITNESS_MARGIN
        for o in range(w_kind.shape[0]):
            if w_skip[l, o]:
                continue
            P, s, kind = w_pose[o], w_size[o], w_kind[o]
            if kind == 4:
                # n in the joint frame: n.p = m.v + n.t
                n0, n1, n2 = P[0, 2], P[1, 2], P[2, 2]
                if center[0] * n0 + center[1] * n1 + center[2] * n2 - s[0] > reach:
                    continue
                m0 = T[j, 0, 0] * n0 + T[j, 1, 0] * n1 + T[j, 2, 0] * n2
                m1 = T[j, 0, 1] * n0 + T[j, 1, 1] * n1 + T[j, 2, 1] * n2
                m2 = T[j, 0, 2] * n0 + T[j, 1, 2] * n1 + T[j, 2, 2] * n2
                level = s[0] - inside - (T[j, 0, 3] * n0 + T[j, 1, 3] * n1 + T[j, 2, 3] * n2)
                for k in range(l_vcfirst[l], l_vclast[l]):
                    # m is a unit vector: the cluster's points are no lower than its centre
                    # less its radius
                    if (m0 * vc_local[k, 0] + m1 * vc_local[k, 1] + m2 * vc_local[k, 2]
                            - vc_radius[k] >= level):
                        continue
                    for v in range(vc_first[k], vc_last[k]):
                        if m0 * v_local[v, 0] + m1 * v_local[v, 1] + m2 * v_local[v, 2] < level:
                            return True
                continue
            if kind == 0:
                bound = np.sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2])
            elif kind == 1:
                bound = s[0]
            elif kind == 2:
                bound = np.sqrt(s[0] * s[0] + s[1] * s[1])
            else:
                bound = s[0] + s[1]
            if _apart(center, P[:, 3], reach + bound):
                continue
            # the joint frame in the obstacle's: a = A v + b, A = R_o^T R_j, b = R_o^T (t_j - t_o)
            for r in range(3):
                for k in range(3):
                    A[r, k] = P[0, r] * T[j, 0, k] + P[1, r] * T[j, 1, k] + P[2, r] * T[j, 2, k]
                A[r, 3] = (P[0, r] * (T[j, 0, 3] - P[0, 3]) + P[1, r] * (T[j, 1, 3] - P[1, 3])
                           + P[2, r] * (T[j, 2, 3] - P[2, 3]))
            for k in range(l_vcfirst[l], l_vclast[l]):
                x, y, z = vc_local[k, 0], vc_local[k, 1], vc_local[k, 2]
                a = A[0, 0] * x + A[0, 1] * y + A[0, 2] * z + A[0, 3]
                b = A[1, 0] * x + A[1, 1] * y + A[1, 2] * z + A[1, 3]
                c = A[2, 0] * x + A[2, 1] * y + A[2, 2] * z + A[2, 3]
                r = vc_radius[k]
                if kind == 0:          # the centre's distance to the box, squared
                    e0, e1 = max(abs(a) - s[0], 0.0), max(abs(b) - s[1], 0.0)
                    e2 = max(abs(c) - s[2], 0.0)
                    if e0 * e0 + e1 * e1 + e2 * e2 > r * r:
                        continue
                elif kind == 1:
                    if a * a + b * b + c * c > (s[0] + r) ** 2:
                        continue
                elif kind == 2:
                    if abs(c) > s[1] + r or a * a + b * b > (s[0] + r) ** 2:
                        continue
                else:
                    e = max(abs(c) - s[1], 0.0)
                    if a * a + b * b + e * e > (s[0] + r) ** 2:
                        continue
                for v in range(vc_first[k], vc_last[k]):
                    x, y, z = v_local[v, 0], v_local[v, 1], v_local[v, 2]
                    a = A[0, 0] * x + A[0, 1] * y + A[0, 2] * z + A[0, 3]
                    b = A[1, 0] * x + A[1, 1] * y + A[1, 2] * z + A[1, 3]
                    c = A[2, 0] * x + A[2, 1] * y + A[2, 2] * z + A[2, 3]
                    if kind == 0:
                        hit = (abs(a) < s[0] - inside and abs(b) < s[1] - inside
                               and abs(c) < s[2] - inside)
                    elif kind == 1:
                        hit = a * a + b * b + c * c < (s[0] - inside) ** 2
                    elif kind == 2:
                        hit = abs(c) < s[1] - inside and a * a + b * b < (s[0] - inside) ** 2
                    else:
                        e = max(abs(c) - s[1], 0.0)
                        hit = a * a + b * b + e * e < (s[0] - inside) ** 2
                    if hit:
                        return True
    return False


@_inlined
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


@_inlined
def _table_clearance(q, meta, grid, nodes):
    """Lower bound from a pair's clearance table at q: on the clearance of the pair's spheres
    (`pair_table`) or of its geometries (a table from convex pieces, pieces.pair_table), so
    on the distance of its geometries either way; -inf when q is outside the table's range."""
    j1, n1, j2, n2 = meta[1], meta[2], meta[3], meta[4]
    u1 = _nearest_node(q[j1 - 1], grid[0], grid[1], grid[2], n1, meta[6])
    if u1 == _OUTSIDE:
        return -np.inf
    d1 = abs(q[j1 - 1] - (grid[0] + u1 * grid[1]))
    u2, d2 = 0, 0.0
    if j2 > 0:
        u2 = _nearest_node(q[j2 - 1], grid[3], grid[4], grid[5], n2, meta[7])
        if u2 == _OUTSIDE:
            return -np.inf
        d2 = abs(q[j2 - 1] - (grid[3] + u2 * grid[4]))
    k = meta[5] + (u1 % n1) * n2 + u2 % n2
    return nodes[k, 0] - d1 * nodes[k, 1] - d2 * nodes[k, 2]


_OUTSIDE = -(2 ** 62)
"""_nearest_node's answer for a value outside a table's range."""


@_inlined
def _nearest_node(x, first, spacing, half, n, periodic):
    """The table node nearest x along one joint (nodes first + i spacing, i < n), as its
    unwrapped index u (the node's angle is first + u spacing; its row is u mod n): for a
    periodic joint (a revolute one whose range spans a full turn: n spacing = 2 pi, the
    table covering one turn, as the pair's relative pose does) any integer, else within
    0..n-1; _OUTSIDE when x is farther than `half` from a node (NaN too)."""
    if not abs(x) < np.inf:
        return _OUTSIDE
    u = int(np.floor((x - first) / spacing + 0.5))
    if not periodic:
        u = min(max(u, 0), n - 1)
        if not abs(x - (first + u * spacing)) <= half:
            return _OUTSIDE
    return u


@_inlined
def _table_walk(qa, qb, lo, hi, meta, grid, nodes):
    """How far from lo towards hi (edge parameter of the straight motion qa -> qb) a pair's
    clearance table (`_table_clearance`) proves the pair apart: hi when it does all the way,
    else where the first cell whose bound is not positive begins (lo: none), or where the
    line leaves the table's range.

    The line crosses the table's cells (the points nearest one node); within a cell the
    bound is the node's clearance less each joint's distance from the node times its slope,
    a loss convex in the edge parameter, so the bound's least value on the line's stretch
    through the cell is at one of the stretch's ends. A walk of a few dozen cells costs
    what one sphere test of the pair does, and proves a whole stretch along which a pair
    close by design (within the spheres' growth) would go to the exact layer piece by piece."""
    j1, n1, j2, n2 = meta[1], meta[2], meta[3], meta[4]
    x1, v1 = qa[j1 - 1], qb[j1 - 1] - qa[j1 - 1]
    x2, v2 = 0.0, 0.0
    if j2 > 0:
        x2, v2 = qa[j2 - 1], qb[j2 - 1] - qa[j2 - 1]
    i1 = _nearest_node(x1 + lo * v1, grid[0], grid[1], grid[2], n1, meta[6])
    i2 = _nearest_node(x2 + lo * v2, grid[3], grid[4], grid[5], n2, meta[7]) if j2 > 0 else 0
    if i1 == _OUTSIDE or i2 == _OUTSIDE:
        return lo
    s = lo
    while True:
        c1, c2 = grid[0] + i1 * grid[1], grid[3] + i2 * grid[4]
        t1 = t2 = np.inf                  # where the line leaves the cell along each joint
        if v1 > 0:
            t1 = (c1 + grid[2] - x1) / v1
        elif v1 < 0:
            t1 = (c1 - grid[2] - x1) / v1
        if j2 > 0 and v2 > 0:
            t2 = (c2 + grid[5] - x2) / v2
        elif j2 > 0 and v2 < 0:
            t2 = (c2 - grid[5] - x2) / v2
        t = min(hi, t1, t2)
        k = meta[5] + (i1 % n1) * n2 + i2 % n2
        worst = 0.0
        for u in (s, t):
            loss = abs(x1 + u * v1 - c1) * nodes[k, 1]
            if j2 > 0:
                loss += abs(x2 + u * v2 - c2) * nodes[k, 2]
            worst = max(worst, loss)
        if not nodes[k, 0] - worst > 0.0:
            return s
        if t >= hi:
            return hi
        if t1 <= t:
            i1 += 1 if v1 > 0 else -1
        if t2 <= t:
            i2 += 1 if v2 > 0 else -1
        if (not meta[6] and not 0 <= i1 < n1) or (j2 > 0 and not meta[7] and not 0 <= i2 < n2):
            return t
        s = t


@_inlined
def _group_growth(g, dq, sweep, g_below):
    """g_below[g, c]: a bound on how far any point of group g moves per unit of edge
    parameter through the joints deeper than c (column 0: every joint), dq = |qb - qa|."""
    acc = 0.0
    for j in range(sweep.shape[1] - 1, 0, -1):
        g_below[g, j] = acc
        acc += dq[j - 1] * sweep[g, j]
    g_below[g, 0] = acc


@_inlined
def _growth_once(g, dq, sweep, g_below, ready):
    """_group_growth of group g, computed once per piece (ready[g] marks it)."""
    if not ready[g]:
        ready[g] = True
        _group_growth(g, dq, sweep, g_below)


@_inlined
def _place_once(T, j, first, last, local, out, stamp, k, state):
    """out[first:last] = world points of local[first:last] on joint j, computed once per
    state (stamp[k] marks it): the groups of a link, or the spheres of a group."""
    if stamp[k] != state:
        stamp[k] = state
        for i in range(first, last):
            _place(T, j, local[i], out[i])


@_inlined
def _abs_difference(a, b):
    """np.abs(b - a) of two 1-D arrays, as a loop (numba's array expressions compile slowly)."""
    out = np.empty(a.shape[0])
    for k in range(a.shape[0]):
        out[k] = abs(b[k] - a[k])
    return out


@_inlined
def _any(row):
    """row.any() of a 1-D array."""
    for k in range(row.shape[0]):
        if row[k]:
            return True
    return False


@register_jitable
def _stable_order(x):
    """np.argsort(x, kind="mergesort") of a 1-D float array (stable, NaN last): insertion
    sort, linear for the nearly sorted pieces it gets."""
    order = np.empty(x.shape[0], dtype=np.int64)
    for i in range(x.shape[0]):
        a, j = x[i], i
        while j > 0:
            b = x[order[j - 1]]
            if not (a < b or (np.isnan(b) and not np.isnan(a))):
                break
            order[j] = order[j - 1]
            j -= 1
        order[j] = i
    return order


@njit(cache=True)
def _run(mode, Q, qa, qb, piece_s, piece_w, sweep, floats, ints, out, flags, witness):
    """The sphere test over many states, with failure flags (L + P,) per failing state:
    links that may touch the world, pairs that may touch.

    mode _STATES: the states Q (N, dof), spheres not grown; flags[i] for state i.
    mode _PIECES: the pieces (piece_s[i], piece_w[i]) of the straight motion qa -> qb, in
    order: the state at edge parameter s with every sphere grown by w * g_below[g, c], g its
    group (the farthest the group moves within the piece through joints deeper than c; c = 0
    against the world), links likewise by w * l_below[l, c]. A piece the spheres cannot
    clear is written to the next row of out (s, w) with its flags in the same row of flags
    (both with a row for every piece). Returns how many, or -1 at a certain collision
    (`_witness`, when `witness`). One pass per state marks every failure.

    Along an edge, a link (or pair) found clear at s with a gap gamma stays clear over every
    piece (s', w') with |s' - s| + w' < gamma / rate, rate = l_below[l, 0] (l_below[a, c] +
    l_below[b, c] for a pair): from s to any point of that piece its points move by less
    than gamma (l_below bounds the motion of any point of the link per unit of edge
    parameter, in every configuration). gamma is the least gap the test found at s, level by
    level: from the link's bounding sphere to each obstacle it stays apart from, else from
    its groups and spheres (between the pair's bounding spheres, else their groups' and
    spheres', or the pair's table bound), so a link close to an obstacle (a hand in a box)
    keeps its clearance from piece to piece too. A pair with a clearance table carries the
    stretch its table walk proves (`_table_walk`, walked again past where one stopped).
    Such links and pairs are not tested again, and a state none of whose links and pairs
    needs a test is free without kinematics. Each link carries the gap to each obstacle
    likewise, so a link tested again because one obstacle is near skips the obstacles whose
    own gap still holds; the link's own stretch is the least of theirs.

    A link's sphere found touching an obstacle (a pair's two spheres found touching) is
    tested first at the next state, where it usually touches again: the same flag, without
    the search for it (a link near contact along a stretch of an edge, a wrist folded over
    the forearm). The flags are those of the full test: a touching sphere lies within its
    group and link, so no test the search would make first could have cleared them, and an
    obstacle whose gap holds over the piece is not asked. Kernel time on the recorded Panda
    and UR5 planning calls 0.97x and 0.87x, their pieces and flags unchanged.

    The one compiled function holding the sphere test: called from Python (states_flags)
    and linked into state_check and edge_check, each call with the same argument types
    (`_STATES`, `_PIECES`, np.bool_ for witness) so that it compiles once.
    """
    parent, placement, axis, prismatic = _fields(floats, ints, "parent placement axis prismatic")
    l_joint, l_local, l_radius, l_gfirst, l_glast = _fields(
        floats, ints, "l_joint l_local l_radius l_gfirst l_glast")
    g_local, g_radius, g_first, g_last = _fields(floats, ints, "g_local g_radius g_first g_last")
    s_local, s_radius, l_sweep = _fields(floats, ints, "s_local s_radius l_sweep")
    box_c, box_r, box_h, cap_a, cap_b, cap_r, hs_n, hs_d, o_cull, skip = _fields(
        floats, ints, "box_c box_r box_h cap_a cap_b cap_r hs_n hs_d o_cull skip")
    pairs, t_meta, t_grid, t_nodes = _fields(floats, ints, "pairs t_meta t_grid t_nodes")
    J, L, G, S, P = parent.shape[0], l_joint.shape[0], g_first.shape[0], s_local.shape[0], pairs.shape[0]
    B, C = box_c.shape[0], cap_a.shape[0]
    O = B + C + hs_n.shape[0]
    coherent = mode == _PIECES
    Q, qa, qb, piece_s, piece_w, sweep, out, flags = borrowed(
        (Q, qa, qb, piece_s, piece_w, sweep, out, flags))
    # growth per unit of edge parameter: l_below as g_below (_group_growth) with the links'
    # sweep bounds, g_below computed for a group when a test first needs it (gready)
    g_below, l_below = np.zeros((G, J)), np.zeros((L, J))
    gready = np.zeros(G, dtype=np.bool_)
    if not coherent:
        gready[:] = True
    dq = _abs_difference(qa, qb)
    if coherent:
        for l in range(L):
            _group_growth(l, dq, l_sweep, l_below)
    # where each link (then each pair) was last found clear, and how far that holds
    # (|s - since| + w < reach)
    since, reach = np.zeros(L + P), np.empty(L + P)
    reach[:] = -1.0
    # the same for each link and obstacle along an edge: a link tested again (near one
    # obstacle) skips the obstacles whose own gap still holds (no rows for lone states)
    rows = L if coherent else 0
    since_o, reach_o = np.zeros((rows, O)), np.full((rows, O), -1.0)
    rate, held = np.empty(L + P), np.zeros(L + P, dtype=np.bool_)
    # pairs with a table: the edge parameter from which their next table walk may begin
    walk_from = np.full(P, -np.inf)
    for l in range(L):
        rate[l] = l_below[l, 0]
    for p in range(P):
        rate[L + p] = l_below[pairs[p, 0], pairs[p, 2]] + l_below[pairs[p, 1], pairs[p, 2]]
    T = np.empty((J, 3, 4))
    lcenters, gcenters, centers = np.empty((L, 3)), np.empty((G, 3)), np.empty((S, 3))
    # centres computed at the current state: groups of link l (lstamp[l]), spheres of group g
    lstamp, gstamp = np.zeros(L, dtype=np.int64), np.zeros(G, dtype=np.int64)
    qbuf = np.empty(qa.shape[0])
    # what last touched (-1: nothing; see the docstring): row l (obstacle, group, sphere) of
    # link l, row L + p (group a, sphere a, group b, sphere b) of pair p
    touched = np.full((L + P, 4), -1)
    center, A = np.empty(3), np.empty((3, 4))           # _witness's scratch
    # the loop works on borrowed views (no reference counting); these stay alive until
    # the one return, after it (`keep_alive`)
    owned = (g_below, l_below, gready, dq, since, reach, since_o, reach_o, rate, held,
             walk_from, T, lcenters, gcenters, centers, lstamp, gstamp, qbuf, touched, center, A)
    (g_below, l_below, gready, dq, since, reach, since_o, reach_o, rate, held, walk_from, T,
     lcenters, gcenters, centers, lstamp, gstamp, qbuf, touched, center, A) = borrowed(owned)
    count, s_par = 0, 0.0
    for i in range(Q.shape[0] if mode == _STATES else piece_s.shape[0]):
        state = i + 1           # the stamp of centres computed at this state
        if mode == _STATES:
            q, w, row = Q[i], 0.0, flags[i]
        else:
            s_par, w = piece_s[i], piece_w[i]
            q, row = qbuf, flags[count]
        row[:] = 0
        needed = False
        for k in range(L + P):
            held[k] = abs(s_par - since[k]) + w < reach[k]
            needed |= not held[k]
        if not needed:
            continue
        if mode == _PIECES:
            for k in range(qbuf.shape[0]):
                qbuf[k] = qa[k] + s_par * (qb[k] - qa[k])
        _joint_transforms(q, parent, placement, axis, prismatic, T)
        for l in range(L):
            _place(T, l_joint[l], l_local[l], lcenters[l])
        free = True
        for l in range(L):
            if held[l]:
                continue
            lc = lcenters[l]
            lr = l_radius[l] + w * l_below[l, 0]
            touch = False
            # the sphere that touched last, unless its obstacle's gap holds (then the loop
            # below would not test it)
            o = touched[l, 0]
            if o >= 0 and not (coherent and _gap_left(since_o, reach_o, l, o, s_par) > w):
                g, sp = touched[l, 1], touched[l, 2]
                _place_once(T, l_joint[l], g_first[g], g_last[g], s_local, centers, gstamp,
                            g, state)
                _growth_once(g, dq, sweep, g_below, gready)
                if (_obstacle_gap(centers[sp], o, B, C, box_c, box_r, box_h, cap_a, cap_b,
                                  cap_r, hs_n, hs_d) <= s_radius[sp] + w * g_below[g, 0]):
                    free = False
                    row[l] = 1
                    continue
                touched[l, 0] = -1
            # how far the link's clearance holds: the least over its obstacles of how far
            # theirs does (one tested here from its gap, one held from where it was tested)
            holds = np.inf
            for o in range(O):
                if skip[l, o]:
                    continue
                if coherent:
                    left = _gap_left(since_o, reach_o, l, o, s_par)
                    if left > w:                    # o's gap holds over this piece
                        holds = min(holds, left)
                        continue
                if _apart(lc, o_cull[o], lr + o_cull[o, 3]):
                    if coherent:
                        gap = _dist(lc, o_cull[o]) - o_cull[o, 3] - l_radius[l]
                        holds = min(holds, _held(since_o, reach_o, l, o, s_par, gap, rate[l]))
                    continue
                d = _obstacle_gap(lc, o, B, C, box_c, box_r, box_h, cap_a, cap_b, cap_r, hs_n, hs_d)
                if d > lr:
                    if coherent:
                        gap = d - l_radius[l]
                        holds = min(holds, _held(since_o, reach_o, l, o, s_par, gap, rate[l]))
                    continue
                # the link's gap to o from the groups and spheres that clear it
                near = np.inf
                _place_once(T, l_joint[l], l_gfirst[l], l_glast[l], g_local, gcenters, lstamp,
                            l, state)
                for g in range(l_gfirst[l], l_glast[l]):
                    _growth_once(g, dq, sweep, g_below, gready)
                    grow = w * g_below[g, 0]
                    dg = _obstacle_gap(gcenters[g], o, B, C, box_c, box_r, box_h, cap_a, cap_b,
                                       cap_r, hs_n, hs_d)
                    if dg > g_radius[g] + grow:
                        near = min(near, dg - g_radius[g])
                        continue
                    _place_once(T, l_joint[l], g_first[g], g_last[g], s_local, centers, gstamp,
                                g, state)
                    for s in range(g_first[g], g_last[g]):
                        ds = _obstacle_gap(centers[s], o, B, C, box_c, box_r, box_h, cap_a,
                                           cap_b, cap_r, hs_n, hs_d)
                        if ds <= s_radius[s] + grow:
                            touch = True
                            touched[l, 0], touched[l, 1], touched[l, 2] = o, g, s
                            break
                        near = min(near, ds - s_radius[s])
                    if touch:
                        break
                if touch:
                    break
                if coherent:
                    gap = max(near, d - l_radius[l])
                    holds = min(holds, _held(since_o, reach_o, l, o, s_par, gap, rate[l]))
            if touch:
                free = False
                row[l] = 1
            elif coherent:
                since[l], reach[l] = s_par, holds
        # a piece to be written out with a link touching the world: a certain collision
        # there ends the edge before its pairs are tested. The witness reads only link
        # flags, so this is the one place it can find one: a piece written out with
        # none (only pairs failing) has none to find
        if (witness and not free
                and _witness(T, row, floats, ints, center, A)):
            count = -1
            break
        for p in range(P):
            if held[L + p]:
                continue
            la, lb, c = pairs[p, 0], pairs[p, 1], pairs[p, 2]
            grow_a, grow_b = w * l_below[la, c], w * l_below[lb, c]
            reach_b = l_radius[lb] + grow_b
            if _apart(lcenters[la], lcenters[lb], l_radius[la] + grow_a + reach_b):
                if coherent:
                    since[L + p] = s_par
                    reach[L + p] = _reach(_dist(lcenters[la], lcenters[lb]) - l_radius[la]
                                          - l_radius[lb], rate[L + p])
                continue
            if t_meta[p, 0] and coherent and s_par - w >= walk_from[p]:
                # the stretch ahead the table proves (see _table_walk), past the
                # edge's end by a piece (a piece is held strictly within a stretch)
                lo = s_par - w
                r = _table_walk(qa, qb, lo, 1.0 + 2 * w, t_meta[p], t_grid[p], t_nodes)
                walk_from[p] = r if r > lo else s_par + w
                if r > lo:
                    since[L + p], reach[L + p] = (lo + r) / 2, (r - lo) / 2
                    if r >= s_par + w:
                        continue
            pgap = -np.inf
            if t_meta[p, 0]:
                bound = _table_clearance(q, t_meta[p], t_grid[p], t_nodes)
                if bound > grow_a + grow_b:
                    if coherent:
                        since[L + p], reach[L + p] = s_par, _reach(bound, rate[L + p])
                    continue
                pgap = bound
            last = touched[L + p]
            if last[0] >= 0:       # the sphere pair that touched last
                ga, sa, gb, sb = last[0], last[1], last[2], last[3]
                _place_once(T, l_joint[la], g_first[ga], g_last[ga], s_local, centers, gstamp,
                            ga, state)
                _place_once(T, l_joint[lb], g_first[gb], g_last[gb], s_local, centers, gstamp,
                            gb, state)
                _growth_once(ga, dq, sweep, g_below, gready)
                _growth_once(gb, dq, sweep, g_below, gready)
                wa, wb = w * g_below[ga, c], w * g_below[gb, c]     # as the search grows them
                apart, _ = _clears(centers[sa], centers[sb], s_radius[sa] + wa + s_radius[sb] + wb,
                                   0.0, 0.0, coherent, np.inf)
                if not apart:
                    free = False
                    row[L + p] = 1
                    continue
                last[0] = -1
            for l in (la, lb):
                _place_once(T, l_joint[l], l_gfirst[l], l_glast[l], g_local, gcenters,
                            lstamp, l, state)
            touch = False
            near = np.inf
            for ga in range(l_gfirst[la], l_glast[la]):
                _growth_once(ga, dq, sweep, g_below, gready)
                wa = w * g_below[ga, c]
                rga = g_radius[ga] + wa
                apart, near = _clears(gcenters[ga], lcenters[lb], rga + reach_b,
                                      g_radius[ga], l_radius[lb], coherent, near)
                if apart:
                    continue
                for gb in range(l_gfirst[lb], l_glast[lb]):
                    _growth_once(gb, dq, sweep, g_below, gready)
                    wb = w * g_below[gb, c]
                    rgb = g_radius[gb] + wb
                    apart, near = _clears(gcenters[ga], gcenters[gb], rga + rgb,
                                          g_radius[ga], g_radius[gb], coherent, near)
                    if apart:
                        continue
                    _place_once(T, l_joint[la], g_first[ga], g_last[ga], s_local, centers,
                                gstamp, ga, state)
                    _place_once(T, l_joint[lb], g_first[gb], g_last[gb], s_local, centers,
                                gstamp, gb, state)
                    for sa in range(g_first[ga], g_last[ga]):
                        ra = s_radius[sa] + wa
                        apart, near = _clears(centers[sa], gcenters[gb], ra + rgb,
                                              s_radius[sa], g_radius[gb], coherent, near)
                        if apart:
                            continue
                        for sb in range(g_first[gb], g_last[gb]):
                            apart, near = _clears(centers[sa], centers[sb],
                                                  ra + s_radius[sb] + wb, s_radius[sa],
                                                  s_radius[sb], coherent, near)
                            if not apart:
                                touch = True
                                touched[L + p, 0], touched[L + p, 1] = ga, sa
                                touched[L + p, 2], touched[L + p, 3] = gb, sb
                                break
                        if touch:
                            break
                    if touch:
                        break
                if touch:
                    break
            if not touch and coherent:
                since[L + p], reach[L + p] = s_par, _reach(max(near, pgap), rate[L + p])
            if touch:
                free = False
                row[L + p] = 1
        if free or mode == _STATES:
            continue
        out[count, 0] = s_par
        out[count, 1] = w
        count += 1
    keep_alive(owned)
    return count


@_inlined
def _reach(gap, rate):
    """How far (edge parameter) a gap (m) holds when points move at most `rate` m per unit."""
    if not gap > 0:
        return -1.0
    return gap / rate if rate > 0 else np.inf


@_inlined
def _gap_left(since, reach, l, o, s):
    """How far past edge parameter s the gap of link l to obstacle o noted last still holds
    (> the piece's half width: the piece is clear of o)."""
    return reach[l, o] - abs(s - since[l, o])


@_inlined
def _held(since, reach, l, o, s, gap, rate):
    """Note link l's gap (m) to obstacle o found at edge parameter s; how far it holds."""
    since[l, o], reach[l, o] = s, _reach(gap, rate)
    return reach[l, o]


def states_flags(Q, floats, ints, flags):
    """flags[i] (L + P,) for each state Q[i] (N, dof): links that may touch the world, pairs
    that may touch (all zero: certainly free). Spheres are not grown.

    Python around `_run`: a kernel of its own would compile `_run` into it once more."""
    none = np.empty(0)
    _run(_STATES, Q, none, none, none, none, np.zeros((0, 0)), floats, ints, np.empty((0, 2)),
         flags, False)


@njit(cache=True)
def edge_check(qa, qb, lower, upper, resolution, probe, sweep, floats, ints, out, out_flags):
    """The sphere pass over the straight motion qa -> qb, in one call.

    The edge is cut into n + 1 pieces centred at s = k / n (edge parameter, 0 at qa) of
    half-width 1 / (2 n), n the fewest making every joint step at most `resolution`. A piece
    is free if the state at its centre is free with every sphere grown by the farthest its
    points can move within the piece (sum over joints of the step times the sphere's sweep
    bound), links and pairs still clear by the gaps found at earlier pieces aside (`_run`).
    Writes the pieces it cannot clear to out (rows s, w) with their failure flags
    and returns how many (0: the edge is free); -1 when an end is outside the limits,
    -2 when out has fewer than n + 1 rows and -3 at a certain collision (`_witness`, at a
    few probe states first when `probe`, then at the pieces in order).
    UNCERTAIN_PROBES - m when m probes leave their states uncertain, before the scan: their
    rows (s, 0) in out[:m], qb's first, and flags in out_flags[:m]. A colliding edge
    usually collides at its new end or at a probe, and exact checks there (then a call
    without probes) are cheaper than the scan of a long edge.
    """
    max_dq = 0.0
    for k in range(qa.shape[0]):
        if not (lower[k] <= qa[k] <= upper[k] and lower[k] <= qb[k] <= upper[k]):
            return -1
        max_dq = max(max_dq, abs(qb[k] - qa[k]))
    n = max(int(np.ceil(max_dq / resolution)), 1)
    if n + 1 > out.shape[0]:
        return -2
    # probes on longer edges: the states at s = 1/2, 1, 1/4, 3/4 alone (pieces of no
    # width), for a certain collision before the scan; in clutter they find most colliding
    # edges' collisions
    if probe and n >= PROBE_PIECES:
        probe_s = np.array([0.5, 1.0, 0.25, 0.75])
        left, left_flags = np.empty((4, 2)), np.empty((4, out_flags.shape[1]), dtype=np.uint8)
        count = _run(_PIECES, np.empty((0, 0)), qa, qb, probe_s, np.zeros(4), sweep, floats,
                     ints, left, left_flags, np.bool_(True))
        if count < 0:
            return -3
        if count > 0:
            m = 0
            for first in (True, False):            # qb's row first
                for i in range(count):
                    if (left[i, 0] == 1.0) == first:
                        out[m, 0], out[m, 1] = left[i, 0], 0.0
                        for k in range(out_flags.shape[1]):
                            out_flags[m, k] = left_flags[i, k]
                        m += 1
            return UNCERTAIN_PROBES - m
    piece_s, piece_w = np.empty(n + 1), np.full(n + 1, 0.5 / n)
    for i in range(n + 1):
        piece_s[i] = i / n
    count = _run(_PIECES, np.empty((0, 0)), qa, qb, piece_s, piece_w, sweep, floats, ints, out,
                 out_flags, np.bool_(True))
    return -3 if count < 0 else count


def unpacked(floats: np.ndarray, ints: np.ndarray, name: str) -> np.ndarray:
    """Packed field `name` (see `pack`) as a view in its shape, from Python (the kernels'
    `_fields` does this in numba)."""
    k, ndim, is_int = _FIELD_LAYOUT[name]
    offset, *shape = (int(x) for x in ints[4 * k: 4 * k + 1 + ndim])
    return (ints if is_int else floats)[offset: offset + int(np.prod(shape))].reshape(shape)


@njit(cache=True)
def merged_runs(pieces, flags):
    """Touching (s, w) pieces merged, in increasing s, into runs (start, end) with the union
    of their flags."""
    order = _stable_order(pieces[:, 0])
    runs = np.empty((pieces.shape[0], 2))
    merged = np.zeros(flags.shape, dtype=np.uint8)
    count = 0
    for i in order:
        s, w = pieces[i, 0], pieces[i, 1]
        if count == 0 or s - w > runs[count - 1, 1] + 1e-12:
            runs[count, 0] = s - w
            count += 1
        runs[count - 1, 1] = s + w
        for k in range(flags.shape[1]):
            merged[count - 1, k] |= flags[i, k]
    return runs[:count], merged[:count]


@njit(cache=True)
def link_motion(q, dq, parent, placement, axis, prismatic, l_joint, l_local, l_radius, carried,
                span):
    """(L, J): how far any point of each link moves, per unit of edge parameter along the
    joint velocity dq (|qb - qa|), anywhere within `span` (edge parameter) of the state q,
    through the joints deeper than c (column c; column 0: every joint).

    Joint j moves a point by at most |dq_j| times its distance to j's axis; that distance is
    measured at q (the link's bounding sphere) plus what the deeper joints can move the
    point within the span (rotation about j and motion above j keep it). carried (L, J)
    uint8: joint j moves link l. span 0 gives the speed bound at q alone.
    """
    J, L = parent.shape[0], l_joint.shape[0]
    T = np.empty((J, 3, 4))
    _joint_transforms(q, parent, placement, axis, prismatic, T)
    out = np.zeros((L, J))
    for l in range(L):
        _motion_row(T, l, dq, span, axis, prismatic, l_joint, l_local, l_radius, carried, out[l])
    return out


@_inlined
def _axis_distance(T, j, axis, x0, x1, x2):
    """Distance from the world point (x0, x1, x2) to the axis of revolute joint j at the
    joint transforms T."""
    a0 = T[j, 0, 0] * axis[j, 0] + T[j, 0, 1] * axis[j, 1] + T[j, 0, 2] * axis[j, 2]
    a1 = T[j, 1, 0] * axis[j, 0] + T[j, 1, 1] * axis[j, 1] + T[j, 1, 2] * axis[j, 2]
    a2 = T[j, 2, 0] * axis[j, 0] + T[j, 2, 1] * axis[j, 1] + T[j, 2, 2] * axis[j, 2]
    v0, v1, v2 = x0 - T[j, 0, 3], x1 - T[j, 1, 3], x2 - T[j, 2, 3]
    along = v0 * a0 + v1 * a1 + v2 * a2
    r0, r1, r2 = v0 - along * a0, v1 - along * a1, v2 - along * a2
    return np.sqrt(r0 * r0 + r1 * r1 + r2 * r2)


@_inlined
def _motion_row(T, l, dq, span, axis, prismatic, l_joint, l_local, l_radius, carried, out):
    """Row l of link_motion at the joint transforms T, into out (J,)."""
    center = np.empty(3)
    _place(T, l_joint[l], l_local[l], center)
    deeper = 0.0
    for j in range(T.shape[0] - 1, 0, -1):
        out[j] = deeper
        if not carried[l, j]:
            continue
        if prismatic[j]:
            reach = 1.0
        else:
            reach = (_axis_distance(T, j, axis, center[0], center[1], center[2]) + l_radius[l]
                     + span * deeper)
        deeper += dq[j - 1] * reach
    out[0] = deeper


@_inlined
def _table_node(q, joints, lo, h, i1, i2):
    """q at node (i1, i2) of a clearance table: joints[m] at lo[m] + i_m h[m] (joints[1] = 0:
    one joint); the other joints as they are."""
    q[joints[0] - 1] = lo[0] + i1 * h[0]
    if joints[1] > 0:
        q[joints[1] - 1] = lo[1] + i2 * h[1]


@njit(cache=True)
def pair_table(floats, ints, p, joints, lo, h, n, rho, lip, cap):
    """The clearance table of checked pair p (links a, b; see `_run`): nodes (n[0] * n[1], 3),
    row i1 * n[1] + i2 for the node x with joints[m] at lo[m] + i_m h[m] (joints[1] = 0: one
    joint, n[1] = 1), the other joints anywhere (they move the pair rigidly): (D, L1, L2).

    Claim: for every q with |q_jm - x_jm| <= rho[m] (m = 1, 2),
    dist(q) >= D - |q_j1 - x_j1| L1 - |q_j2 - x_j2| L2, where dist(q) = min over sphere pairs
    (sa of a, sb of b) of |ca - cb| - ra - rb, the clearance the sphere test sees.

    Proof. lip[s, m] bounds the distance from sphere s's centre to joint m's axis in every
    configuration (0 when joint m does not move s); the pair's relative pose depends only on
    the two joints. Turning joint m by dx moves a point at distance r from its axis by at
    most r |dx| relative to everything that joint does not carry, so along the path from x to
    q the centre difference of pair (sa, sb) changes by at most sum_m |q_jm - x_jm| L_m(sa, sb),
    L_m = lip[sa, m] + lip[sb, m], and so does its clearance d_sasb. With D = min(cap, min
    over pairs of d_sasb(x)) and L_m the maximum of L_m(sa, sb) over the "active" pairs, those
    with d_sasb(x) - sum_m rho[m] L_m(sa, sb) <= D: an inactive pair keeps
    d_sasb(q) > D >= D - ... within the cell; an active one keeps
    d_sasb(q) >= d_sasb(x) - sum_m |q_jm - x_jm| L_m >= D - sum_m |q_jm - x_jm| L_m.
    Group spheres (which contain their spheres) only skip work: a group pair's clearance
    bounds its sphere pairs' from below, and the group maxima of lip bound theirs. D is
    lowered by 1e-9 m for rounding.
    """
    parent, placement, axis, prismatic = _fields(floats, ints, "parent placement axis prismatic")
    l_joint, l_gfirst, l_glast, pairs = _fields(floats, ints, "l_joint l_gfirst l_glast pairs")
    g_local, g_radius, g_first, g_last = _fields(floats, ints, "g_local g_radius g_first g_last")
    s_local, s_radius = _fields(floats, ints, "s_local s_radius")
    la, lb = pairs[p, 0], pairs[p, 1]
    J, G, S = parent.shape[0], g_first.shape[0], s_local.shape[0]
    T = np.empty((J, 3, 4))
    centers, gcenters = np.empty((S, 3)), np.empty((G, 3))
    glip = np.zeros((G, 2))
    for l in (la, lb):
        for g in range(l_gfirst[l], l_glast[l]):
            for s in range(g_first[g], g_last[g]):
                glip[g, 0] = max(glip[g, 0], lip[s, 0])
                glip[g, 1] = max(glip[g, 1], lip[s, 1])
    q = np.zeros(J - 1)
    out = np.empty((n[0] * n[1], 3))
    for i1 in range(n[0]):
        for i2 in range(n[1]):
            _table_node(q, joints, lo, h, i1, i2)
            _joint_transforms(q, parent, placement, axis, prismatic, T)
            for l in (la, lb):
                for g in range(l_gfirst[l], l_glast[l]):
                    _place(T, l_joint[l], g_local[g], gcenters[g])
                    for s in range(g_first[g], g_last[g]):
                        _place(T, l_joint[l], s_local[s], centers[s])
            best = _sphere_gap(la, lb, l_gfirst, l_glast, g_first, g_last, gcenters, g_radius,
                               centers, s_radius, cap) - 1e-9
            L1, L2 = 0.0, 0.0
            for ga in range(l_gfirst[la], l_glast[la]):
                for gb in range(l_gfirst[lb], l_glast[lb]):
                    slack = rho[0] * (glip[ga, 0] + glip[gb, 0]) + rho[1] * (glip[ga, 1] + glip[gb, 1])
                    if _dist(gcenters[ga], gcenters[gb]) - g_radius[ga] - g_radius[gb] - slack > best:
                        continue
                    for sa in range(g_first[ga], g_last[ga]):
                        for sb in range(g_first[gb], g_last[gb]):
                            m1, m2 = lip[sa, 0] + lip[sb, 0], lip[sa, 1] + lip[sb, 1]
                            d = _dist(centers[sa], centers[sb]) - s_radius[sa] - s_radius[sb]
                            if d - rho[0] * m1 - rho[1] * m2 <= best:
                                L1, L2 = max(L1, m1), max(L2, m2)
            k = i1 * n[1] + i2
            out[k, 0], out[k, 1], out[k, 2] = best, L1, L2
    return out


@_inlined
def _sphere_gap(la, lb, l_gfirst, l_glast, g_first, g_last, gcenters, g_radius, centers,
                s_radius, cap):
    """The least gap between a sphere of link la and one of link lb (placed centres), or cap
    when none is below it; groups farther apart than the least so far are skipped."""
    best = cap
    for ga in range(l_gfirst[la], l_glast[la]):
        for gb in range(l_gfirst[lb], l_glast[lb]):
            if _dist(gcenters[ga], gcenters[gb]) - g_radius[ga] - g_radius[gb] >= best:
                continue
            for sa in range(g_first[ga], g_last[ga]):
                for sb in range(g_first[gb], g_last[gb]):
                    best = min(best, _dist(centers[sa], centers[sb]) - s_radius[sa] - s_radius[sb])
    return best


@njit(cache=True)
def table_bounds(Q, floats, ints):
    """(N, P): each checked pair's table bound (`pair_table`) on the clearance of its spheres
    at each state Q[i] (N, dof); -inf for pairs without a table and states outside it."""
    pairs, t_meta, t_grid, t_nodes = _fields(floats, ints, "pairs t_meta t_grid t_nodes")
    out = np.full((Q.shape[0], pairs.shape[0]), -np.inf)
    for i in range(Q.shape[0]):
        for p in range(pairs.shape[0]):
            if t_meta[p, 0]:
                out[i, p] = _table_clearance(Q[i], t_meta[p], t_grid[p], t_nodes)
    return out



@njit(cache=True)
def first_witness(Q, flags, floats, ints):
    """Index of the first state Q[i] (N, dof) with a certain collision (`_witness`) of a
    link its flags row (L + P,) marks, or -1."""
    parent, placement, axis, prismatic = _fields(floats, ints, "parent placement axis prismatic")
    T, center, A = np.empty((parent.shape[0], 3, 4)), np.empty(3), np.empty((3, 4))
    for i in range(Q.shape[0]):
        _joint_transforms(Q[i], parent, placement, axis, prismatic, T)
        if _witness(T, flags[i], floats, ints, center, A):
            return i
    return -1


@_inlined
def _place_geometry(T, g_joint, g_local, g, out):
    """out (3, 4) = world pose of robot geometry g (g_local[g] in the frame of joint
    g_joint[g]) at the joint transforms T."""
    A, X = T[g_joint[g]], g_local[g]
    for r in range(3):
        for c in range(4):
            out[r, c] = A[r, 0] * X[0, c] + A[r, 1] * X[1, c] + A[r, 2] * X[2, c]
        out[r, 3] += A[r, 3]


@njit(cache=True)
def geometry_poses(q, parent, placement, axis, prismatic, g_joint, g_local, o_spheres, g_reach,
                   g_skip, out, bounds):
    """out[k] (3, 4) = world pose at q of robot geometry k, g_local[k] (3, 4) its pose in
    the frame of joint g_joint[k]; bounds[k, o] = a lower bound on its distance to obstacle
    o from bounding spheres (o_spheres (O, 4) centre and radius, g_reach[k] the geometry's
    radius about its origin), inf where g_skip[k, o]."""
    T = np.empty((parent.shape[0], 3, 4))
    _joint_transforms(q, parent, placement, axis, prismatic, T)
    for k in range(g_joint.shape[0]):
        _place_geometry(T, g_joint, g_local, k, out[k])
        X = out[k]
        for o in range(o_spheres.shape[0]):
            if g_skip[k, o]:
                bounds[k, o] = np.inf
            else:
                bounds[k, o] = (np.sqrt((X[0, 3] - o_spheres[o, 0]) ** 2 + (X[1, 3] - o_spheres[o, 1]) ** 2
                                        + (X[2, 3] - o_spheres[o, 2]) ** 2) - o_spheres[o, 3] - g_reach[k])


@_inlined
def _lowest(T, j, l, v_local, clusters, n):
    """min over link l's placed points (v_local, joint j's frame) of n . x, for a unit n:
    cluster by cluster (the witness fields' vc_*, as the tuple `clusters`), the one whose
    sphere reaches lowest first, then only those whose sphere reaches below the least point
    found (the others cannot lower it: their points lie within their spheres)."""
    vc_local, vc_radius, vc_first, vc_last, l_vcfirst, l_vclast = clusters
    # n in joint j's frame: one rotation instead of placing every point
    m0 = T[j, 0, 0] * n[0] + T[j, 1, 0] * n[1] + T[j, 2, 0] * n[2]
    m1 = T[j, 0, 1] * n[0] + T[j, 1, 1] * n[1] + T[j, 2, 1] * n[2]
    m2 = T[j, 0, 2] * n[0] + T[j, 1, 2] * n[1] + T[j, 2, 2] * n[2]
    first, reach = -1, np.inf
    for k in range(l_vcfirst[l], l_vclast[l]):
        b = m0 * vc_local[k, 0] + m1 * vc_local[k, 1] + m2 * vc_local[k, 2] - vc_radius[k]
        if b < reach:
            first, reach = k, b
    low = np.inf
    if first >= 0:
        for v in range(vc_first[first], vc_last[first]):
            low = min(low, m0 * v_local[v, 0] + m1 * v_local[v, 1] + m2 * v_local[v, 2])
    for k in range(l_vcfirst[l], l_vclast[l]):
        if k == first or (m0 * vc_local[k, 0] + m1 * vc_local[k, 1] + m2 * vc_local[k, 2]
                          - vc_radius[k] >= low):
            continue
        for v in range(vc_first[k], vc_last[k]):
            low = min(low, m0 * v_local[v, 0] + m1 * v_local[v, 1] + m2 * v_local[v, 2])
    return low + T[j, 0, 3] * n[0] + T[j, 1, 3] * n[1] + T[j, 2, 3] * n[2]


@_inlined
def _plane_gap(T, j, l, v_local, clusters, P, s, kind, n):
    """min of n . x over the link's points minus max of n . y over obstacle (P, s, kind):
    for a unit n, a lower bound on their distance (a separating plane when > 0)."""
    na = n[0] * P[0, 2] + n[1] * P[1, 2] + n[2] * P[2, 2]          # along the local z axis
    top = n[0] * P[0, 3] + n[1] * P[1, 3] + n[2] * P[2, 3]
    if kind == 0:
        for i in range(3):
            top += abs(n[0] * P[0, i] + n[1] * P[1, i] + n[2] * P[2, i]) * s[i]
    elif kind == 1:
        top += s[0]
    elif kind == 2:
        top += abs(na) * s[1] + s[0] * np.sqrt(max(1.0 - na * na, 0.0))
    else:
        top += abs(na) * s[1] + s[0]
    return _lowest(T, j, l, v_local, clusters, n) - top


@_inlined
def _separation(T, l, o, l_joint, lcenter, v_local, clusters, w_pose, w_size, w_kind, n):
    """A lower bound on the distance from link l's points' hull to obstacle o: the best of a
    few separating-plane gaps (the direction from the obstacle's nearest point to the link's
    centre; for boxes also their face normals); exact for halfspaces. clusters: the
    witness fields' vc_* (`_lowest`); n (3,): scratch."""
    P, s, kind = w_pose[o], w_size[o], w_kind[o]
    j = l_joint[l]
    if kind == 4:
        n[0], n[1], n[2] = P[0, 2], P[1, 2], P[2, 2]
        return _lowest(T, j, l, v_local, clusters, n) - s[0]
    a, b, c = _in_frame(P, lcenter)
    # the obstacle's nearest point to the centre (local), for the direction from it
    if kind == 0:
        na, nb, nc = a - min(max(a, -s[0]), s[0]), b - min(max(b, -s[1]), s[1]), c - min(max(c, -s[2]), s[2])
    elif kind == 1:
        na, nb, nc = a, b, c
    else:
        radial = np.sqrt(a * a + b * b)
        cc = min(max(c, -s[1]), s[1])
        if kind == 2 and radial > s[0]:
            na, nb, nc = a - a / radial * s[0], b - b / radial * s[0], c - cc
        elif kind == 2:
            na, nb, nc = 0.0, 0.0, c - cc
        else:
            na, nb, nc = a, b, c - cc
    best = -np.inf
    norm = np.sqrt(na * na + nb * nb + nc * nc)
    if norm > 0:
        for i in range(3):
            n[i] = (P[i, 0] * na + P[i, 1] * nb + P[i, 2] * nc) / norm
        best = _plane_gap(T, j, l, v_local, clusters, P, s, kind, n)
    if kind == 0:
        for i in range(3):
            side = a if i == 0 else b if i == 1 else c
            sign = 1.0 if side >= 0 else -1.0
            for k in range(3):
                n[k] = sign * P[k, i]
            best = max(best, _plane_gap(T, j, l, v_local, clusters, P, s, kind, n))
    return best


@njit(cache=True)
def separated(Q, flags, floats, ints):
    """(N,) uint8: 1 where, at state Q[i] (N, dof), a separating plane parts every link its
    flags row (L + P,) marks from every obstacle (so it touches none), no link pair is
    marked and every marked link's points span it (v_whole); 0: undecided."""
    parent, placement, axis, prismatic = _fields(floats, ints, "parent placement axis prismatic")
    out = np.zeros(Q.shape[0], dtype=np.uint8)
    T = np.empty((parent.shape[0], 3, 4))
    for i in range(Q.shape[0]):
        if _plane_candidate(flags[i], floats, ints):
            _joint_transforms(Q[i], parent, placement, axis, prismatic, T)
            out[i] = _separated_at(T, flags[i], floats, ints)
    return out


@_inlined
def _plane_candidate(row, floats, ints):
    """True if separating planes can decide the flags row: no pair marked, and every marked
    link's points span it (v_whole)."""
    v_whole, = _fields(floats, ints, "v_whole")
    L = v_whole.shape[0]
    for p in range(L, row.shape[0]):
        if row[p]:
            return False
    for l in range(L):
        if row[l] and not v_whole[l]:
            return False
    return True


@_inlined
def _separated_at(T, row, floats, ints):
    """True if, at the joint transforms T, a separating plane parts every link the flags
    row marks from every obstacle."""
    l_local, l_joint = _fields(floats, ints, "l_local l_joint")
    v_local, w_pose, w_size, w_kind, w_skip = _fields(
        floats, ints, "v_local w_pose w_size w_kind w_skip")
    clusters = _fields(floats, ints, "vc_local vc_radius vc_first vc_last l_vcfirst l_vclast")
    center, n = np.empty(3), np.empty(3)
    for l in range(l_joint.shape[0]):
        if not row[l]:
            continue
        _place(T, l_joint[l], l_local[l], center)
        for o in range(w_kind.shape[0]):
            if not w_skip[l, o] and _separation(T, l, o, l_joint, center, v_local, clusters,
                                                w_pose, w_size, w_kind, n) <= 0.0:
                return False
    return True


@njit(cache=True)
def certify_world(qa, qb, start, end, l, least, carried, floats, ints):
    """Conservative advancement of link l against the world over [start, end] of the edge
    qa -> qb with separating-plane bounds (`_separation`), as the exact layer's does with
    exact distances: returns how far from start it certified (>= end: all), stopping where
    a state's bound certifies less than `least` either side (the exact layer goes on)."""
    parent, placement, axis, prismatic = _fields(floats, ints, "parent placement axis prismatic")
    l_joint, l_local, l_radius = _fields(floats, ints, "l_joint l_local l_radius")
    v_local, w_pose, w_size, w_kind, w_skip = _fields(
        floats, ints, "v_local w_pose w_size w_kind w_skip")
    clusters = _fields(floats, ints, "vc_local vc_radius vc_first vc_last l_vcfirst l_vclast")
    # borrowed views (zenplan.borrowed: no reference counting), the arrays kept until the
    # return (keep_alive)
    qa, qb, carried = borrowed((qa, qb, carried))
    owned = (_abs_difference(qa, qb), np.empty(qa.shape[0]), np.empty((parent.shape[0], 3, 4)),
             np.empty(parent.shape[0]), np.empty(3), np.empty(3))
    dq, q, T, row, center, n = borrowed(owned)
    covered, guess, ahead_lo, ahead_hi = start, 0.0, np.inf, np.inf
    while covered < end:
        t = min(covered + guess, end)
        for i in range(q.shape[0]):
            q[i] = qa[i] + t * (qb[i] - qa[i])
        _joint_transforms(q, parent, placement, axis, prismatic, T)
        _place(T, l_joint[l], l_local[l], center)
        d = np.inf
        for o in range(w_kind.shape[0]):
            if not w_skip[l, o]:
                d = min(d, _separation(T, l, o, l_joint, center, v_local, clusters, w_pose,
                                       w_size, w_kind, n))
        if not d > 0:
            break
        _motion_row(T, l, dq, 0.0, axis, prismatic, l_joint, l_local, l_radius, carried, row)
        span = d / max(row[0], 1e-12)
        _motion_row(T, l, dq, span, axis, prismatic, l_joint, l_local, l_radius, carried, row)
        a = min(span, d / max(row[0], 1e-12))
        if a < least:
            break
        if t - a <= covered:
            covered, guess = t + a, a
        else:                                   # a gap before t: certify from covered
            ahead_lo, ahead_hi, guess = t - a, t + a, 0.0
        if covered >= ahead_lo:
            covered, ahead_lo, ahead_hi = max(covered, ahead_hi), np.inf, np.inf
    keep_alive(owned)
    return covered


@njit(cache=True)
def state_check(Q, lower, upper, floats, ints, flags):
    """The state Q[0] (1, dof) in one call: 0 free (by the spheres or separating planes),
    1 outside the limits (NaN too) or in certain collision (`_witness`), 2 undecided, with
    the sphere layer's failure flags in flags (1, L + P) for the exact layer."""
    for k in range(Q.shape[1]):
        if not (lower[k] <= Q[0, k] <= upper[k]):
            return 1
    none = np.empty(0)
    _run(_STATES, Q, none, none, none, none, np.zeros((0, 0)), floats, ints, np.empty((0, 2)),
         flags, np.bool_(False))
    row = flags[0]
    if not _any(row):
        return 0
    parent, placement, axis, prismatic = _fields(floats, ints, "parent placement axis prismatic")
    T = np.empty((parent.shape[0], 3, 4))
    _joint_transforms(Q[0], parent, placement, axis, prismatic, T)
    if _witness(T, row, floats, ints, np.empty(3), np.empty((3, 4))):
        return 1
    if _plane_candidate(row, floats, ints) and _separated_at(T, row, floats, ints):
        return 0
    return 2


# nogil: verification runs beside the tracking simulation's thread (zenplan.pipeline)
@njit(cache=True, nogil=True)
def clearance_bounds(Q, floats, ints, refine_below, world, pairs_out):
    """Lower bounds from the spheres on clearances at each state Q[i] (N, dof):
    world[i, l, o] (m) from link l to sphere-layer obstacle o (its bounding shape, padding
    included: a bound on the padded clearance; inf where skip[l, o]), pairs_out[i, p] between
    the links of checked pair p. The spheres contain their link's geometry, so the least
    gap from a sphere to the obstacle (or to a sphere of the other link) bounds the
    geometry's; a group whose sphere is farther than the least found so far is skipped, and
    a link without spheres stands in with its bounding sphere (CollisionChecker.min_clearance's
    branch and bound). Where the link's bounding sphere (both links', for a pair) is
    `refine_below` m or more away, its gap is the bound, the spheres not asked: a caller
    that needs bounds only below that value (every bound is valid either way) saves the
    descent for the far obstacles, most of them."""
    parent, placement, axis, prismatic = _fields(floats, ints, "parent placement axis prismatic")
    l_joint, l_local, l_radius, l_gfirst, l_glast = _fields(
        floats, ints, "l_joint l_local l_radius l_gfirst l_glast")
    g_local, g_radius, g_first, g_last = _fields(floats, ints, "g_local g_radius g_first g_last")
    s_local, s_radius = _fields(floats, ints, "s_local s_radius")
    box_c, box_r, box_h, cap_a, cap_b, cap_r, hs_n, hs_d, skip, pairs = _fields(
        floats, ints, "box_c box_r box_h cap_a cap_b cap_r hs_n hs_d skip pairs")
    J, L, G, S, P = parent.shape[0], l_joint.shape[0], g_first.shape[0], s_local.shape[0], pairs.shape[0]
    B, C = box_c.shape[0], cap_a.shape[0]
    O = B + C + hs_n.shape[0]
    T = np.empty((J, 3, 4))
    lcenters, gcenters, centers = np.empty((L, 3)), np.empty((G, 3)), np.empty((S, 3))
    for i in range(Q.shape[0]):
        _joint_transforms(Q[i], parent, placement, axis, prismatic, T)
        for l in range(L):
            j = l_joint[l]
            _place(T, j, l_local[l], lcenters[l])
            for g in range(l_gfirst[l], l_glast[l]):
                _place(T, j, g_local[g], gcenters[g])
                for s in range(g_first[g], g_last[g]):
                    _place(T, j, s_local[s], centers[s])
        for l in range(L):
            for o in range(O):
                if skip[l, o]:
                    world[i, l, o] = np.inf
                    continue
                whole = _obstacle_gap(lcenters[l], o, B, C, box_c, box_r, box_h, cap_a, cap_b,
                                      cap_r, hs_n, hs_d) - l_radius[l]
                if l_glast[l] == l_gfirst[l] or whole >= refine_below:
                    world[i, l, o] = whole           # no spheres, or far: its bounding sphere
                    continue
                least = np.inf
                for g in range(l_gfirst[l], l_glast[l]):
                    if _obstacle_gap(gcenters[g], o, B, C, box_c, box_r, box_h, cap_a, cap_b,
                                     cap_r, hs_n, hs_d) - g_radius[g] >= least:
                        continue
                    for s in range(g_first[g], g_last[g]):
                        least = min(least, _obstacle_gap(centers[s], o, B, C, box_c, box_r, box_h,
                                                         cap_a, cap_b, cap_r, hs_n, hs_d) - s_radius[s])
                world[i, l, o] = least
        for p in range(P):
            la, lb = pairs[p, 0], pairs[p, 1]
            whole = _dist(lcenters[la], lcenters[lb]) - l_radius[la] - l_radius[lb]
            if l_glast[la] == l_gfirst[la] or l_glast[lb] == l_gfirst[lb] or whole >= refine_below:
                pairs_out[i, p] = whole
            else:
                pairs_out[i, p] = _sphere_gap(la, lb, l_gfirst, l_glast, g_first, g_last, gcenters,
                                              g_radius, centers, s_radius, np.inf)
