"""Convex pieces of a shape, and a cheap certain lower bound on the distance between two
placed shapes from them: the layer between a whole-link convex hull (too loose where a link
is concave and another comes close) and the exact triangle meshes (tens of microseconds to
milliseconds per query for fine meshes).

Pieces. A mesh's triangles are split into spatial clusters (recursive bisection of their
centroids along the longest extent); piece k is the convex hull of its cluster's vertices,
so it contains its triangles and the union of the pieces contains the mesh. Primitives are
one piece each: a box its corners, a sphere its centre inflated by the radius, a capsule its
segment inflated, a cylinder or cone the circumscribed polygon prism (pyramid) of its base.
A piece is (vertices, inflation): the set conv(vertices) grown by the inflation.

Distance. For two placed shapes the bound is the least, over pairs of pieces, of a lower
bound on their distance, visiting pairs by increasing bounding-sphere bound and stopping when
the next such bound is no lower than the least found (pairs never visited are farther by
their sphere bound); a pair the best pair's separating plane shows to be no nearer is
skipped. A pair's bound comes from Frank-Wolfe iterations on the Minkowski difference
(Gilbert's algorithm with segment steps): with v the current point nearest the origin and w
the support point in direction -v, every point x of the difference has v . x >= v . w, so
v . w / |v| is a lower bound whenever it is reached; the iterations stop when it is within
a relative tolerance of |v| (an upper bound), or when |v| itself is below FW_FLOOR (the
pair touches, or nearly: 0 is then the bound). Whatever the iteration count, the value
returned is a valid lower bound.
"""

from __future__ import annotations

import functools
import weakref
from dataclasses import dataclass

import numpy as np

from zenplan.borrowed import borrowed, keep_alive
from zenplan.collision.fast import _axis_distance, _joint_transforms, _place_geometry, _table_node
from zenplan.jit import njit, register_jitable
from zenplan.worlds.model import Shape

MAX_PIECES = 64            # pieces per mesh at most
PIECE_RADIUS = 0.012       # m, a cluster is not split once its bounding radius is below this
MIN_FACES = 8              # ... or when it holds fewer triangles
POLYGON_SIDES = 16         # sides of the polygon circumscribing a cylinder or cone base
FW_TOLERANCE = 0.05         # relative gap |v| - bound at which a pair's iterations stop
FW_ITERATIONS = 64         # iterations per pair at most
# m: a pair's iterations stop once the nearest point found is this close (their distance is
# at most this): a bound this small certifies no motion, and touching pairs would run every
# iteration (the exact layer decides them)
FW_FLOOR = 1e-5
BOUND_MARGIN = 2e-6        # m taken off every bound (rounding in the kernels' arithmetic)

# The kernels' helpers are compiled once per argument types and linked into the two kernels
# that call them (register_jitable; as njit functions numba would compile and link each
# again for every caller), the small hot ones inlined by LLVM (forceinline). Nothing here
# sorts: nearest-first visits pick the next least value by a scan, since numba's sorts
# compile slowly and the visits stop after a few.
_inlined = register_jitable(forceinline=True)


@dataclass(frozen=True, eq=False)
class Pieces:
    """The convex pieces of one shape, in its frame: piece k is conv(vertices[first[k]:
    last[k]]) grown by inflation[k] m; centers (K, 3), radii (K,): a sphere around it.
    Where walk[k], the vertices are those of the piece's convex hull and vertex v's hull
    neighbours are adjacent[adjacent_first[v]:adjacent_last[v]] (indices into vertices):
    the support point is then found by walking uphill from the last one, not by a scan."""

    vertices: np.ndarray
    first: np.ndarray
    last: np.ndarray
    inflation: np.ndarray
    centers: np.ndarray
    radii: np.ndarray
    walk: np.ndarray
    adjacent_first: np.ndarray
    adjacent_last: np.ndarray
    adjacent: np.ndarray


_PIECES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()    # per mesh shape


def shape_pieces(shape: Shape) -> Pieces:
    """The pieces of a shape: a mesh's built once per shape (and cached on disk), a
    primitive's once per kind and dimensions, which the obstacles of a scene family repeat
    in a new object in every scene (5 distinct among the 700 primitives of the 100 MBM box
    scenes)."""
    if shape.kind != "mesh":
        return _primitive_pieces(
            shape.kind, None if shape.size is None else tuple(float(x) for x in shape.size),
            _number(shape.radius), _number(shape.length))
    if shape not in _PIECES:
        _PIECES[shape] = _build(shape)
    return _PIECES[shape]


@functools.lru_cache(maxsize=1024)
def _primitive_pieces(kind: str, size, radius, length) -> Pieces:
    return _build(Shape(kind, size=size, radius=radius, length=length))


def _number(x) -> float | None:
    return None if x is None else float(x)


