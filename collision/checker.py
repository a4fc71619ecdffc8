"""State, edge and clearance queries for one world: cheap proofs in front of exact python-fcl.

The sphere layer (collision/fast.py) may only answer "certainly free". Where it cannot,
two more numba proofs come first: a robot surface point strictly inside an obstacle (a
certain collision, `fast._witness`) and a plane between an obstacle and a link's hull
vertices (certainly apart, `fast.separated`). Then each mesh's convex hull, queried with
coal (collision/hulls.py), then the shapes' convex pieces (collision/pieces.py, numba
distance bounds), and only where pieces touch, exact FCL (BVH meshes and primitives),
which stays the authority.

Edges are certified, not only sampled: a piece of an edge centred at a state is free
when that state is free with every shape grown by the farthest any of its points can
move within the piece (bounded from the joint steps and the shape's distance to each
joint axis, as in adaptive dynamic collision checking). Pieces the spheres cannot
certify are halved, then certified by conservative advancement: with separating-plane
bounds in numba as far as they reach, then with convex-piece bounds (per link against the
world, per checked pair), then with hull and exact FCL distances for what is left.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from dataclasses import dataclass
from functools import cached_property, lru_cache
from time import perf_counter

import fcl
import numpy as np
import pinocchio as pin

from zenplan import compiling
from zenplan.collision import fast
from zenplan.collision.defaults import DEFAULT_RESOLUTION
from zenplan.collision.disk_cache import cached
from zenplan.collision.hulls import MARGIN, Hulls, bounding_sphere
from zenplan.collision.layer_stats import LayerStats
from zenplan.collision import pieces as pieces_module
from zenplan.collision.pieces import PieceSet, shape_pieces
from zenplan.collision.shapes import fcl_geometry, grown, inflatable, mesh_hull, world_plane
from zenplan.collision.spheres import link_spheres
from zenplan.worlds.model import PRIMITIVE_KINDS, Placed, Shape, World, frame_id, joint_axes

log = logging.getLogger("zenplan.collision")

# spheres per group of the sphere layer's link -> group -> sphere hierarchy
GROUP_SIZE = 6
# witness points per cluster (`_surface_arrays`)
WITNESS_CLUSTER = 32
# m: min_clearance's sphere bounds descend to a link's spheres only where its bounding
# sphere comes this close to the obstacle or the other link; farther, that sphere's gap is
# the bound. The answer is exact either way (every bound is a valid one): this sets only
# how much work the far pairs get, and a clearance above it costs a few more hull bounds.
# On the verification states of 45 shared Panda problems min_clearance took 0.38x the time
# (1.6 against 4.2 ms), the Kinova's box 0.52x, the UR5's 0.86x (its exact distances of
# fine meshes are most of it), the built-in worlds 0.83x; the same answers, the same exact
# queries. 0.05 and 0.2 m did about as well (the far obstacles are most of the saving)
CLEARANCE_REFINE_BELOW = 0.1
# early rejection tries the exact check at no more than this many piece centres
EARLY_CENTRES = 3
# ... testing their separating planes this many states at a time
SEPARATION_CHUNK = 8
# the exact layer gives up certifying (and reports a collision) below this step (rad)
EXACT_MIN_STEP = 1e-4
# pair clearance tables (fast.pair_table): the largest loss of their bound within a cell (m),
# as a fraction of the pair's median clearance and at least TABLE_MIN_LOSS, with at most
# TABLE_NODES nodes, values capped at TABLE_CAP (m: only clearances below the spheres'
# growth over an edge piece matter)
TABLE_LOSS = 0.15
TABLE_MIN_LOSS = 0.001
TABLE_NODES = 40_000
TABLE_CAP = 0.1
# a pair whose sphere table leaves more than this fraction of its cells unproven even without
# motion gets a table from its convex pieces instead (pieces.pair_table), of at most
# PIECE_TABLE_NODES nodes
TABLE_WEAK = 0.25
PIECE_TABLE_NODES = 40_000
TABLE_CACHE_SIZE = 64     # tables kept for reuse by later checkers (up to ~1 MB each)
SPHERE_CACHE_SIZE = 256   # link sphere models kept for reuse by later checkers


class _BudgetSpent(Exception):
    """A check_edge's exact_budget ran out (it answers False)."""


@dataclass(frozen=True, eq=False)
class PendingEdge:
    """An edge check_edge_lazily neither disproved nor certified: its ends (dof,) rad, the
    pieces (k, 2) of edge parameter the sphere layer left uncertain (centre, half width)
    and their failure flags (k, L + P), whose certification `CollisionChecker.finish_edge`
    does."""

    qa: np.ndarray
    qb: np.ndarray
    pieces: np.ndarray
    flags: np.ndarray


@dataclass(frozen=True)
class Contact:
    """A pair of things in collision: robot link and obstacle, or two robot links."""

    first: str
    second: str


@dataclass(frozen=True)
class Clearance:
    """Smallest distance (m) between the robot and the world or between checked link pairs,
    and the pair that has it; negative or zero when in contact."""

    distance: float
    first: str
    second: str


@dataclass(frozen=True, eq=False)
class _Body:
    """A rigid part of the robot: a link's geometry, or an attached object on a link."""

    name: str
    link: str
    frame: int
    geometries: tuple[Placed, ...]


