"""MotionBenchMaker-like problem families for any arm with a tool: MoveIt planning scene and
MotionPlanRequest YAML folders (the keys of the MotionBenchMaker files) that `zenplan check`
and `zenplan batch --local FOLDER --urdf U --srdf S` run.

Usage: python bench/scenes.py --robot ur5_gripper --family box --count 50 --seed 1
       --out /tmp/zenplan-problems [--robots /tmp/zenplan-robots] [--time-limit 10]
   or: python bench/scenes.py --urdf U --srdf S --family shelf ... (any robot whose SRDF
       has the planning group, a group state for its start and one per other group for the
       joints it locks, e.g. an open gripper)

--robot NAME takes ROBOTS/NAME/NAME.urdf and .srdf, building them with bench/robots.py
first when they are not there. Problems go to OUT/FAMILY_ROBOT/sceneNNNN.yaml and
requestNNNN.yaml, NNNN from 0001.

Families (all obstacles are MoveIt primitives; m and rad; the robot base at the origin, z up):

- table: a table in front of the robot with 4 to 8 cylinders and boxes on it; the goal is a
  pre-grasp of one of them, from the side or from above, the finger tips 1-3 cm short of it.
- shelf: a bookshelf of 2 to 4 compartments with objects at their back; the goal puts the
  tool into a compartment horizontally.
- box: an open box, tilted by up to 0.4 rad, whose opening is only 3-5 cm wider than the
  part of the tool that goes in (measured from the robot's own collision geometry); the goal
  has the tool inside, finger tips 1-3 cm above the floor: a narrow passage.
- cage: the same box turned on its side (1.2 to pi/2 rad), its opening facing the robot:
  the tool goes in horizontally.

The start of every problem is the SRDF's `home` state; joints outside the group are locked
at the other group states' values (e.g. the gripper's `open`). Goals come from tool poses
sampled in the scene, solved by zenplan's damped least-squares IK
(zenplan.planner.ik.solve_pose). Which solution is the goal (--goals):
- way_in (the default): a goal reachable the way a gripper goes into a box, a cage or a
  compartment. Of up to GOAL_SOLUTIONS solutions from the random restarts, in the order
  found, the goal is the first whose tool can be drawn straight back along its approach
  until its finger tips are WAY_IN_MARGIN m out of the opening (`way_in`: steps of
  WAY_IN_STEP m, each an IK run from the step before's, every edge certified free). The
  first solution is the one `first` takes, so a goal with a way in is the same either
  way. Table goals need no way in.
- first: the first solution found from random restarts, no way in asked (the families
  before 2026-12-24 i). In a box or cage that is often a folded arm (the Panda's elbow at
  its limit) whose hand no motion gets out of the opening: 4 of the Panda's 20 cage
  problems went unsolved by zenplan and roboplan alike, one of the UR5's after 120 s.
A problem is kept only when, under zenplan's own collision
checker, its start and goal are valid (collision-free, within limits) and the straight
joint-space line between them is not free (`check_edge` is False); otherwise the scene is
drawn again. Each problem is drawn from its own generator seeded by (seed, family, number):
the same arguments give the same files, and --count 20 gives the first 20 of --count 50.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin
import yaml

from zenplan.collision import CollisionChecker
from zenplan.errors import InvalidGoal
from zenplan.planner.goals import PoseGoal
from zenplan.planner.ik import descend, solve_pose
from zenplan.tools.progress import Progress
from zenplan.worlds.model import frame_id
from zenplan.worlds.moveit import moveit_world
from zenplan.worlds.srdf import load_srdf
from zenplan.worlds.urdf import group_joints

FAMILIES = ("table", "shelf", "box", "cage")
# scenes drawn for one problem before giving up on it
MAX_ATTEMPTS = 200
# tool poses tried per scene
POSES_PER_SCENE = 3
# IK restarts per tool pose; the IK time limit is far above what they take, so that the
# restarts, and so the goals, depend on the seed alone
IK_RESTARTS = 16
IK_TIME_LIMIT = 120.0
GOAL_CHOICES = ("way_in", "first")
# IK solutions (distinct) a way_in goal is chosen from, in the order found
GOAL_SOLUTIONS = 4
# m: a way in draws the tool back in steps of WAY_IN_STEP until its finger tips are
# WAY_IN_MARGIN out of the opening; a step's joints may move by at most WAY_IN_JUMP rad
# (more: the IK went to another branch, not along the line)
WAY_IN_STEP = 0.01
WAY_IN_MARGIN = 0.02
WAY_IN_JUMP = 0.2
DECIMALS = 6          # obstacle poses and sizes are written rounded to a micrometre


@dataclass(frozen=True)
class RobotSetup:
    """What the generator knows about a robot.

    start: (dof,) rad, the group's `home` state; locked: values (rad or m) of the joints
    outside the group; tool_points: (N, 3) m, surface points of everything rigidly moving
    with the last planning joint, in the tcp frame (z: approach, y: finger opening);
    shoulder: (3,) m, the first planning joint's origin; reach: m, the 95th percentile of
    the tcp's distance from the shoulder over random configurations.
    """

    name: str
    urdf: Path
    srdf: Path
    group: str
    tcp: str
    joint_names: tuple[str, ...]
    start: np.ndarray
    locked: dict[str, float]
    tool_points: np.ndarray
    shoulder: np.ndarray
    reach: float
    acm_links: tuple[str, ...]
    disabled: frozenset

    @property
    def tip(self) -> float:
        """m the tool reaches beyond the tcp along the approach (finger tips)."""
        return float(max(self.tool_points[:, 2].max(), 0.0))

    @property
    def length(self) -> float:
        """m from the tcp back to the far end of the last moving body."""
        return float(-self.tool_points[:, 2].min())

    def section(self, depth: float) -> tuple[np.ndarray, np.ndarray]:
        """(min, max) (2,) m of the tool's x, y over its part within `depth` m behind the tcp."""
        part = self.tool_points[self.tool_points[:, 2] >= -depth]
        return part[:, :2].min(axis=0), part[:, :2].max(axis=0)


