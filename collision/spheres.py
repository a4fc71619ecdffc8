"""A conservative, tight sphere model of each robot link, built from its collision geometry.

What: `link_spheres` returns spheres (in the link frame) whose union contains every point
of the link's collision *surface*. The checker's sphere layer may only answer "certainly
free", so containment is the invariant; tightness decides how often it can answer at all
(the Panda's link5 and link7 are ~2 cm apart in most configurations: spheres that bulge
out by more than that make the pair, and so every state, fall back to exact FCL).

Why this construction. A sphere with centre c inside the body at depth d (distance to the
surface) and radius r lies within r - d of the body (the ball of radius d about c is
inside it), and r - d is how far it bulges out along the nearest surface normal: its
*excess*. Centred at depth d below a patch of radius rho it needs only ~rho^2 / (2 d), so
centres belong deep inside (towards the medial axis), each sphere covering one patch.
Spheres centred on the surface (k-means of surface samples, the previous model) bulge out
by about their radius, 2-6 cm on the Panda. The cover here minimises the largest excess
for at most MAX_SPHERES spheres per mesh:

1. Pieces: every triangle is cut by longest-edge bisection into pieces of at most PIECE.
   A ball is convex, so it contains a piece iff it contains the piece's three corners:
   covering every piece by one sphere covers the surface exactly, with no sampling slack.
2. Candidate centres: surface points moved inward along the normal by geometric offsets
   (1.5 mm * 1.8^k), kept if inside (convex hull planes for convex meshes, else nearest
   face / winding number) and at least half as deep as the offset. Deep ones cover big
   patches cheaply; shallow ones near rims, edges and thin parts are what those need.
3. Greedy set cover of a surface subsample for an excess budget e (a candidate covers the
   points within depth + e of it): e = EXCESS_TARGET if that takes at most MAX_SPHERES,
   else the smallest e (bisection) the greedy meets with MAX_SPHERES.
4. Minimax Lloyd refinement: assign each surface point to the sphere needing the least
   excess for it (plus a per-sphere bias that grows for the worst spheres, which evens the
   excesses out) and move every centre by pattern search to minimise its largest excess;
   keep the best round.
5. Exact cover: radius = farthest assigned point; then every piece must lie in one sphere:
   one that none contains is bisected and, at MIN_PIECE, absorbed by the sphere that needs
   the least growth.

On the Panda (shared MotionBenchMaker model): 5-28 spheres per link, 253 in all, bulging
out 8-10.6 mm (link0 and link6 15.5 mm), built in ~1.7 s for the arm; link5 and link7 keep
8+ mm between their spheres where the meshes are ~2 cm apart. Sharp 90-degree rims are
the costly feature (a sphere of excess e covers at most 2.8 e of one), which is what
limits the rim-rich base and wrist. Open or inconsistently oriented meshes only lose
tightness (the inside tests mislead the centre choice); the cover stays exact.

Primitives (`primitive_spheres`): a sphere is its own cover; a capsule gets axis spheres
spaced for CAPSULE_EXCESS; a box the circumscribed spheres of the surface cells of the
best grid (for boxes that structured cover does better than the general one); cylinders
and cones are tessellated by an inscribed polygon, covered like meshes, and the radii grown
by the polygon's sagitta so that the round surface stays covered.

Deterministic: no random choices (`seed` is accepted for API compatibility). The kernels
are numba-compiled and cached on disk (the first build on a machine compiles for ~10 s).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from zenplan.jit import njit, register_jitable
from zenplan.worlds.model import Placed, Shape

PIECE = 0.006             # m, longest edge of a surface piece (exact-cover unit)
MIN_PIECE = 0.0004        # m, pieces are not split below this: a sphere grows instead
POINT_VOXEL = 0.0025      # m, voxel subsample of the piece corners the refinement sees
SELECT_VOXEL = 0.008      # m, voxel subsample of those the greedy cover sees
FINE_SEED = 0.003         # m, voxel of the surface points shallow candidates lie below
SEED_VOXEL = 0.015        # m, voxel of the surface points deep candidates lie below
OFFSET_RATIO = 1.8        # candidate depths: 1.5 mm * OFFSET_RATIO ** k
MAX_SPHERES = 28          # spheres per mesh at most
EXCESS_TARGET = 0.010     # m, fewer spheres when the greedy cover reaches this excess
REFINE_ROUNDS = 20
REFINE_RATE = 0.3         # bias step of the refinement, per unit excess above the mean
REFINE_REACH = 0.004      # m, a centre moves at most this far per refinement round
CLUSTER = 16              # triangles per cluster of the distance queries
CONVEX_TOL = 0.001        # m, a mesh this close to its convex hull uses the hull's planes
CAPSULE_EXCESS = 0.003    # m, excess of capsule axis spheres
ROUND_SIDES = 64          # polygon sides of tessellated cylinders and cones


@dataclass(frozen=True, eq=False)
class LinkSpheres:
    """Spheres of one link in the link frame: centers (S, 3) m, radii (S,) m."""

    link: str
    centers: np.ndarray
    radii: np.ndarray


# helpers of the kernels below, never called from Python: compiled once per argument types
# and inlined by LLVM where called (see collision/fast.py)
_inlined = register_jitable(forceinline=True)

# pattern search directions: the axes and the cube diagonals, unit length
_DIRECTIONS = np.vstack([np.eye(3), -np.eye(3),
                         np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)])
                         / np.sqrt(3)])


# -- geometry kernels ---------------------------------------------------------------------

@_inlined
def _point_triangle_d2(px, py, pz, t):
    """Squared distance from a point to a triangle t (3, 3), and whether the nearest point is
    interior to the face (Ericson, Real-Time Collision Detection, 5.1.5)."""
    ax, ay, az = t[0, 0], t[0, 1], t[0, 2]
    abx, aby, abz = t[1, 0] - ax, t[1, 1] - ay, t[1, 2] - az
    acx, acy, acz = t[2, 0] - ax, t[2, 1] - ay, t[2, 2] - az
    apx, apy, apz = px - ax, py - ay, pz - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return apx * apx + apy * apy + apz * apz, False
    bpx, bpy, bpz = px - t[1, 0], py - t[1, 1], pz - t[1, 2]
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return bpx * bpx + bpy * bpy + bpz * bpz, False
    cpx, cpy, cpz = px - t[2, 0], py - t[2, 1], pz - t[2, 2]
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return cpx * cpx + cpy * cpy + cpz * cpz, False
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        qx, qy, qz = apx - v * abx, apy - v * aby, apz - v * abz
        return qx * qx + qy * qy + qz * qz, False
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        qx, qy, qz = apx - w * acx, apy - w * acy, apz - w * acz
        return qx * qx + qy * qy + qz * qz, False
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        qx = bpx - w * (t[2, 0] - t[1, 0])
        qy = bpy - w * (t[2, 1] - t[1, 1])
        qz = bpz - w * (t[2, 2] - t[1, 2])
        return qx * qx + qy * qy + qz * qz, False
    s = va + vb + vc
    if s <= 0.0:      # degenerate (zero-area) triangle: its nearest corner
        return min(apx * apx + apy * apy + apz * apz,
                   min(bpx * bpx + bpy * bpy + bpz * bpz, cpx * cpx + cpy * cpy + cpz * cpz)), False
    v = vb / s
    w = vc / s
    qx, qy, qz = apx - v * abx - w * acx, apy - v * aby - w * acy, apz - v * abz - w * acz
    return qx * qx + qy * qy + qz * qz, True


@_inlined
def _surface_distance(px, py, pz, tri, cl_start, cl_center, cl_radius, bound, floor=0.0):
    """(distance, nearest triangle, nearest point interior to it) from a point to the
    triangle soup `tri`, clustered as cl_start (C + 1,) with bounding spheres; (bound, -1,
    False) if every triangle is farther than `bound`; some distance below `floor` as soon as
    one is found."""
    best = bound * bound
    stop = floor * floor if floor > 0.0 else -1.0
    arg, interior = -1, False
    for c in range(cl_center.shape[0]):
        dx = px - cl_center[c, 0]
        dy = py - cl_center[c, 1]
        dz = pz - cl_center[c, 2]
        lower = np.sqrt(dx * dx + dy * dy + dz * dz) - cl_radius[c]
        if lower > 0.0 and lower * lower >= best:
            continue
        for f in range(cl_start[c], cl_start[c + 1]):
            d2, inner = _point_triangle_d2(px, py, pz, tri[f])
            if d2 < best:
                best, arg, interior = d2, f, inner
                if best < stop:
                    return np.sqrt(best), arg, interior
    return np.sqrt(best), arg, interior


@_inlined
def _is_inside(px, py, pz, f, interior, tri, normal, faces, trust):
    """Inside test of a point whose nearest surface point lies on triangle f: behind that
    face (nearest point interior to it) is inside; otherwise the winding number decides
    (in front of a face may still be inside another, overlapping part of the mesh)."""
    if trust and f >= 0 and interior and (
            normal[f, 0] * (px - tri[f, 0, 0]) + normal[f, 1] * (py - tri[f, 0, 1])
            + normal[f, 2] * (pz - tri[f, 0, 2])) < 0.0:
        return True
    return _inside(px, py, pz, faces)


@_inlined
def _inside(px, py, pz, tri):
    """Generalised winding number test (|w| >= 1/2), robust to small holes in the mesh."""
    total = 0.0
    for f in range(tri.shape[0]):
        ax, ay, az = tri[f, 0, 0] - px, tri[f, 0, 1] - py, tri[f, 0, 2] - pz
        bx, by, bz = tri[f, 1, 0] - px, tri[f, 1, 1] - py, tri[f, 1, 2] - pz
        cx, cy, cz = tri[f, 2, 0] - px, tri[f, 2, 1] - py, tri[f, 2, 2] - pz
        la = np.sqrt(ax * ax + ay * ay + az * az)
        lb = np.sqrt(bx * bx + by * by + bz * bz)
        lc = np.sqrt(cx * cx + cy * cy + cz * cz)
        det = ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx)
        den = (la * lb * lc + (ax * bx + ay * by + az * bz) * lc + (bx * cx + by * cy + bz * cz) * la
               + (cx * ax + cy * ay + cz * az) * lb)
        total += np.arctan2(det, den)
    return abs(total) >= np.pi


@_inlined
def _plane_depth(px, py, pz, planes):
    """Signed distance to the boundary of a convex polytope {x: n.x + d <= 0} (exact inside)."""
    best = np.inf
    for f in range(planes.shape[0]):
        v = -(planes[f, 0] * px + planes[f, 1] * py + planes[f, 2] * pz + planes[f, 3])
        if v < best:
            best = v
    return best


@njit(cache=True)
def _candidate_depths(cand, offset, planes, slack, tri, cl_start, cl_center, cl_radius, normal,
                      faces, trust):
    """Signed depths of candidates cand[i] = p - offset[i] * n (p on the surface, n its
    outward normal), and whether each is "clean" (its own surface point is its nearest)."""
    n = cand.shape[0]
    depth = np.empty(n)
    clean = np.empty(n, np.bool_)
    for i in range(n):
        px, py, pz = cand[i, 0], cand[i, 1], cand[i, 2]
        t = offset[i]
        if planes.shape[0] > 0:
            d = _plane_depth(px, py, pz, planes)
            clean[i] = d >= t * (1 - 1e-6) - slack
            depth[i] = d - slack
        else:
            d, f, interior = _surface_distance(px, py, pz, tri, cl_start, cl_center, cl_radius,
                                               t * (1 + 1e-9), 0.0)
            # nothing nearer than the surface point the candidate came from: nothing lies
            # between them, so it is inside; so is a point behind the face interior nearest
            # to it. Others (nearest to an edge: rims) would need the costly winding number:
            # dropped, as if outside (the cover only gets a candidate less)
            clean[i] = d >= t * (1 - 1e-6)
            if trust:
                behind = f >= 0 and interior and (
                    normal[f, 0] * (px - tri[f, 0, 0]) + normal[f, 1] * (py - tri[f, 0, 1])
                    + normal[f, 2] * (pz - tri[f, 0, 2])) < 0.0
                depth[i] = d if clean[i] or behind else -d
            else:
                depth[i] = d if _inside(px, py, pz, faces) else -d
    return depth, clean


@njit(cache=True)
def _inside_all(points, faces):
    out = np.empty(points.shape[0], np.bool_)
    for i in range(points.shape[0]):
        out[i] = _inside(points[i, 0], points[i, 1], points[i, 2], faces)
    return out


# -- greedy cover -------------------------------------------------------------------------

@njit(cache=True)
def _cover_sweep(cand, depth, points, emax, lo, cell, dims, start, order, count, idx, val):
    """Points within depth + emax of every candidate, visiting only the grid cells (size
    `cell`, origin `lo`, `dims`, points `order[start[c]:start[c + 1]]` in cell c) in reach:
    counts them into count[j + 1] when idx is empty, else fills idx and val (the excess)
    from the offsets count[j]."""
    fill = idx.shape[0] > 0
    for j in range(cand.shape[0]):
        n = count[j]
        reach = depth[j] + emax
        if reach <= 0.0:
            continue
        reach2 = reach * reach
        lim = np.empty((3, 2), np.int64)
        for a in range(3):
            lim[a, 0] = max(int((cand[j, a] - reach - lo[a]) / cell), 0)
            lim[a, 1] = min(int((cand[j, a] + reach - lo[a]) / cell), dims[a] - 1)
        for ix in range(lim[0, 0], lim[0, 1] + 1):
            for iy in range(lim[1, 0], lim[1, 1] + 1):
                c = (ix * dims[1] + iy) * dims[2]
                for q in range(start[c + lim[2, 0]], start[c + lim[2, 1] + 1]):
                    k = order[q]
                    dx = points[k, 0] - cand[j, 0]
                    dy = points[k, 1] - cand[j, 1]
                    dz = points[k, 2] - cand[j, 2]
                    d2 = dx * dx + dy * dy + dz * dz
                    if d2 <= reach2:
                        if fill:
                            idx[n] = k
                            val[n] = np.sqrt(d2) - depth[j]
                            n += 1
                        else:
                            count[j + 1] += 1


def _cover_lists(cand, depth, points, emax):
    """For every candidate the points it covers with excess <= emax and that excess (CSR
    rows), plus the transposed lists (point -> candidates)."""
    lo = points.min(axis=0)
    cell = max(0.01, float(np.ptp(points, axis=0).max()) / 64)
    cells = ((points - lo) / cell).astype(np.int64)
    dims = cells.max(axis=0) + 1
    key = (cells[:, 0] * dims[1] + cells[:, 1]) * dims[2] + cells[:, 2]
    order = np.argsort(key, kind="stable")
    start = np.concatenate([[0], np.cumsum(np.bincount(key, minlength=int(np.prod(dims))))])
    count = np.zeros(len(cand) + 1, np.int64)
    grid = (lo, float(cell), dims, start, order)
    _cover_sweep(cand, depth, points, emax, *grid, count, np.zeros(0, np.int64), np.zeros(0))
    count = np.cumsum(count)
    idx, val = np.zeros(count[-1], np.int64), np.zeros(count[-1])
    _cover_sweep(cand, depth, points, emax, *grid, count, idx, val)
    rcount = np.concatenate([[0], np.cumsum(np.bincount(idx, minlength=len(points)))])
    ridx, rval = _transpose(count, idx, val, rcount)
    return count, idx, val, rcount, ridx, rval


@njit(cache=True)
def _transpose(count, idx, val, rcount):
    """CSR rows (count, idx, val) as columns: for each column the rows and values."""
    fill = rcount[:-1].copy()
    ridx = np.empty(idx.shape[0], np.int64)
    rval = np.empty(idx.shape[0])
    for j in range(count.shape[0] - 1):
        for q in range(count[j], count[j + 1]):
            k = idx[q]
            ridx[fill[k]] = j
            rval[fill[k]] = val[q]
            fill[k] += 1
    return ridx, rval


@njit(cache=True)
def _greedy(ptr, idx, val, rptr, ridx, rval, e, limit, prefer):
    """Greedy set cover of all points by candidates of excess <= e; (chosen, complete)."""
    J, K = ptr.shape[0] - 1, rptr.shape[0] - 1
    gain = np.zeros(J, np.int64)
    for j in range(J):
        for q in range(ptr[j], ptr[j + 1]):
            if val[q] <= e:
                gain[j] += 1
    covered = np.zeros(K, np.bool_)
    left = K
    chosen = np.empty(limit, np.int64)
    n = 0
    while left > 0:
        best, top = -1, 0
        for j in range(J):
            if gain[j] > top or (gain[j] == top and top > 0 and prefer[j] > prefer[best]):
                best, top = j, gain[j]
        if best < 0 or n >= limit:
            return chosen[:n], False
        chosen[n] = best
        n += 1
        for q in range(ptr[best], ptr[best + 1]):
            k = idx[q]
            if val[q] <= e and not covered[k]:
                covered[k] = True
                left -= 1
                for r in range(rptr[k], rptr[k + 1]):
                    if rval[r] <= e:
                        gain[ridx[r]] -= 1
    return chosen[:n], True


# -- minimax refinement -------------------------------------------------------------------

@njit(cache=True)
def _assign(points, centers, depth, bias):
    """Each point to the sphere needing the least excess plus `bias` for it, and the
    largest over the points of the least excess (no bias)."""
    out = np.empty(points.shape[0], np.int64)
    worst = -np.inf
    for k in range(points.shape[0]):
        best, arg, least = np.inf, 0, np.inf
        for i in range(centers.shape[0]):
            dx = points[k, 0] - centers[i, 0]
            dy = points[k, 1] - centers[i, 1]
            dz = points[k, 2] - centers[i, 2]
            m = np.sqrt(dx * dx + dy * dy + dz * dz) - depth[i]
            if m < least:
                least = m
            if m + bias[i] < best:
                best, arg = m + bias[i], i
        out[k] = arg
        if least > worst:
            worst = least
    return out, worst


@njit(cache=True)
def _excess(points, label, centers, depth):
    """Largest excess of each sphere over its assigned points (-inf if none)."""
    out = np.full(centers.shape[0], -np.inf)
    for k in range(points.shape[0]):
        i = label[k]
        dx = points[k, 0] - centers[i, 0]
        dy = points[k, 1] - centers[i, 1]
        dz = points[k, 2] - centers[i, 2]
        m = np.sqrt(dx * dx + dy * dy + dz * dz) - depth[i]
        if m > out[i]:
            out[i] = m
    return out


@_inlined
def _far(members, cx, cy, cz):
    far = 0.0
    for k in range(members.shape[0]):
        dx = members[k, 0] - cx
        dy = members[k, 1] - cy
        dz = members[k, 2] - cz
        d2 = dx * dx + dy * dy + dz * dz
        if d2 > far:
            far = d2
    return np.sqrt(far)


@_inlined
def _improve_center(members, c, depth, planes, slack, tri, cl_start, cl_center, cl_radius,
                    normal, faces, trust, step, min_step, reach, dirs):
    """Pattern search for the centre minimising max |c - p| - depth(c) over `members`, within
    `reach` of `c` and inside the body; returns (centre, depth)."""
    convex = planes.shape[0] > 0
    x0, y0, z0 = c[0], c[1], c[2]
    far0 = _far(members, x0, y0, z0)
    # only members that can be the farthest from a centre within `reach`
    keep = np.empty(members.shape[0], np.bool_)
    for k in range(members.shape[0]):
        dx = members[k, 0] - x0
        dy = members[k, 1] - y0
        dz = members[k, 2] - z0
        keep[k] = np.sqrt(dx * dx + dy * dy + dz * dz) >= far0 - 2 * reach
    members = members[keep]
    cost = far0 - depth
    cx, cy, cz = x0, y0, z0
    while step >= min_step:
        moved = False
        for d in range(dirs.shape[0]):
            x = cx + step * dirs[d, 0]
            y = cy + step * dirs[d, 1]
            z = cz + step * dirs[d, 2]
            if (x - x0) ** 2 + (y - y0) ** 2 + (z - z0) ** 2 > reach * reach:
                continue
            far = _far(members, x, y, z)
            if far - depth - step >= cost:      # depth grows by at most `step`
                continue
            if convex:
                dep = _plane_depth(x, y, z, planes) - slack
                if dep <= 0.0:
                    continue
            else:
                # only a depth above far - cost improves: stop looking below it
                dep, f, interior = _surface_distance(x, y, z, tri, cl_start, cl_center, cl_radius,
                                                     depth + step, far - cost + 1e-9)
                if far - dep >= cost - 1e-9:
                    continue
                # (crossing no triangle is not enough: an open mesh can be left through a hole)
                if not _is_inside(x, y, z, f, interior, tri, normal, faces, trust):
                    continue
            if far - dep < cost - 1e-9:
                cost, cx, cy, cz, depth = far - dep, x, y, z, dep
                moved = True
                break
        if not moved:
            step *= 0.5
    out = np.empty(3)
    out[0], out[1], out[2] = cx, cy, cz
    return out, depth


@njit(cache=True)
def _improve_all(points, order, first, centers, depth, planes, slack, tri, cl_start, cl_center,
                 cl_radius, normal, faces, trust, step, min_step, reach, dirs):
    """_improve_center for every sphere i on its points order[first[i]:first[i + 1]]."""
    for i in range(centers.shape[0]):
        n = first[i + 1] - first[i]
        if n == 0:
            continue
        members = np.empty((n, 3))
        for k in range(n):
            for a in range(3):
                members[k, a] = points[order[first[i] + k], a]
        c, dep = _improve_center(members, centers[i], depth[i], planes, slack, tri, cl_start,
                                 cl_center, cl_radius, normal, faces, trust, step, min_step, reach,
                                 dirs)
        for a in range(3):
            centers[i, a] = c[a]
        depth[i] = dep


def _refine(points, centers, depth, body, rounds=REFINE_ROUNDS, step=0.25 * PIECE,
            min_step=0.0002, reach=REFINE_REACH, rate=REFINE_RATE):
    """Minimax Lloyd iterations (module docstring, step 4); returns the best centres seen
    and their depths."""
    S = len(centers)
    centers, depth = centers.copy(), depth.copy()
    bias = np.zeros(S)
    best, best_c, best_d = np.inf, centers, depth
    label, worst = _assign(points, centers, depth, bias)     # worst: of the current centres
    for _ in range(rounds):
        if worst < best:
            best, best_c, best_d = worst, centers.copy(), depth.copy()
        order = np.argsort(label, kind="stable")
        first = np.concatenate([[0], np.cumsum(np.bincount(label, minlength=S))])
        _improve_all(points, order, first, centers, depth, *body.args, step, min_step, reach,
                     _DIRECTIONS)
        ex = _excess(points, label, centers, depth)
        used = ex > -np.inf
        bias[used] += rate * (ex[used] - ex[used].mean())
        label, worst = _assign(points, centers, depth, bias)
    if worst < best:
        best_c, best_d = centers, depth
    return best_c, best_d


# -- exact cover of the pieces ------------------------------------------------------------

@_inlined
def _contains(t, cx, cy, cz, r2):
    for v in range(3):
        dx = t[v, 0] - cx
        dy = t[v, 1] - cy
        dz = t[v, 2] - cz
        if dx * dx + dy * dy + dz * dz > r2:
            return False
    return True


@njit(cache=True)
def _cover_pieces(pieces, centers, depth, radii, min_piece):
    """Grow `radii` until every piece lies in one sphere: a piece no sphere contains is
    bisected; below `min_piece` the sphere needing the least growth takes it."""
    S = centers.shape[0]
    stack = np.empty((max(2 * pieces.shape[0], 64), 3, 3))
    top = 0
    for p in range(pieces.shape[0]):
        for v in range(3):
            for a in range(3):
                stack[top, v, a] = pieces[p, v, a]
        top += 1
        while top > 0:
            top -= 1
            t = stack[top]
            hit = False
            for i in range(S):
                if _contains(t, centers[i, 0], centers[i, 1], centers[i, 2], radii[i] * radii[i]):
                    hit = True
                    break
            if hit:
                continue
            e = np.empty(3)
            for a in range(3):
                b = (a + 1) % 3
                e[a] = (t[b, 0] - t[a, 0]) ** 2 + (t[b, 1] - t[a, 1]) ** 2 + (t[b, 2] - t[a, 2]) ** 2
            a = int(np.argmax(e))
            if e[a] > min_piece * min_piece and top + 2 <= stack.shape[0]:
                b, o = (a + 1) % 3, (a + 2) % 3
                for x in range(3):
                    pa, pb, po = t[a, x], t[b, x], t[o, x]
                    mid = 0.5 * (pa + pb)
                    stack[top + 1, 0, x] = mid     # t is stack[top]: fill the second half first
                    stack[top + 1, 1, x] = pb
                    stack[top + 1, 2, x] = po
                    stack[top, 0, x] = pa
                    stack[top, 1, x] = mid
                    stack[top, 2, x] = po
                top += 2
                continue
            best, arg = np.inf, 0
            for i in range(S):
                far = _far(t, centers[i, 0], centers[i, 1], centers[i, 2])
                if far - depth[i] < best:
                    best, arg = far - depth[i], i
            radii[arg] = max(radii[arg], _far(t, centers[arg, 0], centers[arg, 1], centers[arg, 2]))
    return radii


# -- construction -------------------------------------------------------------------------

def _pieces(tri: np.ndarray, size: float) -> np.ndarray:
    """Longest-edge bisection of triangles (F, 3, 3) until no edge exceeds `size`; keeps the
    orientation. The pieces tile the triangles exactly."""
    done = []
    while len(tri):
        edge = np.linalg.norm(tri - np.roll(tri, -1, axis=1), axis=2)   # edge k: v_k -> v_k+1
        small = edge.max(axis=1) <= size
        done.append(tri[small])
        tri, edge = tri[~small], edge[~small]
        order = (edge.argmax(axis=1)[:, None] + np.arange(3)[None]) % 3  # longest edge first
        tri = np.take_along_axis(tri, order[:, :, None], axis=1)
        mid = 0.5 * (tri[:, 0] + tri[:, 1])
        tri = np.concatenate([np.stack([tri[:, 0], mid, tri[:, 2]], axis=1),
                              np.stack([mid, tri[:, 1], tri[:, 2]], axis=1)])
    return np.concatenate(done) if done else np.zeros((0, 3, 3))


def _voxel_first(points: np.ndarray, voxel: float) -> np.ndarray:
    """Indices of one point per occupied voxel (the first in input order)."""
    keys = np.floor((points - points.min(axis=0)) / voxel).astype(np.int64)
    span = keys.max(axis=0) + 1
    flat = (keys[:, 0] * span[1] + keys[:, 1]) * span[2] + keys[:, 2]
    return np.sort(np.unique(flat, return_index=True)[1])


class _Body:
    """What the construction needs to know about the solid a triangle soup bounds: depth
    queries (convex hull planes when the mesh is its hull within CONVEX_TOL, else exact
    triangle distances, the sign from the nearest face or the winding number)."""

    def __init__(self, tri: np.ndarray, outward: bool):
        normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        area = np.linalg.norm(normal, axis=1)
        self.faces = np.ascontiguousarray(tri[area > 0])
        # distance queries: long triangles split, then clustered with bounding spheres
        flat = self.faces.reshape(-1, 3)
        extent = float(np.linalg.norm(flat.max(axis=0) - flat.min(axis=0)))
        soup = _pieces(self.faces, max(0.02, 0.05 * extent))
        order, starts = _clusters(soup.mean(axis=1), CLUSTER)
        self.tri = np.ascontiguousarray(soup[order])
        self.cl_start = starts
        corners = self.tri.reshape(-1, 3)
        lo = np.minimum.reduceat(corners, 3 * starts[:-1])
        hi = np.maximum.reduceat(corners, 3 * starts[:-1])
        self.cl_center = 0.5 * (lo + hi)
        self.cl_radius = 0.5 * np.linalg.norm(hi - lo, axis=1)
        n = np.cross(self.tri[:, 1] - self.tri[:, 0], self.tri[:, 2] - self.tri[:, 0])
        self.normal = n / np.linalg.norm(n, axis=1)[:, None] * (1.0 if outward else -1.0)
        self.planes, self.slack, self.trust = np.zeros((0, 4)), 0.0, True
        hull = _hull(flat)
        if hull is not None:
            tri = self.faces
            volume = np.einsum("ij,ij->", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])) / 6
            area = 0.5 * area.sum()
            if abs(abs(volume) / hull.volume - 1) < 1e-3 and abs(area / hull.area - 1) < 1e-3:
                # the mesh is its hull if every face lies in a hull plane and the areas
                # agree; hull depths minus that deviation bound the mesh depths from below
                eq = hull.equations
                dev = 0.0
                for k in range(0, len(tri), 512):
                    off = np.abs(np.einsum("fvi,hi->fhv", tri[k:k + 512], eq[:, :3])
                                 + eq[None, :, 3, None])
                    dev = max(dev, float(off.max(axis=2).min(axis=1).max()))
                if dev <= CONVEX_TOL:
                    self.planes = np.ascontiguousarray(eq, dtype=float)
                    self.slack = dev

    @property
    def args(self):
        return (self.planes, self.slack, self.tri, self.cl_start, self.cl_center, self.cl_radius,
                self.normal, self.faces, self.trust)

    def check_closed(self, points: np.ndarray, normal: np.ndarray) -> None:
        """Whether "just behind a face is inside" holds (`trust`): winding numbers of points
        just behind a sample of surface points (a closed, consistently oriented mesh);
        else (open or flat patches, zero-thickness parts) every inside test winds."""
        if len(self.planes):
            return
        sample = np.linspace(0, len(points) - 1, min(64, len(points))).astype(int)
        probe = np.ascontiguousarray(points[sample] - 1e-4 * normal[sample])
        self.trust = bool(_inside_all(probe, self.faces).mean() >= 0.95)


def _clusters(points: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray]:
    """An order of the points (Morton order of a 1024^3 grid) and cluster starts (C + 1,)
    of `size` consecutive points."""
    lo, span = points.min(axis=0), np.ptp(points, axis=0).max() + 1e-12
    cell = np.minimum(((points - lo) / span * 1024).astype(np.int64), 1023)
    code = np.zeros(len(points), np.int64)
    for bit in range(10):
        for a in range(3):
            code |= ((cell[:, a] >> bit) & 1) << (3 * bit + a)
    order = np.argsort(code, kind="stable")
    return order, np.append(np.arange(0, len(points), size), len(points)).astype(np.int64)


def _hull(points: np.ndarray):
    from scipy.spatial import ConvexHull   # here, not at import: meshes only, slow to import

    try:
        return ConvexHull(points)
    except Exception:      # flat or degenerate: no interior
        return None


def _candidates(centroid: np.ndarray, normal: np.ndarray, extent: float, body: _Body,
                coarse_voxel: float, fine_voxel: float):
    """Candidate centres (J, 3) and depths (J,) (module docstring, step 2). A candidate as
    deep as its offset ("clean") is dominated by the deeper clean ones below the same spot,
    so clean candidates come from a coarse set of surface points; shallow non-clean ones,
    near rims, edges and thin parts, from a fine one."""
    coarse = _voxel_first(centroid, coarse_voxel)
    out_c, out_d = [np.zeros((0, 3))], [np.zeros(0)]
    t = min(0.0015, extent / 20)
    while t < 0.6 * extent:
        voxel = float(np.clip(2 * t, fine_voxel, coarse_voxel))
        seeds = coarse if voxel >= coarse_voxel else _voxel_first(centroid, voxel)
        cand = np.ascontiguousarray(centroid[seeds] - t * normal[seeds])
        depth, clean = _candidate_depths(cand, np.full(len(cand), t), *body.args)
        keep = (depth >= 0.5 * t) & (~clean | np.isin(seeds, coarse))
        out_c.append(cand[keep])
        out_d.append(depth[keep])
        t *= OFFSET_RATIO
    return np.ascontiguousarray(np.vstack(out_c)), np.concatenate(out_d)


def _greedy_cover(cand, depth, select, max_spheres, target):
    """Indices of the candidates of the greedy cover (module docstring, step 3)."""
    e = max(target, 1e-4)
    emax = 2.5 * e
    lists = _cover_lists(cand, depth, select, emax)
    chosen, ok = _greedy(*lists, e, max_spheres, depth)
    if ok:
        return chosen
    lo, hi = e, 2 * e
    while True:
        if hi > emax:
            emax = 2 * emax
            lists = _cover_lists(cand, depth, select, emax)
        chosen, ok = _greedy(*lists, hi, max_spheres, depth)
        if ok:
            break
        lo, hi = hi, 2 * hi
    for _ in range(5):
        e = 0.5 * (lo + hi)
        trial, ok = _greedy(*lists, e, max_spheres, depth)
        if ok:
            hi, chosen = e, trial
        else:
            lo = e
    return chosen


def surface_spheres(tri: np.ndarray, max_spheres: int = MAX_SPHERES,
                    target: float = EXCESS_TARGET) -> tuple[np.ndarray, np.ndarray]:
    """`_surface_spheres`, from the on-disk cache (collision/disk_cache.py) when it holds the
    model of these triangles: the construction costs up to seconds per link."""
    from zenplan.collision.disk_cache import cached

    tri = np.ascontiguousarray(tri, dtype=float).reshape(-1, 3, 3)
    centers, radii = cached("spheres", (__file__,), (tri, max_spheres, target),
                            lambda: _surface_spheres(tri, max_spheres, target))
    return centers, radii


def _surface_spheres(tri: np.ndarray, max_spheres: int = MAX_SPHERES,
                    target: float = EXCESS_TARGET) -> tuple[np.ndarray, np.ndarray]:
    """Spheres (centers (S, 3), radii (S,)) whose union contains every triangle of `tri`
    (F, 3, 3), centred inside the body the triangles bound, with small excess (module
    docstring). Works for open meshes too: the cover is exact whatever the inside test
    says, only its tightness depends on it."""
    tri = np.ascontiguousarray(tri, dtype=float).reshape(-1, 3, 3)
    if len(tri) == 0:
        return np.zeros((0, 3)), np.zeros(0)
    flat = tri.reshape(-1, 3)
    extent = float(np.linalg.norm(flat.max(axis=0) - flat.min(axis=0)))
    if extent < 1e-6:
        return flat[:1].copy(), np.array([extent + 1e-9])
    # sampling resolutions, coarser for big surfaces so that the work stays bounded
    area = np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    scale = np.sqrt(0.5 * area.sum())
    pieces = _pieces(tri, max(PIECE, scale / 100))
    normal = np.cross(pieces[:, 1] - pieces[:, 0], pieces[:, 2] - pieces[:, 0])
    area = np.linalg.norm(normal, axis=1)
    if not np.any(area > 0):      # nothing but segments and points: one bounding sphere
        center = 0.5 * (flat.max(axis=0) + flat.min(axis=0))
        radius = np.linalg.norm(flat - center, axis=1).max()
        return center[None], np.array([radius * (1 + 1e-9) + 1e-9])
    pieces, normal, area = pieces[area > 0], normal[area > 0], area[area > 0]
    corners = pieces.reshape(-1, 3)
    point_voxel = max(POINT_VOXEL, scale / 120)
    select_voxel = max(SELECT_VOXEL, scale / 50)
    seed_voxel = max(SEED_VOXEL, scale / 25)
    fine_voxel = max(FINE_SEED, scale / 100)
    points = np.ascontiguousarray(corners[_voxel_first(corners, point_voxel)])

    normal = normal / area[:, None]
    centroid = pieces.mean(axis=1)
    outward = np.einsum("ij,ij->", centroid - centroid.mean(axis=0), normal * area[:, None]) >= 0
    if not outward:               # inward-facing mesh: make the normals point out
        normal = -normal
    body = _Body(tri, outward)
    body.check_closed(centroid, normal)
    cand, depth = _candidates(centroid, normal, extent, body, seed_voxel, fine_voxel)
    select = np.ascontiguousarray(points[_voxel_first(points, select_voxel)])
    if len(cand) == 0:            # no inside to speak of (a flat or open patch): centres on it
        cand, depth = select.copy(), np.zeros(len(select))

    chosen = _greedy_cover(cand, depth, select, max_spheres, target)
    centers, depth = _refine(points, cand[chosen], depth[chosen], body)

    label = _assign(points, centers, depth, np.zeros(len(centers)))[0]
    radii = np.zeros(len(centers))
    np.maximum.at(radii, label, np.linalg.norm(points - centers[label], axis=1))
    used = np.bincount(label, minlength=len(centers)) > 0
    centers, depth, radii = centers[used], depth[used], radii[used]
    radii = _cover_pieces(pieces, centers, depth, radii * (1 + 1e-9) + 1e-9, MIN_PIECE)
    return centers, radii * (1 + 1e-12) + 1e-12     # rounding in later transforms


def mesh_spheres(shape: Shape, rng: np.random.Generator | None = None
                 ) -> tuple[np.ndarray, np.ndarray]:
    """Spheres covering a mesh's surface, in the shape frame (module docstring; `rng` is
    unused: the construction is deterministic)."""
    return surface_spheres(np.asarray(shape.vertices, dtype=float)[np.asarray(shape.faces)])


def primitive_spheres(shape: Shape) -> tuple[np.ndarray, np.ndarray]:
    """Spheres (centers (S, 3), radii (S,)) whose union contains a primitive, in its frame."""
    if shape.kind == "sphere":
        return np.zeros((1, 3)), np.array([shape.radius])
    if shape.kind == "capsule":
        # spheres of radius hypot(r, step / 2) centred step apart along the axis from end to
        # end cover the cylinder and, at the ends, the caps
        r, length = shape.radius, shape.length
        if length <= 0:
            return np.zeros((1, 3)), np.array([r])
        step = 2 * np.sqrt((r + CAPSULE_EXCESS) ** 2 - r * r)
        m = max(int(np.ceil(length / step)), 1)
        z = np.linspace(-length / 2, length / 2, m + 1)
        radius = np.hypot(r, length / m / 2)
        return np.column_stack([np.zeros_like(z), np.zeros_like(z), z]), np.full(len(z), radius)
    if shape.kind == "box":
        return _box_spheres(np.asarray(shape.size, dtype=float))
    if shape.kind in ("cylinder", "cone"):
        # every point of the round surface is within the sagitta of the inscribed polygon's
        # surface (radially, at the same height): grow the radii by it
        tri = _round_triangles(shape.radius, shape.length, shape.kind == "cone", ROUND_SIDES)
        centers, radii = surface_spheres(tri)
        return centers, radii + shape.radius * (1 - np.cos(np.pi / ROUND_SIDES)) + 1e-9
    raise ValueError(f"no sphere cover for {shape.kind}")


def _box_spheres(size: np.ndarray, max_spheres: int = MAX_SPHERES,
                 target: float = EXCESS_TARGET) -> tuple[np.ndarray, np.ndarray]:
    """`_box_grid_spheres`, from the on-disk cache when it holds this box's (the search over
    grids takes a noticeable fraction of a second per box)."""
    from zenplan.collision.disk_cache import cached

    size = np.asarray(size, dtype=float)
    centers, radii = cached("box_spheres", (__file__,), (size, max_spheres, target),
                            lambda: _box_grid_spheres(size, max_spheres, target))
    return centers, radii


def _box_grid_spheres(size: np.ndarray, max_spheres: int, target: float
                      ) -> tuple[np.ndarray, np.ndarray]:
    """A box cut into a grid of cells: the circumscribed spheres of the cells on its surface.
    Of all grids with at most `max_spheres` surface cells, the one with the fewest spheres
    whose excess (radius - depth of the centre) is within `target`, else the least excess.
    (For boxes this structured cover beats the general construction at equal counts.)"""
    half = size / 2
    best = None
    for n in np.stack(np.meshgrid(*[np.arange(1, 11)] * 3, indexing="ij"), axis=-1).reshape(-1, 3):
        if np.prod(n) - np.prod(np.maximum(n - 2, 0)) > max_spheres:
            continue
        idx = np.stack(np.meshgrid(*[np.arange(k) for k in n], indexing="ij"), axis=-1).reshape(-1, 3)
        idx = idx[((idx == 0) | (idx == n - 1)).any(axis=1)]
        step = size / n
        centers = -half + (idx + 0.5) * step
        radius = 0.5 * float(np.linalg.norm(step)) * (1 + 1e-12) + 1e-12
        excess = float((radius - (half - np.abs(centers)).min(axis=1)).max())
        key = (max(excess, target), len(idx), excess)
        if best is None or key < best[0]:
            best = (key, centers, np.full(len(idx), radius))
    return best[1], best[2]


def _round_triangles(radius: float, length: float, cone: bool, sides: int) -> np.ndarray:
    """Triangles of the prism (cylinder) or pyramid (cone, apex at +length / 2, as in FCL)
    inscribed in a primitive along z, centred on the origin."""
    a = 2 * np.pi * np.arange(sides) / sides
    ring = np.column_stack([radius * np.cos(a), radius * np.sin(a), np.zeros(sides)])
    bottom, top = ring - [0, 0, length / 2], ring + [0, 0, length / 2]
    nxt = np.roll(np.arange(sides), -1)
    low_c, high_c = np.array([0, 0, -length / 2]), np.array([0, 0, length / 2])
    tri = [np.stack([np.broadcast_to(low_c, (sides, 3)), bottom[nxt], bottom], axis=1)]
    if cone:
        tri.append(np.stack([bottom, bottom[nxt], np.broadcast_to(high_c, (sides, 3))], axis=1))
    else:
        tri.append(np.stack([bottom, bottom[nxt], top[nxt]], axis=1))
        tri.append(np.stack([bottom, top[nxt], top], axis=1))
        tri.append(np.stack([np.broadcast_to(high_c, (sides, 3)), top, top[nxt]], axis=1))
    return np.concatenate(tri)


def link_spheres(link: str, geometries: list[Placed], seed: int = 0) -> LinkSpheres:
    """The sphere model of one link from its collision geometries (poses in the link frame):
    the union of the spheres contains every geometry's surface. Deterministic; `seed` is
    accepted for compatibility and unused."""
    all_c, all_r = [np.zeros((0, 3))], [np.zeros(0)]
    for g in geometries:
        if g.shape.kind == "mesh":
            c, r = mesh_spheres(g.shape)
        else:
            c, r = primitive_spheres(g.shape)
        all_c.append(c @ g.pose[:3, :3].T + g.pose[:3, 3])
        all_r.append(r)
    return LinkSpheres(link=link, centers=np.vstack(all_c), radii=np.concatenate(all_r))
