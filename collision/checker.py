"""State, edge and clearance queries for one world: a sphere layer in front of exact python-fcl.

The sphere layer (collision/fast.py) may only answer "certainly free"; every state it
cannot clear goes to exact FCL (BVH meshes and primitives), which stays the authority.

Edges are certified, not only sampled: a piece of an edge centred at a state is free
when that state is free with every shape grown by the farthest any of its points can
move within the piece (bounded from the joint steps and the shape's distance to each
joint axis, as in adaptive dynamic collision checking). Pieces the spheres cannot
certify are certified with exact FCL distances, or halved until they are.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import fcl
import numpy as np
import pinocchio as pin

from collision import fast
from collision.shapes import fcl_geometry, inflatable
from collision.spheres import link_spheres
from worlds.model import PRIMITIVE_KINDS, Placed, World

# an edge piece is given to the exact layer when its largest joint step is below this (rad)
SPHERE_MIN_STEP = 0.005
# the exact layer gives up certifying (and reports a collision) below this step (rad)
EXACT_MIN_STEP = 1e-4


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
    from; certification refines wherever needed, so a coarse value is safe.
    A checker owns its pinocchio Data and FCL objects: one per thread or worker.
    """

    def __init__(self, world: World, *, resolution: float = 0.05):
        if not resolution > 0:
            raise ValueError("resolution must be > 0")
        self.world = world
        self.robot = world.robot
        self.resolution = resolution
        self.padding = world.padding
        model = self.robot.model
        self._model = model
        self._data = model.createData()
        self.bodies = _bodies(world)
        names = [b.name for b in self.bodies]
        ignored = set(self.robot.disabled_pairs | world.allowed_collisions)
        for a in world.attachments:
            ignored |= {frozenset((a.name, a.link))} | {frozenset((a.name, t)) for t in a.touch_links}
        self.checked_pairs = [(i, j) for i in range(len(names)) for j in range(i + 1, len(names))
                              if frozenset((names[i], names[j])) not in ignored
                              and self.bodies[i].link != self.bodies[j].link]
        # body/obstacle pairs the world allows (e.g. a base bolted to its table)
        self._ignored = np.array([[frozenset((b.name, o.name)) in ignored for o in world.obstacles]
                                  for b in self.bodies], dtype=bool).reshape(len(self.bodies), -1)
        self._build_exact()
        self._build_spheres()
        self._warm_up()

    def _warm_up(self) -> None:
        """Run the sphere kernels once, so numba compiles (or loads its cache) while the
        world loads, not inside a planner's time limit."""
        q = np.ascontiguousarray((self.robot.lower + self.robot.upper) / 2)
        self.check_states(q[None, :])
        self.check_edge(q, q)

    # -- exact layer ------------------------------------------------------------------

    def _build_exact(self) -> None:
        self._geom_body: list[int] = []
        self._geom_local: list[pin.SE3] = []
        self._geom_frame: list[int] = []
        self._objects: list[fcl.CollisionObject] = []
        for b, body in enumerate(self.bodies):
            for g in body.geometries:
                self._geom_body.append(b)
                self._geom_frame.append(body.frame)
                self._geom_local.append(pin.SE3(g.pose[:3, :3], g.pose[:3, 3]))
                self._objects.append(fcl.CollisionObject(fcl_geometry(g.shape)))
        self._body_objects = [[k for k, b in enumerate(self._geom_body) if b == i]
                              for i in range(len(self.bodies))]
        pad = self.padding
        self._obstacle_names = [o.name for o in self.world.obstacles]
        self._obstacles = []
        self._obstacle_needs_distance = []
        for o in self.world.obstacles:
            grow = pad if inflatable(o.shape) else 0.0
            self._obstacles.append(fcl.CollisionObject(fcl_geometry(o.shape, grow),
                                                       fcl.Transform(o.pose[:3, :3], o.pose[:3, 3])))
            self._obstacle_needs_distance.append(pad > 0 and not inflatable(o.shape))
        # unbounded shapes (halfspaces, planes) crash FCL's AABB tree: they are checked pairwise
        unbounded = [k for k, o in enumerate(self.world.obstacles) if o.shape.kind in ("halfspace", "plane")]
        self._world_manager = fcl.DynamicAABBTreeCollisionManager()
        self._world_manager.registerObjects([obj for k, obj in enumerate(self._obstacles)
                                             if k not in unbounded])
        self._world_manager.setup()
        self._distance_obstacles = [k for k, need in enumerate(self._obstacle_needs_distance) if need]
        # per body: use the manager (bounded obstacles) and these obstacles pairwise; bodies
        # with allowed obstacles skip the manager and check every other obstacle pairwise
        self._use_manager = [not self._ignored[b].any() for b in range(len(self.bodies))]
        self._pairwise = [unbounded if self._use_manager[b] else
                          [o for o in range(len(self._obstacles)) if not self._ignored[b, o]]
                          for b in range(len(self.bodies))]
        self._request = fcl.CollisionRequest()
        self._frames = sorted(set(self._geom_frame))
        self._placed: np.ndarray | None = None

    def _place(self, q: np.ndarray) -> None:
        """Forward kinematics and FCL object poses at q (skipped when q is already placed)."""
        if self._placed is not None and np.array_equal(self._placed, q):
            return
        self._placed = np.array(q, dtype=float)
        model, data = self._model, self._data
        pin.forwardKinematics(model, data, q)
        for f in self._frames:
            pin.updateFramePlacement(model, data, f)
        for obj, fid, local in zip(self._objects, self._geom_frame, self._geom_local):
            M = data.oMf[fid] * local
            obj.setRotation(M.rotation)
            obj.setTranslation(M.translation)

    def _exact_collides(self, q: np.ndarray, bodies=None, pairs=None) -> bool:
        """Exact FCL answer at q (padding included) for the given bodies against the world
        and the given checked-pair indices (None: all); assumes q within limits."""
        self._place(q)
        request = self._request
        for b in range(len(self.bodies)) if bodies is None else bodies:
            pairwise = self._pairwise[b]
            for k in self._body_objects[b]:
                obj = self._objects[k]
                if self._use_manager[b]:
                    cdata = fcl.CollisionData(request=request)
                    self._world_manager.collide(obj, cdata, fcl.defaultCollisionCallback)
                    if cdata.result.is_collision:
                        return True
                if any(fcl.collide(obj, self._obstacles[o], request, fcl.CollisionResult())
                       for o in pairwise):
                    return True
                for o in self._distance_obstacles:
                    if not self._ignored[b, o] and fcl.distance(
                            obj, self._obstacles[o], fcl.DistanceRequest(),
                            fcl.DistanceResult()) < self.padding:
                        return True
        for p in range(len(self.checked_pairs)) if pairs is None else pairs:
            i, j = self.checked_pairs[p]
            for a in self._body_objects[i]:
                for b in self._body_objects[j]:
                    if fcl.collide(self._objects[a], self._objects[b], request, fcl.CollisionResult()):
                        return True
        return False

    def _body_clearances(self, q: np.ndarray, bodies, pairs) -> tuple[dict, dict]:
        """Exact distances at q: {body: distance to the world (padding subtracted)} and
        {pair index: distance} for the given bodies and checked-pair indices."""
        self._place(q)
        world = {}
        for b in bodies:
            d = np.inf
            for k in self._body_objects[b]:
                obj = self._objects[k]
                if self._use_manager[b]:
                    ddata = fcl.DistanceData()
                    self._world_manager.distance(obj, ddata, fcl.defaultDistanceCallback)
                    d = min(d, ddata.result.min_distance)
                for o in self._pairwise[b]:
                    d = min(d, fcl.distance(obj, self._obstacles[o], fcl.DistanceRequest(),
                                            fcl.DistanceResult()))
                for o in self._distance_obstacles:
                    if not self._ignored[b, o]:
                        d = min(d, fcl.distance(obj, self._obstacles[o], fcl.DistanceRequest(),
                                                fcl.DistanceResult()) - self.padding)
            world[b] = d
        out = {}
        for p in pairs:
            i, j = self.checked_pairs[p]
            out[p] = min(fcl.distance(self._objects[a], self._objects[b], fcl.DistanceRequest(),
                                      fcl.DistanceResult())
                         for a in self._body_objects[i] for b in self._body_objects[j])
        return world, out

    # -- sphere layer -----------------------------------------------------------------

    def _build_spheres(self) -> None:
        model = self._model
        J = model.njoints
        parent = np.array([0] + [model.parents[j] for j in range(1, J)], dtype=np.int64)
        placement = np.stack([np.eye(4)] + [model.jointPlacements[j].homogeneous for j in range(1, J)])
        axis = np.zeros((J, 3))
        prismatic = np.zeros(J, dtype=np.bool_)
        data = model.createData()
        pin.forwardKinematics(model, data, pin.neutral(model))
        for j in range(1, J):
            S = np.asarray(data.joints[j].S).ravel()
            prismatic[j] = np.linalg.norm(S[:3]) > 0.5
            axis[j] = S[:3] if prismatic[j] else S[3:]
        self._chain = (parent, placement, axis, prismatic)

        s_joint, s_local, s_radius, s_link = [], [], [], []
        l_joint, l_local, l_radius, l_first, l_last = [], [], [], [], []
        for b, body in enumerate(self.bodies):
            frame = model.frames[body.frame]
            spheres = _cached_spheres(body)
            local = frame.placement.homogeneous
            centers = spheres.centers @ local[:3, :3].T + local[:3, 3]
            l_first.append(len(s_radius))
            s_joint += [frame.parentJoint] * len(centers)
            s_local += list(centers)
            s_radius += list(spheres.radii)
            s_link += [b] * len(centers)
            l_last.append(len(s_radius))
            center = 0.5 * (centers.max(axis=0) + centers.min(axis=0))
            l_joint.append(frame.parentJoint)
            l_local.append(center)
            l_radius.append(float((np.linalg.norm(centers - center, axis=1) + spheres.radii).max()))
        self._s_joint = np.array(s_joint, dtype=np.int64)
        self._s_local = np.array(s_local)
        self._s_radius = np.array(s_radius)
        self._s_link = np.array(s_link, dtype=np.int64)
        self._links = (np.array(l_joint, dtype=np.int64), np.array(l_local), np.array(l_radius),
                       np.array(l_first, dtype=np.int64), np.array(l_last, dtype=np.int64))
        self._sweep = self._sweep_bounds(self._s_joint, np.linalg.norm(self._s_local, axis=1) + self._s_radius)
        # (bodies, J): joint j moves body b
        self._carried = np.zeros((len(self.bodies), J), dtype=bool)
        for b, body in enumerate(self.bodies):
            j = model.frames[body.frame].parentJoint
            while j > 0:
                self._carried[b, j] = True
                j = model.parents[j]
        self._world_arrays = _world_arrays(self.world.obstacles, self.padding, self._ignored)
        self._one_state = np.zeros((1, model.nq))
        self._one_flags = np.zeros((1, len(self.bodies) + len(self.checked_pairs)), dtype=np.uint8)
        joints = [model.frames[b.frame].parentJoint for b in self.bodies]
        self._pair_joint = [_common_ancestor(model, joints[i], joints[j]) for i, j in self.checked_pairs]
        self._pairs = np.array([(i, j, c) for (i, j), c in zip(self.checked_pairs, self._pair_joint)],
                               dtype=np.int64).reshape(-1, 3)

    def _sweep_bounds(self, joints: np.ndarray, local_reach: np.ndarray) -> np.ndarray:
        """(n, J): for items carried by `joints` whose points lie within `local_reach` m of that
        joint's origin, a bound on their distance to each ancestor joint's axis (1 for prismatic)."""
        model = self._model
        parent, placement, axis, prismatic = self._chain
        out = np.zeros((len(joints), model.njoints))
        for n, (joint, reach) in enumerate(zip(joints, local_reach)):
            dist, j = reach, int(joint)
            while j > 0:
                out[n, j] = 1.0 if prismatic[j] else dist
                dist += np.linalg.norm(placement[j][:3, 3])
                if prismatic[j]:  # the joint's own travel moves the item away from the axes above
                    dist += max(abs(self.robot.lower[j - 1]), abs(self.robot.upper[j - 1]))
                j = int(parent[j])
        return out

    @cached_property
    def _args(self) -> tuple:
        """The sphere-layer arrays, in the order the kernels of collision/fast.py take them."""
        parent, placement, axis, prismatic = self._chain
        return (parent, placement, axis, prismatic, self._s_joint, self._s_local, self._s_radius,
                self._s_link, *self._links, *self._world_arrays, self._pairs)

    # -- public queries ----------------------------------------------------------------

    def within_limits(self, q: np.ndarray) -> bool:
        return bool(np.all(q >= self.robot.lower) and np.all(q <= self.robot.upper))

    def limit_violations(self, q: np.ndarray) -> list[str]:
        """Names of joints outside their position limits at q."""
        bad = (q < self.robot.lower) | (q > self.robot.upper)
        return [self.robot.joint_names[k] for k in np.flatnonzero(bad)]

    def is_valid(self, q: np.ndarray) -> bool:
        """True if q (dof,) rad is within joint limits and collision-free."""
        q = np.asarray(q, dtype=float)
        if (q < self.robot.lower).any() or (q > self.robot.upper).any():
            return False
        self._one_state[0] = q
        fast.states_flags(self._one_state, *self._args, self._one_flags)
        flags = self._one_flags[0]
        return not flags.any() or not self._exact_collides(q, *self._split(flags))

    def check_states(self, Q: np.ndarray) -> np.ndarray:
        """(N,) bool validity of the states Q (N, dof)."""
        Q = np.array(Q, dtype=float, order="C")     # a writable copy: one kernel signature
        ok = np.all((Q >= self.robot.lower) & (Q <= self.robot.upper), axis=1)
        flags = np.empty((len(Q), len(self.bodies) + len(self.checked_pairs)), dtype=np.uint8)
        fast.states_flags(Q, *self._args, flags)
        for i in np.flatnonzero(ok & flags.any(axis=1)):
            ok[i] = not self._exact_collides(Q[i], *self._split(flags[i]))
        return ok

    def _split(self, flags: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(bodies, pair indices) a sphere-layer flag row marks as uncertain."""
        n = len(self.bodies)
        return np.flatnonzero(flags[:n]), np.flatnonzero(flags[n:])

    def check_edge(self, qa: np.ndarray, qb: np.ndarray) -> bool:
        """True if the straight joint-space motion qa -> qb is free along its whole length
        (and both ends are within limits)."""
        # writable copies: read-only inputs (e.g. named configurations) would make numba
        # compile another specialization of the kernel
        qa, qb = np.array(qa, dtype=float), np.array(qb, dtype=float)
        if not (self.within_limits(qa) and self.within_limits(qb)):
            return False
        dq = np.abs(qb - qa)
        n = max(int(np.ceil(dq.max() / self.resolution)), 1)
        pieces, flags = fast.edge_uncertain(qa, qb, np.arange(n + 1) / n, np.full(n + 1, 0.5 / n),
                                            np.inf, self._sweep, *self._args)
        if len(pieces) == 0:
            return True
        # reject early: exact collision at the centre of any piece the spheres left
        for k in _bisection_order(len(pieces)):
            if self._exact_collides(qa + pieces[k, 0] * (qb - qa), *self._split(flags[k])):
                return False
        refined, flags = fast.edge_uncertain(qa, qb, pieces[:, 0].copy(), pieces[:, 1].copy(),
                                             SPHERE_MIN_STEP, self._sweep, *self._args)
        return all(self._certify(qa, qb, dq, s, w, *self._split(f))
                   for (s, w), f in zip(refined, flags))

    def _body_motion(self, w: float, dq: np.ndarray) -> np.ndarray:
        """(bodies, J) m: below[b, c] bounds how far any point of body b moves, through the
        joints deeper than c, within a piece of half-width w around the placed state.

        Joint j moves a point by at most |dq_j| w times its distance to j's axis; that
        distance is measured at the placed state (body bounding sphere) plus what the deeper
        joints can move the point within the piece (rotation about j and motion above j keep it).
        """
        data = self._data
        parent, placement, axis, prismatic = self._chain
        J = self._model.njoints
        rot = np.stack([data.oMi[j].rotation for j in range(J)])
        origin = np.stack([data.oMi[j].translation for j in range(J)])
        axes = np.einsum("jab,jb->ja", rot, axis)
        l_joint, l_local, l_radius = self._links[:3]
        centers = np.einsum("bac,bc->ba", rot[l_joint], l_local) + origin[l_joint]
        v = centers[:, None, :] - origin[None, :, :]                       # (B, J, 3)
        along = np.einsum("bja,ja->bj", v, axes)
        dist = np.linalg.norm(v - along[..., None] * axes[None], axis=2) + l_radius[:, None]
        step = w * np.concatenate([[0.0], dq])                              # per joint index
        contrib = np.zeros((len(centers), J))
        deeper = np.zeros(len(centers))
        for j in range(J - 1, 0, -1):
            carried = self._carried[:, j]
            reach = 1.0 if prismatic[j] else dist[:, j] + deeper
            contrib[:, j] = np.where(carried, step[j] * reach, 0.0)
            deeper += contrib[:, j]
        below = np.cumsum(contrib[:, ::-1], axis=1)[:, ::-1]                # sum over j >= c
        return np.column_stack([below[:, 1:], np.zeros(len(centers))])     # column c: j > c

    def _certify(self, qa, qb, dq, s: float, w: float, bodies, pairs) -> bool:
        """Exact certification of the piece [s - w, s + w] of the edge for the bodies and
        pairs the spheres could not clear, halving as needed."""
        stack = [(s, w)]
        while stack:
            s, w = stack.pop()
            q = qa + s * (qb - qa)
            if self._exact_collides(q, bodies, pairs):
                return False
            below = self._body_motion(w, dq)
            world, close = self._body_clearances(q, bodies, pairs)
            ok = all(d > below[b, 0] for b, d in world.items()) and all(
                d > below[self.checked_pairs[p][0], self._pair_joint[p]]
                + below[self.checked_pairs[p][1], self._pair_joint[p]] for p, d in close.items())
            if ok:
                continue
            if 2 * w * dq.max() < EXACT_MIN_STEP:
                return False
            stack += [(s - w / 2, w / 2), (s + w / 2, w / 2)]
        return True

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
                    hit = fcl.distance(obj, obstacle, fcl.DistanceRequest(), fcl.DistanceResult()) \
                        < self.padding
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
        q = np.asarray(q, dtype=float)
        self._place(q)
        best = Clearance(np.inf, "", "")
        for k, obj in enumerate(self._objects):
            body = self.bodies[self._geom_body[k]].name
            for o, (name, exact) in enumerate(zip(self._obstacle_names, self._unpadded_obstacles)):
                if self._ignored[self._geom_body[k], o]:
                    continue
                d = _signed_distance(obj, exact) - self.padding
                if d < best.distance:
                    best = Clearance(float(d), body, name)
        for i, j in self.checked_pairs:
            for a in self._body_objects[i]:
                for b in self._body_objects[j]:
                    d = _signed_distance(self._objects[a], self._objects[b])
                    if d < best.distance:
                        best = Clearance(float(d), self.bodies[i].name, self.bodies[j].name)
        return best


def _signed_distance(a: fcl.CollisionObject, b: fcl.CollisionObject) -> float:
    """FCL distance, or minus the deepest penetration when the two touch."""
    d = fcl.distance(a, b, fcl.DistanceRequest(), fcl.DistanceResult())
    if d > 0:
        return d
    result = fcl.CollisionResult()
    if fcl.collide(a, b, fcl.CollisionRequest(num_max_contacts=16, enable_contact=True), result):
        return -max((c.penetration_depth for c in result.contacts), default=0.0)
    return 0.0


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
    bodies = [_Body(name=link, link=link, frame=model.getFrameId(link), geometries=tuple(gs))
              for link, gs in by_link.items()]
    for a in world.attachments:
        bodies.append(_Body(name=a.name, link=a.link, frame=model.getFrameId(a.link),
                            geometries=(Placed(a.name, a.shape, a.pose),)))
    return bodies


_SPHERE_CACHE: dict[tuple, object] = {}


def _cached_spheres(body: _Body):
    """Sphere models depend only on the geometry: share them between checkers of one robot."""
    key = tuple((id(g.shape), g.pose.tobytes()) for g in body.geometries)
    if key not in _SPHERE_CACHE:
        _SPHERE_CACHE[key] = (link_spheres(body.name, list(body.geometries)), body.geometries)
    return _SPHERE_CACHE[key][0]


def _world_arrays(obstacles, pad: float, ignored: np.ndarray):
    """Bounding shapes of the obstacles for the sphere layer: OBBs, capsules, halfspaces,
    each grown by the padding, with culling spheres; `ignored` (bodies, obstacles) bool marks
    body/obstacle pairs never checked."""
    boxes, caps, halves = [], [], []
    order = {"box": [], "cap": [], "hs": []}
    for k, o in enumerate(obstacles):
        R, t, s = o.pose[:3, :3], o.pose[:3, 3], o.shape
        kind = "box" if s.kind in ("box", "mesh") else "cap" if s.kind in PRIMITIVE_KINDS else "hs"
        order[kind].append(k)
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
            n = R @ np.asarray(s.normal)
            halves.append((n, s.offset + n @ t + pad))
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
    columns = order["box"] + order["cap"] + order["hs"]
    skip = np.ascontiguousarray(ignored[:, columns].astype(np.uint8)).reshape(len(ignored), len(columns))
    return (box_c, box_r, box_h, box_c.copy(), box_br, cap_a, cap_b, cap_r, cap_c, cap_br, hs_n, hs_d,
            skip)


def _bisection_order(n: int) -> np.ndarray:
    """Indices 0..n-1: both ends first, then midpoints of ever finer halves."""
    if n <= 2:
        return np.arange(n)
    order, seen = [0, n - 1], {0, n - 1}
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
    return np.array(order)