def _build(shape: Shape) -> Pieces:
    kind = shape.kind
    if kind == "mesh":
        from zenplan.collision.disk_cache import cached

        vertices = np.asarray(shape.vertices, dtype=np.float64)
        faces = np.asarray(shape.faces, dtype=np.int64)
        points, first, last, walk, adjacent_first, adjacent_last, adjacent = cached(
            "pieces", (__file__,), (vertices, faces, MAX_PIECES, PIECE_RADIUS, MIN_FACES),
            lambda: _mesh_pieces(vertices, faces))
        return _pieces([points[a:b] for a, b in zip(first, last)], np.zeros(len(first)),
                       walk.astype(np.uint8), adjacent_first, adjacent_last, adjacent)
    if kind == "box":
        h = np.asarray(shape.size, dtype=float) / 2
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
        return _pieces([corners * h], np.zeros(1))
    if kind == "sphere":
        return _pieces([np.zeros((1, 3))], np.array([shape.radius]))
    if kind == "capsule":
        half = shape.length / 2
        return _pieces([np.array([[0.0, 0.0, -half], [0.0, 0.0, half]])], np.array([shape.radius]))
    if kind in ("cylinder", "cone"):
        angle = 2 * np.pi * np.arange(POLYGON_SIDES) / POLYGON_SIDES
        r = shape.radius / np.cos(np.pi / POLYGON_SIDES)        # the polygon around the circle
        ring = np.column_stack([r * np.cos(angle), r * np.sin(angle), np.zeros(POLYGON_SIDES)])
        half = shape.length / 2
        bottom = ring + [0.0, 0.0, -half]
        top = np.array([[0.0, 0.0, half]]) if kind == "cone" else ring + [0.0, 0.0, half]
        return _pieces([np.vstack([bottom, top])], np.zeros(1))
    raise ValueError(f"no convex pieces for shape kind {kind!r}")


def _pieces(parts: list[np.ndarray], inflation: np.ndarray, walk=None, adjacent_first=None,
            adjacent_last=None, adjacent=None) -> Pieces:
    lengths = np.array([len(p) for p in parts], dtype=np.int64)
    last = np.cumsum(lengths)
    centers = np.array([0.5 * (p.min(axis=0) + p.max(axis=0)) for p in parts])
    radii = np.array([np.linalg.norm(p - c, axis=1).max() for p, c in zip(parts, centers)])
    if walk is None:          # primitives: a few vertices, scanned
        walk = np.zeros(len(parts), dtype=np.uint8)
        adjacent_first = adjacent_last = np.zeros(int(last[-1]), dtype=np.int64)
        adjacent = np.zeros(0, dtype=np.int64)
    return Pieces(vertices=np.ascontiguousarray(np.vstack(parts), dtype=np.float64),
                  first=last - lengths, last=last, inflation=np.asarray(inflation, dtype=np.float64),
                  centers=centers, radii=radii + inflation, walk=walk,
                  adjacent_first=adjacent_first, adjacent_last=adjacent_last, adjacent=adjacent)


def _split_long(vertices: np.ndarray, faces: np.ndarray, longest: float):
    """The same surface with every triangle bisected across its longest edge until no edge
    is longer than `longest` m (CAD meshes hold slivers spanning a whole link, which would
    stretch any piece they fall in)."""
    points, tri = [vertices], faces
    count = len(vertices)
    while len(tri):
        corners = vertices_all = np.vstack(points)
        e = np.stack([np.linalg.norm(corners[tri[:, (k + 1) % 3]] - corners[tri[:, k]], axis=1)
                      for k in range(3)], axis=1)
        long = e.max(axis=1) > longest
        if not long.any():
            break
        done, split = tri[~long], tri[long]
        k = np.argmax(e[long], axis=1)
        a = split[np.arange(len(split)), k]
        b = split[np.arange(len(split)), (k + 1) % 3]
        c = split[np.arange(len(split)), (k + 2) % 3]
        middle = 0.5 * (vertices_all[a] + vertices_all[b])
        m = np.arange(count, count + len(split))
        count += len(split)
        points.append(middle)
        tri = np.vstack([done, np.column_stack([a, m, c]), np.column_stack([m, b, c])])
    return np.vstack(points), tri


def _mesh_pieces(vertices: np.ndarray, faces: np.ndarray):
    """(points, first, last): per cluster of triangles, the vertices of the convex hull of
    its vertices (all its vertices where the hull is degenerate)."""
    from scipy.spatial import ConvexHull, QhullError

    vertices, faces = _split_long(vertices, faces, PIECE_RADIUS)
    import heapq

    centroids = vertices[faces].mean(axis=1)

    def entry(members):
        points = vertices[np.unique(faces[members])]
        center = 0.5 * (points.min(axis=0) + points.max(axis=0))
        return (-float(np.linalg.norm(points - center, axis=1).max()), len(members), id(members),
                members, points)

    # split the largest cluster first, so that the pieces come out of about equal size
    heap, clusters = [entry(np.arange(len(faces)))], []
    while heap:
        negative_radius, count, _, members, points = heapq.heappop(heap)
        if (-negative_radius <= PIECE_RADIUS or count < MIN_FACES
                or len(clusters) + len(heap) + 2 > MAX_PIECES):
            clusters.append(points)
            continue
        extent = centroids[members].max(axis=0) - centroids[members].min(axis=0)
        order = members[np.argsort(centroids[members, int(np.argmax(extent))], kind="stable")]
        half = len(order) // 2
        for part in (order[:half], order[half:]):
            heapq.heappush(heap, entry(part))
    parts, walk, neighbours = [], [], []
    for points in clusters:
        try:
            hull = ConvexHull(points)
        except (QhullError, ValueError):     # flat or tiny: the points themselves, scanned
            parts.append(points)
            walk.append(0)
            neighbours += [[] for _ in points]
            continue
        local = {v: k for k, v in enumerate(hull.vertices)}
        adjacent = [set() for _ in hull.vertices]
        for a, b, c in hull.simplices:
            for u, w in ((a, b), (b, c), (c, a)):
                adjacent[local[u]].add(local[w])
                adjacent[local[w]].add(local[u])
        parts.append(points[hull.vertices])
        walk.append(1)
        neighbours += [sorted(n) for n in adjacent]
    lengths = np.array([len(p) for p in parts], dtype=np.int64)
    last = np.cumsum(lengths)
    first = last - lengths
    owner = np.repeat(first, lengths)            # global index of each vertex's piece start
    counts = np.array([len(n) for n in neighbours], dtype=np.int64)
    adjacent_last = np.cumsum(counts)
    adjacent = np.array([owner[v] + n for v, ns in enumerate(neighbours) for n in ns],
                        dtype=np.int64)
    return (np.vstack(parts), first, last, np.array(walk, dtype=np.int64),
            adjacent_last - counts, adjacent_last, adjacent)


