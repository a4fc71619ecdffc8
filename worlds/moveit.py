"""MoveIt planning scenes and motion plan requests (YAML) as zenplan worlds and problems.

Scene: `world.collision_objects` (primitives with `primitive_poses`, optional object
`pose`, inline `meshes`), `robot_state` (joint values, attached objects) and the
`allowed_collision_matrix` (robot link pairs only). Request: `start_state.joint_state`,
joint `goal_constraints`, `group_name`, `allowed_planning_time`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

import numpy as np

from zenplan.errors import InvalidRequest, MoveItCode, WorldFileError
from zenplan.planner.goals import PoseGoal
from zenplan.request import SCALING_FACTORS, planning_attempts, scaling_factor
from zenplan.worlds.files import FileCache, robot_files, world_files
from zenplan.worlds.geometry import pose_matrix
from zenplan.worlds.model import Attachment, Placed, Robot, Shape, World
from zenplan.worlds.payload import with_payload
from zenplan.worlds.srdf import Srdf, load_srdf, named_states
from zenplan.worlds.urdf import load_robot


@dataclass(frozen=True)
class MoveItProblem:
    """What a MotionPlanRequest asks: joint values by name, the goal (joint values by name,
    or a pose goal), the group, the time budget (s), the velocity and acceleration scaling
    factors (1.0 when 0 or absent, as in MoveIt), the planner_id and the attempts."""

    start: dict[str, float]
    goal: dict[str, float] | PoseGoal
    group: str | None
    time_limit: float | None
    velocity_scaling: float = 1.0
    acceleration_scaling: float = 1.0
    planner_id: str | None = None
    attempts: int = 1


def read_yaml(path: Path, what: str) -> dict:
    import yaml        # here, with its reader: a one-shot plan of a built-in world needs neither

    from zenplan.worlds.fast_yaml import safe_load

    try:
        data = safe_load(Path(path).read_text())
    except (OSError, UnicodeDecodeError) as e:
        raise WorldFileError(f"{path}: cannot read {what}: {e}") from None
    except yaml.YAMLError as e:
        raise WorldFileError(f"{path}: {what} is not valid YAML: {e}") from None
    if not isinstance(data, dict):
        raise WorldFileError(f"{path}: {what} must be a YAML mapping")
    return data


def _joint_state(state: dict | None, where: str) -> dict[str, float]:
    js = (state or {}).get("joint_state") or {}
    names, positions = js.get("name") or [], js.get("position") or []
    if len(names) != len(positions):
        raise WorldFileError(f"{where}: joint_state name and position differ in length")
    try:
        values = {str(n): float(p) for n, p in zip(names, positions)}
    except (TypeError, ValueError):
        raise WorldFileError(f"{where}: joint_state positions must be numbers") from None
    if not all(np.isfinite(v) for v in values.values()):
        raise WorldFileError(f"{where}: joint_state positions must be finite")
    return values


def load_moveit_request(path: Path) -> MoveItProblem:
    """A MotionPlanRequest YAML: start state, the first goal constraint set (joint
    constraints, or a link's position and orientation constraints: a pose goal), group,
    allowed planning time, planner_id, num_planning_attempts and the scaling factors.
    Path constraints are refused until zenplan supports them; workspace_parameters are
    ignored (they bound a mobile base's virtual joint; zenplan's arms have a fixed base)."""
    data = read_yaml(path, "MoveIt motion plan request")
    start = _joint_state(data.get("start_state"), f"{path}: start_state")
    if _constraints_given(data.get("path_constraints")):
        raise InvalidRequest(f"{path}: path_constraints are not supported yet (zenplan plans "
                             "without constraints along the path); leave them out",
                             field="moveit_request.path_constraints",
                             code=MoveItCode.INVALID_GOAL_CONSTRAINTS)
    goals = data.get("goal_constraints") or []
    if not goals or not isinstance(goals, list) or not isinstance(goals[0], dict):
        raise WorldFileError(f"{path}: goal_constraints must hold at least one constraint set",
                             code=MoveItCode.INVALID_GOAL_CONSTRAINTS)
    goal = _joint_goal(goals[0], path) or _pose_goal(goals[0], path)
    limit = data.get("allowed_planning_time")
    limit = float(limit) if isinstance(limit, (int, float)) and limit > 0 else None
    group = data.get("group_name")
    scales = [scaling_factor(data.get(name), f"moveit_request.{name}") for name in SCALING_FACTORS]
    planner_id = data.get("planner_id")
    attempts = planning_attempts(data.get("num_planning_attempts"),
                                 "moveit_request.num_planning_attempts")
    return MoveItProblem(start=start, goal=goal, group=str(group) if group else None,
                         time_limit=limit, velocity_scaling=scales[0],
                         acceleration_scaling=scales[1],
                         planner_id=str(planner_id) if planner_id else None, attempts=attempts)


def _constraints_given(block) -> bool:
    """True if a moveit_msgs/Constraints block holds any constraint."""
    return isinstance(block, dict) and any(
        block.get(k) for k in ("joint_constraints", "position_constraints",
                               "orientation_constraints", "visibility_constraints"))


def _joint_goal(constraints: dict, path: Path) -> dict[str, float] | None:
    goal = {}
    for c in constraints.get("joint_constraints") or []:
        try:
            goal[str(c["joint_name"])] = float(c["position"])
        except (KeyError, TypeError, ValueError):
            raise WorldFileError(f"{path}: goal_constraints[0].joint_constraints entries need "
                                 "joint_name and a numeric position",
                                 code=MoveItCode.INVALID_GOAL_CONSTRAINTS) from None
    return goal or None


def _pose_goal(constraints: dict, path: Path) -> PoseGoal:
    """A link's position constraint (a sphere or box region around a point; the region's
    inscribed sphere is the tolerance) and optional orientation constraint (the smallest of
    its three axis tolerances is the angle tolerance) as a PoseGoal, in the world frame."""
    where = f"{path}: goal_constraints[0]"
    positions = constraints.get("position_constraints") or []
    orientations = constraints.get("orientation_constraints") or []
    if not positions:
        raise WorldFileError(f"{where}: needs joint_constraints or a position_constraint (with "
                             "an optional orientation_constraint) of one link",
                             code=MoveItCode.INVALID_GOAL_CONSTRAINTS)
    if len(positions) > 1 or len(orientations) > 1:
        raise WorldFileError(f"{where}: one position and at most one orientation constraint "
                             "are supported", code=MoveItCode.INVALID_GOAL_CONSTRAINTS)
    pc = positions[0]
    link = pc.get("link_name")
    offset = pc.get("target_point_offset") or {}
    offset = [offset.get(k, 0.0) for k in "xyz"] if isinstance(offset, dict) else offset
    if any(float(v) != 0.0 for v in offset):
        raise WorldFileError(f"{where}.position_constraints[0]: a target_point_offset is not "
                             "supported (constrain the link's origin)",
                             code=MoveItCode.INVALID_GOAL_CONSTRAINTS)
    region = pc.get("constraint_region") or {}
    prims, poses = region.get("primitives") or [], region.get("primitive_poses") or []
    if len(prims) != 1 or len(poses) != 1:
        raise WorldFileError(f"{where}.position_constraints[0].constraint_region: needs one "
                             "primitive (sphere or box) and its pose",
                             code=MoveItCode.INVALID_GOAL_CONSTRAINTS)
    shape = _primitive(prims[0], f"{where}.position_constraints[0].constraint_region."
                                 "primitives[0]")
    if shape.kind not in ("sphere", "box"):
        raise WorldFileError(f"{where}: a goal region must be a sphere or a box, got {shape.kind}",
                             code=MoveItCode.INVALID_GOAL_CONSTRAINTS)
    tolerance = shape.radius if shape.kind == "sphere" else min(shape.size) / 2
    position = _pose(poses[0], f"{where}.position_constraints[0].constraint_region")[:3, 3]
    orientation, angle = None, 1e-2
    if orientations:
        oc = orientations[0]
        if oc.get("link_name") != link:
            raise WorldFileError(f"{where}: the orientation constraint must be on the position "
                                 f"constraint's link {link!r}",
                                 code=MoveItCode.INVALID_GOAL_CONSTRAINTS)
        orientation = _pose({"orientation": oc.get("orientation")}, f"{where}.orientation")
        orientation = _quaternion_of(orientation)
        angle = min(float(oc.get(f"absolute_{a}_axis_tolerance", 1e-2)) for a in "xyz")
    try:
        return PoseGoal(str(link), position, orientation, position_tolerance=tolerance,
                        orientation_tolerance=angle)
    except InvalidRequest as e:
        raise WorldFileError(f"{where}: {e.message}",
                             code=MoveItCode.INVALID_GOAL_CONSTRAINTS) from None


def _quaternion_of(pose: np.ndarray) -> np.ndarray:
    """(x, y, z, w) of a pose's rotation."""
    import pinocchio as pin

    q = pin.Quaternion(pose[:3, :3])
    return np.array([q.x, q.y, q.z, q.w])


