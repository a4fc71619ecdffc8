"""Robots from URDF (+ optional SRDF): pinocchio for kinematics and inertia, our own parse for
collision geometry.

pinocchio gets the URDF with its <collision> and <visual> elements removed, so
zenplan's capsule extension and unresolved mesh paths never reach urdfdom.
Joints outside the planning group are locked (pinocchio's reduced model).
A continuous joint (no position limits: a wheel, an endless wrist) is read as a revolute
joint over CONTINUOUS_RANGE, two turns each way, with its own velocity and effort limits:
the planner works on one real angle per joint (pinocchio's continuous joint has two, its
cosine and sine), and two turns let a motion cross +-pi in either direction from anywhere
within one turn of zero. Its pair clearance tables wrap every turn as for any revolute
joint whose range spans one (collision/checker.py).
"""

from __future__ import annotations

import math
import os
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from types import MappingProxyType

import numpy as np
import pinocchio as pin

from zenplan.errors import MoveItCode, WorldFileError
from zenplan.worlds.geometry import load_mesh, pose_matrix
from zenplan.worlds.model import LinkGeometry, LinkVisual, Robot, Shape
from zenplan.worlds.srdf import Srdf

DEFAULT_ACCELERATION_LIMIT = 10.0  # rad/s^2 (or m/s^2), when neither world nor request gives one
CONTINUOUS_RANGE = 2 * math.pi     # rad, a continuous joint's limits: -CONTINUOUS_RANGE..+


def _floats(text: str | None, n: int, where: str, default: float = 0.0) -> list[float]:
    values = [float(v) for v in text.split()] if text else [default] * n
    if len(values) != n or not all(math.isfinite(v) for v in values):
        raise WorldFileError(f"{where}: expected {n} finite numbers, got {text!r}")
    return values


def _origin(elem: ET.Element | None, where: str) -> np.ndarray:
    if elem is None:
        return np.eye(4)
    return pose_matrix(_floats(elem.get("xyz"), 3, where), _floats(elem.get("rpy"), 3, where))


def package_roots() -> list[Path]:
    """Folders holding ROS-style packages by name, where `package://NAME/...` resolves when
    it is not beside the URDF: each ROS_PACKAGE_PATH entry, the share/ folder of each
    AMENT_PREFIX_PATH entry, and the share/ folder of the cmeel prefix that pip installs
    such packages into (example-robot-data, pinocchio), in that order."""
    roots = [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    roots += [Path(p) / "share" for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)
              if p]
    roots += [Path(p) / "cmeel.prefix" / "share" for p in sys.path if p]
    return [r for r in dict.fromkeys(roots) if r.is_dir()]


def resolve_mesh_path(filename: str, urdf_dir: Path) -> Path:
    """A URDF mesh reference (`package://pkg/rel`, `file://abs`, or relative) as a file path.

    `package://` is looked up beside the URDF first: urdf_dir/pkg/rel, urdf_dir/rel, and
    the same under the URDF folder's parents (the usual ROS package layouts); then as
    root/pkg/rel under each of `package_roots()` (an installed package by name).
    """
    if filename.startswith("file://"):
        return Path(filename[len("file://"):])
    if filename.startswith("package://"):
        rest = filename[len("package://"):]
        parts = Path(rest).parts
        candidates = []
        for base in (urdf_dir, *urdf_dir.parents[:3]):
            candidates += [base / rest, base / Path(*parts[1:])] if len(parts) > 1 else [base / rest]
        if len(parts) > 1:
            candidates += [root / rest for root in package_roots()]
        for c in candidates:
            if c.is_file():
                return c
        return candidates[0]
    path = Path(filename)
    return path if path.is_absolute() else urdf_dir / path


