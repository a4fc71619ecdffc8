"""Rigid-body dynamics of an arm in numba: RNEA, ABA, CRBA and the tracking simulation.

The model of a pinocchio `Model` is packed once into plain arrays (`pack`, a
`RigidBodyArrays`), and the kernels run over those arrays with no Python in their loops:

  inverse dynamics  tau = M(q) qdd + C(q, qd) qd + g(q)   (notes 000, "Inverse Dynamic
                    Equations in Closed Form"; no friction, no tip wrench), by the recursive
                    Newton-Euler algorithm (Featherstone, Rigid Body Dynamics Algorithms,
                    2008, table 5.1): `rnea`, `rnea_batch`, and g(q) = RNEA(q, 0, 0): `gravity`;
  forward dynamics  qdd = M(q)^-1 (tau - C(q, qd) qd - g(q))   (notes 002, eq. 4.26 solved for
                    qdd), by the articulated-body algorithm (Featherstone, table 7.1): `aba`;
  mass matrix       M(q) by the composite-rigid-body algorithm (Featherstone, table 6.2):
                    `mass_matrix`;
  tracking          the whole closed-loop simulation of `dynamics.tracking` in one call:
                    `simulate`.

Spatial vectors follow pinocchio's layout: a motion is (linear, angular), a force (force,
moment). RNEA and ABA work in world axes at the world origin (as pinocchio's aba), so that
a body's quantities join its parent's by addition; CRBA works in each body's joint frame
(pinocchio's local convention). The base acceleration is -model.gravity, so gravity enters
every algorithm as pinocchio's does.
Rotor inertias (`model.armature`) are added to M's diagonal, as pinocchio's rnea, aba and
crba do. Supported joints: revolute about any axis (pinocchio RX, RY, RZ, RevoluteUnaligned)
and prismatic (PX, PY, PZ, PrismaticUnaligned), one coordinate each (nq == nv); for any
other model `pack` returns None and the callers keep pinocchio.
"""

from __future__ import annotations

import contextlib
import contextvars
import math
import weakref
from collections.abc import Iterator
from dataclasses import dataclass, fields

import numpy as np
import pinocchio as pin

from zenplan import compiling
from zenplan.borrowed import borrowed, keep_alive
from zenplan.dynamics.options import CONTROLLERS
from zenplan.jit import njit, register_jitable

REVOLUTE = 0
PRISMATIC = 1
"""Joint kinds in `RigidBodyArrays.joint_kind`."""

_FIXED_AXES = {"JointModelRX": (REVOLUTE, (1.0, 0.0, 0.0)),
               "JointModelRY": (REVOLUTE, (0.0, 1.0, 0.0)),
               "JointModelRZ": (REVOLUTE, (0.0, 0.0, 1.0)),
               "JointModelPX": (PRISMATIC, (1.0, 0.0, 0.0)),
               "JointModelPY": (PRISMATIC, (0.0, 1.0, 0.0)),
               "JointModelPZ": (PRISMATIC, (0.0, 0.0, 1.0))}
_UNALIGNED = {"JointModelRevoluteUnaligned": REVOLUTE,
              "JointModelPrismaticUnaligned": PRISMATIC}

CONTROLLER_CODE = {name: code for code, name in enumerate(CONTROLLERS)}
"""Controller name (options.CONTROLLERS) -> the code `simulate` takes."""
COMPUTED_TORQUE = CONTROLLER_CODE["computed_torque"]
RK_STAGES = {"rk3": 3, "rk4": 4}
"""Integrator name (options.INTEGRATORS) -> its number of stages, the code `simulate` takes."""
PD_PLUS = CONTROLLER_CODE["pd_plus"]
NO_CONTROL = CONTROLLER_CODE["none"]
STOP_POLL = 32
"""Steps between the simulation loop's looks at its stop flag (about 0.1 ms on the Panda)."""
_NEVER = np.zeros(1, dtype=np.uint8)      # the stop flag of a simulation nobody stops

# helpers of the kernels' hot paths: compiled once per argument types and inlined by LLVM
# where they are called (numba's own inline="always" typed them again at every call site,
# seconds of a first use's compilation; as collision/fast.py does)
_inlined = register_jitable(forceinline=True)


@dataclass(frozen=True, eq=False)
class RigidBodyArrays:
    """A fixed-base tree of B bodies (pinocchio joints 1 .. B) with one coordinate each.

    Body i hangs from joint i + 1 of the pinocchio model; parents come before children.
    parent: (B,) int64, the parent body's index, -1 for a body on the base (the universe).
    velocity_index: (B,) int64, the body's joint coordinate in q, qd, qdd, tau (idx_v).
    joint_kind: (B,) int64, REVOLUTE or PRISMATIC.
    axis: (B, 3) float64, joint axis in the joint frame (unit for a revolute joint; a
      prismatic one moves q times it, as in pinocchio): the motion subspace is
      S = (0, axis) for a revolute joint, (axis, 0) for a prismatic one.
    placement_rotation: (B, 3, 3) float64, placement_translation: (B, 3) float64 m: the
      joint frame in its parent joint's frame at q = 0 (model.jointPlacements).
    spatial_inertia: (B, 6, 6) float64, the body's spatial inertia in its joint frame,
      [[m 1, -m [c]x], [m [c]x, I_c - m [c]x [c]x]] (kg, kg m, kg m^2) from model.inertias:
      mass m, centre of mass c (m), rotational inertia I_c about c.
    armature: (dof,) float64 kg m^2 (kg for prismatic): rotor inertia on M's diagonal.
    gravity: (6,) float64, model.gravity as a motion (linear m/s^2, angular rad/s^2).
    mass: (B,) float64 kg, com: (B, 3) float64 m (in the joint frame), rotational_inertia:
      (B, 3, 3) float64 kg m^2 about the centre of mass: the same inertias in parts, which
      RNEA and ABA turn into world axes (spatial_inertia serves CRBA).
    Every array is read-only.
    """

    parent: np.ndarray
    velocity_index: np.ndarray
    joint_kind: np.ndarray
    axis: np.ndarray
    placement_rotation: np.ndarray
    placement_translation: np.ndarray
    spatial_inertia: np.ndarray
    armature: np.ndarray
    gravity: np.ndarray
    mass: np.ndarray
    com: np.ndarray
    rotational_inertia: np.ndarray

    @property
    def dof(self) -> int:
        return self.armature.size

    def as_tuple(self) -> tuple[np.ndarray, ...]:
        """The fields in declaration order: what the kernels take as `body`."""
        return tuple(getattr(self, f.name) for f in fields(self))


_PACKED: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_UNSUPPORTED = object()
_pinocchio_only = contextvars.ContextVar("pinocchio_only", default=False)