# SRDFs, robots and worlds kept while none of the files they were read from is rewritten
_SRDFS, _ROBOTS, _WORLDS = FileCache(16), FileCache(16), FileCache(64)


def _srdf(srdf: str) -> Srdf:
    return _SRDFS.get(srdf, lambda: load_srdf(Path(srdf)), lambda _: (srdf,))


def _robot(urdf: str, srdf: str | None, group: str | None, locked: tuple) -> Robot:
    return _ROBOTS.get(
        (urdf, srdf, group, locked),
        lambda: load_robot(Path(urdf), srdf=_srdf(srdf) if srdf else None,
                           group=group, joint_values=dict(locked)),
        lambda robot: robot_files(robot, srdf))


def load_moveit_world(urdf, srdf=None, scene=None, group: str | None = None,
                      joint_values: dict[str, float] | None = None) -> World:
    """`moveit_world`, kept for the process (what the pipeline loads) and read again once
    one of its files (URDF, SRDF, scene, meshes) is rewritten."""
    urdf, srdf, scene = (None if f is None else Path(f) for f in (urdf, srdf, scene))
    values = tuple(sorted((joint_values or {}).items()))
    return _WORLDS.get((urdf, srdf, scene, group, values),
                       lambda: moveit_world(urdf, srdf, scene, group, dict(values)),
                       lambda world: world.files)


