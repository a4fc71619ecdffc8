"""Potential-field planning (notes 5.2): normalised gradient descent on task-space
potentials, with random-walk escapes from local minima.

Control points (notes 5.2.2): each joint frame's origin and two markers on its axes are
attracted to where they are at the goal configuration (notes 5.6: quadratic within d,
conic beyond); balls inside every link shape are repelled by the nearest obstacle within
rho0 of them (notes 5.7), and by the nearest ball of a link they may collide with. The
task-space forces reach joint space through the transposed point Jacobians. Every step of
the returned path is an edge the collision checker certified: the potentials only steer.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from zenplan.collision import CollisionChecker
from zenplan.errors import PlanningFailed, PlanningTimedOut
from zenplan.planner.options import potential_field_params, run_seed
from zenplan.planner.result import PlanResult
from zenplan.worlds.model import World, frame_id

# m: below this clearance the repulsive potential continues along its tangent (C1): finite,
# and still pushing out balls that overlap an obstacle's bounding shape (cones, meshes)
RHO_FLOOR = 0.005
# relative decrease of the best potential that counts as progress (see stall_iterations)
_PROGRESS = 1e-3


# -- obstacle distances --------------------------------------------------------------------

@dataclass(frozen=True)
class _Obstacle:
    """One obstacle as an analytic signed-distance primitive in its own frame.

    kind: box (half extents), cylinder (radius, half length along z), capsule (radius, half
    length of the segment along z; a sphere has 0), halfspace (normal . x <= offset),
    plane (|normal . x - offset|). rotation (3, 3) and origin (3,) place it in the world.
    """

    kind: str
    rotation: np.ndarray
    origin: np.ndarray
    half: np.ndarray | None = None
    radius: float = 0.0
    normal: np.ndarray | None = None
    offset: float = 0.0


def _primitive(o) -> _Obstacle:
    """The analytic primitive of a world obstacle: exact for boxes, spheres, capsules,
    cylinders, halfspaces and planes; the enclosing capsule of a cone, the oriented bounding
    box of a mesh (both closer than the true surface: more repulsion, never less)."""
    R, t, s = o.pose[:3, :3], o.pose[:3, 3], o.shape
    if s.kind == "box":
        return _Obstacle("box", R, t, half=np.asarray(s.size, dtype=float) / 2)
    if s.kind == "sphere":
        return _Obstacle("capsule", R, t, half=np.zeros(1), radius=s.radius)
    if s.kind in ("capsule", "cone"):
        return _Obstacle("capsule", R, t, half=np.array([s.length / 2]), radius=s.radius)
    if s.kind == "cylinder":
        return _Obstacle("cylinder", R, t, half=np.array([s.length / 2]), radius=s.radius)
    if s.kind in ("halfspace", "plane"):
        return _Obstacle(s.kind, R, t, normal=np.asarray(s.normal, dtype=float), offset=s.offset)
    import trimesh

    obb = trimesh.Trimesh(s.vertices, s.faces, process=False).bounding_box_oriented
    T = o.pose @ obb.primitive.transform
    return _Obstacle("box", T[:3, :3], T[:3, 3], half=np.asarray(obb.primitive.extents) / 2)


def _box_sdf(x: np.ndarray, half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Signed distance (n,) and its gradient (n, k) of points x (n, k) to the centred box
    with half extents half (k,) (k = 2 or 3)."""
    sign = np.where(x >= 0, 1.0, -1.0)
    excess = np.abs(x) - half
    outside = np.maximum(excess, 0.0)
    out_norm = np.linalg.norm(outside, axis=1)
    deepest = np.argmax(excess, axis=1)
    inside = np.minimum(excess[np.arange(len(x)), deepest], 0.0)
    grad = np.zeros_like(x)
    grad[np.arange(len(x)), deepest] = 1.0
    is_out = out_norm > 0
    grad[is_out] = outside[is_out] / out_norm[is_out, None]
    return out_norm + inside, grad * sign