@contextlib.contextmanager
def pinocchio_only() -> Iterator[None]:
    """Within this block (in this thread or task) `pack` returns None, so every caller takes
    its pinocchio code path: for comparing the two paths in tests and benchmarks."""
    token = _pinocchio_only.set(True)
    try:
        yield
    finally:
        _pinocchio_only.reset(token)


def pack(model: pin.Model) -> RigidBodyArrays | None:
    """The arrays of `model`, or None when a joint is of an unsupported type (or inside
    `pinocchio_only`, or while the kernels compile in the background: zenplan.compiling).
    Packed once per model object: a model must not change once packed
    (robot models are fixed after loading; `dynamics.models` variants are new objects)."""
    if _pinocchio_only.get() or not compiling.ready("dynamics"):
        return None          # (not ready: the background compiler of a first use is on it)
    packed = _PACKED.get(model)
    if packed is None:
        packed = _pack(model)
        _PACKED[model] = _UNSUPPORTED if packed is None else packed
    return None if packed is _UNSUPPORTED else packed


def _pack(model: pin.Model) -> RigidBodyArrays | None:
    if model.nq != model.nv:
        return None
    joints, parents = model.joints, model.parents
    bodies = model.njoints - 1
    kind = np.empty(bodies, dtype=np.int64)
    axis = np.empty((bodies, 3))
    for i in range(bodies):
        joint = joints[i + 1]
        name = joint.shortname()
        if joint.nq != 1 or joint.nv != 1:
            return None
        if name in _FIXED_AXES:
            kind[i], axis[i] = _FIXED_AXES[name]
        elif name in _UNALIGNED:
            kind[i], axis[i] = _UNALIGNED[name], joint.extract().axis
        else:
            return None
    revolute = kind == REVOLUTE
    if (np.abs(np.linalg.norm(axis[revolute], axis=1) - 1.0) > 1e-12).any():
        return None      # the rotation formula needs a unit axis (pinocchio makes one)
    placements = [model.jointPlacements[i] for i in range(1, bodies + 1)]
    inertias = [model.inertias[i] for i in range(1, bodies + 1)]
    mass = np.array([b.mass for b in inertias], dtype=np.float64)
    com = np.array([b.lever for b in inertias], dtype=np.float64).reshape(bodies, 3)
    rotational = np.array([b.inertia for b in inertias], dtype=np.float64).reshape(bodies, 3, 3)
    arrays = RigidBodyArrays(
        parent=np.array([parents[i] - 1 for i in range(1, bodies + 1)], dtype=np.int64),
        velocity_index=np.array([joints[i].idx_v for i in range(1, bodies + 1)],
                                dtype=np.int64),
        joint_kind=kind, axis=axis,
        placement_rotation=np.array([p.rotation for p in placements],
                                    dtype=np.float64).reshape(bodies, 3, 3),
        placement_translation=np.array([p.translation for p in placements],
                                       dtype=np.float64).reshape(bodies, 3),
        spatial_inertia=_spatial_inertia(mass, com, rotational),
        armature=np.array(model.armature, dtype=np.float64),
        gravity=np.concatenate([model.gravity.linear, model.gravity.angular]).astype(np.float64),
        mass=mass, com=com, rotational_inertia=rotational)
    for array in arrays.as_tuple():
        array.setflags(write=False)
    return arrays


def _spatial_inertia(mass: np.ndarray, com: np.ndarray, rotational: np.ndarray) -> np.ndarray:
    """(B, 6, 6) [[m 1, -m [c]x], [m [c]x, I_c - m [c]x [c]x]] of masses m (B,) kg, centres
    c (B, 3) m and rotational inertias I_c (B, 3, 3) kg m^2 about them."""
    cx = np.zeros((mass.size, 3, 3))
    cx[:, 0, 1], cx[:, 0, 2], cx[:, 1, 2] = -com[:, 2], com[:, 1], -com[:, 0]
    cx[:, 1, 0], cx[:, 2, 0], cx[:, 2, 1] = com[:, 2], -com[:, 1], com[:, 0]
    m = mass[:, None, None]
    out = np.empty((mass.size, 6, 6))
    out[:, :3, :3] = m * np.eye(3)
    out[:, :3, 3:] = -m * cx
    out[:, 3:, :3] = m * cx
    out[:, 3:, 3:] = rotational - m * (cx @ cx)
    return out


# ------------------------------------------------------------------ Python entry points


def _state(a) -> np.ndarray:
    """`a` as a C-contiguous writable float64 array (one array type for every kernel)."""
    return np.require(a, dtype=np.float64, requirements=("C", "W"))


def rnea(arrays: RigidBodyArrays, q, qd, qdd) -> np.ndarray:
    """tau = M(q) qdd + C(q, qd) qd + g(q), (dof,) N m (N for prismatic joints), of one state:
    q (dof,) rad, qd (dof,) rad/s, qdd (dof,) rad/s^2 (m, m/s, m/s^2 for prismatic)."""
    return _rnea_one(arrays.as_tuple(), _state(q), _state(qd), _state(qdd))


def rnea_batch(arrays: RigidBodyArrays, q, qd, qdd) -> np.ndarray:
    """(N, dof) N m: `rnea` at every row of q, qd, qdd, each (N, dof), in one call."""
    return _rnea_many(arrays.as_tuple(), _state(q), _state(qd), _state(qdd))


def aba(arrays: RigidBodyArrays, q, qd, tau) -> np.ndarray:
    """qdd = M(q)^-1 (tau - C(q, qd) qd - g(q)), (dof,) rad/s^2, of one state: q (dof,) rad,
    qd (dof,) rad/s, tau (dof,) N m."""
    return _aba_one(arrays.as_tuple(), _state(q), _state(qd), _state(tau))


def mass_matrix(arrays: RigidBodyArrays, q) -> np.ndarray:
    """M(q), (dof, dof) kg m^2 (symmetric, both triangles filled), at q (dof,) rad."""
    return _crba_one(arrays.as_tuple(), _state(q))


def gravity(arrays: RigidBodyArrays, q) -> np.ndarray:
    """g(q) = RNEA(q, 0, 0), (dof,) N m, at q (dof,) rad."""
    return _gravity_one(arrays.as_tuple(), _state(q))


