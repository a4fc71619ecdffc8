"""State and edge validity for one world with python-fcl.

Edges are certified, not only sampled: every robot shape is inflated by
`margin` and consecutive checked states are spaced so that no point of the
robot moves more than `2 * margin` between them (a bound from each joint's
step times the farthest reach of the geometry it carries). The swept robot
then stays inside the inflated shapes checked at the samples, so an edge
reported free is free along its whole length, against obstacles and
between links.
"""

from __future__ import annotations

from dataclasses import dataclass

import fcl
import numpy as np
import pinocchio as pin

from worlds.model import Placed, Robot, Shape, World


@dataclass(frozen=True)
class Contact:
    """A pair of things in collision: robot link and obstacle, or two robot links."""

    first: str
    second: str


def fcl_geometry(shape: Shape, inflate: float = 0.0):
    """FCL geometry of a shape grown by `inflate` metres on every side (a superset)."""
    if shape.kind == "box":
        return fcl.Box(*(s + 2 * inflate for s in shape.size))
    if shape.kind == "sphere":
        return fcl.Sphere(shape.radius + inflate)
    if shape.kind == "cylinder":
        return fcl.Cylinder(shape.radius + inflate, shape.length + 2 * inflate)
    if shape.kind == "capsule":
        return fcl.Capsule(shape.radius + inflate, shape.length)
    raise ValueError(f"no FCL geometry for shape kind {shape.kind!r}")


def bounding_radius(shape: Shape) -> float:
    """Radius of a sphere about the shape's origin that contains it."""
    if shape.kind == "box":
        return 0.5 * float(np.linalg.norm(shape.size))
    if shape.kind == "sphere":
        return shape.radius
    if shape.kind == "cylinder":
        return float(np.hypot(shape.radius, 0.5 * shape.length))
    return shape.radius + 0.5 * shape.length


def _fcl_object(placed: Placed, inflate: float) -> fcl.CollisionObject:
    return fcl.CollisionObject(fcl_geometry(placed.shape, inflate),
                               fcl.Transform(placed.pose[:3, :3], placed.pose[:3, 3]))