def _shape(geometry: ET.Element, where: str, urdf_dir: Path, convex: bool) -> Shape:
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
    if g.tag == "mesh":
        filename = g.get("filename")
        if not filename:
            raise WorldFileError(f"{where}: <mesh> needs a filename")
        scale = tuple(_floats(g.get("scale"), 3, f"{where} mesh.scale", default=1.0))
        return load_mesh(resolve_mesh_path(filename, urdf_dir), scale, convex, f"{where}: ")
    raise WorldFileError(f"{where}: unsupported collision geometry <{g.tag}> "
                         "(supported: box, sphere, cylinder, capsule, mesh)")


def _rgba(material: ET.Element | None, named: dict, where: str):
    """The colour of a URDF <material>: its own <color rgba>, else the robot-level material of
    that name; None when neither gives one."""
    if material is None:
        return None
    color = material.find("color")
    if color is not None and color.get("rgba"):
        return tuple(min(max(v, 0.0), 1.0) for v in _floats(color.get("rgba"), 4, f"{where} rgba"))
    return named.get(material.get("name"))


def link_visuals(urdf_path: Path) -> tuple[tuple[LinkVisual, ...], dict[str, str]]:
    """The <visual> geometry of every link of a URDF (poses in the link frame, m; colours from
    the materials), and {link: reason} for the links whose visuals cannot all be read (a mesh
    file that is not there, an unsupported shape): those links have none in the first part,
    so a viewer can draw their collision geometry instead. Nothing here reaches the checker.
    """
    urdf_path = Path(urdf_path)
    try:
        root = ET.parse(urdf_path).getroot()
    except (OSError, ET.ParseError) as e:
        raise WorldFileError(f"{urdf_path}: cannot read URDF: {e}") from None
    urdf_dir = urdf_path.resolve().parent
    named = {}
    for m in root.findall("material"):
        color = m.find("color")
        if m.get("name") and color is not None and color.get("rgba"):
            named[m.get("name")] = _rgba(m, {}, f"{urdf_path}: material {m.get('name')}")
    visuals, unreadable = [], {}
    for link in root.findall("link"):
        link_name = link.get("name", "")
        own = []
        for i, visual in enumerate(link.findall("visual")):
            where = f"{urdf_path}: link {link_name} visual {i}"
            try:
                geometry = visual.find("geometry")
                if geometry is None:
                    raise WorldFileError(f"{where}: missing <geometry>")
                own.append(LinkVisual(name=visual.get("name") or f"{link_name}/visual{i}",
                                      shape=_shape(geometry, where, urdf_dir, False),
                                      pose=_origin(visual.find("origin"), where), link=link_name,
                                      rgba=_rgba(visual.find("material"), named, where)))
            except WorldFileError as e:
                unreadable[link_name] = e.message
                own = []
                break
        visuals += own
    return tuple(visuals), unreadable


def group_joints(root: ET.Element, srdf: Srdf, group: str) -> list[str]:
    """Names of the joints an SRDF planning group moves, in URDF tree order."""
    parent_joint = {j.find("child").get("link"): j for j in root.findall("joint")}
    if group not in srdf.groups:
        raise WorldFileError(f"SRDF has no group {group!r}; groups: {', '.join(srdf.groups)}",
                             code=MoveItCode.INVALID_GROUP_NAME)
    names: set[str] = set()

    def add(g):
        names.update(g.joints)
        for link in g.links:
            if link in parent_joint:
                names.add(parent_joint[link].get("name"))
        for base, tip in g.chains:
            link = tip
            while link != base and link in parent_joint:
                joint = parent_joint[link]
                names.add(joint.get("name"))
                link = joint.find("parent").get("link")
            if link != base:
                raise WorldFileError(f"SRDF group {g.name}: {base} is not an ancestor of {tip}")
        for sub in g.subgroups:
            add(srdf.groups[sub])

    add(srdf.groups[group])
    return [j.get("name") for j in root.findall("joint")
            if j.get("name") in names and j.get("type") != "fixed"]