class CollisionChecker:
    """Validity of configurations and straight joint-space edges in one world.

    resolution: rad, the largest joint step between the states an edge check starts
    from; certification refines wherever needed, so the value trades speed, not safety.
    Finer pieces grow the spheres less, so more of an edge is cleared without the exact
    layer: on the 300 MBM problems 0.015 rad plans about 20% faster than 0.05 (0.01 has a
    longer tail).
    A checker owns its pinocchio Data and FCL objects: one per thread or worker.
    """

    def __init__(self, world: World, *, resolution: float = DEFAULT_RESOLUTION,
                 warm: bool = True):
        """warm: compile (or load from numba's cache) the kernels now, while the world
        loads, and build the pair clearance tables; False leaves the kernels to their first
        call and the sphere layer without tables (zenplan.compiling's background compiler)."""
        if not resolution > 0:
            raise ValueError("resolution must be > 0")
        self.world = world
        self.robot = world.robot
        self.resolution = resolution
        self.padding = world.padding
        model = self.robot.model
        self._model = model
        self.bodies = _bodies(world)
        names = [b.name for b in self.bodies]
        ignored = set(self.robot.disabled_pairs | world.allowed_collisions)
        for a in world.attachments:
            ignored |= {frozenset((a.name, a.link))} | {frozenset((a.name, t)) for t in a.touch_links}
        candidates = [(i, j) for i in range(len(names)) for j in range(i + 1, len(names))
                      if frozenset((names[i], names[j])) not in ignored
                      and self.bodies[i].link != self.bodies[j].link]
        # body/obstacle pairs the world allows (e.g. a base bolted to its table)
        self._ignored = np.array([[frozenset((b.name, o.name)) in ignored for o in world.obstacles]
                                  for b in self.bodies], dtype=bool).reshape(len(self.bodies), -1)
        rigid = _rigid_pairs(world, self.bodies, candidates, self._ignored)
        self.checked_pairs = [p for p in candidates if p not in rigid.pairs]
        self._ignored |= rigid.world_free
        self.rigid = rigid
        # entries into each layer and their seconds (planner_stats.collision_layers)
        self.layer_stats = LayerStats()
        # exact-layer queries the running check_edge may still make (see check_edge), and
        # the edges refused because their budget ran out
        self._exact_left = math.inf
        self.over_budget = 0
        self._build_exact()
        self._build_spheres(tables=warm)
        if warm and not CollisionChecker._warmed:
            self._warm_up()
            CollisionChecker._warmed = True

    _warmed = False
    """Whether a checker of this process has run the kernels (`_warm_up`): every world's
    arrays have the same types, so later checkers find them compiled."""

    def _warm_up(self) -> None:
        """Run the kernels once, so numba compiles (or loads its cache) while the world
        loads, not inside a planner's time limit; on a first use those of `warm_up_proofs`
        compile in the background meanwhile (zenplan.compiling). Once per process."""
        q = np.ascontiguousarray((self.robot.lower + self.robot.upper) / 2)
        self.check_states(q[None, :])
        self.check_edge(q, q)
        # the slow path's kernels too (certification)
        qb = q.copy()
        qb[0] += 1e-3
        fast.merged_runs(np.array([[0.5, 0.5]]), np.zeros((1, self._one_flags.shape[1]),
                                                          dtype=np.uint8))
        fast.state_check(self._one_state, self._lower, self._upper, *self._args, self._one_flags)
        fast.certify_world(q, qb, 0.0, 1.0, 0, 1e-3, self._carried, *self._args)
        compiling.wait("collision")
        self.warm_up_proofs()

    def warm_up_proofs(self) -> None:
        """Run the kernels of the proofs behind the sphere layer once (separating planes,
        fast.separated; the exact layer's motion bound, fast.link_motion; the convex pieces'
        kernels of collision/pieces.py, on empty stretches [1, 1] of an edge), so that numba
        compiles them or loads them from its cache."""
        q = np.ascontiguousarray((self.robot.lower + self.robot.upper) / 2)
        qb = q.copy()
        qb[0] += 1e-3
        fast.separated(self._one_state, self._one_flags, *self._args)
        fast.link_motion(q, np.abs(qb - q), *self._chain, *self._links[:3], self._carried, 1.0)
        self._place(q)
        if self.bodies:
            geometries = self._body_geometries[0]
            pieces_module.certify_world_pieces(
                q, qb, 1.0, 1.0, 0, geometries, 1e-3, *self._chain, *self._geometry_frames,
                self._carried, *self._convex.arrays(), *self._world_pieces, self._ignored_rows[0])
            pieces_module.certify_pair(
                q, qb, 1.0, 1.0, 0, 0, 0, geometries, geometries, 1e-3, *self._chain,
                *self._geometry_frames, self._carried, *self._convex.arrays())
            if len(geometries):
                pose = self._geometry_poses[geometries[0]]
                self._convex.bound(geometries[0], pose, geometries[0], pose)

    def warm_up_clearance(self) -> None:
        """Run the spheres' clearance bounds once (fast.clearance_bounds, min_clearance's),
        so that numba compiles them or loads them from its cache: the background compiler's
        last part ("clearance", zenplan.compiling), as no planning waits for it."""
        self._sphere_bounds(self._one_state)

    # -- exact layer ------------------------------------------------------------------

    def _build_exact(self) -> None:
        self._geom_body: list[int] = []
        self._geom_local: list[pin.SE3] = []
        self._objects: list[fcl.CollisionObject] = []
        geometries = []
        for b, body in enumerate(self.bodies):
            for g in body.geometries:
                geometries.append((g.shape, b))
                self._geom_body.append(b)
                self._geom_local.append(pin.SE3(g.pose[:3, :3], g.pose[:3, 3]))
                self._objects.append(fcl.CollisionObject(fcl_geometry(g.shape)))
        self._body_objects = [[k for k, b in enumerate(self._geom_body) if b == i]
                              for i in range(len(self.bodies))]
        self._body_geometries = [np.array(k, dtype=np.int64) for k in self._body_objects]
        self._ignored_rows = [np.ascontiguousarray(self._ignored[b].astype(np.uint8))
                              for b in range(len(self.bodies))]
        pad = self.padding
        self._obstacle_names = [o.name for o in self.world.obstacles]
        self._obstacles = []
        self._obstacle_needs_distance = []
        for o in self.world.obstacles:
            self._obstacles.append(fcl.CollisionObject(fcl_geometry(o.shape, pad),
                                                       fcl.Transform(o.pose[:3, :3], o.pose[:3, 3])))
            self._obstacle_needs_distance.append(pad > 0 and not inflatable(o.shape))
        # unbounded shapes (halfspaces, planes) crash FCL's AABB tree and its distance
        # queries: they are checked pairwise, their distances computed by the hull layer
        self._flat = {k for k, o in enumerate(self.world.obstacles) if o.shape.kind in ("halfspace", "plane")}
        self._world_manager = fcl.DynamicAABBTreeCollisionManager()
        self._world_manager.registerObjects([obj for k, obj in enumerate(self._obstacles)
                                             if k not in self._flat])
        self._world_manager.setup()
        self._distance_obstacles = [k for k, need in enumerate(self._obstacle_needs_distance) if need]
        # per body: use the manager (bounded obstacles) and these obstacles pairwise; bodies
        # with allowed obstacles skip the manager and check every other obstacle pairwise
        self._use_manager = [not self._ignored[b].any() for b in range(len(self.bodies))]
        self._pairwise = [sorted(self._flat) if self._use_manager[b] else
                          [o for o in range(len(self._obstacles)) if not self._ignored[b, o]]
                          for b in range(len(self.bodies))]
        # convex stand-ins, asked first: exact FCL only where they touch or come too close
        self._hulls = Hulls(geometries, self.world.obstacles, pad, self._ignored)
        self._body_hulled = [any(g.shape.kind == "mesh" for g in body.geometries) for body in self.bodies]
        self._pair_hulled = [self._body_hulled[i] or self._body_hulled[j] for i, j in self.checked_pairs]
        # convex pieces of every geometry (collision/pieces.py): bounds between the hulls and FCL
        self._convex = _piece_set([shape for shape, _ in geometries])
        self._world_pieces = self._world_piece_arrays()
        self._request = fcl.CollisionRequest()
        self._placed: bytes | None = None              # the q (bytes) poses are computed at
        # per geometry: its joint and pose in the joint's frame; its world pose at q
        model = self._model
        self._geometry_frames = (
            np.array([model.frames[self.bodies[b].frame].parentJoint for b in self._geom_body],
                     dtype=np.int64),
            np.array([(model.frames[self.bodies[b].frame].placement * local).homogeneous[:3]
                      for b, local in zip(self._geom_body, self._geom_local)]).reshape(-1, 3, 4))
        self._geometry_poses = np.empty((len(self._objects), 3, 4))
        self._hull_placed = np.zeros(len(self.bodies), dtype=bool)
        self._fcl_placed = np.zeros(len(self.bodies), dtype=bool)

    def _world_piece_arrays(self) -> tuple:
        """The world as certify_world_pieces takes it: the obstacles' convex pieces, padding
        included (one piece set), their poses, the halfspaces and planes, bounding spheres."""
        pad, obstacles = self.padding, self.world.obstacles
        O = len(obstacles)
        pieces, o_piece = [], np.full(O, -1, dtype=np.int64)
        o_pose, o_normal = np.zeros((O, 3, 4)), np.zeros((O, 3))
        o_offset, o_pad = np.zeros(O), np.zeros(O)
        o_plane = np.zeros(O, dtype=np.uint8)
        for o, obstacle in enumerate(obstacles):
            shape = obstacle.shape
            o_pose[o] = obstacle.pose[:3]
            if shape.kind in ("halfspace", "plane"):
                o_normal[o], o_offset[o] = world_plane(grown(shape, pad), obstacle.pose)
                o_plane[o] = shape.kind == "plane"
                o_pad[o] = pad if shape.kind == "plane" else 0.0     # planes do not grow
                continue
            if inflatable(shape):
                part = shape_pieces(grown(shape, pad))
            else:                # meshes: their padding as the pieces' inflation
                part = shape_pieces(shape)
                part = dataclasses.replace(part, inflation=part.inflation + pad,
                                           radii=part.radii + pad)
            o_piece[o] = len(pieces)
            pieces.append(part)
        world = PieceSet.of(pieces) if pieces else PieceSet.of([shape_pieces(Shape("sphere", radius=1.0))])
        self._obstacle_pieces = (world, o_piece)       # also min_clearance's bounds
        return (*world.arrays(), o_pose, o_piece, o_normal, o_offset, o_plane, o_pad,
                np.ascontiguousarray(self._hulls.spheres.reshape(O, 4)))

    def _place(self, q: np.ndarray, bodies=None, exact: bool = True) -> None:
        """The poses at q of the given bodies' stand-ins (bodies None: all), and of their
        FCL objects when `exact`; work already done for this q is kept."""
        q = np.array(q, dtype=float)        # writable float64: one kernel signature
        key = q.tobytes()
        if key != self._placed:
            self._placed = key
            hulls = self._hulls
            fast.geometry_poses(q, *self._chain, *self._geometry_frames, hulls.spheres, hulls.reach,
                                hulls.skip, self._geometry_poses, hulls.bounds)
            self._hull_placed[:] = False
            self._fcl_placed[:] = False
        poses = self._geometry_poses
        for b in range(len(self.bodies)) if bodies is None else bodies:
            if not self._hull_placed[b]:
                self._hull_placed[b] = True
                for k in self._body_objects[b]:
                    self._hulls.place(k, poses[k, :, :3], poses[k, :, 3])
            if exact and not self._fcl_placed[b]:
                self._fcl_placed[b] = True
                for k in self._body_objects[b]:
                    self._objects[k].setRotation(poses[k, :, :3])
                    self._objects[k].setTranslation(poses[k, :, 3])

    def _involved(self, bodies, pairs):
        """The bodies a query over these bodies and checked-pair indices touches (None: all)."""
        if bodies is None or pairs is None:
            return None
        return {*bodies, *(i for p in pairs for i in self.checked_pairs[p])}

    def _exact_collides(self, q: np.ndarray, bodies=None, pairs=None) -> bool:
        """Exact FCL answer at q (padding included) for the given bodies against the world
        and the given checked-pair indices (None: all); assumes q within limits. A geometry
        whose stand-in is clear is clear; only where the stand-in touches is FCL asked."""
        started, exact = perf_counter(), None      # exact: seconds in FCL, None: not asked
        self._place(q, self._involved(bodies, pairs), exact=False)
        hulls = self._hulls
        try:
            for b in range(len(self.bodies)) if bodies is None else bodies:
                for k in self._body_objects[b]:
                    if hulls.world_collides(k):
                        if exact is None:
                            self._spend_exact()
                        asked = perf_counter()
                        self._place(q, [b])
                        hit = self._world_collides(b, k)
                        exact = (exact or 0.0) + perf_counter() - asked
                        if hit:
                            return True
            request = self._request
            for p in range(len(self.checked_pairs)) if pairs is None else pairs:
                i, j = self.checked_pairs[p]
                for a in self._body_objects[i]:
                    for b in self._body_objects[j]:
                        if hulls.pair_collides(a, b):
                            if exact is None:
                                self._spend_exact()
                            asked = perf_counter()
                            self._place(q, [i, j])
                            hit = fcl.collide(self._objects[a], self._objects[b], request,
                                              fcl.CollisionResult())
                            exact = (exact or 0.0) + perf_counter() - asked
                            if hit:
                                return True
            return False
        finally:
            stats = self.layer_stats
            stats.record("hulls", perf_counter() - started - (exact or 0.0))
            if exact is not None:
                stats.record("exact", exact)

    def _world_collides(self, b: int, k: int) -> bool:
        """True if the placed FCL object of geometry k of body b touches the (padded) world."""
        obj = self._objects[k]
        request = self._request
        if self._use_manager[b]:
            cdata = fcl.CollisionData(request=request)
            self._world_manager.collide(obj, cdata, fcl.defaultCollisionCallback)
            if cdata.result.is_collision:
                return True
        if any(fcl.collide(obj, self._obstacles[o], request, fcl.CollisionResult())
               for o in self._pairwise[b]):
            return True
        return any(not self._ignored[b, o] and self._distance(k, o) < self.padding
                   for o in self._distance_obstacles)

    def _distance(self, k: int, o: int) -> float:
        """Exact distance from placed robot geometry k to obstacle o (as the checker pads
        it); signed for halfspaces and planes, which the hull layer computes (python-fcl's
        distance to them crashes)."""
        if o in self._flat:
            return self._hulls.flat_distance(k, o)
        return fcl.distance(self._objects[k], self._obstacles[o], fcl.DistanceRequest(),
                            fcl.DistanceResult())

    def _body_clearances(self, q: np.ndarray, bodies, pairs, exact: bool) -> tuple[dict, dict]:
        """Distances at q from the given bodies to the world, {body: distance (padding
        subtracted)}, and between the given checked pairs, {pair index: distance}: exact
        FCL distances, or the stand-ins' lower bounds."""
        if exact:
            self._spend_exact()
        self._place(q, self._involved(bodies, pairs), exact=exact)
        hulls = self._hulls
        world = {}
        for b in bodies:
            d = np.inf
            for k in self._body_objects[b]:
                if not exact:
                    d = min(d, hulls.world_distance(k))
                    continue
                if self._use_manager[b]:
                    ddata = fcl.DistanceData()
                    self._world_manager.distance(self._objects[k], ddata, fcl.defaultDistanceCallback)
                    d = min(d, ddata.result.min_distance)
                for o in self._pairwise[b]:
                    d = min(d, self._distance(k, o))
                for o in self._distance_obstacles:
                    if not self._ignored[b, o]:
                        d = min(d, self._distance(k, o) - self.padding)
            world[b] = d
        out = {}
        for p in pairs:
            i, j = self.checked_pairs[p]
            out[p] = min(fcl.distance(self._objects[a], self._objects[b], fcl.DistanceRequest(),
                                      fcl.DistanceResult()) if exact else hulls.pair_distance(a, b)
                         for a in self._body_objects[i] for b in self._body_objects[j])
        return world, out

    # -- sphere layer -----------------------------------------------------------------

    def _build_spheres(self, tables: bool = True) -> None:
        model = self._model
        robot = _robot_spheres(model, self.bodies, self.robot.lower, self.robot.upper)
        self._chain = robot.chain
        self._s_joint, self._s_local = robot.s_joint, robot.s_local
        self._s_radius, self._s_group = robot.s_radius, robot.s_group
        self._groups, self._links = robot.groups, robot.links
        self._sweep, self._carried = robot.sweep, robot.carried
        parent, placement, axis, prismatic = self._chain
        self._one_state = np.zeros((1, model.nq))
        self._one_flags = np.zeros((1, len(self.bodies) + len(self.checked_pairs)), dtype=np.uint8)
        self._lower, self._upper = np.array(self.robot.lower), np.array(self.robot.upper)
        self._pieces = np.empty((256, 2))         # edge_check scratch: pieces the spheres leave
        self._piece_flags = np.empty((256, self._one_flags.shape[1]), dtype=np.uint8)
        joints = [model.frames[b.frame].parentJoint for b in self.bodies]
        self._pair_joint = [_common_ancestor(model, joints[i], joints[j]) for i, j in self.checked_pairs]
        self._pairs = np.array([(i, j, c) for (i, j), c in zip(self.checked_pairs, self._pair_joint)],
                               dtype=np.int64).reshape(-1, 3)
        world = dict(zip(("box_c", "box_r", "box_h", "cap_a", "cap_b", "cap_r", "hs_n", "hs_d",
                          "o_cull", "skip"),
                         _world_arrays(self.world.obstacles, self.padding, self._ignored)))
        self._sphere_order = np.array(sphere_layer_order(self.world.obstacles), dtype=np.int64)
        P = len(self._pairs)
        arrays = dict(placement=placement, axis=axis, l_local=self._links[1], l_radius=self._links[2],
                      g_local=self._groups[0], g_radius=self._groups[1], s_local=self._s_local,
                      s_radius=self._s_radius, **world, parent=parent, prismatic=prismatic,
                      l_joint=self._links[0], l_gfirst=self._links[3], l_glast=self._links[4],
                      g_first=self._groups[2], g_last=self._groups[3], pairs=self._pairs,
                      l_sweep=robot.l_sweep,
                      t_meta=np.zeros((P, 8)), t_grid=np.zeros((P, 6)), t_nodes=np.zeros((0, 3)),
                      **self._witness_arrays(robot))
        if tables:
            arrays.update(self._pair_tables(lambda: fast.pack(arrays), robot))
        self._whole = arrays["v_whole"].astype(bool)
        # the sphere-layer model, packed as the kernels of collision/fast.py take it
        self._args = fast.pack(arrays)

    def _witness_arrays(self, robot: _RobotSpheres) -> dict:
        """Surface points of the bodies (mesh hull vertices, box corners: robot.surface) and
        the obstacles FCL holds as bounded primitives, as the packed witness fields: a
        surface point strictly inside an obstacle proves a collision without the exact
        layer (fast._witness), a plane between an obstacle and the points' hull its absence
        (fast.separated)."""
        _, _, v_local, spanned, clusters = robot.surface
        kinds, poses, sizes, columns = [], [], [], []
        for k, o in enumerate(self.world.obstacles):
            s, pose = grown(o.shape, self.padding), o.pose[:3].copy()     # as FCL holds it
            if s.kind == "box":
                kind, size = 0, np.asarray(s.size) / 2
            elif s.kind == "sphere":
                kind, size = 1, [s.radius, 0, 0]
            elif s.kind == "cylinder":
                kind, size = 2, [s.radius, s.length / 2, 0]
            elif s.kind == "capsule":
                kind, size = 3, [s.radius, s.length / 2, 0]
            elif s.kind == "halfspace":
                pose[:, 2], offset = world_plane(s, o.pose)
                kind, size = 4, [offset, 0, 0]
            else:       # meshes, planes, unpadded cones: no exact inside test here
                continue
            kinds.append(kind)
            poses.append(pose)
            sizes.append(np.asarray(size, dtype=float))
            columns.append(k)
        listed = [all(self._ignored[b, k] or k in columns for k in range(len(self.world.obstacles)))
                  for b in range(len(self.bodies))]
        return dict(**clusters,
                    v_whole=np.array([a and b for a, b in zip(spanned, listed)], dtype=np.int64),
                    v_local=v_local, w_kind=np.array(kinds, dtype=np.int64),
                    w_pose=np.array(poses).reshape(-1, 3, 4), w_size=np.array(sizes).reshape(-1, 3),
                    w_skip=self._ignored[:, columns].reshape(len(self.bodies), len(columns)))

    def _pair_tables(self, packing, robot: _RobotSpheres) -> dict:
        """Clearance tables (fast.pair_table, pieces.pair_table) of the checked pairs whose
        relative pose hangs on one or two revolute joints with finite limits, as the packed
        fields t_meta, t_grid and t_nodes; shared between the checkers of one robot
        (robot.tables by pair, bodies and common joint; robot.table_fields by the checked
        pairs: worlds of one robot usually check the same), between robots with the same
        spheres (_TABLE_CACHE) and between processes (collision/disk_cache.py). packing()
        gives the packed sphere model a new table is built from."""
        key = self._pairs.tobytes()
        if key not in robot.table_fields:
            robot.table_fields[key] = self._pair_table_fields(packing, robot.tables)
        return robot.table_fields[key]

    def _pair_table_fields(self, packing, tables: dict) -> dict:
        P = len(self._pairs)
        meta, grid, nodes, used = np.zeros((P, 8), dtype=np.int64), np.zeros((P, 6)), [], 0
        packed = None
        for p, (a, b, c) in enumerate(self._pairs):
            if (a, b, c) not in tables:
                packed = packing() if packed is None else packed
                tables[a, b, c] = self._new_pair_table(packed, p, a, b)
            if tables[a, b, c] is None:
                continue
            joints2, g, table = tables[a, b, c]
            meta[p] = (1, joints2[0], g[0, 2], joints2[1], g[1, 2], used, g[0, 4], g[1, 4])
            grid[p] = (g[0, 0], g[0, 1], g[0, 3], g[1, 0], g[1, 1], g[1, 3])
            nodes.append(table)
            used += len(table)
        return {"t_meta": meta, "t_grid": grid,
                "t_nodes": np.concatenate(nodes) if nodes else np.zeros((0, 3))}

    def _new_pair_table(self, packed, p: int, a: int, b: int):
        """(joints, grid, nodes) of checked pair p (bodies a, b), or None when its relative
        pose does not hang on one or two revolute joints with finite limits."""
        placement, axis = self._chain[1], self._chain[2]
        l_joint, g_first, g_last = self._links[0], self._groups[2], self._groups[3]
        l_gfirst, l_glast = self._links[3], self._links[4]
        lower, upper = self._lower, self._upper

        def _spheres_of(l):
            return np.arange(g_first[l_gfirst[l]], g_last[l_glast[l] - 1])

        joints2 = self._pair_joints(a, b)
        if joints2 is None:
            return None
        spheres = np.r_[_spheres_of(a), _spheres_of(b)]
        lip = np.zeros((len(self._s_radius), 2))
        for m, j in enumerate(joints2):
            for s in spheres if j else ():
                lip[s, m] = _axis_reach(self._chain, j, self._s_joint[s], self._s_local[s])
        key = (tuple(joints2), placement.tobytes(), axis.tobytes(), lower.tobytes(),
               upper.tobytes(), *((int(l_joint[l]), self._s_local[_spheres_of(l)].tobytes(),
                                   self._s_radius[_spheres_of(l)].tobytes()) for l in (a, b)))
        if key not in _TABLE_CACHE:
            if len(_TABLE_CACHE) >= TABLE_CACHE_SIZE:     # e.g. many attached objects
                _TABLE_CACHE.pop(next(iter(_TABLE_CACHE)))
            joint_ids = np.array(joints2, dtype=np.int64)

            def sphere_nodes(lo, h, n, rho):
                return fast.pair_table(*packed, p, joint_ids, lo, h, n, rho, lip, TABLE_CAP)

            _TABLE_CACHE[key] = cached("pair_tables", (__file__, fast.__file__),
                                       (*key, lip, TABLE_CAP, TABLE_LOSS, TABLE_MIN_LOSS,
                                        TABLE_NODES),
                                       lambda: _pair_table(sphere_nodes, joints2, lower, upper,
                                                           lip.max(axis=0), TABLE_NODES))
        grid, table = _TABLE_CACHE[key]
        worst = table[:, 0] - grid[0, 3] * table[:, 1] - grid[1, 3] * table[:, 2]
        if np.mean(worst <= 0) > TABLE_WEAK:
            return (joints2, *self._piece_table(a, b, joints2))
        return (joints2, grid, table)

    def _piece_table(self, a: int, b: int, joints2: list[int]) -> tuple[np.ndarray, np.ndarray]:
        """(grid, nodes) of the clearance table (pieces.pair_table) of bodies a and b over
        joints2, from their geometries' convex pieces: for pairs close by design (a UR arm's
        base and upper arm, a few millimetres apart), whose spheres' table cannot clear them;
        shared like the sphere tables (_TABLE_CACHE, disk)."""
        parent, placement, axis, prismatic = self._chain
        g_joint, g_local = self._geometry_frames
        V, F, L, I, C, R, W, AF, AL, A, PF, PL = self._convex.arrays()
        lower, upper = self._lower, self._upper
        lip = self._piece_lip(a, b, joints2)
        described = []
        for body in (a, b):
            for g in self._body_geometries[body]:
                pieces = slice(PF[g], PL[g])
                described += [g_joint[g], g_local[g], V[F[PF[g]]:L[PL[g] - 1]],
                              F[pieces] - F[PF[g]], L[pieces] - F[PF[g]], I[pieces], C[pieces],
                              R[pieces], lip[pieces]]
        key = ("pieces", tuple(joints2), placement.tobytes(), axis.tobytes(), lower.tobytes(),
               upper.tobytes(), *(np.asarray(x).tobytes() for x in described))
        if key not in _TABLE_CACHE:
            if len(_TABLE_CACHE) >= TABLE_CACHE_SIZE:
                _TABLE_CACHE.pop(next(iter(_TABLE_CACHE)))
            a_geometries, b_geometries = self._body_geometries[a], self._body_geometries[b]
            joint_ids = np.array(joints2, dtype=np.int64)

            def piece_nodes(lo, h, n, rho):
                return pieces_module.pair_table(
                    parent, placement, axis, prismatic, g_joint, g_local, a_geometries,
                    b_geometries, joint_ids, lo, h, n, rho, lip, TABLE_CAP,
                    *self._convex.arrays())

            _TABLE_CACHE[key] = cached("piece_tables", (__file__, pieces_module.__file__),
                                       (*key[1:], TABLE_CAP, TABLE_LOSS, TABLE_MIN_LOSS,
                                        PIECE_TABLE_NODES),
                                       lambda: _pair_table(piece_nodes, joints2, lower, upper, None,
                                                           PIECE_TABLE_NODES))
        return _TABLE_CACHE[key]

    def _piece_lip(self, a: int, b: int, joints2: list[int]) -> np.ndarray:
        """(pieces, 2): for each convex piece of bodies a and b, a bound (m/rad) on how far
        its points move per radian of joints2[m] in every configuration (its bounding
        sphere's centre's distance to the axis, plus the radius; 0 where the joint does not
        carry it), as pieces.pair_table takes it."""
        parent = self._chain[0]
        g_joint, g_local = self._geometry_frames
        C, R, PF, PL = (self._convex.arrays()[k] for k in (4, 5, 10, 11))
        lip = np.zeros((len(R), 2))
        for body in (a, b):
            for g in self._body_geometries[body]:
                for m, j in enumerate(joints2):
                    if j == 0 or not _carries(parent, j, int(g_joint[g])):
                        continue
                    for k in range(PF[g], PL[g]):
                        centre = g_local[g][:, :3] @ C[k] + g_local[g][:, 3]
                        lip[k, m] = _axis_reach(self._chain, j, int(g_joint[g]), centre) + R[k]
        return lip

    def _pair_joints(self, a: int, b: int) -> list[int] | None:
        """[j1, j2] (j2 = 0: one joint), the joints the relative pose of bodies a and b
        hangs on, or None unless they are one or two revolute joints with finite limits."""
        parent, prismatic = self._chain[0], self._chain[3]
        l_joint = self._links[0]
        model = self._model
        joint_a, joint_b = (model.frames[self.bodies[x].frame].parentJoint for x in (a, b))
        c = _common_ancestor(model, joint_a, joint_b)
        joints = sorted({j for l in (a, b) for j in _joints_below(parent, l_joint[l], c)})
        lower, upper = self._lower, self._upper
        if not 1 <= len(joints) <= 2 or any(prismatic[j] for j in joints) \
                or not np.all(np.isfinite(upper[np.array(joints) - 1] - lower[np.array(joints) - 1])):
            return None
        return (joints + [0])[:2]

    # -- public queries ----------------------------------------------------------------

    def within_limits(self, q: np.ndarray) -> bool:
        return bool(np.all(q >= self.robot.lower) and np.all(q <= self.robot.upper))

    def limit_violations(self, q: np.ndarray) -> list[str]:
        """Names of joints outside their position limits at q."""
        bad = (q < self.robot.lower) | (q > self.robot.upper)
        return [self.robot.joint_names[k] for k in np.flatnonzero(bad)]

    def is_valid(self, q: np.ndarray) -> bool:
        """True if q (dof,) rad is within joint limits and collision-free."""
        self._one_state[0] = q
        started = perf_counter()
        answer = fast.state_check(self._one_state, self._lower, self._upper, *self._args,
                                  self._one_flags)
        self.layer_stats.add("spheres", started)
        if answer < 2:
            return answer == 0
        return not self._exact_collides(self._one_state[0], *self._split(self._one_flags[0]))

    def check_states(self, Q: np.ndarray) -> np.ndarray:
        """(N,) bool validity of the states Q (N, dof)."""
        Q = np.array(Q, dtype=float, order="C")     # a writable copy: one kernel signature
        ok = np.all((Q >= self.robot.lower) & (Q <= self.robot.upper), axis=1)
        flags = np.empty((len(Q), len(self.bodies) + len(self.checked_pairs)), dtype=np.uint8)
        started = perf_counter()
        fast.states_flags(Q, *self._args, flags)
        self.layer_stats.add("spheres", started)
        for i in np.flatnonzero(ok & flags.any(axis=1)):
            ok[i] = self.is_valid(Q[i])
        return ok

    def _split(self, flags: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(bodies, pair indices) a sphere-layer flag row marks as uncertain."""
        n = len(self.bodies)
        return np.flatnonzero(flags[:n]), np.flatnonzero(flags[n:])

    def check_edge(self, qa: np.ndarray, qb: np.ndarray, exact_budget: int | None = None
                   ) -> bool:
        """True if the straight joint-space motion qa -> qb is free along its whole length
        (and both ends are within limits).

        exact_budget: at most this many exact-layer queries (an FCL collision test or a
        set of exact distances at one state); an edge that would need more is answered
        False without a proof either way (counted in `over_budget`). For callers to whom
        a refusal costs only optimality, as a path simplifier's shortcuts: on fine meshes
        an edge grazing a link certifies in steps of tenths of a millimetre at about a
        millisecond of FCL each."""
        self._exact_left = math.inf if exact_budget is None else exact_budget
        try:
            return self._check_edge(qa, qb)
        except _BudgetSpent:
            self.over_budget += 1
            return False
        finally:
            self._exact_left = math.inf

    def check_edge_lazily(self, qa: np.ndarray, qb: np.ndarray) -> bool | PendingEdge:
        """check_edge without the certification of the parts the sphere layer leaves
        uncertain: False when the motion is disproved (an end outside the limits, a certain
        collision, an exact collision at one of the states it probes first), True when the
        fast layers alone certify it free, else a PendingEdge: only that certification
        stands between it and True (`finish_edge` then gives check_edge's answer; of the
        parts it leaves, 0.4% fail on the UR5's box scenes, 4% on the Panda's).
        For a planner growing trees, most of whose edges never become part of a path: it
        certifies only the edges of the path it finds (planner/ompl_planner.py). No exact
        budget: outside check_edge, _exact_left is always infinite."""
        return self._check_edge(qa, qb, lazy=True)

    def _spend_exact(self) -> None:
        """One exact-layer query of the running check_edge's budget (_BudgetSpent past it)."""
        self._exact_left -= 1
        if self._exact_left < 0:
            raise _BudgetSpent

    def _check_edge(self, qa: np.ndarray, qb: np.ndarray, lazy: bool = False
                    ) -> bool | PendingEdge:
        # writable float64 copies: other array types (e.g. read-only named configurations)
        # would make numba compile another specialization of the kernel
        qa, qb = np.array(qa, dtype=float), np.array(qb, dtype=float)
        # a long edge's probe states left uncertain get their exact checks before the scan:
        # qb's alone (an edge usually collides at its new end), or, under an exact budget (a
        # caller expecting refusals, as shortcuts), up to EARLY_CENTRES of them, qb first
        count = self._sphere_pass(qa, qb, True)
        end_checked = False
        if count <= fast.UNCERTAIN_PROBES:
            m = fast.UNCERTAIN_PROBES - count
            end_checked = self._pieces[0, 0] == 1.0
            if self._exact_left == math.inf:
                m = int(end_checked)
            if m:
                states = qa + self._pieces[:m, :1] * (qb - qa)
                if self._any_collides(states, self._piece_flags[:m].copy(), EARLY_CENTRES):
                    return False
            count = self._sphere_pass(qa, qb, False)
        if count <= 0:      # free, or an end outside the limits, or a certain collision
            return count == 0
        pieces, flags = self._pieces[:count].copy(), self._piece_flags[:count].copy()
        # reject early: exact collision at the centres of the first few pieces the spheres
        # left (where no separating plane shows the world apart), the end qb first, the
        # start qa (usually known valid) last; certification covers every piece anyway
        order = _bisection_order(len(pieces))
        if end_checked and pieces[order[0], 0] == 1.0:
            order = order[1:]
        centres = qa + pieces[order, 0][:, None] * (qb - qa)
        if self._any_collides(centres, flags[order], EARLY_CENTRES):
            return False
        if np.array_equal(qa, qb):     # one state (two pieces), and its exact check passed
            return True
        if lazy:                       # the certification of the uncertain pieces is left
            return PendingEdge(qa, qb, pieces, flags)
        return self._certify_pieces(qa, qb, pieces, flags)

    def finish_edge(self, edge: PendingEdge) -> bool:
        """The certification check_edge_lazily left of an edge: check_edge's answer."""
        return self._certify_pieces(edge.qa, edge.qb, edge.pieces, edge.flags)

    def _certify_pieces(self, qa: np.ndarray, qb: np.ndarray, pieces: np.ndarray,
                        flags: np.ndarray) -> bool:
        """True if the uncertain pieces (k, 2) of the edge qa -> qb, with their sphere-layer
        failure flags (k, L + P), are free: touching pieces merged into runs, each certified
        for the bodies and pairs its pieces flag (_certify). The pieces are not halved by
        the sphere layer first: that tested each of them again, and the halves it cleared
        saved the exact layers less than it cost (BENCHMARKS.md, 2026-12-25 c)."""
        runs, run_flags = fast.merged_runs(pieces, flags)
        return all(self._certify(qa, qb, lo, hi, *self._split(f))
                   for (lo, hi), f in zip(runs, run_flags))

    def _any_collides(self, states: np.ndarray, flags: np.ndarray, tries: int) -> bool:
        """True if the exact check finds one of the states (with their sphere-layer flags)
        in collision, asked of at most `tries` of them, in order, skipping those a
        separating plane shows apart (tested a few states at a time: the tries usually end
        within the first)."""
        for first in range(0, len(states), SEPARATION_CHUNK):
            chunk = slice(first, first + SEPARATION_CHUNK)
            started = perf_counter()
            separated = fast.separated(states[chunk], flags[chunk], *self._args)
            self.layer_stats.add("planes", started)
            for q, f, apart in zip(states[chunk], flags[chunk], separated):
                if not apart:
                    if self._exact_collides(q, *self._split(f)):
                        return True
                    tries -= 1
                    if tries == 0:
                        return False
        return False

    def _sphere_pass(self, qa: np.ndarray, qb: np.ndarray, probe: bool) -> int:
        """fast.edge_check into the scratch arrays, grown when the edge needs more rows."""
        started = perf_counter()
        count = fast.edge_check(qa, qb, self._lower, self._upper, self.resolution, probe,
                                self._sweep, *self._args, self._pieces, self._piece_flags)
        self.layer_stats.add("spheres", started)
        if count == -2:
            n = int(np.ceil(np.abs(qb - qa).max() / self.resolution)) + 1
            self._pieces = np.empty((n, 2))
            self._piece_flags = np.empty((n, self._piece_flags.shape[1]), dtype=np.uint8)
            return self._sphere_pass(qa, qb, probe)
        return count

    def _certify(self, qa, qb, start: float, end: float, bodies, pairs) -> bool:
        """Exact certification of the part [start, end] of the edge for the bodies and pairs
        the spheres could not clear: each body against the world first with separating
        planes in numba (fast.certify_world), as far as they reach; the rest here."""
        least = EXACT_MIN_STEP / (2 * np.abs(qb - qa).max())
        stats = self.layer_stats
        rest = []
        for b in bodies:
            reached = start
            if self._whole[b]:
                started = perf_counter()
                reached = fast.certify_world(qa, qb, start, end, b, least, self._carried, *self._args)
                stats.add("planes", started)
            if reached < end:      # the link's and the world's convex pieces from there
                started = perf_counter()
                reached = pieces_module.certify_world_pieces(
                    qa, qb, reached, end, b, self._body_geometries[b], least, *self._chain,
                    *self._geometry_frames, self._carried, *self._convex.arrays(),
                    *self._world_pieces, self._ignored_rows[b])
                stats.add("pieces", started)
            if reached < end:
                rest.append((reached, b))
        left = []          # pairs with the part their pieces did not certify
        for p in pairs:
            (i, j), c = self.checked_pairs[p], self._pair_joint[p]
            started = perf_counter()
            reached = pieces_module.certify_pair(
                qa, qb, start, end, i, j, c, self._body_geometries[i], self._body_geometries[j],
                least, *self._chain, *self._geometry_frames, self._carried,
                *self._convex.arrays())
            stats.add("pieces", started)
            if reached < end:
                left.append((reached, p))
        return (all(self._certify_exact(qa, qb, lo, end, [b], []) for lo, b in rest)
                and all(self._certify_exact(qa, qb, lo, end, [], [p]) for lo, p in left))

    def _certify_exact(self, qa, qb, start: float, end: float, bodies, pairs) -> bool:
        """Certification of [start, end] for the given bodies and pairs with exact layer
        distances, by conservative advancement: the exact clearance d at a
        state t and the motion bound g there (m per unit of edge parameter) make
        [t - d / g, t + d / g] free. Each next state is placed one previous advance beyond
        the certified part, so that its own interval reaches back when the clearance varies
        slowly (one evaluation per two advances); where it does not, the state at the end of
        the certified part is evaluated."""
        dq = np.abs(qb - qa)
        # below this advance (a joint step of EXACT_MIN_STEP / 2) a state certifies nothing
        least = EXACT_MIN_STEP / (2 * dq.max())
        covered, guess, ahead = start, 0.0, None
        while covered < end:
            t = min(covered + guess, end)
            a = self._advance(qa, qb, dq, t, bodies, pairs, least)
            if a < least:
                if t == covered or self._exact_collides(qa + t * (qb - qa), bodies, pairs):
                    return False
                guess = 0.0
                continue
            if t - a <= covered:
                covered, guess = t + a, a
            else:                                  # a gap before t: certify from covered
                ahead, guess = (t - a, t + a), 0.0
            if ahead is not None and covered >= ahead[0]:
                covered, ahead = max(covered, ahead[1]), None
        return True

    def _advance(self, qa, qb, dq, t: float, bodies, pairs, least: float) -> float:
        """Half-width (edge parameter) of the interval around state t that the clearances
        there certify for the given bodies and checked pairs (<= 0 in contact): hull
        distances, and exact ones for the bodies and pairs whose hulls certify less than
        `least`. The motion bounds hold within a span sized from the speeds at t (a
        distance d certifies min(span, d / bound) either side)."""
        q = qa + t * (qb - qa)
        speeds = self._motion(q, dq, 0.0)
        stats, started = self.layer_stats, perf_counter()
        world, close = self._body_clearances(q, bodies, pairs, exact=False)
        stats.add("hulls", started)
        advance = self._advances(q, dq, speeds, world, close)
        short = [b for b in world if advance[("b", b)] < least and self._body_hulled[b]]
        short_pairs = [p for p in close if advance[("p", p)] < least and self._pair_hulled[p]]
        if short_pairs:       # the pairs' convex pieces, before their exact meshes
            started = perf_counter()
            bounds = self._piece_clearances(short_pairs)
            stats.add("pieces", started)
            advance.update(self._advances(q, dq, speeds, {}, bounds))
            short_pairs = [p for p in short_pairs if advance[("p", p)] < least]
        if short or short_pairs:
            started = perf_counter()
            distances = self._body_clearances(q, short, short_pairs, exact=True)
            stats.add("exact", started)
            advance.update(self._advances(q, dq, speeds, *distances))
        return min(advance.values(), default=np.inf)

    def world_clearance_bound(self, q: np.ndarray, bodies) -> float:
        """A lower bound (m, padding subtracted) on the clearance to the world at q (dof,)
        rad of the given bodies (indices into `bodies`): their convex stand-ins' distances,
        no exact mesh; cheap (planner/escape.py's test of a tip being out)."""
        world, _ = self._body_clearances(np.array(q, dtype=float), list(bodies), [], exact=False)
        return min(world.values(), default=np.inf)

    def _piece_clearances(self, pairs) -> dict:
        """{pair index: lower bound (m) on its distance} from the convex pieces of its
        geometries (collision/pieces.py), at the poses `_place` last computed."""
        return {p: min(self._pieces_pair(a, b)
                       for a in self._body_objects[self.checked_pairs[p][0]]
                       for b in self._body_objects[self.checked_pairs[p][1]])
                for p in pairs}

    def _motion(self, q, dq, span: float) -> np.ndarray:
        return fast.link_motion(q, dq, *self._chain, *self._links[:3], self._carried, span)

    def _rates(self, g: np.ndarray, world: dict, close: dict) -> dict:
        """{("b", body) or ("p", pair): m per unit of edge parameter} from link_motion g."""
        rates = {("b", b): max(g[b, 0], 1e-12) for b in world}
        for p in close:
            (i, j), c = self.checked_pairs[p], self._pair_joint[p]
            rates[("p", p)] = max(g[i, c] + g[j, c], 1e-12)
        return rates

    def _advances(self, q, dq, speeds: np.ndarray, world: dict, close: dict) -> dict:
        """{("b", body) or ("p", pair): the half-width its clearance certifies around q}: the
        speed bounds at q (`speeds`, link_motion with span 0) give the half-width `span` the
        clearances could reach, and within that span the bounds that hold there certify
        min(span, d / bound)."""
        d = {**{("b", b): v for b, v in world.items()}, **{("p", p): v for p, v in close.items()}}
        rates = self._rates(speeds, world, close)
        span = max([max(d[k], 0.0) / r for k, r in rates.items()], default=0.0)
        rates = self._rates(self._motion(q, dq, span), world, close)
        return {k: min(span, d[k] / r) if d[k] > 0 else d[k] / r for k, r in rates.items()}

    def check_path(self, path: np.ndarray) -> bool:
        """True if every edge of a (N, dof) waypoint path is free."""
        return all(self.check_edge(path[k], path[k + 1]) for k in range(len(path) - 1))

    def contacts(self, q: np.ndarray) -> list[Contact]:
        """Every colliding (body, obstacle) and (body, body) pair at q, for error messages."""
        self._place(np.asarray(q, dtype=float))
        found = []
        for k, obj in enumerate(self._objects):
            body = self.bodies[self._geom_body[k]].name
            for o, (name, obstacle) in enumerate(zip(self._obstacle_names, self._obstacles)):
                if self._ignored[self._geom_body[k], o]:
                    continue
                if self._obstacle_needs_distance[o]:
                    hit = self._distance(k, o) < self.padding
                else:
                    hit = fcl.collide(obj, obstacle, self._request, fcl.CollisionResult()) > 0
                if hit:
                    found.append(Contact(body, name))
        for i, j in self.checked_pairs:
            if any(fcl.collide(self._objects[a], self._objects[b], self._request, fcl.CollisionResult())
                   for a in self._body_objects[i] for b in self._body_objects[j]):
                found.append(Contact(self.bodies[i].name, self.bodies[j].name))
        return list(dict.fromkeys(found))

    @cached_property
    def _unpadded_obstacles(self) -> list[fcl.CollisionObject]:
        """The obstacles without padding (clearance subtracts the padding itself)."""
        if self.padding == 0:
            return self._obstacles
        return [fcl.CollisionObject(fcl_geometry(o.shape), fcl.Transform(o.pose[:3, :3], o.pose[:3, 3]))
                for o in self.world.obstacles]

    def clearance(self, q: np.ndarray) -> Clearance:
        """Minimum distance from the robot to the world (padding subtracted) and between
        checked body pairs at q, with the pair."""
        return self.min_clearance(np.asarray(q, dtype=float)[None])[0]

    def min_clearance(self, states: np.ndarray) -> tuple[Clearance, int]:
        """The smallest clearance over the states (N, dof) rad and the index of the state
        that has it: exactly min over states and pairs of `_pair_clearance`, found by branch
        and bound. Lower bounds come first: the sphere layer's spheres (every state in one
        kernel call), bounding spheres, then the convex stand-ins and the convex pieces; the
        exact distance is asked only of pairs whose bound is below the best found so far,
        states with the smallest bounds first."""
        states = np.array(states, dtype=float, ndmin=2, order="C")
        hulls = self._hulls
        left = np.array([leftover for _, _, leftover in hulls._obstacles])
        pair_geoms = [(p, a, b) for p, (i, j) in enumerate(self.checked_pairs)
                      for a in self._body_objects[i] for b in self._body_objects[j]]
        pair_of = np.array([p for p, _, _ in pair_geoms], dtype=np.int64)
        first = np.array([a for _, a, _ in pair_geoms], dtype=np.int64)
        second = np.array([b for _, _, b in pair_geoms], dtype=np.int64)
        # the spheres' bounds per body and obstacle, and per checked pair, for every state at
        # once: a state whose bounds all exceed the best found is never placed. While a first
        # use's background compiler is still on them, no such bounds (the same answer)
        n, bodies, obstacles = len(states), len(self.bodies), len(self.world.obstacles)
        if compiling.ready("clearance"):
            sphere_world, sphere_pairs = self._sphere_bounds(states)
        else:
            sphere_world = np.full((n, bodies, len(self._sphere_order)), -np.inf)
            sphere_pairs = np.full((n, len(self.checked_pairs)), -np.inf)
        by_obstacle = np.full((n, bodies, obstacles), np.inf)
        by_obstacle[:, :, self._sphere_order] = sphere_world
        geom_body = np.array(self._geom_body, dtype=np.int64)
        # (states, geometries, obstacles) and (states, geometry pairs); a gap of 0 or less
        # bounds no penetration depth (the negative clearance of shapes that touch)
        sphere_world = _positive(by_obstacle[:, geom_body])
        sphere_pairs = _positive(sphere_pairs[:, pair_of])
        lows = np.minimum(sphere_world.min(axis=(1, 2), initial=np.inf),
                          sphere_pairs.min(axis=1, initial=np.inf))
        best, where = self.rigid.clearance, 0   # the same in every state
        for s in np.argsort(lows, kind="stable"):
            if lows[s] >= best.distance:
                break
            q = states[s]
            self._place(q, exact=False)
            world = np.maximum(hulls.bounds - left[None, :], sphere_world[s])
            t = self._geometry_poses[:, :, 3]
            pairs = np.maximum(np.linalg.norm(t[first] - t[second], axis=1)
                               - hulls.reach[first] - hulls.reach[second], sphere_pairs[s])
            candidates = [(world[k, o], 0, k, o) for k, o in zip(*np.nonzero(world < best.distance))]
            candidates += [(pairs[m], 1, int(first[m]), int(second[m]))
                           for m in np.flatnonzero(pairs < best.distance)]
            for bound, kind, a, b in sorted(candidates):
                if bound >= best.distance:
                    break
                if kind == 0:
                    if b not in self._flat and (self._hull_world(a, b) >= best.distance
                                                or _rules_out(self._pieces_world(a, b), best)):
                        continue
                    d = self._world_clearance(q, a, b)
                    names = (self.bodies[self._geom_body[a]].name, self._obstacle_names[b])
                else:
                    if (hulls.pair_distance(a, b) >= best.distance
                            or _rules_out(self._pieces_pair(a, b), best)):
                        continue
                    self._place(q, [self._geom_body[a], self._geom_body[b]])
                    d = _signed_distance(self._objects[a], self._objects[b])
                    names = (self.bodies[self._geom_body[a]].name,
                             self.bodies[self._geom_body[b]].name)
                if d < best.distance:
                    best, where = Clearance(float(d), *names), s
        # the base-fixed pairs measured only now: the same in every state, as best's start
        anywhere = (self.robot.lower + self.robot.upper) / 2
        for bound, b, o in self.rigid.deferred:
            if bound >= best.distance:
                break
            for k in self._body_objects[b]:
                d = self._world_clearance(anywhere, k, o)
                if d < best.distance:
                    best, where = Clearance(float(d), self.bodies[b].name,
                                            self._obstacle_names[o]), 0
        return best, where

    def _sphere_bounds(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """fast.clearance_bounds at the states (N, dof): (N, bodies, sphere-layer obstacles)
        and (N, checked pairs) lower bounds (m) from the spheres."""
        world = np.empty((len(states), len(self.bodies), len(self._sphere_order)))
        pairs = np.empty((len(states), len(self.checked_pairs)))
        fast.clearance_bounds(np.ascontiguousarray(states, dtype=float), *self._args,
                              CLEARANCE_REFINE_BELOW, world, pairs)
        return world, pairs

    def _hull_world(self, k: int, o: int) -> float:
        """Lower bound (m, padding subtracted) on the clearance of placed geometry k to
        bounded obstacle o: their convex stand-ins' distance."""
        hulls = self._hulls
        geometry, pose, leftover = hulls._obstacles[o]
        return hulls._pair(hulls._geometry[k], hulls._pose[k], geometry, pose) - leftover - MARGIN

    def _pieces_world(self, k: int, o: int) -> float:
        """Lower bound (m, padding subtracted; <= 0 where they may touch) on the clearance of
        placed geometry k to bounded obstacle o, from their convex pieces."""
        pieces, piece_of = self._obstacle_pieces
        return self._convex.bound(k, self._geometry_poses[k], int(piece_of[o]),
                                  self.world.obstacles[o].pose, other=pieces) - MARGIN

    def _pieces_pair(self, a: int, b: int) -> float:
        """Lower bound (m; <= 0 where they may touch) on the distance of placed geometries a
        and b, from their convex pieces (collision/pieces.py)."""
        poses = self._geometry_poses
        return self._convex.bound(a, poses[a], b, poses[b]) - MARGIN

    def _world_clearance(self, q: np.ndarray, k: int, o: int) -> float:
        """Exact clearance (m, padding subtracted) of robot geometry k to obstacle o at q."""
        if o in self._flat:      # the halfspace padded, the plane not
            plane = self.world.obstacles[o].shape.kind == "plane"
            return self._distance(k, o) - (self.padding if plane else 0.0)
        self._place(q, [self._geom_body[k]])
        return _signed_distance(self._objects[k], self._unpadded_obstacles[o]) - self.padding


def _rules_out(bound: float, best: Clearance) -> bool:
    """Whether a lower bound on a distance shows it is no smaller than best's: a bound of 0
    or less bounds no penetration depth (the negative clearance of shapes that touch)."""
    return bound > 0.0 and bound >= best.distance


def _positive(bounds: np.ndarray) -> np.ndarray:
    """Lower bounds on distances, with those of 0 or less (shapes that may touch) replaced
    by -inf: they bound a distance, not a penetration depth."""
    return np.where(bounds > 0.0, bounds, -np.inf)


def _signed_distance(a: fcl.CollisionObject, b: fcl.CollisionObject) -> float:
    """FCL distance, or minus the deepest penetration when the two touch."""
    d = fcl.distance(a, b, fcl.DistanceRequest(), fcl.DistanceResult())
    if d > 0:
        return d
    result = fcl.CollisionResult()
    if fcl.collide(a, b, fcl.CollisionRequest(num_max_contacts=16, enable_contact=True), result):
        return -max((c.penetration_depth for c in result.contacts), default=0.0)
    return 0.0


@dataclass(frozen=True, eq=False)
class RigidPairs:
    """The pairs no planning joint moves relative to each other, checked once per world.

    Two robot bodies hanging from the same joint of the (reduced) model, e.g. gripper links
    when the gripper is not planned, a tool flange or a sensor on fixed joints, keep their
    relative pose in every state, and so do a body hanging from the base (joint 0) and the
    world's obstacles. pairs: the robot body pairs (indices into the checker's bodies),
    never checked again; touching: those of them in contact (the robot description's own
    overlap, never reported as a collision; `zenplan check` lists them); world_free
    (bodies, obstacles) bool: base-fixed bodies clear of an obstacle, never checked again
    (those in contact stay checked, so every state reports them); clearance: the smallest
    clearance among the robot pairs kept clear and the base-fixed pairs measured, part of
    every state's clearance; deferred: (lower bound, body, obstacle), by bound, of the
    base-fixed pairs bounding spheres prove apart, measured only when a clearance could be
    theirs (`CollisionChecker.min_clearance`; an FCL distance of a fine base mesh takes a
    millisecond, and most obstacles are far from the base).
    """

    pairs: frozenset[tuple[int, int]]
    touching: tuple[tuple[str, str], ...]
    world_free: np.ndarray
    clearance: Clearance
    deferred: tuple[tuple[float, int, int], ...] = ()


def _rigid_pairs(world: World, bodies: list[_Body], candidates: list[tuple[int, int]],
                 ignored: np.ndarray) -> RigidPairs:
    """The candidate pairs and base-fixed body/obstacle pairs whose relative pose no joint
    changes, evaluated once with exact FCL at the middle of the joint ranges."""
    model = world.robot.model
    joint = [model.frames[b.frame].parentJoint for b in bodies]
    pairs = [(i, j) for i, j in candidates if joint[i] == joint[j]]
    fixed = [b for b in range(len(bodies)) if joint[b] == 0]
    world_free = np.zeros_like(ignored)
    best = Clearance(np.inf, "", "")
    if not pairs and not fixed:
        return RigidPairs(frozenset(), (), world_free, best)
    data = model.createData()
    pin.framesForwardKinematics(model, data, (world.robot.lower + world.robot.upper) / 2)
    poses, objects = {}, {}

    def posed(b: int) -> list[np.ndarray]:
        """World poses (4 x 4) of body b's geometries at the middle of the ranges, once."""
        if b not in poses:
            frame = data.oMf[bodies[b].frame].homogeneous
            poses[b] = [frame @ g.pose for g in bodies[b].geometries]
        return poses[b]

    def placed(b: int) -> list:
        """FCL objects of body b's geometries at those poses, made once."""
        if b not in objects:
            objects[b] = [fcl.CollisionObject(fcl_geometry(g.shape),
                                              fcl.Transform(pose[:3, :3], pose[:3, 3]))
                          for g, pose in zip(bodies[b].geometries, posed(b))]
        return objects[b]

    touching = []
    for i, j in pairs:
        d = _rigid_distance(bodies, i, j, posed, placed)
        if d <= 0:
            touching.append((bodies[i].name, bodies[j].name))
        elif d < best.distance:
            best = Clearance(float(d), bodies[i].name, bodies[j].name)
    deferred = []
    for b in fixed:
        spheres = [bounding_sphere(g.shape, pose)
                   for g, pose in zip(bodies[b].geometries, posed(b))]
        for o, obstacle in enumerate(world.obstacles):
            if ignored[b, o] or obstacle.shape.kind in ("halfspace", "plane"):
                continue
            bound = min((_obstacle_bound(obstacle, sphere[:3]) - sphere[3] for sphere in spheres),
                        default=np.inf) - world.padding
            if bound > 0:        # apart: the exact distance only if a clearance needs it
                world_free[b, o] = True
                deferred.append((float(bound), b, o))
                continue
            exact = fcl.CollisionObject(fcl_geometry(obstacle.shape),
                                        fcl.Transform(obstacle.pose[:3, :3], obstacle.pose[:3, 3]))
            d = min((_signed_distance(a, exact) for a in placed(b)), default=np.inf) - world.padding
            if d > 0:
                world_free[b, o] = True
                if d < best.distance:
                    best = Clearance(float(d), bodies[b].name, obstacle.name)
    if touching:
        log.warning("%s: rigidly attached robot parts overlap and are never checked against "
                    "each other: %s", world.name, ", ".join(f"{a} - {b}" for a, b in touching))
    return RigidPairs(frozenset(pairs), tuple(touching), world_free, best,
                      tuple(sorted(deferred)))


def _obstacle_bound(obstacle, point: np.ndarray) -> float:
    """A lower bound (m) on the distance from a world point to a bounded obstacle (padding
    not included): exact for a box, else from the obstacle's bounding sphere."""
    if obstacle.shape.kind == "box":
        local = obstacle.pose[:3, :3].T @ (point - obstacle.pose[:3, 3])
        half = 0.5 * np.asarray(obstacle.shape.size)
        return float(np.linalg.norm(np.maximum(np.abs(local) - half, 0.0)))
    sphere = bounding_sphere(obstacle.shape, obstacle.pose)
    return float(np.linalg.norm(point - sphere[:3]) - sphere[3])


_RIGID_DISTANCES: dict[tuple, tuple[float, tuple]] = {}
RIGID_CACHE_SIZE = 4096


def _rigid_distance(bodies: list[_Body], i: int, j: int, posed, placed) -> float:
    """The signed distance of bodies i and j, which keep their relative pose: min over their
    geometries' pairs of `_signed_distance`, each pair computed once per process for its two
    shapes at their two world poses (every world of one robot has the same robot pairs; the
    fine meshes of a tool make each distance a millisecond). posed(b), placed(b): the world
    poses and the FCL objects of the checker's body b's geometries (the objects made only
    when a pair is not known)."""
    d = np.inf
    for m, (ga, pose_a) in enumerate(zip(bodies[i].geometries, posed(i))):
        for n, (gb, pose_b) in enumerate(zip(bodies[j].geometries, posed(j))):
            key = (id(ga.shape), pose_a.tobytes(), id(gb.shape), pose_b.tobytes())
            if key not in _RIGID_DISTANCES:
                if len(_RIGID_DISTANCES) >= RIGID_CACHE_SIZE:
                    _RIGID_DISTANCES.pop(next(iter(_RIGID_DISTANCES)))
                # the shapes are kept with the entry, so that their ids stay theirs
                _RIGID_DISTANCES[key] = (_signed_distance(placed(i)[m], placed(j)[n]),
                                         (ga.shape, gb.shape))
            d = min(d, _RIGID_DISTANCES[key][0])
    return d


def _common_ancestor(model: pin.Model, a: int, b: int) -> int:
    """The deepest joint that both joints a and b hang from (0: the universe)."""
    ancestors = set()
    while a > 0:
        ancestors.add(a)
        a = model.parents[a]
    while b > 0 and b not in ancestors:
        b = model.parents[b]
    return b


def _bodies(world: World) -> list[_Body]:
    model = world.robot.model
    by_link: dict[str, list[Placed]] = {}
    for g in world.robot.geometries:
        by_link.setdefault(g.link, []).append(g)
    bodies = [_Body(name=link, link=link, frame=frame_id(model, link), geometries=tuple(gs))
              for link, gs in by_link.items()]
    for a in world.attachments:
        bodies.append(_Body(name=a.name, link=a.link, frame=frame_id(model, a.link),
                            geometries=(Placed(a.name, a.shape, a.pose),)))
    return bodies


_SPHERE_CACHE: dict[tuple, object] = {}
_TABLE_CACHE: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}


@dataclass(frozen=True, eq=False)
class _RobotSpheres:
    """The robot's half of the sphere layer, the same in every world of one robot (one
    model, one set of bodies): the kinematic chain, spheres grouped per link, sweep bounds
    and which joints carry each body; `tables` fills with the self-collision clearance
    tables of the pairs the worlds check, by (body, body, common joint), `table_fields`
    with their packed fields, by the checked pairs."""

    chain: tuple
    s_joint: np.ndarray
    s_local: np.ndarray
    s_radius: np.ndarray
    s_group: np.ndarray
    groups: tuple
    links: tuple
    sweep: np.ndarray
    l_sweep: np.ndarray
    carried: np.ndarray
    tables: dict
    table_fields: dict
    keep: tuple          # the model and bodies the entry was built from (their ids are its key)
    surface: tuple       # the witness fields' robot half (_surface_arrays)


_PIECE_SETS: dict[tuple, tuple] = {}
PIECE_SET_CACHE_SIZE = 16


def _piece_set(shapes: list[Shape]) -> PieceSet:
    """PieceSet.of the shapes' convex pieces, shared by the checkers of one robot (the same
    shape objects: its own geometries and attachments)."""
    key = tuple(id(shape) for shape in shapes)
    if key not in _PIECE_SETS:
        if len(_PIECE_SETS) >= PIECE_SET_CACHE_SIZE:
            _PIECE_SETS.pop(next(iter(_PIECE_SETS)))
        # the shapes are kept with the entry, so that their ids stay theirs
        _PIECE_SETS[key] = (tuple(shapes), PieceSet.of([shape_pieces(s) for s in shapes]))
    return _PIECE_SETS[key][1]


_ROBOT_CACHE: dict[tuple, _RobotSpheres] = {}
ROBOT_CACHE_SIZE = 16


def _robot_spheres(model: pin.Model, bodies: list[_Body], lower: np.ndarray,
                   upper: np.ndarray) -> _RobotSpheres:
    key = (id(model), lower.tobytes(), upper.tobytes(),
           tuple((b.name, b.frame, tuple((id(g.shape), g.pose.tobytes()) for g in b.geometries))
                 for b in bodies))
    if key not in _ROBOT_CACHE:
        if len(_ROBOT_CACHE) >= ROBOT_CACHE_SIZE:
            _ROBOT_CACHE.pop(next(iter(_ROBOT_CACHE)))
        _ROBOT_CACHE[key] = _new_robot_spheres(model, bodies, lower, upper)
    return _ROBOT_CACHE[key]


def _new_robot_spheres(model: pin.Model, bodies: list[_Body], lower: np.ndarray,
                       upper: np.ndarray) -> _RobotSpheres:
    J = model.njoints
    parent = np.array([0] + [model.parents[j] for j in range(1, J)], dtype=np.int64)
    placement = np.stack([np.eye(4)[:3]] + [model.jointPlacements[j].homogeneous[:3]
                                            for j in range(1, J)])
    axis, prismatic = joint_axes(model)
    chain = (parent, placement, axis, prismatic)

    s_joint, s_local, s_radius, s_group = [], [], [], []
    g_local, g_radius, g_first, g_last = [], [], [], []
    l_joint, l_local, l_radius, l_gfirst, l_glast = [], [], [], [], []
    for body in bodies:
        frame = model.frames[body.frame]
        spheres = _cached_spheres(body)
        local = frame.placement.homogeneous
        centers = spheres.centers @ local[:3, :3].T + local[:3, 3]
        l_gfirst.append(len(g_radius))
        for members in _sphere_groups(centers, GROUP_SIZE):
            c, r = centers[members], spheres.radii[members]
            center = 0.5 * (c.max(axis=0) + c.min(axis=0))
            g_first.append(len(s_radius))
            s_joint += [frame.parentJoint] * len(c)
            s_local += list(c)
            s_radius += list(r)
            s_group += [len(g_radius)] * len(c)
            g_last.append(len(s_radius))
            g_local.append(center)
            g_radius.append(float((np.linalg.norm(c - center, axis=1) + r).max()))
        l_glast.append(len(g_radius))
        center = 0.5 * (centers.max(axis=0) + centers.min(axis=0))
        l_joint.append(frame.parentJoint)
        l_local.append(center)
        l_radius.append(float((np.linalg.norm(centers - center, axis=1) + spheres.radii).max()))
    s_joint = np.array(s_joint, dtype=np.int64)
    s_local, s_radius = np.array(s_local), np.array(s_radius)
    s_group = np.array(s_group, dtype=np.int64)
    groups = (np.array(g_local), np.array(g_radius), np.array(g_first, dtype=np.int64),
              np.array(g_last, dtype=np.int64))
    links = (np.array(l_joint, dtype=np.int64), np.array(l_local), np.array(l_radius),
             np.array(l_gfirst, dtype=np.int64), np.array(l_glast, dtype=np.int64))
    sweep_s = _sweep_bounds(chain, lower, upper, s_joint,
                            np.linalg.norm(s_local, axis=1) + s_radius)
    sweep = np.zeros((len(g_radius), J))     # per group: its spheres' max
    np.maximum.at(sweep, s_group, sweep_s)
    l_sweep = np.array([sweep[a:b].max(axis=0) for a, b in zip(links[3], links[4])]).reshape(-1, J)
    carried = np.zeros((len(bodies), J), dtype=np.uint8)      # (bodies, J): joint j moves body b
    for b, body in enumerate(bodies):
        j = model.frames[body.frame].parentJoint
        while j > 0:
            carried[b, j] = 1
            j = model.parents[j]
    return _RobotSpheres(chain, s_joint, s_local, s_radius, s_group, groups, links, sweep,
                         l_sweep, carried, {}, {}, (model, tuple(bodies)),
                         _surface_arrays(model, bodies))


def _surface_arrays(model: pin.Model, bodies: list[_Body]) -> tuple:
    """The witness fields' robot half: the bodies' surface points in their joint frames
    (mesh hull vertices, box corners), body b's rows v_first[b]:v_last[b] of v_local, and
    whether every geometry of a body is a mesh or a box (its points' hull then holds it);
    and the points in clusters of neighbours (at most WITNESS_CLUSTER; `_sphere_groups`),
    rows vc_first[c]:vc_last[c] of v_local within a sphere (vc_local, vc_radius), body b's
    clusters l_vcfirst[b]:l_vclast[b]. `fast._witness` and `fast._lowest` pass whole the
    clusters whose sphere cannot matter (on the xArm7, hull vertices run to 800 a link)."""
    v_first, v_last, parts, count = [], [], [np.zeros((0, 3))], 0
    centres, radii, c_first, c_last, l_first, l_last = [], [], [], [], [], []
    for body in bodies:
        local_frame = model.frames[body.frame].placement.homogeneous
        points = [np.zeros((0, 3))]
        for g in body.geometries:
            local = local_frame @ g.pose
            points.append(_surface_points(g.shape) @ local[:3, :3].T + local[:3, 3])
        points = np.concatenate(points)
        groups = _sphere_groups(points, WITNESS_CLUSTER) if len(points) else []
        v_first.append(count)
        l_first.append(len(c_first))
        for group in groups:
            part = points[group]
            centre = (part.min(axis=0) + part.max(axis=0)) / 2
            centres.append(centre)
            # grown a little for rounding: a cluster passed holds no point inside
            radii.append(np.linalg.norm(part - centre, axis=1).max() * (1 + 1e-9) + 1e-9)
            c_first.append(count)
            parts.append(part)
            count += len(part)
            c_last.append(count)
        v_last.append(count)
        l_last.append(len(c_first))
    spanned = [all(g.shape.kind in ("mesh", "box") for g in body.geometries) for body in bodies]
    clusters = dict(vc_local=np.array(centres, dtype=float).reshape(-1, 3),
                    vc_radius=np.array(radii, dtype=float),
                    **{name: np.array(values, dtype=np.int64) for name, values in
                       (("vc_first", c_first), ("vc_last", c_last), ("l_vcfirst", l_first),
                        ("l_vclast", l_last))})
    return np.array(v_first), np.array(v_last), np.concatenate(parts), spanned, clusters


def _sweep_bounds(chain, lower: np.ndarray, upper: np.ndarray, joints: np.ndarray,
                  local_reach: np.ndarray) -> np.ndarray:
    """(n, J): for items carried by `joints` whose points lie within `local_reach` m of that
    joint's origin, a bound on their distance to each ancestor joint's axis (1 for prismatic)."""
    parent, placement, axis, prismatic = chain
    out = np.zeros((len(joints), len(parent)))
    for n, (joint, reach) in enumerate(zip(joints, local_reach)):
        dist, j = reach, int(joint)
        while j > 0:
            out[n, j] = 1.0 if prismatic[j] else dist
            dist += np.linalg.norm(placement[j][:3, 3])
            if prismatic[j]:  # the joint's own travel moves the item away from the axes above
                dist += max(abs(lower[j - 1]), abs(upper[j - 1]))
            j = int(parent[j])
    return out


def _cached_spheres(body: _Body):
    """Sphere models depend only on the geometry: share them between checkers of one robot."""
    key = tuple((id(g.shape), g.pose.tobytes()) for g in body.geometries)
    if key not in _SPHERE_CACHE:
        if len(_SPHERE_CACHE) >= SPHERE_CACHE_SIZE:      # e.g. many requests' attached objects
            _SPHERE_CACHE.pop(next(iter(_SPHERE_CACHE)))
        _SPHERE_CACHE[key] = (link_spheres(body.name, list(body.geometries)), body.geometries)
    return _SPHERE_CACHE[key][0]


def _sphere_kind(shape) -> str:
    """How the sphere layer bounds an obstacle shape: "box" (an OBB), "cap" (a capsule) or
    "hs" (a halfspace)."""
    return "box" if shape.kind in ("box", "mesh") else "cap" if shape.kind in PRIMITIVE_KINDS else "hs"


def sphere_layer_order(obstacles) -> list[int]:
    """The world obstacle index of each of the sphere layer's obstacles: boxes, then
    capsules, then halfspaces, each in world order (_world_arrays)."""
    kinds = [_sphere_kind(o.shape) for o in obstacles]
    return [k for kind in ("box", "cap", "hs") for k, other in enumerate(kinds) if other == kind]


def _world_arrays(obstacles, pad: float, ignored: np.ndarray):
    """Bounding shapes of the obstacles for the sphere layer: OBBs, capsules, halfspaces,
    each grown by the padding, and culling spheres around them (fast.py: world); `ignored`
    (bodies, obstacles) bool marks body/obstacle pairs never checked."""
    boxes, caps, halves = [], [], []
    for o in obstacles:
        R, t, s = o.pose[:3, :3], o.pose[:3, 3], o.shape
        if s.kind == "box":
            boxes.append((t, R, np.asarray(s.size) / 2 + pad))
        elif s.kind == "mesh":
            import trimesh

            obb = trimesh.Trimesh(s.vertices, s.faces, process=False).bounding_box_oriented
            T = o.pose @ obb.primitive.transform
            boxes.append((T[:3, 3], T[:3, :3], np.asarray(obb.primitive.extents) / 2 + pad))
        elif s.kind == "sphere":
            caps.append((t, t, s.radius + pad))
        elif s.kind in ("capsule", "cylinder", "cone"):
            # a capsule of the same radius and axis contains the cylinder and the cone
            half = R[:, 2] * s.length / 2
            caps.append((t - half, t + half, s.radius + pad))
        else:  # halfspace, or a plane bounded by the halfspace below it
            n, offset = world_plane(s, o.pose)
            halves.append((n, offset + pad))
    box_c = np.array([b[0] for b in boxes]).reshape(-1, 3)
    box_r = np.array([b[1] for b in boxes]).reshape(-1, 3, 3)
    box_h = np.array([b[2] for b in boxes]).reshape(-1, 3)
    box_br = np.linalg.norm(box_h, axis=1)
    cap_a = np.array([c[0] for c in caps]).reshape(-1, 3)
    cap_b = np.array([c[1] for c in caps]).reshape(-1, 3)
    cap_r = np.array([c[2] for c in caps])
    cap_c = 0.5 * (cap_a + cap_b)
    cap_br = np.linalg.norm(cap_b - cap_a, axis=1) / 2 + cap_r
    hs_n = np.array([h[0] for h in halves]).reshape(-1, 3)
    hs_d = np.array([h[1] for h in halves])
    cull = np.concatenate([np.c_[box_c, box_br], np.c_[cap_c, cap_br],
                           np.c_[np.zeros((len(hs_d), 3)), np.full(len(hs_d), np.inf)]]).reshape(-1, 4)
    columns = sphere_layer_order(obstacles)
    skip = np.ascontiguousarray(ignored[:, columns].astype(np.uint8)).reshape(len(ignored), len(columns))
    return box_c, box_r, box_h, cap_a, cap_b, cap_r, hs_n, hs_d, cull, skip


def _surface_points(shape) -> np.ndarray:
    """Points on the surface of a robot shape, in its frame (none for curved primitives)."""
    if shape.kind == "mesh":
        return np.asarray(mesh_hull(shape).vertices, dtype=float)
    if shape.kind == "box":
        half = np.asarray(shape.size) / 2
        return np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * half
    return np.zeros((0, 3))


def _sphere_groups(centers: np.ndarray, size: int) -> list[np.ndarray]:
    """Indices of neighbouring spheres in groups of at most `size`: halves split at the
    median along the widest spread, recursively (links are long, so groups are compact)."""
    groups, todo = [], [np.arange(len(centers))]
    while todo:
        idx = todo.pop()
        if len(idx) <= size:
            groups.append(idx)
            continue
        axis = int(np.argmax(np.ptp(centers[idx], axis=0)))
        order = idx[np.argsort(centers[idx, axis], kind="stable")]
        todo += [order[len(order) // 2:], order[: len(order) // 2]]
    return groups


@lru_cache(maxsize=1024)
def _bisection_order(n: int) -> np.ndarray:
    """Indices 0..n-1: the last first, then midpoints of ever finer halves, the first last."""
    if n <= 2:
        return np.arange(n)[::-1]
    order, seen = [n - 1], {0, n - 1}
    intervals = [(0, n - 1)]
    while intervals:
        nxt = []
        for lo, hi in intervals:
            if hi - lo < 2:
                continue
            mid = (lo + hi) // 2
            if mid not in seen:
                seen.add(mid)
                order.append(mid)
            nxt += [(lo, mid), (mid, hi)]
        intervals = nxt
    out = np.array(order + [0])
    out.setflags(write=False)       # shared by every caller (cached)
    return out


def _carries(parent: np.ndarray, j: int, k: int) -> bool:
    """True if joint j is joint k or one of its ancestors."""
    while k != j and k != 0:
        k = int(parent[k])
    return k == j


def _joints_below(parent: np.ndarray, joint: int, ancestor: int) -> list[int]:
    """The joints from `joint` up to, not including, its ancestor `ancestor`."""
    out, j = [], int(joint)
    while j != ancestor and j > 0:
        out.append(j)
        j = int(parent[j])
    return out


def _axis_reach(chain, j: int, k: int, local: np.ndarray) -> float:
    """A bound (m) on the distance from the point `local` of joint k's frame to revolute joint
    j's axis (j = k or an ancestor of k, revolute joints between) in every configuration, or 0
    when j does not carry it. In joint j's frame the axis passes through the origin; the
    point sits at t + R v, t the translation of the placement of j's child c on the way to k,
    |v| its distance to c's origin, at most |local| plus the placement translations below c
    (rotations keep lengths): distance <= |t off the axis| + |v|."""
    parent, placement, axis, _ = chain
    path = [k]
    while path[-1] != j:
        if path[-1] == 0:
            return 0.0
        path.append(int(parent[path[-1]]))
    a = axis[j]
    if k == j:
        return float(np.linalg.norm(local - (local @ a) * a))
    child = path[-2]
    reach = np.linalg.norm(local) + sum(np.linalg.norm(placement[m][:, 3]) for m in path[:-2])
    t = placement[child][:, 3]
    return float(np.linalg.norm(t - (t @ a) * a) + reach)


def _pair_table(kernel, joints: list[int], lower: np.ndarray, upper: np.ndarray,
                lmax: np.ndarray | None, most: int) -> tuple[np.ndarray, np.ndarray]:
    """A clearance table (fast.pair_table, pieces.pair_table) over `joints` ([j1, j2], j2 = 0:
    one joint), `kernel(lo, h, n, rho)` computing its nodes: grid rows (first node, spacing,
    nodes, cell half-width) per joint, and the nodes. The spacing makes the worst loss
    within a cell (sum over the joints of half-width times the largest Lipschitz bound
    `lmax` (2,), split evenly; None: the largest of a coarse table's nodes) TABLE_LOSS times
    the median clearance of a coarse table, at least TABLE_MIN_LOSS, with at most `most`
    nodes."""
    used = [m for m in range(2) if joints[m] > 0]
    lo, span = np.zeros(2), np.zeros(2)
    for m in used:
        lo[m], span[m] = lower[joints[m] - 1], upper[joints[m] - 1] - lower[joints[m] - 1]
    # a revolute joint whose range spans a full turn or more: the pair's relative pose
    # repeats every turn, so the table covers one turn and wraps (a UR arm's +-2 pi joints:
    # a quarter of the nodes at the same spacing)
    periodic = span >= 2 * np.pi
    span = np.where(periodic, 2 * np.pi, span)

    def build(spacing):
        h, n, rho = np.ones(2), np.ones(2, dtype=np.int64), np.zeros(2)
        for m in used:
            if periodic[m]:          # n nodes h apart around the turn, the last next to the first
                n[m] = max(int(np.ceil(span[m] / spacing[m])), 2)
                h[m] = span[m] / n[m]
                rho[m] = h[m] / 2 * (1 + 1e-9)
            elif span[m] > 0:        # a locked joint keeps one node and no cell
                h[m] = min(spacing[m], span[m])
                n[m] = int(np.ceil(span[m] / h[m])) + 1
                rho[m] = h[m] / 2 * (1 + 1e-9)
        grid = np.stack([lo, h, n, rho, periodic], axis=1)
        return grid, kernel(lo, h, n, rho)

    _, coarse = build(span / 15)
    if lmax is None:
        lmax = coarse[:, 1:].max(axis=0)
    loss = max(TABLE_MIN_LOSS, TABLE_LOSS * float(np.median(coarse[:, 0])))
    spacing = np.array([2 * loss / (len(used) * lmax[m]) if lmax[m] > 0 else span[m] for m in range(2)])
    nodes = np.prod([np.ceil(span[m] / spacing[m]) + 1 for m in used if span[m] > 0])
    if nodes > most:
        spacing *= (nodes / most) ** (1 / len(used))
    return build(spacing)
