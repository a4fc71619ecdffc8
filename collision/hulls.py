"""Convex stand-ins for the exact layer: each robot mesh's convex hull, queried with coal.

A hull contains its mesh, so a hull that is free is a mesh that is free, and a hull's
distance bounds the mesh's from below. The Panda's collision meshes are within 0.4 mm of
their hulls (link 6: 18 mm), and hull queries cost a few microseconds against tens to
hundreds for a mesh BVH. coal, not python-fcl, answers them: python-fcl's (libccd) GJK
distance between convex shapes stops up to 3 percent above the true distance, coal's with
the duality-gap criterion within GJK_TOLERANCE of it.
"""

from __future__ import annotations

import weakref

import coal
import numpy as np

from zenplan.collision.shapes import grown, inflatable, lowest, mesh_hull, world_plane
from zenplan.worlds.model import Shape

# coal's GJK stops when its duality gap (an upper bound on its distance error) is below this (m)
GJK_TOLERANCE = 1e-9
# taken off every lower bound (m): FCL, the authority, and coal differ by up to ~5e-7 m near
# contact (FCL's own GJK against curved shapes is approximate)
MARGIN = 2e-6


# coal geometries of shapes, shared by the checkers of every world the shapes are in (a
# robot's shapes are loaded once): queries take the pose separately and never change them
_GEOMETRIES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _coal_geometry(shape: Shape):
    """coal geometry of a shape (meshes: their convex hull); None for halfspaces and planes."""
    if shape not in _GEOMETRIES:
        _GEOMETRIES[shape] = _new_coal_geometry(shape)
    return _GEOMETRIES[shape]


def _new_coal_geometry(shape: Shape):
    kind = shape.kind
    if kind == "box":
        return coal.Box(*shape.size)
    if kind == "sphere":
        return coal.Sphere(shape.radius)
    if kind == "cylinder":
        return coal.Cylinder(shape.radius, shape.length)
    if kind == "capsule":
        return coal.Capsule(shape.radius, shape.length)
    if kind == "cone":
        return coal.Cone(shape.radius, shape.length)
    if kind == "mesh":
        hull = mesh_hull(shape)
        vertices, triangles = coal.StdVec_Vec3s(), coal.StdVec_Triangle()
        for v in np.asarray(hull.vertices, dtype=float):
            vertices.append(v)
        for a, b, c in hull.faces:
            triangles.append(coal.Triangle(int(a), int(b), int(c)))
        return coal.Convex(vertices, triangles)
    return None


# per mesh shape, for as long as it lives: `reach`, which every checker of a robot (one per
# world) asks of each of its meshes (1.8 ms a world for a UR5 with a 43k-triangle hand)
_MESH_REACH: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def reach(shape: Shape) -> float:
    """Radius of a sphere about a shape's origin that contains it."""
    if shape.kind == "mesh":
        if shape not in _MESH_REACH:
            _MESH_REACH[shape] = float(np.linalg.norm(np.asarray(shape.vertices), axis=1).max())
        return _MESH_REACH[shape]
    if shape.kind == "box":
        return float(np.linalg.norm(shape.size) / 2)
    if shape.kind == "sphere":
        return float(shape.radius)
    if shape.kind == "capsule":
        return float(shape.length / 2 + shape.radius)
    return float(np.hypot(shape.radius, shape.length / 2))      # cylinder, cone


# per mesh shape, for as long as it lives: its bounding sphere in its own frame (centre,
# radius), which every new world of a robot with fine meshes would otherwise measure again
_MESH_SPHERES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def bounding_sphere(shape: Shape, pose: np.ndarray) -> np.ndarray:
    """(centre, radius) of a sphere around a shape placed at pose (infinite for halfspaces
    and planes)."""
    t = pose[:3, 3]
    if shape.kind in ("halfspace", "plane"):
        return np.array([0.0, 0.0, 0.0, np.inf])
    if shape.kind == "mesh":
        if shape not in _MESH_SPHERES:
            v = np.asarray(shape.vertices)
            centre = 0.5 * (v.min(axis=0) + v.max(axis=0))
            _MESH_SPHERES[shape] = (centre, float(np.linalg.norm(v - centre, axis=1).max()))
        centre, radius = _MESH_SPHERES[shape]
        return np.array([*(pose[:3, :3] @ centre + t), radius])
    return np.array([*t, reach(shape)])