def robot_setup(urdf: Path, srdf: Path, group: str = "arm", start_state: str = "home",
                tcp: str | None = None) -> RobotSetup:
    """The generator's view of a robot from its URDF and SRDF (see RobotSetup)."""
    description = load_srdf(srdf)
    if group not in description.groups:
        raise SystemExit(f"{srdf}: no group {group!r}; groups: {', '.join(description.groups)}")
    chains = description.groups[group].chains
    tcp = tcp or (chains[-1][1] if chains else None)
    if tcp is None:
        raise SystemExit(f"{srdf}: group {group} has no chain; give --tcp")
    joints = group_joints(ET.parse(urdf).getroot(), description, group)
    if (group, start_state) not in description.group_states:
        raise SystemExit(f"{srdf}: no group_state {start_state!r} of group {group}")
    home = description.group_states[(group, start_state)]
    values = {}
    for (other, _), state in sorted(description.group_states.items()):
        if other != group:
            values.update({j: v for j, v in state.items() if j not in joints})
    robot = moveit_world(urdf, srdf, group=group, joint_values=values).robot
    locked = dict(robot.locked)          # every joint outside the group, mimic joints too
    start = np.array([home[j] for j in robot.joint_names])
    model = robot.model
    data = model.createData()
    if not model.existFrame(tcp):
        raise SystemExit(f"{urdf}: no frame {tcp!r} for the tcp")
    fid = frame_id(model, tcp)
    pin.framesForwardKinematics(model, data, start)
    to_tcp = data.oMf[fid].inverse()
    last = model.frames[fid].parentJoint
    points = []
    for g in robot.geometries:
        frame = frame_id(model, g.link)
        if model.frames[frame].parentJoint != last:
            continue
        T = (to_tcp * data.oMf[frame]).homogeneous @ g.pose
        local = _surface_points(g.shape)
        points.append(local @ T[:3, :3].T + T[:3, 3])
    rng = np.random.default_rng(0)
    distances = []
    for q in rng.uniform(robot.lower, robot.upper, size=(500, robot.dof)):
        pin.framesForwardKinematics(model, data, q)
        distances.append(np.linalg.norm(data.oMf[fid].translation - data.oMi[1].translation))
    pin.framesForwardKinematics(model, data, start)
    links = tuple(sorted({g.link for g in robot.geometries}))
    return RobotSetup(name=robot.name, urdf=Path(urdf), srdf=Path(srdf), group=group, tcp=tcp,
                      joint_names=robot.joint_names, start=start, locked=locked,
                      tool_points=np.vstack(points), shoulder=data.oMi[1].translation.copy(),
                      reach=float(np.percentile(distances, 95)), acm_links=links,
                      disabled=robot.disabled_pairs)