def _signed_distance(ob: _Obstacle, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Signed distance (P,) m from world points (P, 3) to the obstacle's surface (negative
    inside) and its gradient (P, 3): the unit direction away from the nearest surface point."""
    if ob.kind in ("halfspace", "plane"):
        n = ob.rotation @ ob.normal
        s = points @ n - (ob.offset + n @ ob.origin)
        if ob.kind == "halfspace":
            return s, np.broadcast_to(n, points.shape).copy()
        return np.abs(s), np.where(s >= 0, 1.0, -1.0)[:, None] * n
    x = (points - ob.origin) @ ob.rotation                     # points in the obstacle frame
    if ob.kind == "box":
        sd, grad = _box_sdf(x, ob.half)
    elif ob.kind == "capsule":
        nearest = np.zeros_like(x)
        nearest[:, 2] = np.clip(x[:, 2], -ob.half[0], ob.half[0])
        v = x - nearest
        r = np.linalg.norm(v, axis=1)
        grad = np.where(r[:, None] > 0, v / np.where(r > 0, r, 1.0)[:, None], [1.0, 0.0, 0.0])
        sd = r - ob.radius
    else:  # cylinder: a 2-D box in (distance from the axis, height)
        radial = np.linalg.norm(x[:, :2], axis=1)
        sd, g2 = _box_sdf(np.column_stack([radial, x[:, 2]]), np.array([ob.radius, ob.half[0]]))
        safe = np.where(radial > 0, radial, 1.0)[:, None]
        direction = np.where(radial[:, None] > 0, x[:, :2] / safe, [1.0, 0.0])
        grad = np.column_stack([g2[:, :1] * direction, g2[:, 1]])
    return sd, grad @ ob.rotation.T


# -- the potential -------------------------------------------------------------------------

def _repulsion(rho: np.ndarray, eta: float, rho0: float) -> tuple[np.ndarray, np.ndarray]:
    """U_rep = eta/2 (1/rho - 1/rho0)^2 within rho0, else 0 (notes 5.7), and dU_rep/drho;
    below RHO_FLOOR continued along its tangent so that it stays finite and C1."""
    inv0 = 1.0 / rho0
    rho = np.minimum(rho, rho0)                         # beyond rho0 both vanish
    r = np.maximum(rho, RHO_FLOOR)
    slope = -eta * (1.0 / r - inv0) / r ** 2
    return 0.5 * eta * (1.0 / r - inv0) ** 2 + slope * (rho - r), slope


class PotentialField:
    """Total potential U(q) = U_att(q) + U_rep(q) (notes 5.5) on task-space control points,
    and its joint-space gradient through the point Jacobians (notes 5.2.2).

    U_att: zeta times notes 5.6 for each attracted marker's distance to its goal position.
    U_rep: eta times notes 5.7 for each robot ball's clearance to its nearest obstacle
    (influence rho0) and to its nearest ball on a link it may collide with (rho0_self; 0
    leaves self collision out).
    goal: (dof,) rad; zeta 1/m^2, d m, eta m^2, rho0 and rho0_self m (POTENTIAL_FIELD_PARAMS);
    padding: m kept around every obstacle (the world's, as the checker uses it).
    U is dimensionless. Owns its pinocchio Data: one field per thread.
    """

    def __init__(self, world: World, goal: np.ndarray, *, zeta: float, d: float, eta: float,
                 rho0: float, rho0_self: float = 0.0, marker: float = 0.3, padding: float = 0.0):
        self.model = world.robot.model
        self.data = self.model.createData()
        self.zeta, self.d, self.eta, self.rho0, self.rho0_self = zeta, d, eta, rho0, rho0_self
        att_joint, att_local = _frame_markers(self.model, marker)
        joint, local, radius, body = _control_points(world)
        # attracted markers first, then the balls; one Jacobian pass serves both
        self.n_att = len(att_joint)
        self.joint = np.concatenate([att_joint, joint])
        self.local = np.concatenate([att_local, local])
        self.radius = radius
        self.padding = padding
        self.obstacles = [_primitive(o) for o in world.obstacles]
        # (balls, obstacles): obstacles that cannot repel this ball: the world lets its body
        # touch them, or the ball is on the fixed base
        allowed = world.allowed_collisions | world.robot.disabled_pairs
        self.ignored = np.array([[frozenset((b, o.name)) in allowed for o in world.obstacles]
                                 for b in body], dtype=bool).reshape(len(joint), -1)
        self.ignored[joint == 0] = True                 # nothing moves the base's balls
        self.self_pairs = _self_pairs(world, body, joint)
        self.goal_points = self._points(np.asarray(goal, dtype=float))[:self.n_att]
        self._last = None

    def _points(self, q: np.ndarray) -> np.ndarray:
        """(P, 3) m world positions of the control points at q (runs forward kinematics)."""
        pin.forwardKinematics(self.model, self.data, q)
        rot = np.stack([M.rotation for M in self.data.oMi])
        origin = np.stack([M.translation for M in self.data.oMi])
        return np.einsum("pab,pb->pa", rot[self.joint], self.local) + origin[self.joint]

    def _clearance(self, balls: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """rho (B,) m from each ball at `balls` (B, 3) to its nearest obstacle (padding
        included), and the gradient of rho (B, 3) with respect to the ball's centre; inf and 0
        for balls that no obstacle concerns."""
        rho = np.full(len(balls), np.inf)
        grad = np.zeros_like(balls)
        for k, ob in enumerate(self.obstacles):
            sd, g = _signed_distance(ob, balls)
            sd = np.where(self.ignored[:, k], np.inf, sd - self.radius - self.padding)
            closer = sd < rho
            rho[closer], grad[closer] = sd[closer], g[closer]
        return rho, grad

    def _self_repulsion(self, balls: np.ndarray) -> tuple[float, np.ndarray]:
        """Self-collision part of U_rep: each ball repelled by its nearest ball on a link it
        may collide with; value and gradient (B, 3) with respect to the ball centres."""
        grad = np.zeros_like(balls)
        if self.rho0_self == 0 or not self.self_pairs.any():
            return 0.0, grad
        diff = balls[:, None, :] - balls[None, :, :]
        dist = np.linalg.norm(diff, axis=2)
        gap = np.where(self.self_pairs, dist - self.radius[:, None] - self.radius[None, :], np.inf)
        nearest = np.argmin(gap, axis=1)
        rows = np.arange(len(balls))
        rho = gap[rows, nearest]
        u, slope = _repulsion(rho, self.eta, self.rho0_self)
        unit = diff[rows, nearest] / np.maximum(dist[rows, nearest], 1e-12)[:, None]
        force = slope[:, None] * unit                   # zero for balls with no partner
        grad += force                                   # d rho_i / d p_i = unit
        np.add.at(grad, nearest, -force)                # d rho_i / d p_nearest = -unit
        return float(u.sum()), grad

    def _point_terms(self, q: np.ndarray) -> tuple[float, np.ndarray]:
        """U(q) and its gradient (P, 3) with respect to every control point; the last answer
        is kept, as the descent asks for U and then for dU/dq at one q."""
        if self._last is not None and np.array_equal(self._last[0], q):
            return self._last[1]
        terms = self._compute_terms(q)
        self._last = (q.copy(), terms)
        return terms

    def _compute_terms(self, q: np.ndarray) -> tuple[float, np.ndarray]:
        points = self._points(q)
        markers, balls = points[:self.n_att], points[self.n_att:]
        e = markers - self.goal_points
        dist = np.linalg.norm(e, axis=1)
        near = dist <= self.d
        u = self.zeta * np.where(near, 0.5 * dist ** 2, self.d * dist - 0.5 * self.d ** 2).sum()
        g_att = self.zeta * np.where(near[:, None], e,
                                     self.d * e / np.where(dist > 0, dist, 1.0)[:, None])
        g_rep = np.zeros_like(balls)
        if self.eta > 0:
            rho, drho = self._clearance(balls)
            u_obstacles, slope = _repulsion(rho, self.eta, self.rho0)
            u_self, g_rep = self._self_repulsion(balls)
            u += u_obstacles.sum() + u_self
            g_rep += slope[:, None] * drho
        return float(u), np.concatenate([g_att, g_rep])

    def potential(self, q: np.ndarray) -> float:
        """U(q) for q (dof,) rad (notes 5.5-5.7, summed over the control points)."""
        return self._point_terms(np.asarray(q, dtype=float))[0]

    def gradient(self, q: np.ndarray) -> np.ndarray:
        """(dof,) dU/dq: the task-space gradients mapped by the transposed point Jacobians,
        J_p = J_v - [r]x J_w of the carrying joint (LOCAL_WORLD_ALIGNED; notes 5.2.2)."""
        q = np.asarray(q, dtype=float)
        g_points = self._point_terms(q)[1]
        model, data = self.model, self.data
        pin.computeJointJacobians(model, data, q)
        J = np.stack([np.zeros((6, model.nv))] + [       # the base (joint 0) does not move
            pin.getJointJacobian(model, data, j, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
            for j in range(1, model.njoints)])
        rot = np.stack([M.rotation for M in data.oMi])
        offset = np.einsum("pab,pb->pa", rot[self.joint], self.local)    # joint origin -> point
        J_lin, J_ang = J[self.joint, :3], J[self.joint, 3:]
        J_point = J_lin - np.cross(offset[:, :, None], J_ang, axis=1)
        return np.einsum("pai,pa->i", J_point, g_points)

    def descent_direction(self, q: np.ndarray) -> np.ndarray:
        """tau / ||tau|| with tau = -dU/dq (notes 5.4): the unit step of Algorithm 1;
        zeros at a stationary point."""
        tau = -self.gradient(q)
        norm = np.linalg.norm(tau)
        return tau / norm if norm > 0 else tau


def _frame_markers(model: pin.Model, offset: float) -> tuple[np.ndarray, np.ndarray]:
    """Attracted points: each joint frame's origin (notes 5.2.2) and two markers `offset` m
    along its x and y axes, so that the points fix every frame's pose and U_att is zero only
    at the goal (origins alone miss rotations about an axis through them, as a wrist's)."""
    local = np.array([[0.0, 0.0, 0.0], [offset, 0.0, 0.0], [0.0, offset, 0.0]])
    joints = np.repeat(np.arange(1, model.njoints), len(local))
    return joints, np.tile(local, (model.njoints - 1, 1))


# at most this many balls along one axis of one link shape
_MAX_POINTS_PER_AXIS = 8


def _shape_points(shape) -> tuple[np.ndarray, np.ndarray]:
    """Balls approximating one robot shape, in its own frame: centres (n, 3) m and radii (n,)
    m, spaced at most a diameter apart along its long axes (at most _MAX_POINTS_PER_AXIS each).
    Inside the shape for spheres, capsules, cylinders and boxes; a cone gets its cylinder's,
    a mesh its oriented bounding box's."""
    if shape.kind == "sphere":
        return np.zeros((1, 3)), np.array([shape.radius])
    if shape.kind in ("capsule", "cylinder", "cone"):
        center, rotation = np.zeros(3), np.eye(3)
        radius = shape.radius
        # a capsule's caps hold the end balls; a cylinder's flat ends must
        along = shape.length / 2 if shape.kind == "capsule" else max(shape.length / 2 - radius, 0.0)
        half = np.array([0.0, 0.0, along])
    elif shape.kind in ("box", "mesh"):
        if shape.kind == "box":
            center, rotation, extents = np.zeros(3), np.eye(3), np.asarray(shape.size, dtype=float)
        else:
            import trimesh

            obb = trimesh.Trimesh(shape.vertices, shape.faces, process=False).bounding_box_oriented
            T = obb.primitive.transform
            center, rotation, extents = T[:3, 3], T[:3, :3], np.asarray(obb.primitive.extents)
        radius = float(extents.min()) / 2
        half = extents / 2 - radius
    else:  # halfspaces and planes are never robot geometry
        return np.zeros((0, 3)), np.zeros(0)
    if radius <= 0:  # flat: no ball fits
        return np.zeros((0, 3)), np.zeros(0)
    counts = np.minimum(np.ceil(half / radius).astype(int) + 1, _MAX_POINTS_PER_AXIS)
    axes = [np.linspace(-h, h, n) if h > 0 else np.zeros(1) for h, n in zip(half, counts)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    return grid @ rotation.T + center, np.full(len(grid), radius)


def _control_points(world: World) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    """Balls of the robot's links and attachments: carrying joint (B,) (0: the fixed base),
    centre (B, 3) m in that joint's frame, radius (B,) m, body name (link or attachment)."""
    model = world.robot.model
    shapes = [(g.link, g.link, g.shape, g.pose) for g in world.robot.geometries]
    shapes += [(a.name, a.link, a.shape, a.pose) for a in world.attachments]
    joint, local, radius, body = [], [], [], []
    for name, link, shape, pose in shapes:
        frame = model.frames[frame_id(model, link)]
        centers, radii = _shape_points(shape)
        in_joint = frame.placement.homogeneous @ pose
        local += list(centers @ in_joint[:3, :3].T + in_joint[:3, 3])
        radius += list(radii)
        joint += [frame.parentJoint] * len(radii)
        body += [name] * len(radii)
    return (np.array(joint, dtype=np.int64), np.array(local).reshape(-1, 3), np.array(radius),
            body)


def _self_pairs(world: World, body: list[str], joint: np.ndarray) -> np.ndarray:
    """(B, B) bool: balls on two bodies that may collide (not the same link, not a disabled
    or allowed pair, not an attachment and its link or touch links), not both on the base."""
    links = {a.name: a.link for a in world.attachments}
    ignored = set(world.robot.disabled_pairs | world.allowed_collisions)
    for a in world.attachments:
        ignored |= {frozenset((a.name, a.link))} | {frozenset((a.name, t)) for t in a.touch_links}
    names = sorted(set(body))
    checked = {frozenset((m, n)) for m in names for n in names if m != n
               and links.get(m, m) != links.get(n, n) and frozenset((m, n)) not in ignored}
    index = {n: k for k, n in enumerate(names)}
    body_pair = np.array([[frozenset((m, n)) in checked for n in names] for m in names],
                         dtype=bool).reshape(len(names), len(names))
    ids = np.array([index[b] for b in body], dtype=np.int64)
    moving = joint > 0
    return body_pair[ids][:, ids] & (moving[:, None] | moving[None, :])


# -- the planner ---------------------------------------------------------------------------

class LocalMinimum(PlanningFailed):
    """The descent is stuck and its escape or iteration budget is spent; carries where it
    stopped: configuration (dof,) rad and the potential there."""

    def __init__(self, message: str, configuration: np.ndarray, potential: float):
        super().__init__(message)
        self.configuration = np.array(configuration)
        self.potential = potential


class _Search:
    """Descent and random walks from start towards goal with budgets; records the path."""

    def __init__(self, checker, start, goal, options, params, rng):
        self.t0 = time.perf_counter()
        self.checker = checker
        self.goal = goal
        self.params = params
        self.rng = rng
        self.field = PotentialField(checker.world, goal, zeta=params["zeta"], d=params["d"],
                                    eta=params["eta"], rho0=params["rho0"],
                                    rho0_self=params["rho0_self"], marker=params["marker"],
                                    padding=checker.padding)
        self.lower, self.upper = checker.robot.lower, checker.robot.upper
        self.time_limit = options.time_limit
        self.path = [np.array(start, dtype=float)]
        self.iterations = self.escapes = self.edges = self.walk_accepted = 0

    def _edge_free(self, qa: np.ndarray, qb: np.ndarray) -> bool:
        self.edges += 1
        return self.checker.check_edge(qa, qb)

    def _tick(self) -> None:
        """Count one iteration; raise when the time or iteration budget is spent."""
        if time.perf_counter() - self.t0 > self.time_limit:
            raise PlanningTimedOut(f"potential_field found no path within planner.time_limit = "
                                   f"{self.time_limit} s", field="planner.time_limit")
        if self.iterations >= self.params["max_iterations"]:
            q = self.path[-1]
            raise LocalMinimum(
                f"potential_field: local minimum not escaped within params.max_iterations = "
                f"{self.params['max_iterations']} iterations ({self.escapes} escapes), "
                f"{np.linalg.norm(q - self.goal):.3g} rad from the goal", q,
                self.field.potential(q))
        self.iterations += 1

    def _feasible_direction(self, q: np.ndarray) -> np.ndarray:
        """The unit descent direction tau / ||tau|| (notes 5.4) without the components that
        push joints at a limit further out (they would be clipped away, stalling the step)."""
        tau = -self.field.gradient(q)
        tau[((q <= self.lower) & (tau < 0)) | ((q >= self.upper) & (tau > 0))] = 0.0
        norm = np.linalg.norm(tau)
        return tau / norm if norm > 0 else tau

    def _descend(self) -> None:
        """Normalised gradient descent (Algorithm 1) from the path's end, appending accepted
        steps, until within epsilon of the goal or stuck (step below min_alpha, no progress
        for stall_iterations, or no feasible descent direction). A step is accepted when it
        lowers U and the checker certifies its edge; the step halves otherwise and grows
        back by half after each accepted one (up to alpha)."""
        p = self.params
        q = self.path[-1]
        alpha = p["alpha"]
        u = self.field.potential(q)
        best, since_best = u, 0
        while np.linalg.norm(q - self.goal) >= p["epsilon"]:
            if alpha < p["min_alpha"] or since_best >= p["stall_iterations"]:
                return
            self._tick()
            step = self._feasible_direction(q)
            if not step.any():
                return
            q_new = np.clip(q + alpha * step, self.lower, self.upper)
            u_new = self.field.potential(q_new)
            if u_new < u and self._edge_free(q, q_new):
                q, u = q_new, u_new
                self.path.append(q)
                alpha = min(p["alpha"], 1.5 * alpha)
            else:
                alpha *= 0.5
            if u < best * (1 - _PROGRESS):
                best, since_best = u, 0
            else:
                since_best += 1

    def _walk(self) -> None:
        """A random walk of walk_steps Gaussian joint steps (walk_sigma rad); steps whose edge
        is not free are dropped."""
        q = self.path[-1]
        for _ in range(self.params["walk_steps"]):
            self._tick()
            q_new = np.clip(q + self.rng.normal(0.0, self.params["walk_sigma"], len(q)),
                            self.lower, self.upper)
            if self._edge_free(q, q_new):
                q = q_new
                self.path.append(q)
                self.walk_accepted += 1

    def run(self) -> np.ndarray:
        """(N, dof) rad path from start to goal: descend, connect the goal by a straight
        checked edge, else escape by a random walk and descend again. Raises LocalMinimum
        once max_escapes walks are spent."""
        while True:
            self._descend()
            q = self.path[-1]
            # tried when stuck too: repulsion near the goal can offset the minimum from it
            if self._edge_free(q, self.goal):
                self.path.append(self.goal.copy())
                return np.array(self.path)
            if self.escapes >= self.params["max_escapes"]:
                raise LocalMinimum(
                    f"potential_field: stuck in a local minimum "
                    f"{np.linalg.norm(q - self.goal):.3g} rad from the goal after "
                    f"{self.escapes} escapes (params.max_escapes = "
                    f"{self.params['max_escapes']})", q, self.field.potential(q))
            self.escapes += 1
            self._walk()


def _shortcut(path: np.ndarray, edge_free) -> np.ndarray:
    """Drop waypoints while the edge from the last kept one to the next remains free."""
    kept = [path[0]]
    for k in range(1, len(path) - 1):
        if not edge_free(kept[-1], path[k + 1]):
            kept.append(path[k])
    kept.append(path[-1])
    return np.array(kept)


def plan_potential_field(checker: CollisionChecker, start: np.ndarray, goal: np.ndarray,
                         options) -> PlanResult:
    """Plan a free path from start to goal ((dof,) rad, both known valid) by potential-field
    descent with random-walk escapes (notes 5.2, Algorithm 1).

    options: type, time_limit (s), seed (None draws one, reported in the result), simplify
    (drop waypoints while the checker certifies the shortcut), params (POTENTIAL_FIELD_PARAMS).
    Raises InvalidRequest for bad params, LocalMinimum (a PlanningFailed, "local minimum")
    when the escape or iteration budget is spent, PlanningTimedOut at the time limit.
    """
    params = potential_field_params(getattr(options, "params", None))
    seed = run_seed(options.seed)
    start, goal = np.array(start, dtype=float), np.array(goal, dtype=float)
    search = _Search(checker, start, goal, options, params, np.random.default_rng(seed))
    path = search.run()
    planning_time = time.perf_counter() - search.t0
    t1 = time.perf_counter()
    if getattr(options, "simplify", False):
        path = _shortcut(path, search._edge_free)
    simplify_time = time.perf_counter() - t1
    path[0], path[-1] = start, goal
    stats = {"iterations": search.iterations, "escapes": search.escapes,
             "edges_checked": search.edges, "walk_steps": search.walk_accepted,
             "waypoints": len(path)}
    return PlanResult(path=path, seed=seed, planning_time=planning_time,
                      simplify_time=simplify_time, stats=stats)