class Hulls:
    """The robot geometries' convex stand-ins and the world as the checker pads it.

    geometries: (shape, body) per robot geometry, in the checker's order; obstacles with
    the padding; ignored (bodies, obstacles) bool: pairs never checked. Poses are set per
    geometry with `place`, and `bounds` for all, before the queries (fast.geometry_poses
    computes both)."""

    def __init__(self, geometries: list[tuple[Shape, int]], obstacles, padding: float,
                 ignored: np.ndarray):
        self._shapes = [shape for shape, _ in geometries]
        self._geometry = [_coal_geometry(shape) for shape in self._shapes]
        self.reach = np.array([reach(shape) for shape in self._shapes])
        self._pose: list = [None] * len(geometries)         # coal.Transform3s per geometry
        self._rt: list = [None] * len(geometries)            # (R, t) per geometry
        self.padding = padding
        self._obstacles = []        # (coal geometry or None, transform, padding left to subtract)
        self._flat = {}             # halfspaces, planes: world normal, offset (padded), plane?
        spheres = []
        for k, o in enumerate(obstacles):
            shape = grown(o.shape, padding)
            spheres.append(bounding_sphere(shape, o.pose))
            if shape.kind in ("halfspace", "plane"):
                self._flat[k] = (*world_plane(shape, o.pose), shape.kind == "plane")
            self._obstacles.append((_coal_geometry(shape),
                                    coal.Transform3s(o.pose[:3, :3], o.pose[:3, 3]),
                                    0.0 if inflatable(o.shape) else padding))
        self.spheres = np.array(spheres).reshape(-1, 4)
        # per geometry and obstacle: never checked; and (set with the poses, see `place`) the
        # lower bound on their distance from the bounding spheres, inf where never checked
        self.skip = np.ascontiguousarray(ignored[[b for _, b in geometries]].astype(np.uint8)).reshape(
            len(geometries), len(obstacles))
        self.bounds = np.full((len(geometries), len(obstacles)), np.inf)
        self._distance_request = coal.DistanceRequest()
        self._distance_request.gjk_convergence_criterion = coal.GJKConvergenceCriterion.DualityGap
        self._distance_request.gjk_convergence_criterion_type = coal.GJKConvergenceCriterionType.Absolute
        self._distance_request.gjk_tolerance = GJK_TOLERANCE
        self._distance_result = coal.DistanceResult()
        self._collision_request = coal.CollisionRequest()
        self._collision_result = coal.CollisionResult()

    def place(self, k: int, R: np.ndarray, t: np.ndarray) -> None:
        self._rt[k] = (R, t)
        self._pose[k] = coal.Transform3s(R, t)

    def _pair(self, g1, T1, g2, T2) -> float:
        self._distance_result.clear()
        return coal.distance(g1, T1, g2, T2, self._distance_request, self._distance_result)

    def flat_distance(self, k: int, o: int) -> float:
        """Signed distance from robot geometry k (mesh or stand-in alike: the extremes of a
        linear function over a mesh are at its hull's vertices) to halfspace or plane o."""
        n, offset, plane = self._flat[o]
        R, t = self._rt[k]
        below = lowest(self._shapes[k], R, t, n) - offset
        if not plane:
            return below
        above = offset + lowest(self._shapes[k], R, t, -n)          # offset - max n . x
        return below if below > 0 else above if above > 0 else max(below, above)

    def world_distance(self, k: int) -> float:
        """Lower bound (m, padding subtracted; <= 0 in contact) on the distance from robot
        geometry k to the world: obstacles nearest first by bounding spheres, until the next
        one's bound exceeds the best distance found."""
        bounds = self.bounds[k]
        best = np.inf
        for o in np.argsort(bounds):
            if bounds[o] >= best:
                break
            geometry, pose, left = self._obstacles[o]
            if geometry is None:
                d = self.flat_distance(k, o)
            else:
                d = self._pair(self._geometry[k], self._pose[k], geometry, pose)
            best = min(best, d - left)
        return best - MARGIN

    def pair_distance(self, a: int, b: int) -> float:
        """Lower bound (m) on the distance between robot geometries a and b."""
        return self._pair(self._geometry[a], self._pose[a], self._geometry[b], self._pose[b]) - MARGIN

    def world_collides(self, k: int) -> bool:
        """False if robot geometry k's stand-in is clear of the (padded) world, so the
        geometry is too; True where it touches (the geometry may still be clear)."""
        for o in np.flatnonzero(self.bounds[k] <= self.padding):
            geometry, pose, left = self._obstacles[o]
            if geometry is None:
                if self.flat_distance(k, o) <= left:
                    return True
            elif left > 0:
                if self._pair(self._geometry[k], self._pose[k], geometry, pose) <= left:
                    return True
            elif self._collide(self._geometry[k], self._pose[k], geometry, pose):
                return True
        return False

    def pair_collides(self, a: int, b: int) -> bool:
        """False if the stand-ins of robot geometries a and b are apart."""
        return self._collide(self._geometry[a], self._pose[a], self._geometry[b], self._pose[b])

    def _collide(self, g1, T1, g2, T2) -> bool:
        self._collision_result.clear()
        return bool(coal.collide(g1, T1, g2, T2, self._collision_request, self._collision_result))