def moveit_world(urdf: Path, srdf: Path | None = None, scene: Path | None = None,
                 group: str | None = None, joint_values: dict[str, float] | None = None) -> World:
    """A world from a URDF (+ SRDF) and an optional MoveIt planning scene.

    joint_values (rad/m) lock the joints outside `group`; they default to the scene's
    robot state. The world's named configurations are the SRDF's group states that set
    every planning joint (`srdf.named_states`: `home` for a group that defines it).
    """
    data = read_yaml(scene, "MoveIt planning scene") if scene else {}
    values = _joint_state(data.get("robot_state"), f"{scene}: robot_state")
    values.update(joint_values or {})
    urdf_key, srdf_key = str(Path(urdf).resolve()), str(Path(srdf).resolve()) if srdf else None
    robot = _robot(urdf_key, srdf_key, group, ())
    if group is not None:
        # lock the joints outside the group at the state's values
        full = _robot(urdf_key, srdf_key, None, ())
        locked = tuple(sorted((k, v) for k, v in values.items()
                              if k in full.joint_names and k not in robot.joint_names))
        robot = _robot(urdf_key, srdf_key, group, locked)
    obstacles = []
    for i, obj in enumerate(((data.get("world") or {}).get("collision_objects")) or []):
        obstacles += _collision_object(obj, f"{scene}: world.collision_objects[{i}]")
    attachments = []
    for i, att in enumerate(((data.get("robot_state") or {}).get("attached_collision_objects")) or []):
        where = f"{scene}: robot_state.attached_collision_objects[{i}]"
        link = att.get("link_name")
        if link not in {f.name for f in robot.model.frames}:
            raise WorldFileError(f"{where}: link_name {link!r} is not a robot link")
        for part in _collision_object(att.get("object") or {}, where):
            attachments.append(Attachment(name=part.name, link=link, shape=part.shape, pose=part.pose,
                                          touch_links=tuple(att.get("touch_links") or ()),
                                          mass=float(att.get("weight") or 0.0)))
    links = {g.link for g in robot.geometries}
    allowed = set()
    acm = data.get("allowed_collision_matrix") or {}
    names, rows = acm.get("entry_names") or [], acm.get("entry_values") or []
    for a, row in zip(names, rows):
        for b, ok in zip(names, row):
            if ok and a != b and a in links and b in links:
                allowed.add(frozenset((a, b)))
    name = Path(scene).stem if scene else robot.name
    return World(name=name, robot=with_payload(robot, tuple(attachments)), obstacles=tuple(obstacles),
                 configurations=MappingProxyType(
                     named_states(_srdf(srdf_key), group, robot.joint_names) if srdf_key else {}),
                 allowed_collisions=frozenset(allowed), attachments=tuple(attachments),
                 source=str(scene or urdf),
                 files=world_files(scene, robot, srdf_key,
                                   [*(o.shape for o in obstacles), *(a.shape for a in attachments)]))