def simulate(plant: RigidBodyArrays, controller_model: RigidBodyArrays, controller: str,
             q0, qd0, q_ref, qd_ref, a_ref, v_ref, steps, kp, kd, viscous, coulomb,
             has_friction: bool, effort_limit, same_model: bool = False,
             integrator: str = "rk3", with_velocity: bool = False,
             stop_flag: np.ndarray | None = None) -> tuple[np.ndarray, ...]:
    """The closed-loop simulation of `dynamics.tracking.simulate_tracking`, in one call.

    plant: the true model; controller_model: the controller's (mass mismatch); controller:
    a name of options.CONTROLLERS. q0, qd0: (dof,) rad, rad/s, the start state. q_ref,
    qd_ref: (K+1, dof) rad, rad/s, q_d and qd_d at the control instants; a_ref: (K, dof)
    rad/s^2 the mean desired acceleration over each step; v_ref: (K, dof) rad/s the mean
    desired speed over each step (friction compensation); steps: (K,) s, the step lengths.
    kp: (dof,) 1/s^2, kd: (dof,) 1/s, per joint (pd_plus: already times diag M^(q_d(0)), in
    N m/rad and N m s/rad). viscous (dof,) N m s/rad, coulomb (dof,) N m: the plant's
    friction, used only when has_friction. effort_limit: (dof,) N m, torques are clipped to it.
    same_model: the controller's model is the plant's (no mass mismatch): with
    computed_torque, no friction and no clipping, the plant's acceleration at the start of a
    step is then the commanded one, ABA(q, qd, RNEA(q, qd, a)) = a, and the first stage
    takes it without an ABA call (the same result to rounding, one ABA call fewer a step).
    integrator: a name of options.INTEGRATORS, "rk3" (Ralston's third-order Runge-Kutta,
    three stages) or "rk4" (classical, four stages). Returns q: (K+1, dof) rad at the
    instants, tau: (K, dof) N m applied over each step, saturated: (K,) bool, some
    commanded torque exceeded its limit at that step; with_velocity: (q, qd, tau,
    saturated), qd (K+1, dof) rad/s at the instants. The loop restarts exactly: from the
    state at instant k it computes the same steps as one call from the start.
    stop_flag: (1,) uint8 array (or None) that another thread may set non-zero while the
    loop runs (dynamics.tracking.StopSignal): the loop then ends within STOP_POLL steps,
    and the arrays hold only the instants and steps it took (fewer than K).
    """
    flag = _NEVER if stop_flag is None else stop_flag
    q, qd, tau, saturated, done = _simulate(
        plant.as_tuple(), controller_model.as_tuple(), CONTROLLER_CODE[controller], _state(q0),
        _state(qd0), _state(q_ref), _state(qd_ref), _state(a_ref), _state(v_ref), _state(steps),
        _state(kp), _state(kd), _state(viscous), _state(coulomb), bool(has_friction),
        _state(effort_limit), bool(same_model), RK_STAGES[integrator], flag)
    if done < tau.shape[0]:
        q, qd, tau, saturated = q[:done + 1], qd[:done + 1], tau[:done], saturated[:done]
    return (q, qd, tau, saturated) if with_velocity else (q, tau, saturated)


# ----------------------------------------------------------------------------- kernels
# body: RigidBodyArrays.as_tuple(), unpacked in its field order (body[0] is `parent`, (B,),
# whose size is the number of bodies). Scratch arrays are allocated once per kernel call and
# passed down; the per-state functions below allocate nothing. They are inlined into each
# kernel that calls them (forceinline): a call between compiled functions passes every
# array of the body and the scratch field by field, about a fifth of a tracking step's time
# on the Panda (a step with them inlined: 0.7x).


@_inlined
def _joint_poses(body, q, rot, trans):
    """rot (B, 3, 3), trans (B, 3) m: each body's joint frame in its parent's frame at q
    (pinocchio's liMi = jointPlacement * joint motion(q))."""
    parent, index, kind, axis, place_rot, place_trans = body[:6]
    for i in range(parent.size):
        x = q[index[i]]
        ux, uy, uz = axis[i, 0], axis[i, 1], axis[i, 2]
        if kind[i] == PRISMATIC:
            for r in range(3):
                trans[i, r] = place_trans[i, r] + x * (place_rot[i, r, 0] * ux
                                                       + place_rot[i, r, 1] * uy
                                                       + place_rot[i, r, 2] * uz)
                for c in range(3):
                    rot[i, r, c] = place_rot[i, r, c]
        else:
            s, co = math.sin(x), math.cos(x)
            t = 1.0 - co
            # Rodrigues: cos x 1 + sin x [u]x + (1 - cos x) u u^T
            j00, j01, j02 = t * ux * ux + co, t * ux * uy - s * uz, t * ux * uz + s * uy
            j10, j11, j12 = t * ux * uy + s * uz, t * uy * uy + co, t * uy * uz - s * ux
            j20, j21, j22 = t * ux * uz - s * uy, t * uy * uz + s * ux, t * uz * uz + co
            for r in range(3):
                a0, a1, a2 = place_rot[i, r, 0], place_rot[i, r, 1], place_rot[i, r, 2]
                rot[i, r, 0] = a0 * j00 + a1 * j10 + a2 * j20
                rot[i, r, 1] = a0 * j01 + a1 * j11 + a2 * j21
                rot[i, r, 2] = a0 * j02 + a1 * j12 + a2 * j22
                trans[i, r] = place_trans[i, r]


@_inlined
def _add_force_to_parent(rot, trans, f, out):
    """out += liMi f: the force f (6,) of the child's frame expressed in the parent's
    (force R f, moment R n + p x R f)."""
    fx = rot[0, 0] * f[0] + rot[0, 1] * f[1] + rot[0, 2] * f[2]
    fy = rot[1, 0] * f[0] + rot[1, 1] * f[1] + rot[1, 2] * f[2]
    fz = rot[2, 0] * f[0] + rot[2, 1] * f[1] + rot[2, 2] * f[2]
    out[0] += fx
    out[1] += fy
    out[2] += fz
    for r in range(3):
        out[3 + r] += rot[r, 0] * f[3] + rot[r, 1] * f[4] + rot[r, 2] * f[5]
    out[3] += trans[1] * fz - trans[2] * fy
    out[4] += trans[2] * fx - trans[0] * fz
    out[5] += trans[0] * fy - trans[1] * fx


@_inlined
def _project(kind, axis, f):
    """S^T f (a force f (6,) on the joint's motion subspace)."""
    first = 0 if kind == PRISMATIC else 3
    return axis[0] * f[first] + axis[1] * f[first + 1] + axis[2] * f[first + 2]


@_inlined
def _turned_row(rot, i, m, row, col):
    """Row i of R M R^T, M the 3 x 3 block of m at (row, col), as a 3-tuple."""
    y0 = rot[i, 0] * m[row, col] + rot[i, 1] * m[row + 1, col] + rot[i, 2] * m[row + 2, col]
    y1 = (rot[i, 0] * m[row, col + 1] + rot[i, 1] * m[row + 1, col + 1]
          + rot[i, 2] * m[row + 2, col + 1])
    y2 = (rot[i, 0] * m[row, col + 2] + rot[i, 1] * m[row + 1, col + 2]
          + rot[i, 2] * m[row + 2, col + 2])
    return (y0 * rot[0, 0] + y1 * rot[0, 1] + y2 * rot[0, 2],
            y0 * rot[1, 0] + y1 * rot[1, 1] + y2 * rot[1, 2],
            y0 * rot[2, 0] + y1 * rot[2, 1] + y2 * rot[2, 2])


