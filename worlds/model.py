"""The data model every stage shares: shapes, robots, obstacles, worlds.

Everything here is fixed once loaded; per-call scratch (pinocchio `Data`,
FCL request objects) belongs to the caller.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Mapping

import numpy as np
import pinocchio as pin

PRIMITIVE_KINDS = ("box", "sphere", "cylinder", "capsule", "cone")
SHAPE_KINDS = (*PRIMITIVE_KINDS, "halfspace", "plane", "mesh")


@dataclass(frozen=True, eq=False)
class Shape:
    """A collision shape in its own frame, metres.

    box: `size` = (x, y, z) full edge lengths; sphere: `radius`;
    cylinder, capsule, cone: `radius` and `length` along the local z axis, centred
    on the origin (a capsule's length excludes its caps, as in FCL);
    halfspace: points x with normal . x <= offset; plane: normal . x = offset;
    mesh: `vertices` (V, 3) and `faces` (F, 3), scale applied; `convex` asks for
    its convex hull instead of the triangle soup. `source` names the mesh file.
    """

    kind: str
    size: tuple[float, float, float] | None = None
    radius: float | None = None
    length: float | None = None
    normal: tuple[float, float, float] | None = None
    offset: float | None = None
    vertices: np.ndarray | None = None
    faces: np.ndarray | None = None
    convex: bool = False
    source: str = ""


@dataclass(frozen=True, eq=False)
class Placed:
    """A shape with a name and a pose (4x4 homogeneous, metres) in a parent frame."""

    name: str
    shape: Shape
    pose: np.ndarray


@dataclass(frozen=True, eq=False)
class LinkGeometry(Placed):
    """Collision geometry of one robot link; `pose` is in the link frame."""

    link: str = ""


@dataclass(frozen=True, eq=False)
class LinkVisual(LinkGeometry):
    """Visual geometry of one robot link (a URDF <visual>): what people see, never checked.

    `pose` is in the link frame; `rgba` (each in [0, 1]) is the URDF material's colour, None
    when the URDF gives none.
    """

    rgba: tuple[float, float, float, float] | None = None


@dataclass(frozen=True, eq=False)
class Attachment:
    """A shape carried by a robot link (a grasped object).

    `pose` is in the link frame; `touch_links` may touch it without counting as a
    collision; `mass` (kg, at the shape origin) reaches the dynamics as payload.
    """

    name: str
    link: str
    shape: Shape
    pose: np.ndarray
    touch_links: tuple[str, ...] = ()
    mass: float = 0.0


@dataclass(frozen=True, eq=False)
class Robot:
    """A fixed-base serial robot loaded from URDF, reduced to its planning joints.

    `model` is the pinocchio model (base pose folded in, nq == dof, one revolute or
    prismatic joint per degree of freedom; joints outside the planning group are
    locked at `locked` values, rad or m). Limits are (dof,) arrays in rad, rad/s,
    rad/s^2 and N m. `disabled_pairs` are link pairs never checked against each
    other (adjacent links and the SRDF's disable_collisions).
    """

    name: str
    model: pin.Model
    joint_names: tuple[str, ...]
    lower: np.ndarray
    upper: np.ndarray
    velocity_limit: np.ndarray
    acceleration_limit: np.ndarray
    effort_limit: np.ndarray
    geometries: tuple[LinkGeometry, ...]
    disabled_pairs: frozenset[frozenset[str]]
    locked: Mapping[str, float] = field(default_factory=lambda: MappingProxyType({}))
    source: str = ""

    @property
    def dof(self) -> int:
        return len(self.joint_names)


@dataclass(frozen=True, eq=False)
class World:
    """A robot among obstacles, with named configurations and ignored link pairs.

    padding: m, added around every obstacle by the collision checker.
    files: every file the world was read from (world file or scene, URDF, SRDF, meshes),
    which the loaders' caches check for rewrites (worlds/files.py).
    """

    name: str
    robot: Robot
    obstacles: tuple[Placed, ...]
    configurations: Mapping[str, np.ndarray] = field(default_factory=lambda: MappingProxyType({}))
    allowed_collisions: frozenset[frozenset[str]] = frozenset()
    attachments: tuple[Attachment, ...] = ()
    padding: float = 0.0
    source: str = ""
    files: tuple[str, ...] = ()


def frame_id(model: pin.Model, name: str) -> int:
    """Id of the model frame `name`: the link's (pinocchio's BODY frame) when a link has that
    name, else the one frame that has it. pinocchio's getFrameId(name) refuses a name that a
    link and a joint share, as they do in some URDFs (the Unitree Z1's link and fixed joint
    gripperStator); a link is what zenplan means by the name."""
    if model.existFrame(name, pin.FrameType.BODY):
        return model.getFrameId(name, pin.FrameType.BODY)
    return model.getFrameId(name)


def joint_axes(model: pin.Model) -> tuple[np.ndarray, np.ndarray]:
    """(axis (J, 3), prismatic (J,) bool) of each joint of a model with one-dof joints, in
    the joint's own frame (row 0, the universe: zeros), from its motion subspace S: the
    linear part for a prismatic joint, the angular part for a revolute one."""
    J = model.njoints
    axis = np.zeros((J, 3))
    prismatic = np.zeros(J, dtype=np.bool_)
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    for j in range(1, J):
        S = np.asarray(data.joints[j].S).ravel()
        prismatic[j] = np.linalg.norm(S[:3]) > 0.5
        axis[j] = S[:3] if prismatic[j] else S[3:]
    return axis, prismatic