@dataclass(frozen=True, eq=False)
class PieceSet:
    """The pieces of several shapes (a checker's geometries) in one set of arrays, as the
    kernels take them: geometry g's pieces are piece_first[g]:piece_last[g]; the fields of
    `Pieces`, concatenated (adjacency re-indexed into the concatenation)."""

    vertices: np.ndarray
    first: np.ndarray
    last: np.ndarray
    inflation: np.ndarray
    centers: np.ndarray
    radii: np.ndarray
    walk: np.ndarray
    adjacent_first: np.ndarray
    adjacent_last: np.ndarray
    adjacent: np.ndarray
    piece_first: np.ndarray
    piece_last: np.ndarray

    @classmethod
    def of(cls, pieces: list[Pieces]) -> PieceSet:
        vertex_offset = np.cumsum([0] + [len(p.vertices) for p in pieces])
        edge_offset = np.cumsum([0] + [len(p.adjacent) for p in pieces])
        counts = np.array([len(p.first) for p in pieces], dtype=np.int64)
        piece_last = np.cumsum(counts)
        return cls(
            vertices=np.ascontiguousarray(np.vstack([p.vertices for p in pieces])),
            first=np.concatenate([p.first + o for p, o in zip(pieces, vertex_offset)]),
            last=np.concatenate([p.last + o for p, o in zip(pieces, vertex_offset)]),
            inflation=np.concatenate([p.inflation for p in pieces]),
            centers=np.ascontiguousarray(np.vstack([p.centers for p in pieces])),
            radii=np.concatenate([p.radii for p in pieces]),
            walk=np.concatenate([p.walk for p in pieces]).astype(np.uint8),
            adjacent_first=np.concatenate([p.adjacent_first + o for p, o in zip(pieces, edge_offset)]),
            adjacent_last=np.concatenate([p.adjacent_last + o for p, o in zip(pieces, edge_offset)]),
            adjacent=np.concatenate([p.adjacent + o for p, o in zip(pieces, vertex_offset)]),
            piece_first=piece_last - counts, piece_last=piece_last)

    def arrays(self) -> tuple:
        """The fields in the kernels' order."""
        return (self.vertices, self.first, self.last, self.inflation, self.centers, self.radii,
                self.walk, self.adjacent_first, self.adjacent_last, self.adjacent,
                self.piece_first, self.piece_last)

    def bound(self, a: int, pose_a: np.ndarray, b: int, pose_b: np.ndarray,
              other: PieceSet | None = None) -> float:
        """A certain lower bound (m, <= 0 when they may touch) on the distance between
        geometry a and geometry b (of `other`, default this set) placed at pose_a and pose_b
        ((3, 4) or (4, 4) rigid transforms)."""
        other = self if other is None else other
        return set_bound(*self.arrays(), a, np.ascontiguousarray(pose_a[:3], dtype=np.float64),
                          *other.arrays(), b, np.ascontiguousarray(pose_b[:3], dtype=np.float64),
                          FW_TOLERANCE, FW_ITERATIONS)


def distance_bound(a: Pieces, pose_a: np.ndarray, b: Pieces, pose_b: np.ndarray) -> float:
    """A certain lower bound (m, <= 0 when they may touch) on the distance between the
    shapes of pieces a and b placed at pose_a and pose_b."""
    return PieceSet.of([a, b]).bound(0, pose_a, 1, pose_b)


@njit(cache=True)
def set_bound(V, F, L, I, C, R, W, AF, AL, A, PF, PL, a, Ta, VB, FB, LB, IB, CB, RB, WB, AFB,
              ALB, AB, PFB, PLB, b, Tb, tol, iterations):
    """`_set_bound` called from Python (PieceSet.bound): the distance bound itself (rates
    1/2 per piece, no margin)."""
    half_a = np.full(PL[a] - PF[a], 0.5)
    half_b = np.full(PLB[b] - PFB[b], 0.5)
    return _set_bound(V, F, L, I, C, R, W, AF, AL, A, PF, PL, a, Ta, half_a, VB, FB, LB, IB, CB,
                      RB, WB, AFB, ALB, AB, PFB, PLB, b, Tb, half_b, 0.0, tol, iterations,
                      np.full(1, -1))


@_inlined
def _least(x):
    """The index of the least value of the 1-D array x (the first of equal ones), or -1 when
    none is below inf (NaN included)."""
    m, least = -1, np.inf
    for i in range(x.shape[0]):
        if x[i] < least:
            m, least = i, x[i]
    return m


@_inlined
def _placed(T, points):
    out = np.empty(points.shape)
    for i in range(points.shape[0]):
        for r in range(3):
            out[i, r] = (T[r, 0] * points[i, 0] + T[r, 1] * points[i, 1] + T[r, 2] * points[i, 2]
                         + T[r, 3])
    return out