@_inlined
def _turned(rot, m, row, col):
    """R M R^T of the 3 x 3 block of m at (row, col), as a tuple of its rows."""
    return (_turned_row(rot, 0, m, row, col), _turned_row(rot, 1, m, row, col),
            _turned_row(rot, 2, m, row, col))


@_inlined
def _times_skew(x, px, py, pz):
    """The row vector x times [p]x (rows (0, -pz, py), (pz, 0, -px), (-py, px, 0))."""
    return (x[1] * pz - x[2] * py, x[2] * px - x[0] * pz, x[0] * py - x[1] * px)


@_inlined
def _add_to_parent_inertia(rot, trans, inertia, out):
    """out += X^T inertia X, X = liMi^-1 = [[R^T, -R^T P], [0, R^T]] the motion transform
    from the parent's frame to the child's (P = [p]x): a symmetric (6, 6) inertia of the
    child's frame expressed in the parent's. By blocks, inertia = [[A, B], [B^T, C]] turned
    into the parent's axes (A' = R A R^T, B', C' alike) and then moved by p:
    [[A', B' - A' P], [(B' - A' P)^T, C' + P B' + (P B')^T - P A' P]], written as
    C' + E + E^T with E = P D, D = B' - A' P / 2 (P A' P is symmetric). In scalars and
    tuples, which the compiler keeps in registers: about half the time of the same sums
    over 3 x 3 scratch arrays."""
    px, py, pz = trans[0], trans[1], trans[2]
    a, b, c = _turned(rot, inertia, 0, 0), _turned(rot, inertia, 0, 3), _turned(rot, inertia, 3, 3)
    ap = (_times_skew(a[0], px, py, pz), _times_skew(a[1], px, py, pz),
          _times_skew(a[2], px, py, pz))            # rows of A' P
    # columns of E = P D: column k of E is p x (column k of D)
    d = ((b[0][0] - 0.5 * ap[0][0], b[1][0] - 0.5 * ap[1][0], b[2][0] - 0.5 * ap[2][0]),
         (b[0][1] - 0.5 * ap[0][1], b[1][1] - 0.5 * ap[1][1], b[2][1] - 0.5 * ap[2][1]),
         (b[0][2] - 0.5 * ap[0][2], b[1][2] - 0.5 * ap[1][2], b[2][2] - 0.5 * ap[2][2]))
    e = ((py * d[0][2] - pz * d[0][1], pz * d[0][0] - px * d[0][2], px * d[0][1] - py * d[0][0]),
         (py * d[1][2] - pz * d[1][1], pz * d[1][0] - px * d[1][2], px * d[1][1] - py * d[1][0]),
         (py * d[2][2] - pz * d[2][1], pz * d[2][0] - px * d[2][2], px * d[2][1] - py * d[2][0]))
    for r in range(3):
        for k in range(3):
            out[r, k] += a[r][k]
            corner = b[r][k] - ap[r][k]
            out[r, 3 + k] += corner
            out[3 + k, r] += corner
            out[3 + r, 3 + k] += c[r][k] + e[k][r] + e[r][k]


@_inlined
def _world_pose(i, up, rot, trans, pose_rot, pose_trans):
    """Body i's joint frame in the world: (pose_rot[i], pose_trans[i]) = parent's * liMi."""
    if up < 0:
        for r in range(3):
            pose_trans[i, r] = trans[i, r]
            for c in range(3):
                pose_rot[i, r, c] = rot[i, r, c]
    else:
        for r in range(3):
            pose_trans[i, r] = (pose_trans[up, r] + pose_rot[up, r, 0] * trans[i, 0]
                                + pose_rot[up, r, 1] * trans[i, 1]
                                + pose_rot[up, r, 2] * trans[i, 2])
            for c in range(3):
                pose_rot[i, r, c] = (pose_rot[up, r, 0] * rot[i, 0, c]
                                     + pose_rot[up, r, 1] * rot[i, 1, c]
                                     + pose_rot[up, r, 2] * rot[i, 2, c])


@_inlined
def _world_motion(i, kind, axis, pose_rot, pose_trans, motion):
    """motion[i] = S_i in world axes at the origin, (p x w, w) with w = R axis for a
    revolute joint, (R axis, 0) for a prismatic one; returned as a 6-tuple too."""
    ux, uy, uz = axis[0], axis[1], axis[2]
    wx = pose_rot[i, 0, 0] * ux + pose_rot[i, 0, 1] * uy + pose_rot[i, 0, 2] * uz
    wy = pose_rot[i, 1, 0] * ux + pose_rot[i, 1, 1] * uy + pose_rot[i, 1, 2] * uz
    wz = pose_rot[i, 2, 0] * ux + pose_rot[i, 2, 1] * uy + pose_rot[i, 2, 2] * uz
    if kind == PRISMATIC:
        s = (wx, wy, wz, 0.0, 0.0, 0.0)
    else:
        px, py, pz = pose_trans[i, 0], pose_trans[i, 1], pose_trans[i, 2]
        s = (py * wz - pz * wy, pz * wx - px * wz, px * wy - py * wx, wx, wy, wz)
    for r in range(6):
        motion[i, r] = s[r]
    return s


@_inlined
def _world_com(i, com, pose_rot, pose_trans):
    """Body i's centre of mass in the world (3-tuple, m)."""
    return (pose_trans[i, 0] + pose_rot[i, 0, 0] * com[i, 0] + pose_rot[i, 0, 1] * com[i, 1]
            + pose_rot[i, 0, 2] * com[i, 2],
            pose_trans[i, 1] + pose_rot[i, 1, 0] * com[i, 0] + pose_rot[i, 1, 1] * com[i, 1]
            + pose_rot[i, 1, 2] * com[i, 2],
            pose_trans[i, 2] + pose_rot[i, 2, 0] * com[i, 0] + pose_rot[i, 2, 1] * com[i, 1]
            + pose_rot[i, 2, 2] * com[i, 2])


