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

SHAPE_KINDS = ("box", "sphere", "cylinder", "capsule")


@dataclass(frozen=True)
class Shape:
    """A collision primitive in its own frame, metres.

    box: `size` = (x, y, z) full edge lengths; sphere: `radius`;
    cylinder and capsule: `radius` and `length` along the local z axis
    (a capsule's length excludes its hemispherical caps, as in FCL).
    """

    kind: str
    size: tuple[float, float, float] | None = None
    radius: float | None = None
    length: float | None = None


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
class Robot:
    """A fixed-base serial robot loaded from URDF.

    `model` is the pinocchio model (base pose already folded in, nq == dof,
    one revolute or prismatic joint per degree of freedom). Limits are (dof,)
    arrays in rad, rad/s, rad/s^2 and N m.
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
    adjacent_links: frozenset[frozenset[str]]

    @property
    def dof(self) -> int:
        return len(self.joint_names)


@dataclass(frozen=True, eq=False)
class World:
    """A robot among obstacles, with named configurations and ignored link pairs."""

    name: str
    robot: Robot
    obstacles: tuple[Placed, ...]
    configurations: Mapping[str, np.ndarray] = field(default_factory=lambda: MappingProxyType({}))
    allowed_collisions: frozenset[frozenset[str]] = frozenset()
    source: str = ""
