"""Robots from URDF: pinocchio for kinematics and inertia, our own parse for collision geometry.

pinocchio gets the URDF with its <collision> and <visual> elements removed, so
zenplan's capsule extension and unresolved mesh paths never reach urdfdom.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

from worlds.errors import WorldFileError
from worlds.model import LinkGeometry, Robot, Shape


def pose_matrix(xyz, rpy) -> np.ndarray:
    """4x4 homogeneous transform from translation (m) and roll-pitch-yaw (rad, URDF convention)."""
    T = np.eye(4)
    T[:3, :3] = pin.rpy.rpyToMatrix(*map(float, rpy))
    T[:3, 3] = np.asarray(xyz, dtype=float)
    return T


def _floats(text: str | None, n: int, where: str) -> list[float]:
    values = [float(v) for v in (text or "").split()] if text else [0.0] * n
    if len(values) != n or not all(math.isfinite(v) for v in values):
        raise WorldFileError(f"{where}: expected {n} finite numbers, got {text!r}")
    return values


def _origin(elem: ET.Element | None, where: str) -> np.ndarray:
    if elem is None:
        return np.eye(4)
    return pose_matrix(_floats(elem.get("xyz"), 3, where), _floats(elem.get("rpy"), 3, where))


def _shape(geometry: ET.Element, where: str) -> Shape:
    children = list(geometry)
    if len(children) != 1:
        raise WorldFileError(f"{where}: <geometry> must hold exactly one shape")
    g = children[0]

    def attr(name: str) -> float:
        value = _floats(g.get(name), 1, f"{where} {g.tag}.{name}")[0]
        if value <= 0:
            raise WorldFileError(f"{where}: {g.tag} {name} must be > 0, got {value}")
        return value

    if g.tag == "box":
        size = tuple(_floats(g.get("size"), 3, f"{where} box.size"))
        if min(size) <= 0:
            raise WorldFileError(f"{where}: box size must be > 0, got {size}")
        return Shape("box", size=size)
    if g.tag == "sphere":
        return Shape("sphere", radius=attr("radius"))
    if g.tag in ("cylinder", "capsule"):
        return Shape(g.tag, radius=attr("radius"), length=attr("length"))
    raise WorldFileError(f"{where}: unsupported collision geometry <{g.tag}> "
                         "(supported: box, sphere, cylinder, capsule)")


def load_robot(urdf_path: Path, base_pose: np.ndarray, acceleration_limit) -> Robot:
    """Load a fixed-base robot; every non-fixed joint is a planning joint.

    base_pose: 4x4 pose of the URDF root in the world. acceleration_limit: (dof,) rad/s^2
    (URDF has no acceleration limits, so the world file supplies them).
    """
    try:
        tree = ET.parse(urdf_path)
    except (OSError, ET.ParseError) as e:
        raise WorldFileError(f"{urdf_path}: cannot read URDF: {e}") from None
    root = tree.getroot()
    geometries = []
    for link in root.findall("link"):
        link_name = link.get("name", "")
        for i, coll in enumerate(link.findall("collision")):
            where = f"{urdf_path}: link {link_name} collision {i}"
            geometry = coll.find("geometry")
            if geometry is None:
                raise WorldFileError(f"{where}: missing <geometry>")
            name = coll.get("name") or f"{link_name}/{i}"
            geometries.append(LinkGeometry(name=name, shape=_shape(geometry, where),
                                           pose=_origin(coll.find("origin"), where), link=link_name))
        for tag in ("collision", "visual"):
            for elem in link.findall(tag):
                link.remove(elem)
    try:
        model = pin.buildModelFromXML(ET.tostring(root, encoding="unicode"))
    except (RuntimeError, ValueError) as e:
        raise WorldFileError(f"{urdf_path}: pinocchio cannot build the model: {e}") from None
    if model.nq != model.nv or any(model.joints[j].nq != 1 for j in range(1, model.njoints)):
        raise WorldFileError(f"{urdf_path}: only revolute and prismatic joints are supported")
    _fold_base_pose(model, base_pose)

    dof = model.nq
    accel = np.asarray(acceleration_limit, dtype=float)
    if accel.shape != (dof,) or not np.all(accel > 0):
        raise WorldFileError(f"{urdf_path}: acceleration_limits must be {dof} positive numbers, "
                             f"got {list(accel)}")
    joint_names = tuple(model.names[1:])
    for name, lo, hi, v, e in zip(joint_names, model.lowerPositionLimit, model.upperPositionLimit,
                                  model.velocityLimit, model.effortLimit):
        if not (lo < hi and v > 0 and e > 0):
            raise WorldFileError(f"{urdf_path}: joint {name} needs <limit> with lower < upper, "
                                 "velocity > 0 and effort > 0")

    links = {f.name for f in model.frames if f.type == pin.FrameType.BODY}
    for g in geometries:
        if g.link not in links:
            raise WorldFileError(f"{urdf_path}: collision geometry on unknown link {g.link}")
    adjacent = frozenset(frozenset((j.find("parent").get("link"), j.find("child").get("link")))
                         for j in root.findall("joint"))
    return Robot(name=root.get("name", urdf_path.stem), model=model, joint_names=joint_names,
                 lower=model.lowerPositionLimit.copy(), upper=model.upperPositionLimit.copy(),
                 velocity_limit=model.velocityLimit.copy(), acceleration_limit=accel,
                 effort_limit=model.effortLimit.copy(), geometries=tuple(geometries),
                 adjacent_links=adjacent)


def _fold_base_pose(model: pin.Model, base_pose: np.ndarray) -> None:
    """Move the whole tree by base_pose: joints and frames hanging off the universe."""
    base = pin.SE3(base_pose[:3, :3], base_pose[:3, 3])
    for j in range(1, model.njoints):
        if model.parents[j] == 0:
            model.jointPlacements[j] = base * model.jointPlacements[j]
    for frame in model.frames:
        if frame.parentJoint == 0 and frame.name != "universe":
            frame.placement = base * frame.placement