@_inlined
def _inertia_times(m, cx, cy, cz, turned, x0, x1, x2, x3, x4, x5):
    """I x for a body's spatial inertia in world axes at the origin (mass m, centre of mass
    c, rotational inertia `turned` about c, as a tuple of rows) and a motion x:
    (m (x_lin - c x x_ang), turned x_ang + c x (that linear part)), a 6-tuple."""
    l0 = m * (x0 - (cy * x5 - cz * x4))
    l1 = m * (x1 - (cz * x3 - cx * x5))
    l2 = m * (x2 - (cx * x4 - cy * x3))
    return (l0, l1, l2,
            turned[0][0] * x3 + turned[0][1] * x4 + turned[0][2] * x5 + cy * l2 - cz * l1,
            turned[1][0] * x3 + turned[1][1] * x4 + turned[1][2] * x5 + cz * l0 - cx * l2,
            turned[2][0] * x3 + turned[2][1] * x4 + turned[2][2] * x5 + cx * l1 - cy * l0)


@_inlined
def _world_inertia(i, m, cx, cy, cz, turned, out):
    """out[i] = the body's 6 x 6 spatial inertia in world axes at the origin,
    [[m 1, -m [c]x], [m [c]x, turned + m (|c|^2 1 - c c^T)]] (mass m, world centre of mass c,
    rotational inertia `turned` about c, a tuple of rows), as its upper triangle (21,) row
    by row (the packed layout of `_upper_row`)."""
    mcx, mcy, mcz = m * cx, m * cy, m * cz
    spread = m * (cx * cx + cy * cy + cz * cz)
    out[i, 0], out[i, 1], out[i, 2], out[i, 3], out[i, 4], out[i, 5] = m, 0.0, 0.0, 0.0, mcz, -mcy
    out[i, 6], out[i, 7], out[i, 8], out[i, 9], out[i, 10] = m, 0.0, -mcz, 0.0, mcx
    out[i, 11], out[i, 12], out[i, 13], out[i, 14] = m, mcy, -mcx, 0.0
    out[i, 15] = turned[0][0] - m * cx * cx + spread
    out[i, 16] = turned[0][1] - m * cx * cy
    out[i, 17] = turned[0][2] - m * cx * cz
    out[i, 18] = turned[1][1] - m * cy * cy + spread
    out[i, 19] = turned[1][2] - m * cy * cz
    out[i, 20] = turned[2][2] - m * cz * cz + spread


@_inlined
def _upper_row(m, i):
    """Row i of m (B, 21), a symmetric 6 x 6 matrix's upper triangle row by row
    ((0, 0), (0, 1), ..., (0, 5), (1, 1), ..., (5, 5)), as a 21-tuple: read into registers
    at once, before the stores into another row of the same array that follow it."""
    return (m[i, 0], m[i, 1], m[i, 2], m[i, 3], m[i, 4], m[i, 5], m[i, 6], m[i, 7], m[i, 8],
            m[i, 9], m[i, 10], m[i, 11], m[i, 12], m[i, 13], m[i, 14], m[i, 15], m[i, 16],
            m[i, 17], m[i, 18], m[i, 19], m[i, 20])


@_inlined
def _symmetric_times(a, x0, x1, x2, x3, x4, x5):
    """A x, a 6-tuple, for the symmetric A held as `_upper_row`'s 21-tuple a."""
    return (a[0] * x0 + a[1] * x1 + a[2] * x2 + a[3] * x3 + a[4] * x4 + a[5] * x5,
            a[1] * x0 + a[6] * x1 + a[7] * x2 + a[8] * x3 + a[9] * x4 + a[10] * x5,
            a[2] * x0 + a[7] * x1 + a[11] * x2 + a[12] * x3 + a[13] * x4 + a[14] * x5,
            a[3] * x0 + a[8] * x1 + a[12] * x2 + a[15] * x3 + a[16] * x4 + a[17] * x5,
            a[4] * x0 + a[9] * x1 + a[13] * x2 + a[16] * x3 + a[18] * x4 + a[19] * x5,
            a[5] * x0 + a[10] * x1 + a[14] * x2 + a[17] * x3 + a[19] * x4 + a[20] * x5)


@_inlined
def _add_reduced(out, up, a, u, inv):
    """out[up] += A - u u^T inv, upper triangles packed as `_upper_row`'s (a: A's 21-tuple)."""
    k = 0
    for r in range(6):
        w = u[r] * inv
        for c in range(r, 6):
            out[up, k] += a[k] - w * u[c]
            k += 1


@_inlined
def _cross_motion(v0, v1, v2, v3, v4, v5, m0, m1, m2, m3, m4, m5):
    """The motion cross product v x m of v = (linear, angular) and m, a 6-tuple:
    (w x m_lin + v_lin x m_ang, w x m_ang)."""
    return (v4 * m2 - v5 * m1 + v1 * m5 - v2 * m4,
            v5 * m0 - v3 * m2 + v2 * m3 - v0 * m5,
            v3 * m1 - v4 * m0 + v0 * m4 - v1 * m3,
            v4 * m5 - v5 * m4,
            v5 * m3 - v3 * m5,
            v3 * m4 - v4 * m3)


@_inlined
def _cross_force(v0, v1, v2, v3, v4, v5, l0, l1, l2, n0, n1, n2):
    """The force cross product v x* f of a motion v and a force f = (l, n), a 6-tuple:
    (w x l, w x n + v_lin x l)."""
    return (v4 * l2 - v5 * l1,
            v5 * l0 - v3 * l2,
            v3 * l1 - v4 * l0,
            v4 * n2 - v5 * n1 + v1 * l2 - v2 * l1,
            v5 * n0 - v3 * n2 + v2 * l0 - v0 * l2,
            v3 * n1 - v4 * n0 + v0 * l1 - v1 * l0)