class CollisionChecker:
    """Validity of configurations and straight joint-space edges in one world.

    margin: m, inflation of robot shapes used by `is_valid` and `check_edge`.
    resolution: rad, the largest joint step between checked states of an edge
    (a finer step is taken wherever the certification bound needs it).
    A checker owns its pinocchio Data and FCL objects: one per thread or worker.
    """

    def __init__(self, world: World, *, margin: float = 0.005, resolution: float = 0.01):
        if not margin >= 0 or not resolution > 0:
            raise ValueError("margin must be >= 0 and resolution > 0")
        self.world = world
        self.robot: Robot = world.robot
        self.margin = margin
        self.resolution = resolution
        model = self.robot.model
        self._data = model.createData()
        self._frame_ids = [model.getFrameId(g.link) for g in self.robot.geometries]
        self._local = [pin.SE3(g.pose[:3, :3], g.pose[:3, 3]) for g in self.robot.geometries]
        self._links = [g.link for g in self.robot.geometries]
        self._padded = [_fcl_object(g, margin) for g in self.robot.geometries]
        self._exact = [_fcl_object(g, 0.0) for g in self.robot.geometries]
        self._obstacles = [_fcl_object(o, 0.0) for o in world.obstacles]
        self._obstacle_names = [o.name for o in world.obstacles]
        self._robot_manager = {}
        for key, objects in (("padded", self._padded), ("exact", self._exact)):
            manager = fcl.DynamicAABBTreeCollisionManager()
            manager.registerObjects(objects)
            manager.setup()
            self._robot_manager[key] = manager
        self._world_manager = fcl.DynamicAABBTreeCollisionManager()
        self._world_manager.registerObjects(self._obstacles)
        self._world_manager.setup()
        ignored = self.robot.adjacent_links | world.allowed_collisions
        self._self_pairs = [(i, j) for i in range(len(self._links)) for j in range(i + 1, len(self._links))
                            if self._links[i] != self._links[j]
                            and frozenset((self._links[i], self._links[j])) not in ignored]
        self._request = fcl.CollisionRequest()
        self._reach = self._joint_reach()

    # -- configurations -------------------------------------------------------------

    def within_limits(self, q: np.ndarray) -> bool:
        return bool(np.all(q >= self.robot.lower) and np.all(q <= self.robot.upper))

    def is_valid(self, q: np.ndarray, exact: bool = False) -> bool:
        """True if q is within joint limits and collision-free (robot shapes padded by
        `margin` unless `exact`)."""
        if not self.within_limits(q):
            return False
        objects = self._place(q, exact)
        manager = self._robot_manager["exact" if exact else "padded"]
        manager.update()
        cdata = fcl.CollisionData(request=self._request)
        manager.collide(self._world_manager, cdata, fcl.defaultCollisionCallback)
        if cdata.result.is_collision:
            return False
        for i, j in self._self_pairs:
            if fcl.collide(objects[i], objects[j], self._request, fcl.CollisionResult()):
                return False
        return True

    def contacts(self, q: np.ndarray, exact: bool = True) -> list[Contact]:
        """Every colliding (link, obstacle) and (link, link) pair at q, for error messages."""
        objects = self._place(q, exact)
        found = []
        for i, obj in enumerate(objects):
            for name, obstacle in zip(self._obstacle_names, self._obstacles):
                if fcl.collide(obj, obstacle, self._request, fcl.CollisionResult()):
                    found.append(Contact(self._links[i], name))
        for i, j in self._self_pairs:
            if fcl.collide(objects[i], objects[j], self._request, fcl.CollisionResult()):
                found.append(Contact(self._links[i], self._links[j]))
        return list(dict.fromkeys(found))

    def limit_violations(self, q: np.ndarray) -> list[str]:
        """Names of joints outside their position limits at q."""
        bad = (q < self.robot.lower) | (q > self.robot.upper)
        return [self.robot.joint_names[k] for k in np.flatnonzero(bad)]

    # -- edges ------------------------------------------------------------------------

    def edge_states(self, qa: np.ndarray, qb: np.ndarray) -> np.ndarray:
        """(n, dof) states checked for the edge qa -> qb, both ends included."""
        step = np.abs(qb - qa)
        sweep = float(step @ self._reach)
        n = max(int(np.ceil(step.max() / self.resolution)),
                int(np.ceil(sweep / (2 * self.margin))) if self.margin > 0 else 0, 1)
        s = np.linspace(0.0, 1.0, n + 1)[:, None]
        return qa + s * (qb - qa)

    def check_edge(self, qa: np.ndarray, qb: np.ndarray) -> bool:
        """True if the straight joint-space motion qa -> qb is free along its whole length.

        Certified when margin > 0 (see module docstring); with margin 0 it is a plain
        discrete check at `resolution`.
        """
        states = self.edge_states(qa, qb)
        # check ends first, then bisection order: collisions are found sooner on average
        order = _bisection_order(len(states))
        return all(self.is_valid(states[k]) for k in order)

    def check_path(self, path: np.ndarray) -> bool:
        """True if every edge of a (N, dof) waypoint path is free."""
        return all(self.check_edge(path[k], path[k + 1]) for k in range(len(path) - 1))

    # -- internals ----------------------------------------------------------------------

    def _place(self, q: np.ndarray, exact: bool) -> list[fcl.CollisionObject]:
        model, data = self.robot.model, self._data
        pin.framesForwardKinematics(model, data, q)
        objects = self._exact if exact else self._padded
        for obj, fid, local in zip(objects, self._frame_ids, self._local):
            M = data.oMf[fid] * local
            obj.setRotation(M.rotation)
            obj.setTranslation(M.translation)
        return objects

    def _joint_reach(self) -> np.ndarray:
        """(dof,) m: for each joint, a bound on the distance from its axis to any point
        of the geometry it moves (1 for prismatic joints: displacement per metre)."""
        model = self.robot.model
        reach = np.zeros(model.nq)
        for k in range(model.nq):
            joint = k + 1
            if model.joints[joint].shortname().startswith("JointModelP"):
                reach[k] = 1.0
                continue
            for g, fid in zip(self.robot.geometries, self._frame_ids):
                chain = _chain(model, model.frames[fid].parentJoint)
                if joint not in chain:
                    continue
                # joint -> ... -> parent joint of the link -> frame -> shape origin, plus the shape
                dist = sum(np.linalg.norm(model.jointPlacements[c].translation)
                           for c in chain[chain.index(joint) + 1:])
                local = model.frames[fid].placement * pin.SE3(g.pose[:3, :3], g.pose[:3, 3])
                dist += np.linalg.norm(local.translation) + bounding_radius(g.shape) + self.margin
                reach[k] = max(reach[k], dist)
        return reach


def _chain(model: pin.Model, joint: int) -> list[int]:
    """Joint ids from the root down to `joint`."""
    chain = []
    while joint > 0:
        chain.append(joint)
        joint = model.parents[joint]
    return chain[::-1]


def _bisection_order(n: int) -> list[int]:
    """Indices 0..n-1: both ends first, then midpoints of ever finer halves."""
    if n <= 2:
        return list(range(n))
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
    return order