def _surface_points(shape) -> np.ndarray:
    """(N, 3) points on a shape's surface in its frame: mesh vertices, box corners, and
    rings of 16 points round cylinders, capsules, cones and spheres."""
    if shape.kind == "mesh":
        return np.asarray(shape.vertices, dtype=float)
    if shape.kind == "box":
        half = np.asarray(shape.size) / 2
        return np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
    angles = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    ring = np.stack([np.cos(angles), np.sin(angles), np.zeros(16)], axis=1) * shape.radius
    if shape.kind == "sphere":
        return np.vstack([ring, ring[:, [0, 2, 1]], ring[:, [2, 0, 1]]])
    half = shape.length / 2 + (shape.radius if shape.kind == "capsule" else 0.0)
    return np.vstack([ring + [0, 0, -half], ring + [0, 0, half]])


# ---------------------------------------------------------------- scene building blocks


@dataclass(frozen=True)
class Obstacle:
    """A MoveIt primitive: kind box (dimensions x, y, z), cylinder (height, radius) or sphere
    (radius); pose: 4x4 in the world, m."""

    id: str
    kind: str
    dimensions: tuple[float, ...]
    pose: np.ndarray


def _rot(axis: str, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def _pose(R: np.ndarray | None = None, p=(0.0, 0.0, 0.0)) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = np.eye(3) if R is None else R
    T[:3, 3] = p
    return T


def _box(name: str, size, frame: np.ndarray, center) -> Obstacle:
    """A box of full edges `size` centred at `center` in `frame` (4x4, world)."""
    return Obstacle(name, "box", tuple(float(s) for s in size), frame @ _pose(p=center))


def _tool_frame(approach: np.ndarray, opening: np.ndarray) -> np.ndarray:
    """3x3 rotation of a tcp with z along `approach` and y along `opening` (made orthogonal)."""
    z = approach / np.linalg.norm(approach)
    y = opening - z * (opening @ z)
    y /= np.linalg.norm(y)
    return np.stack([np.cross(y, z), y, z], axis=1)


def _clear_of(center: np.ndarray, radius: float, placed: list[tuple[np.ndarray, float]],
              spacing: float) -> bool:
    return all(np.linalg.norm(center - c) >= radius + r + spacing for c, r in placed)


def _objects_on(name: str, frame: np.ndarray, rng, count: int, x_range, y_range,
                max_height: float) -> list[Obstacle]:
    """Up to `count` cylinders and boxes (radius 2-4 cm, 8-20 cm high, no higher than
    max_height m) standing on the z = 0 plane of `frame` within the x, y ranges (m), 3 cm
    apart at least."""
    objects, placed = [], []
    for k in range(count):
        for _ in range(20):
            radius = rng.uniform(0.02, 0.04)
            height = rng.uniform(0.08, min(0.2, max_height))
            xy = np.array([rng.uniform(*x_range), rng.uniform(*y_range)])
            if _clear_of(xy, radius, placed, 0.03):
                break
        else:
            continue
        placed.append((xy, radius))
        if rng.uniform() < 0.5:
            objects.append(Obstacle(f"{name}{k + 1}", "cylinder", (height, radius),
                                    frame @ _pose(p=(xy[0], xy[1], height / 2))))
        else:
            side = radius * math.sqrt(2)
            objects.append(Obstacle(f"{name}{k + 1}", "box", (side, side, height),
                                    frame @ _pose(_rot("z", rng.uniform(0, np.pi / 2)),
                                                  (xy[0], xy[1], height / 2))))
    return objects


def _facing(setup: RobotSetup, rng, distance: float, azimuth_range: float, height: float,
            yaw_jitter: float) -> np.ndarray:
    """A frame `distance` m from the shoulder axis at a random azimuth, x pointing away from
    the robot (yawed by up to yaw_jitter rad), at `height` m above the shoulder."""
    azimuth = rng.uniform(-azimuth_range, azimuth_range)
    direction = np.array([math.cos(azimuth), math.sin(azimuth), 0.0])
    origin = setup.shoulder + distance * direction + [0.0, 0.0, height]
    return _pose(_rot("z", azimuth + rng.uniform(-yaw_jitter, yaw_jitter)), origin)


# --------------------------------------------------------------------------- families
# Each returns (obstacles, tool poses to try): the poses are (position (3,), rotation 3x3)
# of the tcp in the world.


def table_scene(setup: RobotSetup, rng) -> tuple[list[Obstacle], list[tuple]]:
    depth, width, thickness = rng.uniform(0.5, 0.8), rng.uniform(0.8, 1.4), 0.03
    near_edge = rng.uniform(0.15, 0.3)
    table = _facing(setup, rng, near_edge + depth / 2, 0.5, rng.uniform(-0.35, -0.05), 0.2)
    obstacles = [_box("table_top", (depth, width, thickness), table, (0, 0, -thickness / 2))]
    leg_height = 0.7
    for sx, sy, name in ((1, 1, "left_back"), (1, -1, "right_back"), (-1, 1, "left_front"),
                         (-1, -1, "right_front")):
        obstacles.append(_box(f"table_leg_{name}", (0.04, 0.04, leg_height), table,
                              (sx * (depth / 2 - 0.03), sy * (width / 2 - 0.03),
                               -thickness - leg_height / 2)))
    objects = _objects_on("Object", table, rng, int(rng.integers(4, 9)),
                          (-depth / 2 + 0.06, depth / 2 - 0.06), (-width / 2 + 0.06, width / 2 - 0.06),
                          0.2)
    obstacles += objects
    poses = []
    for target in rng.permutation(len(objects))[:POSES_PER_SCENE]:
        obj = objects[target]
        center = obj.pose[:3, 3]
        height = obj.dimensions[0] if obj.kind == "cylinder" else obj.dimensions[2]
        radius = obj.dimensions[1] if obj.kind == "cylinder" else obj.dimensions[0] / math.sqrt(2)
        standoff = setup.tip + rng.uniform(0.01, 0.03)
        up = table[:3, 2]
        if rng.uniform() < 0.5:          # from above, fingers opening along a random yaw
            yaw = rng.uniform(-np.pi, np.pi)
            opening = table[:3, :3] @ [math.cos(yaw), math.sin(yaw), 0.0]
            position = center + up * (height / 2 + standoff)
            poses.append((position, _tool_frame(-up, opening), 0.0))
        else:                            # from the side, fingers opening horizontally
            outward = center - setup.shoulder
            outward[2] = 0.0
            azimuth = math.atan2(outward[1], outward[0]) + rng.uniform(-0.6, 0.6)
            approach = np.array([math.cos(azimuth), math.sin(azimuth), 0.0])
            low, high = setup.section(setup.length)
            lift = max(-low[0], high[0]) + 0.02          # tool's half height above the table
            z = max(center[2] + rng.uniform(-0.2, 0.2) * height, center[2] - height / 2 + lift)
            position = np.array([center[0], center[1], z]) - approach * (radius + standoff)
            poses.append((position, _tool_frame(approach, np.cross(up, approach)), 0.0))
    return obstacles, poses


def shelf_scene(setup: RobotSetup, rng) -> tuple[list[Obstacle], list[tuple]]:
    width, depth, board = rng.uniform(0.5, 0.8), rng.uniform(0.28, 0.38), 0.02
    levels = int(rng.integers(2, 5))
    heights = rng.uniform(0.22, 0.3, size=levels)
    shelf = _facing(setup, rng, rng.uniform(0.38, 0.55) * setup.reach, 0.8,
                    rng.uniform(-0.45, -0.15), 0.3)
    total = float(heights.sum() + board * (levels + 1))
    obstacles = [
        _box("back", (board, width + 2 * board, total), shelf, (depth + board / 2, 0, total / 2)),
        _box("side_left", (depth, board, total), shelf, (depth / 2, width / 2 + board / 2, total / 2)),
        _box("side_right", (depth, board, total), shelf, (depth / 2, -width / 2 - board / 2, total / 2)),
    ]
    floors, z = [], 0.0
    for k in range(levels + 1):
        obstacles.append(_box(f"board{k}", (depth, width, board), shelf, (depth / 2, 0, z + board / 2)))
        z += board
        if k < levels:
            floors.append((z, heights[k]))
            z += heights[k]
    for k, (z0, h) in enumerate(floors):
        level = shelf @ _pose(p=(0, 0, z0))
        obstacles += _objects_on(f"Object{k + 1}_", level, rng, int(rng.integers(0, 3)),
                                 (0.6 * depth, depth - 0.05), (-width / 2 + 0.05, width / 2 - 0.05),
                                 h - 0.04)
    poses = []
    for _ in range(POSES_PER_SCENE):
        z0, h = floors[int(rng.integers(levels))]
        insertion = rng.uniform(0.05, max(0.06, depth - setup.tip - 0.05))
        low, high = setup.section(insertion + 0.05)
        # the finger opening (tcp y) horizontal, the tool's x extent vertical
        flip = rng.choice([-1.0, 1.0])
        yaw = rng.uniform(-0.15, 0.15)
        approach = _rot("z", yaw) @ np.array([1.0, 0.0, 0.0])
        R_local = _tool_frame(approach, flip * np.array([0.0, 1.0, 0.0]))
        half_vertical = max(-low[0], high[0]) + 0.015
        half_lateral = max(-low[1], high[1]) + 0.03
        if h < 2 * half_vertical or width < 2 * half_lateral:
            continue
        local = np.array([insertion,
                          rng.uniform(-width / 2 + half_lateral, width / 2 - half_lateral),
                          z0 + rng.uniform(half_vertical, h - half_vertical)])
        position = shelf[:3, :3] @ local + shelf[:3, 3]
        poses.append((position, shelf[:3, :3] @ R_local, insertion + setup.tip + WAY_IN_MARGIN))
    return obstacles, poses


def box_scene(setup: RobotSetup, rng, tilt=(0.0, 0.4), height=(-0.35, 0.0)
              ) -> tuple[list[Obstacle], list[tuple]]:
    """An open box `tilt` rad (range) from upright towards the robot, its floor `height` m
    (range) from the shoulder; the opening a few cm wider than the tool's part inside."""
    wall = 0.015
    insertion = rng.uniform(0.4, 0.7) * setup.length       # tcp depth below the rim
    low, high = setup.section(insertion + 0.02)
    gap = rng.uniform(0.015, 0.025)                         # per side: 3-5 cm in all
    inner_x, inner_y = high[0] - low[0] + 2 * gap, high[1] - low[1] + 2 * gap
    floor_gap = rng.uniform(0.01, 0.03)
    inner_depth = insertion + setup.tip + floor_gap
    distance = rng.uniform(0.4, 0.65) * setup.reach
    frame = _facing(setup, rng, distance, 1.0, rng.uniform(*height), 0.0)
    # tilt the opening towards the robot (about the frame's y), then turn the box about its axis
    frame = frame @ _pose(_rot("y", -rng.uniform(*tilt))) @ _pose(_rot("z", rng.uniform(-np.pi, np.pi)))
    outer_x, outer_y = inner_x + 2 * wall, inner_y + 2 * wall
    obstacles = [
        _box("box_floor", (outer_x, outer_y, wall), frame, (0, 0, -wall / 2)),
        _box("box_side_front", (wall, outer_y, inner_depth), frame, (-(inner_x + wall) / 2, 0, inner_depth / 2)),
        _box("box_side_back", (wall, outer_y, inner_depth), frame, ((inner_x + wall) / 2, 0, inner_depth / 2)),
        _box("box_side_left", (inner_x, wall, inner_depth), frame, (0, (inner_y + wall) / 2, inner_depth / 2)),
        _box("box_side_right", (inner_x, wall, inner_depth), frame, (0, -(inner_y + wall) / 2, inner_depth / 2)),
    ]
    poses = []
    for _ in range(POSES_PER_SCENE):
        spin = rng.choice([0.0, np.pi]) + rng.uniform(-0.02, 0.02)
        R_local = _rot("z", spin) @ np.diag([1.0, -1.0, -1.0])      # tcp z down into the box
        centre = -(low + high) / 2                                  # section centred in the box
        # room the section leaves at each side, in the box frame, after the spin
        slack = gap - 0.5 * abs(math.sin(spin)) * max(inner_x, inner_y) - 0.008
        shift = rng.uniform(-1, 1, size=2) * max(slack, 0.0)
        xy = (R_local[:2, :2] @ centre) + shift
        local = np.array([xy[0], xy[1], setup.tip + floor_gap])
        poses.append((frame[:3, :3] @ local + frame[:3, 3], frame[:3, :3] @ R_local,
                      insertion + setup.tip + WAY_IN_MARGIN))
    return obstacles, poses


def cage_scene(setup: RobotSetup, rng) -> tuple[list[Obstacle], list[tuple]]:
    """The box on its side, its opening facing the robot (a cage entered horizontally)."""
    return box_scene(setup, rng, tilt=(1.2, np.pi / 2), height=(-0.2, 0.2))


SCENES: dict[str, Callable] = {"table": table_scene, "shelf": shelf_scene, "box": box_scene,
                               "cage": cage_scene}


# ----------------------------------------------------------------------------- output


def _quat_xyzw(R: np.ndarray) -> list[float]:
    q = pin.Quaternion(R)
    q.normalize()
    return [q.x, q.y, q.z, q.w]


def _rounded(values) -> list[float]:
    return [round(float(v), DECIMALS) + 0.0 for v in values]


def scene_yaml(setup: RobotSetup, name: str, obstacles: list[Obstacle]) -> dict:
    """A MoveIt PlanningScene as MotionBenchMaker writes it (robot state, ACM, objects)."""
    names = [*setup.joint_names, *setup.locked]
    positions = [*map(float, setup.start), *map(float, setup.locked.values())]
    links = list(setup.acm_links)
    acm = [[a != b and frozenset((a, b)) in setup.disabled for b in links] for a in links]
    objects = [{"id": o.id,
                "primitives": [{"type": o.kind, "dimensions": _rounded(o.dimensions)}],
                "primitive_poses": [{"position": _rounded(o.pose[:3, 3]),
                                     "orientation": _rounded(_quat_xyzw(o.pose[:3, :3]))}]}
               for o in obstacles]
    return {
        "name": name,
        "robot_model_name": setup.name,
        "robot_state": {
            "joint_state": {"name": names, "position": positions},
            "multi_dof_joint_state": {"joint_names": ["virtual_joint"],
                                      "transforms": [{"translation": [0, 0, 0], "rotation": [0, 0, 0, 1]}],
                                      "twist": [], "wrench": []},
        },
        "allowed_collision_matrix": {"entry_names": links, "entry_values": acm},
        "fixed_frame_transforms": [{"child_frame_id": "world",
                                    "transform": {"translation": [0, 0, 0], "rotation": [0, 0, 0, 1]}}],
        "world": {"collision_objects": objects},
    }


def request_yaml(setup: RobotSetup, goal: np.ndarray, time_limit: float) -> dict:
    """A MoveIt MotionPlanRequest: start state, joint goal, group, time budget (s)."""
    names = [*setup.joint_names, *setup.locked]
    positions = [*map(float, setup.start), *map(float, setup.locked.values())]
    return {
        "group_name": setup.group,
        "planner_id": "RRTConnect",
        "allowed_planning_time": float(time_limit),
        "num_planning_attempts": 1,
        "max_velocity_scaling_factor": 0,
        "max_acceleration_scaling_factor": 0,
        "workspace_parameters": {"header": {"frame_id": ""}, "min_corner": [-1, -1, -1],
                                 "max_corner": [1, 1, 1]},
        "start_state": {
            "joint_state": {"name": names, "position": positions},
            "multi_dof_joint_state": {"joint_names": ["virtual_joint"],
                                      "transforms": [{"translation": [0, 0, 0], "rotation": [0, 0, 0, 1]}],
                                      "twist": [], "wrench": []},
        },
        "goal_constraints": [{"joint_constraints": [
            {"joint_name": j, "position": float(v)} for j, v in zip(setup.joint_names, goal)]}],
    }


def _dump(data: dict, path: Path) -> None:
    path.write_text(yaml.safe_dump(data, default_flow_style=None, sort_keys=False, width=120))


# ------------------------------------------------------------------------- generation


@dataclass(frozen=True)
class Generated:
    """One kept problem: the scene and request written, and what it took (attempts: scenes
    drawn; straight: goals rejected because the straight joint-space line was free)."""

    scene: Path
    request: Path
    attempts: int
    straight: int


def way_in(checker: CollisionChecker, setup: RobotSetup, goal: np.ndarray, position: np.ndarray,
           rotation: np.ndarray, distance: float) -> bool:
    """True if the tool at the goal (its tcp at position, rotation) can be drawn straight
    back along its approach (the tcp's z) by `distance` m: every WAY_IN_STEP m an IK solution
    (from the step before's) within WAY_IN_JUMP rad of it, and every edge between them
    certified free; that motion backwards is a way into the goal."""
    steps = math.ceil(distance / WAY_IN_STEP)
    quat = np.array(_quat_xyzw(rotation))
    q = goal
    for k in range(1, steps + 1):
        back = position - rotation[:, 2] * min(k * WAY_IN_STEP, distance)
        nxt = descend(checker.robot, PoseGoal(setup.tcp, back, quat), q)
        if nxt is None or np.abs(nxt - q).max() > WAY_IN_JUMP or not checker.check_edge(q, nxt):
            return False
        q = nxt
    return True


def _goal(checker: CollisionChecker, setup: RobotSetup, position: np.ndarray,
          rotation: np.ndarray, way_in_m: float, ik_seed: int, goals: str) -> np.ndarray | None:
    """The goal state for the tool pose (tcp at position, rotation) under the --goals choice
    (see the module's docstring), or None."""
    first = goals == "first"
    goal_pose = PoseGoal(setup.tcp, position, np.array(_quat_xyzw(rotation)))
    try:
        solutions = solve_pose(checker, goal_pose, seed=ik_seed, restarts=IK_RESTARTS,
                               max_solutions=1 if first else GOAL_SOLUTIONS,
                               time_limit=IK_TIME_LIMIT)
    except InvalidGoal:
        return None
    if first or way_in_m <= 0:
        return solutions[0]
    for q in solutions:
        if way_in(checker, setup, q, position, rotation, way_in_m):
            return q
    return None


def generate_problem(setup: RobotSetup, family: str, number: int, seed: int, folder: Path,
                     time_limit: float, goals: str = "way_in") -> Generated:
    """Draw scenes for problem `number` (from 1) until one has a valid start, a valid IK goal
    inside (chosen as `goals` says: GOAL_CHOICES) and no free straight line between them;
    write sceneNNNN.yaml and requestNNNN.yaml."""
    if goals not in GOAL_CHOICES:
        raise ValueError(f"goals must be one of {GOAL_CHOICES}, not {goals!r}")
    rng = np.random.default_rng([seed, FAMILIES.index(family), number])
    scene_path, request_path = folder / f"scene{number:04d}.yaml", folder / f"request{number:04d}.yaml"
    straight = 0
    with tempfile.TemporaryDirectory() as tmp:
        trial = Path(tmp) / scene_path.name
        for attempt in range(1, MAX_ATTEMPTS + 1):
            obstacles, poses = SCENES[family](setup, rng)
            scene = scene_yaml(setup, f"{family}_{setup.name}_{number:04d}", obstacles)
            _dump(scene, trial)
            world = moveit_world(setup.urdf, setup.srdf, trial, group=setup.group,
                                 joint_values=setup.locked)
            checker = CollisionChecker(world)
            if not checker.is_valid(setup.start):
                continue
            for position, rotation, way_in_m in poses:
                ik_seed = int(rng.integers(1, 2**31 - 1))
                goal = _goal(checker, setup, position, rotation, way_in_m, ik_seed, goals)
                if goal is None:
                    continue
                if checker.check_edge(setup.start, goal):
                    straight += 1
                    continue
                _dump(scene, scene_path)
                _dump(request_yaml(setup, goal, time_limit), request_path)
                return Generated(scene_path, request_path, attempt, straight)
    raise SystemExit(f"{family} problem {number}: no valid problem in {MAX_ATTEMPTS} scenes")


def main(args=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    robot = parser.add_mutually_exclusive_group(required=True)
    robot.add_argument("--robot", help="a robot of bench/robots.py (built into --robots if missing)")
    robot.add_argument("--urdf", type=Path, help="any robot's URDF (with --srdf)")
    parser.add_argument("--srdf", type=Path, help="the SRDF of --urdf")
    parser.add_argument("--robots", type=Path, default=Path("/tmp/zenplan-robots"),
                        help="where bench/robots.py writes robots (default /tmp/zenplan-robots)")
    parser.add_argument("--group", default="arm", help="planning group (default arm)")
    parser.add_argument("--start-state", default="home", help="group state the problems start from")
    parser.add_argument("--tcp", help="tool frame (default: the group's chain tip)")
    parser.add_argument("--family", choices=FAMILIES, action="append",
                        help="problem family (repeatable; default: all)")
    parser.add_argument("--count", type=int, default=20, help="problems per family (default 20)")
    parser.add_argument("--first", type=int, default=1, help="number of the first problem (default 1)")
    parser.add_argument("--seed", type=int, default=1, help="seed (default 1)")
    parser.add_argument("--time-limit", type=float, default=10.0,
                        help="allowed_planning_time written into the requests, s (default 10)")
    parser.add_argument("--goals", choices=GOAL_CHOICES, default="way_in",
                        help="way_in (default): goals whose tool can be drawn straight out of "
                             "the opening; first: the first IK solution from random restarts, "
                             "no way in asked (the families before 2026-12-24 i)")
    parser.add_argument("--out", type=Path, required=True, help="folder for the FAMILY_ROBOT folders")
    args = parser.parse_args(args)

    if args.robot:
        urdf = args.robots / args.robot / f"{args.robot}.urdf"
        srdf = urdf.with_suffix(".srdf")
        if not (urdf.is_file() and srdf.is_file()):
            import robots  # bench/robots.py, beside this script

            print(f"building {args.robot} into {args.robots}", file=sys.stderr, flush=True)
            urdf, srdf = robots.build(args.robot, args.robots,
                                      log=lambda m: print(m, file=sys.stderr, flush=True))
    else:
        if args.srdf is None:
            parser.error("--urdf needs --srdf")
        urdf, srdf = args.urdf, args.srdf
    setup = robot_setup(urdf, srdf, args.group, args.start_state, args.tcp)
    print(f"{setup.name}: {len(setup.joint_names)} joints, tcp {setup.tcp}, reach {setup.reach:.2f} m, "
          f"tool {setup.length:.3f} m behind the tcp and {setup.tip:.3f} m beyond", file=sys.stderr)
    for family in args.family or FAMILIES:
        folder = args.out / f"{family}_{setup.name}"
        folder.mkdir(parents=True, exist_ok=True)
        progress = Progress(family, args.count)
        attempts = straight = 0
        for number in range(args.first, args.first + args.count):
            made = generate_problem(setup, family, number, args.seed, folder, args.time_limit,
                                    args.goals)
            attempts += made.attempts
            straight += made.straight
            progress.advance(f"{attempts} scenes drawn, {straight} goals with a free straight "
                             "line dropped")
        print(f"{family}: {args.count} problems in {folder}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