@_inlined
def _rnea_into(body, q, qd, qdd, rot, trans, pose_rot, pose_trans, motion, vel, acc, force, tau):
    """tau (dof,) = RNEA(q, qd, qdd) (Featherstone table 5.1), in world axes at the world
    origin as `_aba_into`: v_i = v_parent + S_i qd_i, a_i = a_parent + S_i qdd_i + v_parent x
    S_i qd_i (a_base = -gravity), f_i = I_i a_i + v_i x* I_i v_i with I_i from the body's
    mass, world centre of mass c and R_i I_c R_i^T (products (m (x - c x w), R I_c R^T w +
    c x (their linear part)), no 6 x 6 matrix); tau_i = S_i^T f_i + armature_i qdd_i,
    f_parent += f_i (no change of frame: 0.65-0.67x the time of the joint-frame form on the
    Panda, UR5 and Kinova arms). The rest: scratch of `_rnea_scratch`."""
    parent, index, kind, axis = body[0], body[1], body[2], body[3]
    armature, gravity, mass, com, rotational = body[7], body[8], body[9], body[10], body[11]
    _joint_poses(body, q, rot, trans)
    for i in range(parent.size):
        j, up = index[i], parent[i]
        _world_pose(i, up, rot, trans, pose_rot, pose_trans)
        s0, s1, s2, s3, s4, s5 = _world_motion(i, kind[i], axis[i], pose_rot, pose_trans, motion)
        rate, accel = qd[j], qdd[j]
        m0, m1, m2, m3, m4, m5 = s0 * rate, s1 * rate, s2 * rate, s3 * rate, s4 * rate, s5 * rate
        if up < 0:
            v0 = v1 = v2 = v3 = v4 = v5 = 0.0
            a0, a1, a2 = -gravity[0], -gravity[1], -gravity[2]
            a3, a4, a5 = -gravity[3], -gravity[4], -gravity[5]
        else:
            v0, v1, v2 = vel[up, 0], vel[up, 1], vel[up, 2]
            v3, v4, v5 = vel[up, 3], vel[up, 4], vel[up, 5]
            a0, a1, a2 = acc[up, 0], acc[up, 1], acc[up, 2]
            a3, a4, a5 = acc[up, 3], acc[up, 4], acc[up, 5]
        # a_i = a_parent + S qdd + v_parent x (S qd)
        c = _cross_motion(v0, v1, v2, v3, v4, v5, m0, m1, m2, m3, m4, m5)
        a0, a1, a2 = a0 + s0 * accel + c[0], a1 + s1 * accel + c[1], a2 + s2 * accel + c[2]
        a3, a4, a5 = a3 + s3 * accel + c[3], a4 + s4 * accel + c[4], a5 + s5 * accel + c[5]
        v0, v1, v2, v3, v4, v5 = v0 + m0, v1 + m1, v2 + m2, v3 + m3, v4 + m4, v5 + m5
        vel[i, 0], vel[i, 1], vel[i, 2] = v0, v1, v2
        vel[i, 3], vel[i, 4], vel[i, 5] = v3, v4, v5
        acc[i, 0], acc[i, 1], acc[i, 2] = a0, a1, a2
        acc[i, 3], acc[i, 4], acc[i, 5] = a3, a4, a5
        m = mass[i]
        cx, cy, cz = _world_com(i, com, pose_rot, pose_trans)
        turned = _turned(pose_rot[i], rotational[i], 0, 0)
        l0, l1, l2, n0, n1, n2 = _inertia_times(m, cx, cy, cz, turned, v0, v1, v2, v3, v4, v5)
        k0, k1, k2, e0, e1, e2 = _inertia_times(m, cx, cy, cz, turned, a0, a1, a2, a3, a4, a5)
        # f_i = I a + v x* (I v)
        p = _cross_force(v0, v1, v2, v3, v4, v5, l0, l1, l2, n0, n1, n2)
        force[i, 0], force[i, 1], force[i, 2] = k0 + p[0], k1 + p[1], k2 + p[2]
        force[i, 3], force[i, 4], force[i, 5] = e0 + p[3], e1 + p[4], e2 + p[5]
    for i in range(parent.size - 1, -1, -1):
        j, up = index[i], parent[i]
        x = armature[j] * qdd[j]
        for r in range(6):
            x += motion[i, r] * force[i, r]
        tau[j] = x
        if up >= 0:
            for r in range(6):
                force[up, r] += force[i, r]


@njit(cache=True)
def _rnea_scratch(bodies):
    return (np.empty((bodies, 3, 3)), np.empty((bodies, 3)), np.empty((bodies, 3, 3)),
            np.empty((bodies, 3)), np.empty((bodies, 6)), np.empty((bodies, 6)),
            np.empty((bodies, 6)), np.empty((bodies, 6)))


@_inlined
def _aba_into(body, q, qd, tau, rot, trans, pose_rot, pose_trans, motion, vel, bias,
              art_inertia, art_force, u_vec, d_inv, u_gen, acc, qdd):
    """qdd (dof,) = ABA(q, qd, tau) (Featherstone table 7.1), in world axes as pinocchio's aba:
    every spatial quantity is expressed at the world origin, so a body's articulated inertia
    and force join its parent's by plain addition (no 6 x 6 change of frame per body,
    0.67-0.72x the time of the same algorithm in joint frames on the Panda, UR5 and Kinova).

    Outward: each joint's pose (R_i, p_i) in the world and its motion subspace there
    S_i = (p_i x w_i, w_i), w_i = R_i axis (revolute; (R_i axis, 0) prismatic); v_i =
    v_parent + S_i qd_i, bias acceleration c_i = v_parent x S_i qd_i (the derivative of
    S_i qd_i with qdd_i = 0); I^A_i = I_i (from mass, world centre of mass c and R_i I_c
    R_i^T), p^A_i = v_i x* I_i v_i. Inward: U_i = I^A_i S_i, D_i = S_i^T U_i + armature_i,
    u_i = tau_i - S_i^T p^A_i; the parent gains I^A_i - U_i U_i^T / D_i and p^A_i +
    I^a_i c_i + U_i u_i / D_i. Outward: a_i = a_parent + c_i (a_base = -gravity), qdd_i =
    (u_i - U_i^T a_i) / D_i, a_i += S_i qdd_i. The articulated inertias are held as their
    upper triangles (art_inertia (B, 21), `_upper_row`), each body's read into registers
    before its parent's is updated (0.75-0.79x the time of the full 6 x 6 matrices on the
    Panda, whose rows the compiler reloaded after every store into the same array).
    The rest: scratch of `_aba_scratch`.
    """
    parent, index, kind, axis = body[0], body[1], body[2], body[3]
    armature, gravity, mass, com, rotational = body[7], body[8], body[9], body[10], body[11]
    bodies = parent.size
    _joint_poses(body, q, rot, trans)
    for i in range(bodies):
        j, up = index[i], parent[i]
        _world_pose(i, up, rot, trans, pose_rot, pose_trans)
        s0, s1, s2, s3, s4, s5 = _world_motion(i, kind[i], axis[i], pose_rot, pose_trans, motion)
        rate = qd[j]
        m0, m1, m2, m3, m4, m5 = s0 * rate, s1 * rate, s2 * rate, s3 * rate, s4 * rate, s5 * rate
        if up < 0:
            v0 = v1 = v2 = v3 = v4 = v5 = 0.0
        else:
            v0, v1, v2 = vel[up, 0], vel[up, 1], vel[up, 2]
            v3, v4, v5 = vel[up, 3], vel[up, 4], vel[up, 5]
        # c_i = v_parent x (S_i qd_i)
        c_i = _cross_motion(v0, v1, v2, v3, v4, v5, m0, m1, m2, m3, m4, m5)
        for r in range(6):
            bias[i, r] = c_i[r]
        v0, v1, v2, v3, v4, v5 = v0 + m0, v1 + m1, v2 + m2, v3 + m3, v4 + m4, v5 + m5
        vel[i, 0], vel[i, 1], vel[i, 2] = v0, v1, v2
        vel[i, 3], vel[i, 4], vel[i, 5] = v3, v4, v5
        m = mass[i]
        cx, cy, cz = _world_com(i, com, pose_rot, pose_trans)
        turned = _turned(pose_rot[i], rotational[i], 0, 0)
        _world_inertia(i, m, cx, cy, cz, turned, art_inertia)
        # momentum I_i v_i = (m (v - c x w), R I_c R^T w + c x (its linear part))
        l0, l1, l2, n0, n1, n2 = _inertia_times(m, cx, cy, cz, turned, v0, v1, v2, v3, v4, v5)
        # p^A_i = v_i x* (I_i v_i)
        p = _cross_force(v0, v1, v2, v3, v4, v5, l0, l1, l2, n0, n1, n2)
        for r in range(6):
            art_force[i, r] = p[r]
    for i in range(bodies - 1, -1, -1):
        j, up = index[i], parent[i]
        a = _upper_row(art_inertia, i)
        s0, s1, s2 = motion[i, 0], motion[i, 1], motion[i, 2]
        s3, s4, s5 = motion[i, 3], motion[i, 4], motion[i, 5]
        u = _symmetric_times(a, s0, s1, s2, s3, s4, s5)
        p = art_force[i]
        d = armature[j] + s0 * u[0] + s1 * u[1] + s2 * u[2] + s3 * u[3] + s4 * u[4] + s5 * u[5]
        along = s0 * p[0] + s1 * p[1] + s2 * p[2] + s3 * p[3] + s4 * p[4] + s5 * p[5]
        inv = 1.0 / d
        d_inv[i] = inv
        u_gen[i] = tau[j] - along
        for r in range(6):
            u_vec[i, r] = u[r]
        if up >= 0:
            c0, c1, c2, c3, c4, c5 = bias[i, 0], bias[i, 1], bias[i, 2], bias[i, 3], bias[i, 4], bias[i, 5]
            # I^a c + U u / D = I^A c + U gain
            gain = (u_gen[i] - (u[0] * c0 + u[1] * c1 + u[2] * c2 + u[3] * c3 + u[4] * c4
                                + u[5] * c5)) * inv
            ic = _symmetric_times(a, c0, c1, c2, c3, c4, c5)
            for r in range(6):
                art_force[up, r] += p[r] + u[r] * gain + ic[r]
            _add_reduced(art_inertia, up, a, u, inv)
    for i in range(bodies):
        j, up = index[i], parent[i]
        for r in range(6):
            acc[i, r] = (-gravity[r] if up < 0 else acc[up, r]) + bias[i, r]
        along = 0.0
        for r in range(6):
            along += u_vec[i, r] * acc[i, r]
        x = (u_gen[i] - along) * d_inv[i]
        qdd[j] = x
        for r in range(6):
            acc[i, r] += motion[i, r] * x


