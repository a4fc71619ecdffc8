"""An independent exact collision check for tests: pinocchio FK + pairwise python-fcl,
no padding, no broad phase, no shared code with collision/."""

from __future__ import annotations

import fcl
import numpy as np
import pinocchio as pin


def _geometry(shape):
    if shape.kind == "mesh":
        bvh = fcl.BVHModel()
        bvh.beginModel(len(shape.vertices), len(shape.faces))
        bvh.addSubModel(np.asarray(shape.vertices, dtype=float), np.asarray(shape.faces))
        bvh.endModel()
        return bvh
    if shape.kind == "box":
        return fcl.Box(*shape.size)
    if shape.kind == "sphere":
        return fcl.Sphere(shape.radius)
    if shape.kind == "cylinder":
        return fcl.Cylinder(shape.radius, shape.length)
    if shape.kind == "cone":
        return fcl.Cone(shape.radius, shape.length)
    return fcl.Capsule(shape.radius, shape.length)


class DenseChecker:
    def __init__(self, world):
        self.world = world
        self.model = world.robot.model
        self.data = self.model.createData()
        self.links = [g.link for g in world.robot.geometries]
        self.local = [g.pose for g in world.robot.geometries]
        self.frames = [self.model.getFrameId(g.link) for g in world.robot.geometries]
        self.objects = [fcl.CollisionObject(_geometry(g.shape)) for g in world.robot.geometries]
        self.obstacles = [fcl.CollisionObject(_geometry(o.shape),
                                              fcl.Transform(o.pose[:3, :3], o.pose[:3, 3]))
                          for o in world.obstacles]
        ignored = world.robot.disabled_pairs | world.allowed_collisions
        n = len(self.links)
        self.pairs = [(i, j) for i in range(n) for j in range(i + 1, n)
                      if self.links[i] != self.links[j]
                      and frozenset((self.links[i], self.links[j])) not in ignored]

    def world_contact(self, q) -> bool:
        """True if some link touches an obstacle (self collision not considered)."""
        self._place(q)
        req = fcl.CollisionRequest()
        return any(fcl.collide(obj, obstacle, req, fcl.CollisionResult())
                   for obj in self.objects for obstacle in self.obstacles)

    def _place(self, q) -> None:
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        for obj, fid, local in zip(self.objects, self.frames, self.local):
            T = self.data.oMf[fid].homogeneous @ local
            obj.setTransform(fcl.Transform(T[:3, :3], T[:3, 3]))

    def in_collision(self, q) -> bool:
        self._place(q)
        req = fcl.CollisionRequest()
        for link, obj in zip(self.links, self.objects):
            for o, obstacle in zip(self.world.obstacles, self.obstacles):
                if (frozenset((link, o.name)) not in self.world.allowed_collisions
                        and fcl.collide(obj, obstacle, req, fcl.CollisionResult())):
                    return True
        return any(fcl.collide(self.objects[i], self.objects[j], req, fcl.CollisionResult())
                   for i, j in self.pairs)

    def path_collides(self, path: np.ndarray, step: float) -> bool:
        """Check every edge at joint steps no larger than `step` (rad, max norm)."""
        for qa, qb in zip(path[:-1], path[1:]):
            n = max(int(np.ceil(np.max(np.abs(qb - qa)) / step)), 1)
            for s in np.linspace(0.0, 1.0, n + 1):
                if self.in_collision(qa + s * (qb - qa)):
                    return True
        return False