def load_robot(urdf_path: Path, *, base_pose: np.ndarray | None = None, acceleration_limit=None,
               srdf: Srdf | None = None, group: str | None = None,
               joint_values: dict[str, float] | None = None, convex: bool = False) -> Robot:
    """Load a fixed-base robot reduced to its planning joints.

    group: SRDF group name; without one every actuated (non-fixed, non-mimic) joint plans.
    joint_values: rad/m for joints outside the group (e.g. from a start state); others
    lock at 0 clipped into their limits. base_pose: 4x4 pose of the URDF root in the world.
    acceleration_limit: (dof,) or scalar rad/s^2 (URDF has none); default
    DEFAULT_ACCELERATION_LIMIT. convex: use the convex hull of mesh collision geometry.
    """
    urdf_path = Path(urdf_path)
    try:
        root = ET.parse(urdf_path).getroot()
    except (OSError, ET.ParseError) as e:
        raise WorldFileError(f"{urdf_path}: cannot read URDF: {e}") from None
    if root.tag != "robot":
        raise WorldFileError(f"{urdf_path}: not a URDF (root element <{root.tag}>)")
    urdf_dir = urdf_path.resolve().parent
    geometries = []
    for link in root.findall("link"):
        link_name = link.get("name", "")
        for i, coll in enumerate(link.findall("collision")):
            where = f"{urdf_path}: link {link_name} collision {i}"
            geometry = coll.find("geometry")
            if geometry is None:
                raise WorldFileError(f"{where}: missing <geometry>")
            name = coll.get("name") or f"{link_name}/{i}"
            geometries.append(LinkGeometry(name=name, shape=_shape(geometry, where, urdf_dir, convex),
                                           pose=_origin(coll.find("origin"), where), link=link_name))
        for tag in ("collision", "visual"):
            for elem in link.findall(tag):
                link.remove(elem)
    for joint in root.findall("joint"):
        if joint.find("parent") is None or joint.find("child") is None:
            raise WorldFileError(f"{urdf_path}: joint {joint.get('name')} needs <parent> and <child>")
        if joint.get("type") == "continuous":
            _as_revolute(joint)
    try:
        full = pin.buildModelFromXML(ET.tostring(root, encoding="unicode"))
    except (RuntimeError, ValueError) as e:
        raise WorldFileError(f"{urdf_path}: pinocchio cannot build the model: {e}") from None

    mimic = {j.get("name"): j.find("mimic") for j in root.findall("joint") if j.find("mimic") is not None}
    if group is not None:
        if srdf is None:
            raise WorldFileError(f"{urdf_path}: a planning group ({group}) needs an SRDF")
        planning = group_joints(root, srdf, group)
    else:
        planning = [full.names[j] for j in range(1, full.njoints) if full.names[j] not in mimic]
    locked = _locked_values(full, planning, mimic, joint_values or {})
    model = _reduce(full, planning, locked, urdf_path)
    _fold_base_pose(model, np.eye(4) if base_pose is None else base_pose)

    dof = model.nq
    if model.nq != model.nv or any(model.joints[j].nq != 1 for j in range(1, model.njoints)):
        raise WorldFileError(f"{urdf_path}: planning joints must be revolute, continuous or "
                             "prismatic (multi-DoF joints are not supported)")
    accel = np.asarray(DEFAULT_ACCELERATION_LIMIT if acceleration_limit is None
                       else acceleration_limit, dtype=float)
    if accel.ndim == 0:
        accel = np.full(dof, float(accel))
    if accel.shape != (dof,) or not np.all(accel > 0):
        raise WorldFileError(f"{urdf_path}: acceleration_limits must be {dof} positive numbers, "
                             f"got {np.asarray(acceleration_limit).tolist()}")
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
    disabled = _adjacent_pairs(root, {g.link for g in geometries})
    if srdf is not None:
        disabled |= srdf.disabled_pairs
    return Robot(name=root.get("name", urdf_path.stem), model=model, joint_names=joint_names,
                 lower=model.lowerPositionLimit.copy(), upper=model.upperPositionLimit.copy(),
                 velocity_limit=model.velocityLimit.copy(), acceleration_limit=accel.copy(),
                 effort_limit=model.effortLimit.copy(), geometries=tuple(geometries),
                 disabled_pairs=frozenset(disabled),
                 locked=MappingProxyType({full.names[j]: v for j, v in locked.items()}),
                 source=str(urdf_path))