@njit(cache=True)
def _aba_scratch(bodies):
    return (np.empty((bodies, 3, 3)), np.empty((bodies, 3)), np.empty((bodies, 3, 3)),
            np.empty((bodies, 3)), np.empty((bodies, 6)), np.empty((bodies, 6)),
            np.empty((bodies, 6)), np.empty((bodies, 21)), np.empty((bodies, 6)),
            np.empty((bodies, 6)), np.empty(bodies), np.empty(bodies), np.empty((bodies, 6)))


@njit(cache=True)
def _crba_into(body, q, rot, trans, composite, column, moved, out):
    """out (dof, dof) = M(q) (Featherstone table 6.2): composite inertias I^c_i = I_i plus
    X^T I^c X of the children; F = I^c_i S_i, M_ii = S_i^T F + armature_i, and
    M_ij = M_ji = S_j^T F carried up to each ancestor j."""
    parent, index, kind, axis, _, _, inertia, armature, _ = body[:9]
    _joint_poses(body, q, rot, trans)
    for i in range(parent.size):
        for r in range(6):
            for c in range(6):
                composite[i, r, c] = inertia[i, r, c]
    for i in range(parent.size - 1, -1, -1):
        j = index[i]
        first = 0 if kind[i] == PRISMATIC else 3
        for r in range(6):
            column[r] = (composite[i, r, first] * axis[i, 0]
                         + composite[i, r, first + 1] * axis[i, 1]
                         + composite[i, r, first + 2] * axis[i, 2])
        out[j, j] = _project(kind[i], axis[i], column) + armature[j]
        k = i
        while parent[k] >= 0:
            moved[:] = 0.0
            _add_force_to_parent(rot[k], trans[k], column, moved)
            for r in range(6):
                column[r] = moved[r]
            k = parent[k]
            out[j, index[k]] = _project(kind[k], axis[k], column)
            out[index[k], j] = out[j, index[k]]
        if parent[i] >= 0:
            _add_to_parent_inertia(rot[i], trans[i], composite[i], composite[parent[i]])


@njit(cache=True)
def _rnea_one(body, q, qd, qdd):
    rot, trans, pose_rot, pose_trans, motion, vel, acc, force = _rnea_scratch(body[0].size)
    tau = np.empty(q.size)
    _rnea_into(body, q, qd, qdd, rot, trans, pose_rot, pose_trans, motion, vel, acc, force, tau)
    return tau


# nogil: the torque checks on the verification grid run beside the tracking simulation's
# thread, which needs the GIL for its set-up and between its kernel calls
@njit(cache=True, nogil=True)
def _rnea_many(body, q, qd, qdd):
    scratch = _rnea_scratch(body[0].size)
    tau_out = np.empty(q.shape)
    # borrowed views in the loop (zenplan.borrowed), their arrays kept until the return
    rot, trans, pose_rot, pose_trans, motion, vel, acc, force = borrowed(scratch)
    body = borrowed(body)
    q, qd, qdd, tau = borrowed((q, qd, qdd, tau_out))
    for n in range(q.shape[0]):
        _rnea_into(body, q[n], qd[n], qdd[n], rot, trans, pose_rot, pose_trans, motion, vel,
                   acc, force, tau[n])
    keep_alive(scratch)
    return tau_out


@njit(cache=True)
def _gravity_one(body, q):
    rot, trans, pose_rot, pose_trans, motion, vel, acc, force = _rnea_scratch(body[0].size)
    rest = np.zeros(q.size)
    tau = np.empty(q.size)
    _rnea_into(body, q, rest, rest, rot, trans, pose_rot, pose_trans, motion, vel, acc, force, tau)
    return tau


@njit(cache=True)
def _aba_one(body, q, qd, tau):
    s = _aba_scratch(body[0].size)
    qdd = np.empty(q.size)
    _aba_into(body, q, qd, tau, s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8], s[9],
              s[10], s[11], s[12], qdd)
    return qdd