@_inlined
def _support(points, first, last, walk, adjacent_first, adjacent_last, adjacent, start, T,
             d0, d1, d2, out):
    """out = the point of T (conv(points[first:last])) with the largest dot product with the
    world direction d (turned into the points' frame, not the points into the world); returns
    the vertex index. A hull piece (walk) is climbed from vertex `start` along its edges (on a
    convex polytope a vertex no neighbour beats is the maximum), others are scanned."""
    l0 = T[0, 0] * d0 + T[1, 0] * d1 + T[2, 0] * d2
    l1 = T[0, 1] * d0 + T[1, 1] * d1 + T[2, 1] * d2
    l2 = T[0, 2] * d0 + T[1, 2] * d1 + T[2, 2] * d2
    if walk:
        arg = start if first <= start < last else first
        best = points[arg, 0] * l0 + points[arg, 1] * l1 + points[arg, 2] * l2
        moved = True
        while moved:
            moved = False
            for e in range(adjacent_first[arg], adjacent_last[arg]):
                n = adjacent[e]
                s = points[n, 0] * l0 + points[n, 1] * l1 + points[n, 2] * l2
                if s > best:
                    best, arg, moved = s, n, True
    else:
        best, arg = -np.inf, first
        for i in range(first, last):
            s = points[i, 0] * l0 + points[i, 1] * l1 + points[i, 2] * l2
            if s > best:
                best, arg = s, i
    x, y, z = points[arg, 0], points[arg, 1], points[arg, 2]
    for r in range(3):
        out[r] = T[r, 0] * x + T[r, 1] * y + T[r, 2] * z + T[r, 3]
    return arg


@_inlined
def _pair_bound(va, fa, la, wa, afa, ala, aa, Ta, vb, fb, lb, wb, afb, alb, ab, Tb, ca, cb,
                enough, tol, iterations, direction, sa, sb):
    """Lower bound on the distance between T_a conv(va[fa:la]) and T_b conv(vb[fb:lb])
    (module docstring): Frank-Wolfe on their Minkowski difference from the difference of
    the pieces' centres ca - cb (world); stops early once the bound reaches `enough`.
    direction (3,): set to the unit v/|v| that gave the bound (a separating direction from
    b towards a when the bound is positive), left as it was when none did. sa, sb (3,):
    scratch."""
    v0, v1, v2 = ca[0] - cb[0], ca[1] - cb[1], ca[2] - cb[2]
    # the centre difference need not lie in the difference set: start from a support point
    ia = _support(va, fa, la, wa, afa, ala, aa, fa, Ta, -v0, -v1, -v2, sa)
    ib = _support(vb, fb, lb, wb, afb, alb, ab, fb, Tb, v0, v1, v2, sb)
    v0, v1, v2 = sa[0] - sb[0], sa[1] - sb[1], sa[2] - sb[2]
    bound = -np.inf
    for _ in range(iterations):
        norm = np.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
        if norm <= FW_FLOOR:
            return max(bound, 0.0)
        # w = argmin over a - b of v . x, each support walked from the last one
        ia = _support(va, fa, la, wa, afa, ala, aa, ia, Ta, -v0, -v1, -v2, sa)
        ib = _support(vb, fb, lb, wb, afb, alb, ab, ib, Tb, v0, v1, v2, sb)
        w0, w1, w2 = sa[0] - sb[0], sa[1] - sb[1], sa[2] - sb[2]
        here = (v0 * w0 + v1 * w1 + v2 * w2) / norm
        if here > bound:
            bound = here
            direction[0], direction[1], direction[2] = v0 / norm, v1 / norm, v2 / norm
        if bound >= enough or norm - bound <= tol * norm:
            break
        e0, e1, e2 = w0 - v0, w1 - v1, w2 - v2
        ee = e0 * e0 + e1 * e1 + e2 * e2
        if ee <= 0.0:
            break
        t = min(max(-(v0 * e0 + v1 * e1 + v2 * e2) / ee, 0.0), 1.0)
        v0, v1, v2 = v0 + t * e0, v1 + t * e1, v2 + t * e2
    return bound