def _pose(p: dict | None, where: str) -> np.ndarray:
    if p is None:
        return np.eye(4)
    try:
        position = p.get("position", [0, 0, 0])
        orientation = p.get("orientation", [0, 0, 0, 1])
        if isinstance(position, dict):
            position = [position.get(k, 0.0) for k in "xyz"]
        if isinstance(orientation, dict):
            orientation = [orientation.get(k, 0.0 if k != "w" else 1.0) for k in "xyzw"]
        position = [float(v) for v in position]
        orientation = [float(v) for v in orientation]
    except (AttributeError, TypeError, ValueError):
        raise WorldFileError(f"{where}: pose needs numeric position [x, y, z] and orientation "
                             "[x, y, z, w]") from None
    if len(position) != 3 or len(orientation) != 4 or not np.all(np.isfinite(position + orientation)) \
            or np.linalg.norm(orientation) < 1e-9:
        raise WorldFileError(f"{where}: bad pose {p!r}")
    return pose_matrix(position, quat_xyzw=orientation)


def _collision_object(obj: dict, where: str) -> list[Placed]:
    """The primitives and meshes of one MoveIt CollisionObject, posed in the world."""
    name = str(obj.get("id", "object"))
    base = _pose(obj.get("pose"), f"{where}.pose") if "pose" in obj else np.eye(4)
    parts = []
    prims, poses = obj.get("primitives") or [], obj.get("primitive_poses") or []
    if len(prims) != len(poses):
        raise WorldFileError(f"{where}: primitives and primitive_poses differ in length")
    for k, (prim, pose) in enumerate(zip(prims, poses)):
        parts.append((_primitive(prim, f"{where}.primitives[{k}]"),
                      base @ _pose(pose, f"{where}.primitive_poses[{k}]")))
    meshes, mesh_poses = obj.get("meshes") or [], obj.get("mesh_poses") or []
    for k, (mesh, pose) in enumerate(zip(meshes, mesh_poses)):
        try:
            vertices = np.array([[v["x"], v["y"], v["z"]] if isinstance(v, dict) else v
                                 for v in mesh["vertices"]], dtype=float)
            faces = np.array([t["vertex_indices"] if isinstance(t, dict) else t
                              for t in mesh["triangles"]], dtype=np.int32)
        except (KeyError, TypeError, ValueError):
            raise WorldFileError(f"{where}.meshes[{k}]: needs vertices and triangles") from None
        parts.append((Shape("mesh", vertices=vertices, faces=faces),
                      base @ _pose(pose, f"{where}.mesh_poses[{k}]")))
    return [Placed(name if len(parts) == 1 else f"{name}/{k}", shape, pose)
            for k, (shape, pose) in enumerate(parts)]


# shape_msgs/SolidPrimitive types: names (ROS 1 YAML) or the ROS 2 integers
PRIMITIVE_TYPES = {1: "box", 2: "sphere", 3: "cylinder", 4: "cone"}


def _primitive(prim: dict, where: str) -> Shape:
    kind = prim.get("type")
    if isinstance(kind, int) and not isinstance(kind, bool):
        kind = PRIMITIVE_TYPES.get(kind, kind)
    elif isinstance(kind, str):
        kind = kind.lower()
    if kind == "cone":
        raise WorldFileError(f"{where}: cone primitives (CONE = 4) are not supported in MoveIt "
                             "scenes; give the object as a mesh or a cylinder")
    dims = prim.get("dimensions") or []
    try:
        dims = [float(d) for d in dims]
    except (TypeError, ValueError):
        raise WorldFileError(f"{where}: dimensions must be numbers") from None
    need = {"box": 3, "sphere": 1, "cylinder": 2}
    if kind not in need:
        raise WorldFileError(f"{where}: type must be one of {', '.join(need)} (or the ROS 2 "
                             f"integers BOX = 1, SPHERE = 2, CYLINDER = 3), got {kind!r}")
    if len(dims) < need[kind] or not all(d > 0 and np.isfinite(d) for d in dims[:need[kind]]):
        raise WorldFileError(f"{where}: {kind} needs {need[kind]} positive dimensions, got {dims}")
    if kind == "box":
        return Shape("box", size=tuple(dims[:3]))
    if kind == "sphere":
        return Shape("sphere", radius=dims[0])
    return Shape("cylinder", length=dims[0], radius=dims[1])  # MoveIt: [height, radius]