@njit(cache=True)
def _crba_one(body, q):
    bodies = body[0].size
    out = np.zeros((q.size, q.size))
    _crba_into(body, q, np.empty((bodies, 3, 3)), np.empty((bodies, 3)),
               np.empty((bodies, 6, 6)), np.empty(6), np.empty(6), out)
    return out


@_inlined
def _sign(x):
    """np.sign of a float: 1, -1, or 0 at 0."""
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0


@njit(cache=True, nogil=True)
def _simulate(plant, model, controller, q0, qd0, q_ref, qd_ref, a_ref, v_ref, steps, kp, kd,
              viscous, coulomb, has_friction, limit, same_model, stages, stop):
    """See `simulate`. Per step k: the controller's torque from the state at t_k, clipped
    and held; one step of RK4 (stages 4) or Ralston's RK3 (stages 3) on
    (q, qd)' = (qd, ABA(q, qd, u - Fv qd - Fs sgn(qd))). Returns (q, qd, tau, saturated,
    the number of steps taken): all of them, unless stop[0] became non-zero (looked at every
    STOP_POLL steps)."""
    # the first stage's acceleration is the commanded one (see `simulate`)
    inverse_of_plant = same_model and controller == COMPUTED_TORQUE and not has_friction
    dof = q0.size
    count = steps.size
    q_out, v_out = np.empty((count + 1, dof)), np.empty((count + 1, dof))
    tau_out, saturated_out = np.zeros((count, dof)), np.zeros(count, dtype=np.bool_)
    aba_scratch, rnea_scratch = _aba_scratch(plant[0].size), _rnea_scratch(model[0].size)
    work = np.zeros((13, dof))
    # the loops work on borrowed views (zenplan.borrowed: no reference counting); the
    # arrays themselves stay alive until a return, which uses them (keep_alive)
    plant, model, s = borrowed(plant), borrowed(model), borrowed(aba_scratch)
    rot, trans, pose_rot, pose_trans, motion, vel, acc, force = borrowed(rnea_scratch)
    q0, qd0, q_ref, qd_ref, a_ref, v_ref, steps, kp, kd, viscous, coulomb, limit, stop = borrowed(
        (q0, qd0, q_ref, qd_ref, a_ref, v_ref, steps, kp, kd, viscous, coulomb, limit, stop))
    q, v, tau, saturated, rows = borrowed((q_out, v_out, tau_out, saturated_out, work))
    u, cmd, desired, rest, applied, qs = rows[0], rows[1], rows[2], rows[3], rows[4], rows[5]
    a1, a2, a3, a4, v2, v3, v4 = rows[6], rows[7], rows[8], rows[9], rows[10], rows[11], rows[12]
    for j in range(dof):
        q[0, j] = q0[j]
        v[0, j] = qd0[j]
    for k in range(count):
        if k % STOP_POLL == 0 and stop[0] != 0:
            keep_alive((aba_scratch, rnea_scratch, work))
            return q_out, v_out, tau_out, saturated_out, k
        qk, vk, h = q[k], v[k], steps[k]
        commanded = False
        if controller != NO_CONTROL:
            if controller == COMPUTED_TORQUE:
                for j in range(dof):
                    desired[j] = (a_ref[k, j] + kp[j] * (q_ref[k, j] - qk[j])
                                  + kd[j] * (qd_ref[k, j] - vk[j]))
                _rnea_into(model, qk, vk, desired, rot, trans, pose_rot, pose_trans, motion, vel,
                           acc, force, cmd)
                if has_friction:
                    for j in range(dof):
                        cmd[j] = cmd[j] + viscous[j] * v_ref[k, j] + coulomb[j] * _sign(v_ref[k, j])
            else:
                _rnea_into(model, qk, rest, rest, rot, trans, pose_rot, pose_trans, motion, vel,
                           acc, force, cmd)
                for j in range(dof):
                    cmd[j] = (cmd[j] + kp[j] * (q_ref[k, j] - qk[j])
                              + kd[j] * (qd_ref[k, j] - vk[j]))
            for j in range(dof):
                if abs(cmd[j]) > limit[j]:
                    saturated[k] = True
                u[j] = min(max(cmd[j], -limit[j]), limit[j])
                tau[k, j] = u[j]
            commanded = inverse_of_plant and not saturated[k]
        half = 0.5 * h
        for stage in range(stages):
            # RK4's stage states: (qk, vk), (qk + h/2 vk, v2), (qk + h/2 v2, v3),
            # (qk + h v3, v4); Ralston's RK3's: (qk, vk), (qk + h/2 vk, v2), (qk + 3h/4 v2, v3)
            if stage == 0:
                for j in range(dof):
                    qs[j] = qk[j]
                vs, out = vk, a1
            elif stage == 1:
                for j in range(dof):
                    v2[j] = vk[j] + half * a1[j]
                    qs[j] = qk[j] + half * vk[j]
                vs, out = v2, a2
            elif stage == 2:
                third = 0.75 * h if stages == 3 else half
                for j in range(dof):
                    v3[j] = vk[j] + third * a2[j]
                    qs[j] = qk[j] + third * v2[j]
                vs, out = v3, a3
            else:
                for j in range(dof):
                    v4[j] = vk[j] + h * a3[j]
                    qs[j] = qk[j] + h * v3[j]
                vs, out = v4, a4
            if stage == 0 and commanded:
                for j in range(dof):
                    a1[j] = desired[j]
                continue
            if has_friction:
                for j in range(dof):
                    applied[j] = u[j] - viscous[j] * vs[j] - coulomb[j] * _sign(vs[j])
            else:
                for j in range(dof):
                    applied[j] = u[j]
            _aba_into(plant, qs, vs, applied, s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7],
                      s[8], s[9], s[10], s[11], s[12], out)
        if stages == 3:
            ninth = h / 9.0
            for j in range(dof):
                q[k + 1, j] = qk[j] + ninth * (2.0 * vk[j] + 3.0 * v2[j] + 4.0 * v3[j])
                v[k + 1, j] = vk[j] + ninth * (2.0 * a1[j] + 3.0 * a2[j] + 4.0 * a3[j])
        else:
            sixth = h / 6.0
            for j in range(dof):
                q[k + 1, j] = qk[j] + sixth * (vk[j] + 2.0 * (v2[j] + v3[j]) + v4[j])
                v[k + 1, j] = vk[j] + sixth * (a1[j] + 2.0 * (a2[j] + a3[j]) + a4[j])
    keep_alive((aba_scratch, rnea_scratch, work))
    return q_out, v_out, tau_out, saturated_out, count