def _as_revolute(joint: ET.Element) -> None:
    """A continuous URDF joint turned, in place, into a revolute one over +-CONTINUOUS_RANGE
    (its <limit>'s velocity and effort kept; 0 where it has none, which the limit checks
    then name if the joint plans)."""
    joint.set("type", "revolute")
    limit = joint.find("limit")
    if limit is None:
        limit = ET.SubElement(joint, "limit")
    for key in ("effort", "velocity"):      # urdfdom requires both of a revolute joint
        limit.set(key, limit.get(key, "0"))
    limit.set("lower", repr(-CONTINUOUS_RANGE))
    limit.set("upper", repr(CONTINUOUS_RANGE))


def _locked_values(full: pin.Model, planning: list[str], mimic: dict, values: dict) -> dict[int, float]:
    """{joint id: value} for every joint outside the planning group."""
    locked = {}
    for j in range(1, full.njoints):
        name = full.names[j]
        if name in planning or full.joints[j].nq != 1:
            continue
        idx = full.joints[j].idx_q
        if name in values:
            v = values[name]
        elif name in mimic and mimic[name].get("joint") in values:
            m = mimic[name]
            v = float(m.get("multiplier", 1.0)) * values[m.get("joint")] + float(m.get("offset", 0.0))
        else:
            v = float(np.clip(0.0, full.lowerPositionLimit[idx], full.upperPositionLimit[idx]))
        locked[j] = float(v)
    return locked


def _reduce(full: pin.Model, planning: list[str], locked: dict[int, float], urdf_path) -> pin.Model:
    """The model with the `locked` joints ({joint id: value}) fixed at their values."""
    missing = [n for n in planning if not full.existJointName(n)]
    if missing:
        raise WorldFileError(f"{urdf_path}: planning joints not in the URDF: {', '.join(missing)}")
    unsupported = [full.names[j] for j in range(1, full.njoints)
                   if full.names[j] not in planning and j not in locked]
    if unsupported:
        raise WorldFileError(f"{urdf_path}: cannot lock multi-DoF joints {', '.join(unsupported)}")
    if not locked:
        return full
    q_ref = pin.neutral(full)
    for j, v in locked.items():
        q_ref[full.joints[j].idx_q] = v
    return pin.buildReducedModel(full, sorted(locked), q_ref)


def _adjacent_pairs(root: ET.Element, with_geometry: set[str]) -> set[frozenset[str]]:
    """Each link with geometry paired with its parent link and its nearest ancestor with geometry."""
    parent = {j.find("child").get("link"): j.find("parent").get("link") for j in root.findall("joint")}
    pairs = {frozenset((c, p)) for c, p in parent.items()}
    for link in with_geometry:
        up = parent.get(link)
        while up is not None and up not in with_geometry:
            up = parent.get(up)
        if up is not None:
            pairs.add(frozenset((link, up)))
    return pairs


def _fold_base_pose(model: pin.Model, base_pose: np.ndarray) -> None:
    """Move the whole tree by base_pose: joints and frames hanging off the universe."""
    base = pin.SE3(base_pose[:3, :3], base_pose[:3, 3])
    for j in range(1, model.njoints):
        if model.parents[j] == 0:
            model.jointPlacements[j] = base * model.jointPlacements[j]
    for frame in model.frames:
        if frame.parentJoint == 0 and frame.name != "universe":
            frame.placement = base * frame.placement