@register_jitable
def _set_bound(V, F, L, I, C, R, W, AF, AL, A, PF, PL, a, Ta, rate_a, VB, FB, LB, IB, CB, RB, WB,
               AFB, ALB, AB, PFB, PLB, b, Tb, rate_b, margin, tol, iterations, hint):
    """The least, over pairs of piece i of geometry a (one piece set) and piece j of
    geometry b (another set, or the same for a robot's own pairs), placed at Ta and Tb, of
    (a lower bound on their distance - margin) / (rate_a[i] + rate_b[j]) (rates indexed
    from each geometry's first piece). With rates 1/2, a lower bound on the geometries'
    distance; with the pieces' motion bounds along an edge (`_piece_rates`), how far in
    edge parameter the geometries certainly stay apart: a piece near a joint axis moves
    far less than its link's farthest point, and only the pair nearest in that measure
    sets the advance.

    Pairs are visited by increasing bounding-sphere value (module docstring), the least
    one first, then only those whose sphere value is below the least value found, and of
    those only the pairs that the plane of the best pair so far (its Frank-Wolfe direction
    u: the distance of two convex sets is at least min u . x over one less max u . y over
    the other) does not already show to be no nearer. Near a large obstacle every sphere
    bound is low (its bounding sphere is large) while the plane bound of most pieces is
    nearly their distance: the plane check costs two support points where Frank-Wolfe
    takes about a dozen iterations.
    hint (1,) int64, in and out: the pair (index i * nb + j) to visit first, as it comes
    back the pair that gave the value: along an edge the nearest pair changes seldom, so it
    sets the plane that skips the others (< 0: the least sphere value's first)."""
    na, nb = PL[a] - PF[a], PLB[b] - PFB[b]
    # borrowed views (zenplan.borrowed: no reference counting), the arrays kept until a
    # return (keep_alive)
    V, F, L, I, C, R, W, AF, AL, A, PF, PL, Ta, rate_a = borrowed(
        (V, F, L, I, C, R, W, AF, AL, A, PF, PL, Ta, rate_a))
    VB, FB, LB, IB, CB, RB, WB, AFB, ALB, AB, PFB, PLB, Tb, rate_b, hint = borrowed(
        (VB, FB, LB, IB, CB, RB, WB, AFB, ALB, AB, PFB, PLB, Tb, rate_b, hint))
    owned = (_placed(Ta, C[PF[a]:PL[a]]), _placed(Tb, CB[PFB[b]:PLB[b]]), np.empty(na * nb),
             np.empty(na * nb), np.empty(na * nb, dtype=np.int64), np.zeros((6, 3)))
    A_, B_, sphere, rate, left, work = borrowed(owned)
    u, found, sa, sb, pa, pb = work[0], work[1], work[2], work[3], work[4], work[5]
    for i in range(na):
        for j in range(nb):
            d = np.sqrt((A_[i, 0] - B_[j, 0]) ** 2 + (A_[i, 1] - B_[j, 1]) ** 2
                        + (A_[i, 2] - B_[j, 2]) ** 2)
            r = max(rate_a[i] + rate_b[j], 1e-12)
            rate[i * nb + j] = r
            sphere[i * nb + j] = (d - R[PF[a] + i] - RB[PFB[b] + j] - margin) / r
    # the pair with the least sphere value first; then only the pairs whose sphere value is
    # below what it gave can lower it: few, visited by increasing sphere value
    m = hint[0] if 0 <= hint[0] < na * nb else max(_least(sphere), 0)
    hint[0] = m
    best = (_piece_pair(V, F, L, I, W, AF, AL, A, PF[a] + m // nb, Ta, A_[m // nb], VB, FB, LB,
                        IB, WB, AFB, ALB, AB, PFB[b] + m % nb, Tb, B_[m % nb], np.inf, tol,
                        iterations, u, pa, pb) - margin) / rate[m]
    if best <= 0.0:
        keep_alive(owned)
        return best
    sphere[m] = np.inf
    # the candidates: pairs whose sphere value is below it (as `best` falls, fewer qualify)
    n = 0
    for k in range(na * nb):
        if sphere[k] < best:
            left[n] = k
            n += 1
    while n > 0:
        pick = 0
        for k in range(1, n):
            if sphere[left[k]] < sphere[left[pick]]:
                pick = k
        m = left[pick]
        if not sphere[m] < best:
            break
        n -= 1
        left[pick] = left[n]
        i, j = PF[a] + m // nb, PFB[b] + m % nb
        _support(V, F[i], L[i], W[i], AF, AL, A, F[i], Ta, -u[0], -u[1], -u[2], sa)
        _support(VB, FB[j], LB[j], WB[j], AFB, ALB, AB, FB[j], Tb, u[0], u[1], u[2], sb)
        plane = (u[0] * (sa[0] - sb[0]) + u[1] * (sa[1] - sb[1]) + u[2] * (sa[2] - sb[2])
                 - I[i] - IB[j])
        if (plane - margin) / rate[m] >= best:
            continue
        pair = (_piece_pair(V, F, L, I, W, AF, AL, A, i, Ta, A_[m // nb], VB, FB, LB, IB, WB,
                            AFB, ALB, AB, j, Tb, B_[m % nb], best * rate[m] + margin, tol,
                            iterations, found, pa, pb) - margin) / rate[m]
        if pair < best:
            best = pair
            hint[0] = m
            u[0], u[1], u[2] = found[0], found[1], found[2]
        if best <= 0.0:
            break
    keep_alive(owned)
    return best


@_inlined
def _piece_pair(V, F, L, I, W, AF, AL, A, i, Ta, ci, VB, FB, LB, IB, WB, AFB, ALB, AB, j, Tb, cj,
                best, tol, iterations, direction, sa, sb):
    """The lower bound of piece i of one set and piece j of another (world centres ci, cj);
    a pair whose bound reaches `best` cannot lower it and stops there. direction, sa, sb:
    as in `_pair_bound`."""
    return _pair_bound(V, F[i], L[i], W[i], AF, AL, A, Ta, VB, FB[j], LB[j], WB[j], AFB, ALB, AB,
                       Tb, ci, cj, best + I[i] + IB[j], tol, iterations, direction, sa,
                       sb) - I[i] - IB[j]


@_inlined
def _piece_rates(T, pose, first, last, C, R, body, c, dq, span, axis, prismatic, carried, out,
                 centres):
    """out[k - first] = how far any point of piece k (of a geometry of `body` placed at
    pose) moves per unit of edge parameter along the joint velocity dq, anywhere within
    `span` (edge parameter) of the joint transforms T, through the joints deeper than c:
    as fast.link_motion for a link, from the piece's bounding sphere (C[k], R[k]) instead
    of the link's. Joint j moves a point by at most |dq_j| times its distance to j's axis,
    that distance measured at T plus what the deeper joints move the point within the span.
    centres[k] = the piece's centre in the world, on the way."""
    for k in range(first, last):
        for r in range(3):
            centres[k, r] = (pose[r, 0] * C[k, 0] + pose[r, 1] * C[k, 1] + pose[r, 2] * C[k, 2]
                             + pose[r, 3])
        x0, x1, x2 = centres[k, 0], centres[k, 1], centres[k, 2]
        deeper = 0.0
        for j in range(T.shape[0] - 1, c, -1):
            if not carried[body, j]:
                continue
            if prismatic[j]:
                reach = 1.0
            else:
                reach = _axis_distance(T, j, axis, x0, x1, x2) + R[k] + span * deeper
            deeper += dq[j - 1] * reach
        out[k - first] = deeper


@_inlined
def _place_with_rates(T, geometries, body, c, dq, span, axis, prismatic, g_joint, g_local,
                      carried, C, R, PF, PL, poses, rates, centres):
    """poses[g], rates[PF[g]:PL[g]] and the pieces' world centres (`_piece_rates`) of the
    geometries of `body` at the joint transforms T."""
    for x in range(geometries.shape[0]):
        g = geometries[x]
        _place_geometry(T, g_joint, g_local, g, poses[g])
        _piece_rates(T, poses[g], PF[g], PL[g], C, R, body, c, dq, span, axis, prismatic,
                     carried, rates[PF[g]:PL[g]], centres)


@njit(cache=True)
def certify_pair(qa, qb, start, end, i, j, c, a_geometries, b_geometries, least, parent,
                 placement, axis, prismatic, g_joint, g_local, carried, V, F, L, I, C, R, W, AF,
                 AL, A, PF, PL):
    """Conservative advancement of the checked pair of bodies i and j (their deepest common
    joint c; geometries a_geometries, b_geometries) over [start, end] of the edge qa -> qb,
    with the pieces' distance bounds and motion bounds, as the exact layer's does with
    exact distances: returns how far from start it certified (>= end: all), stopping where
    a state certifies less than `least` either side (the exact layer goes on from there).

    At each state the advance is the least over piece pairs of their distance bound over
    their motion bound (`_set_bound` with `_piece_rates`), the rates holding within `span`
    of the state: the advance is capped at that span, and the next state's span is twice
    the advance found (the whole stretch at first)."""
    # borrowed views (zenplan.borrowed: no reference counting), the arrays kept until a
    # return (keep_alive)
    qa, qb, a_geometries, b_geometries, parent, placement, axis, prismatic = borrowed(
        (qa, qb, a_geometries, b_geometries, parent, placement, axis, prismatic))
    g_joint, g_local, carried, V, F, L, I, C, R, W, AF, AL, A, PF, PL = borrowed(
        (g_joint, g_local, carried, V, F, L, I, C, R, W, AF, AL, A, PF, PL))
    # hints: the nearest piece pairs
    owned = (np.abs(qb - qa), np.empty(qa.shape[0]), np.empty((parent.shape[0], 3, 4)),
             np.empty((g_joint.shape[0], 3, 4)), np.empty(R.shape[0]), np.empty((R.shape[0], 3)),
             np.full((a_geometries.shape[0], b_geometries.shape[0]), -1))
    dq, q, T, poses, rates, centres, hints = borrowed(owned)
    covered, guess, ahead_lo, ahead_hi = start, 0.0, np.inf, np.inf
    span = end - start
    while covered < end:
        t = min(covered + guess, end)
        for k in range(q.shape[0]):
            q[k] = qa[k] + t * (qb[k] - qa[k])
        _joint_transforms(q, parent, placement, axis, prismatic, T)
        _place_with_rates(T, a_geometries, i, c, dq, span, axis, prismatic, g_joint, g_local,
                          carried, C, R, PF, PL, poses, rates, centres)
        _place_with_rates(T, b_geometries, j, c, dq, span, axis, prismatic, g_joint, g_local,
                          carried, C, R, PF, PL, poses, rates, centres)
        a = np.inf
        for x in range(a_geometries.shape[0]):
            ga = a_geometries[x]
            for y in range(b_geometries.shape[0]):
                gb = b_geometries[y]
                a = min(a, _set_bound(V, F, L, I, C, R, W, AF, AL, A, PF, PL, ga, poses[ga],
                                      rates[PF[ga]:PL[ga]], V, F, L, I, C, R, W, AF, AL, A, PF,
                                      PL, gb, poses[gb], rates[PF[gb]:PL[gb]], BOUND_MARGIN,
                                      FW_TOLERANCE, FW_ITERATIONS, hints[x, y:y + 1]))
        a = min(a, span)
        if not a >= least:
            break
        span = min(2 * a, end - start)
        if t - a <= covered:
            covered, guess = t + a, a
        else:                                   # a gap before t: certify from covered
            ahead_lo, ahead_hi, guess = t - a, t + a, 0.0
        if covered >= ahead_lo:
            covered, ahead_lo, ahead_hi = max(covered, ahead_hi), np.inf, np.inf
    keep_alive(owned)
    return covered


@_inlined
def _flat_bound(V, F, L, I, W, AF, AL, A, PF, PL, g, T, rates, normal, offset, plane, margin):
    """The least over the pieces k of geometry g (placed at T) of (a lower bound on their
    distance to a halfspace n . x <= offset (their lowest point along n above it) or,
    two-sided, a plane n . x = offset, less margin) / rates[k - PF[g]]: as `_set_bound`
    for a flat obstacle."""
    out = np.empty(3)
    below, below_rated = np.inf, np.inf
    above, above_rated = np.inf, np.inf
    for k in range(PF[g], PL[g]):
        r = max(rates[k - PF[g]], 1e-12)
        _support(V, F[k], L[k], W[k], AF, AL, A, F[k], T, -normal[0], -normal[1], -normal[2], out)
        low = out[0] * normal[0] + out[1] * normal[1] + out[2] * normal[2] - I[k] - offset
        below = min(below, low)
        below_rated = min(below_rated, (low - margin) / r)
        if plane:
            _support(V, F[k], L[k], W[k], AF, AL, A, F[k], T, normal[0], normal[1], normal[2],
                     out)
            high = offset - (out[0] * normal[0] + out[1] * normal[1] + out[2] * normal[2] + I[k])
            above = min(above, high)
            above_rated = min(above_rated, (high - margin) / r)
    if not plane or below > 0:
        return below_rated
    return above_rated if above > 0 else max(below_rated, above_rated)


@njit(cache=True)
def certify_world_pieces(qa, qb, start, end, b, geometries, least, parent, placement, axis,
                         prismatic, g_joint, g_local, carried, V, F, L, I, C, R, W, AF, AL, A,
                         PF, PL, VO, FO, LO, IO, CO, RO, WO, AFO, ALO, AO, PFO, PLO, o_pose,
                         o_piece, o_normal, o_offset, o_plane, o_pad, o_sphere, skip):
    """Conservative advancement of body b (its geometries) against the world over [start,
    end] of the edge qa -> qb with the pieces' distance and motion bounds, as `certify_pair`
    does for a pair: returns how far from start it certified. Obstacle o is geometry
    o_piece[o] of the world's piece set at o_pose[o] (padding included in the pieces), or,
    where o_piece[o] < 0, a halfspace or plane (o_normal, o_offset, o_plane; o_pad taken off
    its bound); o_sphere (O, 4) a sphere around it (radius inf for flat ones); skip[o]:
    never checked against b."""
    # borrowed views (zenplan.borrowed: no reference counting), the arrays kept until the
    # return (keep_alive)
    qa, qb, geometries, parent, placement, axis, prismatic, g_joint, g_local, carried = borrowed(
        (qa, qb, geometries, parent, placement, axis, prismatic, g_joint, g_local, carried))
    V, F, L, I, C, R, W, AF, AL, A, PF, PL = borrowed((V, F, L, I, C, R, W, AF, AL, A, PF, PL))
    VO, FO, LO, IO, CO, RO, WO, AFO, ALO, AO, PFO, PLO = borrowed(
        (VO, FO, LO, IO, CO, RO, WO, AFO, ALO, AO, PFO, PLO))
    o_pose, o_piece, o_normal, o_offset, o_plane, o_pad, o_sphere, skip = borrowed(
        (o_pose, o_piece, o_normal, o_offset, o_plane, o_pad, o_sphere, skip))
    # rates of the world's pieces: still (obstacles do not move); hints: nearest piece pairs
    owned = (np.abs(qb - qa), np.empty(qa.shape[0]), np.empty((parent.shape[0], 3, 4)),
             np.empty((g_joint.shape[0], 3, 4)), np.empty(R.shape[0]), np.zeros(RO.shape[0]),
             np.empty((R.shape[0], 3)), np.full((geometries.shape[0], o_pose.shape[0]), -1),
             np.empty(o_pose.shape[0]))
    dq, q, T, poses, rates, still, centres, hints, coarse = borrowed(owned)
    covered, guess, ahead_lo, ahead_hi = start, 0.0, np.inf, np.inf
    span = end - start
    while covered < end:
        t = min(covered + guess, end)
        for k in range(q.shape[0]):
            q[k] = qa[k] + t * (qb[k] - qa[k])
        _joint_transforms(q, parent, placement, axis, prismatic, T)
        _place_with_rates(T, geometries, b, 0, dq, span, axis, prismatic, g_joint, g_local,
                          carried, C, R, PF, PL, poses, rates, centres)
        a = np.inf
        for x in range(geometries.shape[0]):
            ga = geometries[x]
            # obstacles nearest first by bounding spheres (over the fastest piece's rate),
            # until the next cannot certify less
            c = centres[PF[ga]:PL[ga]]
            reach, fastest = 0.0, 1e-12
            cx = cy = cz = 0.0
            for k in range(c.shape[0]):
                cx += c[k, 0] / c.shape[0]
                cy += c[k, 1] / c.shape[0]
                cz += c[k, 2] / c.shape[0]
                fastest = max(fastest, rates[PF[ga] + k])
            for k in range(c.shape[0]):
                reach = max(reach, np.sqrt((c[k, 0] - cx) ** 2 + (c[k, 1] - cy) ** 2
                                           + (c[k, 2] - cz) ** 2) + R[PF[ga] + k])
            for o in range(o_pose.shape[0]):
                coarse[o] = np.inf if skip[o] else (
                    np.sqrt((o_sphere[o, 0] - cx) ** 2 + (o_sphere[o, 1] - cy) ** 2
                            + (o_sphere[o, 2] - cz) ** 2)
                    - o_sphere[o, 3] - reach - BOUND_MARGIN) / fastest
            while True:
                o = _least(coarse)
                if o < 0 or not coarse[o] < a:
                    break
                coarse[o] = np.inf
                if o_piece[o] < 0:
                    here = _flat_bound(V, F, L, I, W, AF, AL, A, PF, PL, ga, poses[ga],
                                       rates[PF[ga]:PL[ga]], o_normal[o], o_offset[o],
                                       o_plane[o], o_pad[o] + BOUND_MARGIN)
                else:
                    here = _set_bound(V, F, L, I, C, R, W, AF, AL, A, PF, PL, ga, poses[ga],
                                      rates[PF[ga]:PL[ga]], VO, FO, LO, IO, CO, RO, WO, AFO,
                                      ALO, AO, PFO, PLO, o_piece[o], o_pose[o], still,
                                      BOUND_MARGIN, FW_TOLERANCE, FW_ITERATIONS, hints[x, o:o + 1])
                a = min(a, here)
        a = min(a, span)
        if not a >= least:
            break
        span = min(2 * a, end - start)
        if t - a <= covered:
            covered, guess = t + a, a
        else:                                   # a gap before t: certify from covered
            ahead_lo, ahead_hi, guess = t - a, t + a, 0.0
        if covered >= ahead_lo:
            covered, ahead_lo, ahead_hi = max(covered, ahead_hi), np.inf, np.inf
    keep_alive(owned)
    return covered


@njit(cache=True)
def pair_table(parent, placement, axis, prismatic, g_joint, g_local, a_geometries, b_geometries,
               joints, lo, h, n, rho, lip, cap, V, F, L, I, C, R, W, AF, AL, A, PF, PL):
    """The clearance table of a checked pair from the convex pieces of its geometries
    (a_geometries, b_geometries of one piece set), in the format of fast.pair_table: nodes
    (n[0] * n[1], 3), row i1 * n[1] + i2 for the node x with joints[m] at lo[m] + i_m h[m]
    (joints[1] = 0: one joint, n[1] = 1), the other joints at 0 (they move the pair
    rigidly): (D, L1, L2).

    Claim: for every q with |q_jm - x_jm| <= rho[m] (m = 1, 2), the distance between the
    pair's geometries is at least D - |q_j1 - x_j1| L1 - |q_j2 - x_j2| L2.

    Proof, as fast.pair_table's for spheres: lip[k, m] bounds how far a point of piece k
    moves per radian of joint m in every configuration (the distance from its bounding
    sphere's centre to the axis, plus its radius; 0 when joint m does not carry it), so the
    distance of pieces pa, pb changes by at most sum_m |q_jm - x_jm| L_m(pa, pb) on the way
    from x to q, L_m = lip[pa, m] + lip[pb, m]. D = min(cap, the least piece bound at x)
    (less BOUND_MARGIN and 1e-9 m), and L_m the maximum of L_m(pa, pb) over the "active"
    pairs, those whose bound at x less sum_m rho[m] L_m(pa, pb) is not above D (a pair's
    bound: its bounding spheres', or Frank-Wolfe's where that is not enough to show it
    inactive). An inactive pair stays farther than D within the cell, an active one at least
    D - sum_m |q_jm - x_jm| L_m; the pieces cover the geometries.
    """
    G = g_joint.shape[0]
    T = np.empty((parent.shape[0], 3, 4))
    poses = np.empty((G, 3, 4))
    half = np.full(R.shape[0], 0.5)
    hints = np.full((a_geometries.shape[0], b_geometries.shape[0]), -1)
    direction, pa, pb = np.zeros(3), np.empty(3), np.empty(3)
    q = np.zeros(parent.shape[0] - 1)
    out = np.empty((n[0] * n[1], 3))
    for i1 in range(n[0]):
        for i2 in range(n[1]):
            _table_node(q, joints, lo, h, i1, i2)
            _joint_transforms(q, parent, placement, axis, prismatic, T)
            for x in range(a_geometries.shape[0]):
                _place_geometry(T, g_joint, g_local, a_geometries[x], poses[a_geometries[x]])
            for y in range(b_geometries.shape[0]):
                _place_geometry(T, g_joint, g_local, b_geometries[y], poses[b_geometries[y]])
            best = cap
            for x in range(a_geometries.shape[0]):
                ga = a_geometries[x]
                for y in range(b_geometries.shape[0]):
                    gb = b_geometries[y]
                    best = min(best, _set_bound(V, F, L, I, C, R, W, AF, AL, A, PF, PL, ga,
                                                poses[ga], half[PF[ga]:PL[ga]], V, F, L, I, C,
                                                R, W, AF, AL, A, PF, PL, gb, poses[gb],
                                                half[PF[gb]:PL[gb]], 0.0, FW_TOLERANCE,
                                                FW_ITERATIONS, hints[x, y:y + 1]))
            best -= BOUND_MARGIN + 1e-9
            L1, L2 = 0.0, 0.0
            for x in range(a_geometries.shape[0]):
                ga = a_geometries[x]
                ca = _placed(poses[ga], C[PF[ga]:PL[ga]])
                for y in range(b_geometries.shape[0]):
                    gb = b_geometries[y]
                    cb = _placed(poses[gb], C[PF[gb]:PL[gb]])
                    for i in range(PF[ga], PL[ga]):
                        for j in range(PF[gb], PL[gb]):
                            m1, m2 = lip[i, 0] + lip[j, 0], lip[i, 1] + lip[j, 1]
                            if m1 <= L1 and m2 <= L2:       # cannot raise them
                                continue
                            slack = rho[0] * m1 + rho[1] * m2
                            u, w = ca[i - PF[ga]], cb[j - PF[gb]]
                            sphere = (np.sqrt((u[0] - w[0]) ** 2 + (u[1] - w[1]) ** 2
                                              + (u[2] - w[2]) ** 2) - R[i] - R[j])
                            if sphere - slack > best:
                                continue
                            bound = _piece_pair(V, F, L, I, W, AF, AL, A, i, poses[ga], u, V, F,
                                                L, I, W, AF, AL, A, j, poses[gb], w,
                                                best + slack + BOUND_MARGIN, FW_TOLERANCE,
                                                FW_ITERATIONS, direction, pa, pb) - BOUND_MARGIN
                            if bound - slack > best:
                                continue
                            L1, L2 = max(L1, m1), max(L2, m2)
            k = i1 * n[1] + i2
            out[k, 0], out[k, 1], out[k, 2] = best, L1, L2
    return out
