"""Side by side with a peer planner: zenplan's RRT-Connect against roboplan's, on the same
problems, starts, goals, time limit and seeds.

Usage: python bench/peers.py [--families DIR ...] [--urdf U --srdf S] [--problems 20]
       [--seeds 1] [--time-limit 5] [--check-states 20] [--json out.json]

Needs the `bench` extra (`pip install -e '.[bench]'`: roboplan, C++ on pinocchio and coal).
--families takes folders of MoveIt sceneNNNN/requestNNNN.yaml problems (default: the shared
MotionBenchMaker Panda families, with their URDF and SRDF); `bench/scenes.py` writes such
folders for the test robots of `bench/robots.py` (give their --urdf and --srdf).

Every problem is loaded once by zenplan (`zenplan.tools.problems`, `zenplan.pipeline`), and
its `World` is translated into a roboplan scene (`peer_scene`): the same URDF with zenplan's
own mesh triangles in place of the mesh files (roboplan's loader, coal's assimp MeshLoader,
assembles some files differently: `--roboplan-meshes own` uses it), the locked joints at
zenplan's values, the obstacles as coal primitives at their poses, and exactly the link
pairs zenplan's checker checks. Both checkers then judge the start, the goal,
`--check-states` random states within the joint limits and the states along roboplan's
paths (`Agreement`); a disagreement means the translation is wrong, or a state lies within
coal's tolerance of a contact (zenplan's clearance there is reported).

Each problem whose start and goal zenplan finds valid is planned once per seed 1..k by both:
zenplan's OMPL RRT-Connect (`zenplan.planner.plan`, the time of OMPL's solve alone, as
`bench/planners.py` reports it: no simplification, no re-validation) and roboplan's
RRT-Connect (`RRT.plan` with `rrt_connect`, its wall time from Python: tree set-up, solve and
path extraction; roboplan has no shortcutting inside `plan`). Both at their default
parameters but roboplan's `max_nodes`, raised so that the time limit, not the node budget,
ends a search. roboplan checks an edge at discrete states (`collision_check_step_size`
apart, default 0.05 rad); zenplan certifies whole edges; so every roboplan path is re-checked
with zenplan's checker: the paths it rejects are counted (in contact, or too close to one to
be certified), with the colliding states found along them.

Prints per family: problems, solved by each, median and p95 planning time of each (ms; an
unsolved run counts at the time limit) and the ratios zenplan / roboplan of both; stderr
shows progress and roboplan's errors.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import json
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from dataclasses import asdict, dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
import pinocchio as pin

from zenplan.collision import CollisionChecker
from zenplan.collision.shapes import grown, mesh_hull
from zenplan.errors import ZenplanError
from zenplan.pipeline import load_problem
from zenplan.planner import PoseGoal, plan
from zenplan.request import parse_request
from zenplan.tools.problems import load_problems
from zenplan.tools.progress import Progress
from zenplan.worlds import World
from zenplan.worlds.model import Robot, Shape, frame_id
from zenplan.worlds.urdf import resolve_mesh_path

ROOT = Path(__file__).resolve().parents[1]
MBM = ROOT.parent / "shared" / "mbm"
GROUP = "zenplan"                 # the roboplan group holding zenplan's planning joints
HALFSPACE_DEPTH = 50.0            # m: a halfspace becomes a box this deep and twice as wide
PLANE_THICKNESS = 1e-3            # m: a plane becomes a box this thin
MAX_NODES = 10**8                 # roboplan's node budget, far beyond any time limit
PATH_STEP = 0.005                 # rad: states along roboplan's paths both checkers judge
FINE_STEP = 0.0005                # rad: the states a rejected path's clearance is taken at
SHOWN = 10                        # disagreements printed per family
COLOUR = np.array([0.5, 0.5, 0.5, 1.0])


def _roboplan():
    """roboplan's core and rrt modules (the `bench` extra), imported where used."""
    try:
        from roboplan import core, rrt
    except ImportError as e:
        raise SystemExit(f"bench/peers.py needs roboplan: pip install -e '.[bench]' ({e})") from None
    return core, rrt


# -- the world as a roboplan scene ------------------------------------------------------------

@dataclass
class PeerScene:
    """A zenplan World translated into a roboplan Scene.

    joint_names: zenplan's planning joints, roboplan's group GROUP in the same order;
    reference: (nq,) the full roboplan configuration with the locked joints at zenplan's
    values (rad, m); base: (4, 4) pose of the URDF root in zenplan's world (obstacles are posed
    by inv(base) in roboplan, whose root is the world); notes: what the translation could only
    approximate.
    """

    scene: object
    joint_names: tuple[str, ...]
    reference: np.ndarray
    group_indices: np.ndarray
    base: np.ndarray
    notes: list[str] = field(default_factory=list)

    def full(self, q: np.ndarray) -> np.ndarray:
        """(nq,) roboplan configuration of zenplan's (dof,) rad `q`."""
        out = self.reference.copy()
        out[self.group_indices] = q
        return out

    def in_collision(self, q: np.ndarray) -> bool:
        """roboplan's answer for zenplan's (dof,) rad `q` (joint limits not included)."""
        return bool(self.scene.hasCollisions(self.full(q)))


@lru_cache(maxsize=8)
def _urdf_for_roboplan(robot: Robot, own_meshes: bool) -> str:
    """The robot's URDF XML for roboplan, without visuals. Mesh collision geometry: zenplan's
    own triangles (scale applied; the hull when zenplan takes it), written as STL files that
    live as long as this process, so that both check the same surfaces; with `own_meshes`,
    the URDF's files as zenplan's resolver finds them, read by roboplan's loader (coal's
    assimp MeshLoader) instead."""
    root = ET.parse(robot.source).getroot()
    urdf_dir = Path(robot.source).resolve().parent
    ours = {}
    for g in robot.geometries:
        ours.setdefault(g.link, []).append(g)
    folder = Path(_mesh_folder().name)
    for link in root.findall("link"):
        for visual in link.findall("visual"):
            link.remove(visual)
        for i, collision in enumerate(link.findall("collision")):
            mesh = collision.find("geometry/mesh")
            if mesh is None:
                continue
            if own_meshes:
                mesh.set("filename", str(resolve_mesh_path(mesh.get("filename", ""), urdf_dir).resolve()))
                continue
            shape = ours[link.get("name")][i].shape
            path = folder / f"{len(list(folder.iterdir()))}.stl"
            _trimesh(shape).export(path)
            mesh.set("filename", str(path))
            mesh.attrib.pop("scale", None)
    return ET.tostring(root, encoding="unicode")


@lru_cache(maxsize=1)
def _mesh_folder() -> tempfile.TemporaryDirectory:
    """Where this process writes meshes for roboplan (removed at exit)."""
    return tempfile.TemporaryDirectory(prefix="zenplan-peers-")


def _trimesh(shape: Shape):
    """A zenplan mesh shape as a trimesh (its convex hull when `shape.convex`)."""
    import trimesh
    if shape.convex:
        return mesh_hull(shape)
    return trimesh.Trimesh(shape.vertices, shape.faces, process=False)


def peer_scene(world: World, checker: CollisionChecker, *, own_meshes: bool = False) -> PeerScene:
    """roboplan's scene of `world`, checking what `checker` checks.

    Robot pairs: all disabled, then exactly `checker.checked_pairs` enabled (adjacent links,
    the SRDF's and the scene's allowed pairs and rigidly joined parts stay off, as in
    zenplan); obstacle/obstacle pairs off; robot/obstacle pairs the world allows off.
    Attached objects ride on their links. own_meshes: roboplan reads the URDF's mesh files
    itself (see `_urdf_for_roboplan`). Raises RuntimeError (roboplan's) or ValueError.
    """
    core, _ = _roboplan()
    robot = world.robot
    scene = core.Scene(world.name or "world", core.loadUrdfSceneDescriptionFromXml(
        _urdf_for_roboplan(robot, own_meshes)))
    scene.addGroup(GROUP, list(robot.joint_names))
    actuated = set(scene.getJointNames())
    reference = scene.getCurrentJointPositions().copy()
    locked = [name for name in robot.locked if name in actuated]
    if locked:
        reference[scene.getJointPositionIndices(locked)] = [robot.locked[n] for n in locked]
    scene.setJointPositions(reference)
    group_indices = np.asarray(scene.getJointPositionIndices(list(robot.joint_names)))

    # zenplan folds a base pose into its model; roboplan's URDF root sits at the world origin
    link = robot.geometries[0].link if robot.geometries else robot.model.frames[1].name
    data = robot.model.createData()
    q_mid = (robot.lower + robot.upper) / 2
    pin.framesForwardKinematics(robot.model, data, q_mid)
    ours = data.oMf[frame_id(robot.model, link)].homogeneous
    full_mid = reference.copy()
    full_mid[group_indices] = q_mid
    base = ours @ np.linalg.inv(np.asarray(scene.forwardKinematics(full_mid, link)))
    peer = PeerScene(scene, robot.joint_names, reference, group_indices, base)

    names_of: dict[str, list[str]] = {}   # zenplan name -> roboplan geometry names
    with tempfile.TemporaryDirectory(prefix="zenplan-peers-") as tmp:
        for a in world.attachments:
            names_of[a.name] = _add_shape(peer, f"attached:{a.name}", a.link, a.shape, a.pose,
                                          0.0, Path(tmp))
        inv_base = np.linalg.inv(base)
        for k, o in enumerate(world.obstacles):
            names_of.setdefault(o.name, []).extend(_add_shape(
                peer, f"obstacle{k}:{o.name}", "universe", o.shape, inv_base @ o.pose,
                world.padding, Path(tmp)))

    links = sorted({g.link for g in robot.geometries})
    robot_bodies = links + [n for a in world.attachments for n in names_of[a.name]]
    body_names = {b.name: names_of.get(b.name, [b.name]) for b in checker.bodies}
    off = [(a, b) for i, a in enumerate(robot_bodies) for b in robot_bodies[i + 1:]]
    obstacles = [n for o in world.obstacles for n in names_of[o.name]]
    off += [(a, b) for i, a in enumerate(obstacles) for b in obstacles[i + 1:]]
    for a, b in (tuple(p) for p in world.allowed_collisions if len(p) == 2):
        if a in names_of or b in names_of:      # a robot/obstacle pair the world allows
            off += [(x, y) for x in names_of.get(a, [a]) for y in names_of.get(b, [b])]
    for a in world.attachments:
        off += [(x, t) for x in names_of[a.name] for t in (a.link, *a.touch_links)]
    on = [(x, y) for i, j in checker.checked_pairs
          for x in body_names[checker.bodies[i].name] for y in body_names[checker.bodies[j].name]]
    if off:
        scene.setCollisions(off, False)
    if on:
        scene.setCollisions(on, True)
    return peer


def _add_shape(peer: PeerScene, name: str, frame: str, shape: Shape, pose: np.ndarray,
               padding: float, tmp: Path) -> list[str]:
    """Add one zenplan shape (padded as zenplan pads it) at pose (4, 4) in `frame`; the names
    of the roboplan geometries it became."""
    core, _ = _roboplan()
    scene = peer.scene
    shape = grown(shape, padding)
    if padding > 0 and shape.kind in ("mesh", "plane"):
        peer.notes.append(f"{name}: padding {padding} m not applied to a {shape.kind}")
    kind = shape.kind
    if kind == "box":
        scene.addBoxGeometry(name, frame, core.Box(*shape.size), pose, COLOUR)   # full edges
    elif kind == "sphere":
        scene.addSphereGeometry(name, frame, core.Sphere(shape.radius), pose, COLOUR)
    elif kind == "cylinder":
        scene.addCylinderGeometry(name, frame, core.Cylinder(shape.radius, shape.length), pose,
                                  COLOUR)
    elif kind == "capsule":       # exactly: a cylinder and a sphere at each end
        scene.addCylinderGeometry(name, frame, core.Cylinder(shape.radius, shape.length), pose,
                                  COLOUR)
        for end, z in (("top", shape.length / 2), ("bottom", -shape.length / 2)):
            scene.addSphereGeometry(f"{name}#{end}", frame, core.Sphere(shape.radius),
                                    pose @ _translation(0.0, 0.0, z), COLOUR)
        return [name, f"{name}#top", f"{name}#bottom"]
    elif kind in ("halfspace", "plane"):
        depth = HALFSPACE_DEPTH if kind == "halfspace" else PLANE_THICKNESS
        n = np.asarray(shape.normal, dtype=float)
        n = n / np.linalg.norm(n)
        frame_pose = np.eye(4)
        frame_pose[:3, :3] = _frame_with_z(n)
        # the box's +z face on the plane (halfspace: n . x <= offset), centred on it
        frame_pose[:3, 3] = n * (shape.offset - (depth / 2 if kind == "halfspace" else 0.0))
        scene.addBoxGeometry(name, frame, core.Box(2 * HALFSPACE_DEPTH, 2 * HALFSPACE_DEPTH, depth),
                             pose @ frame_pose, COLOUR)
        peer.notes.append(f"{name}: {kind} as a {2 * HALFSPACE_DEPTH:g} m wide box")
    elif kind in ("mesh", "cone"):
        scene.addMeshGeometry(name, frame, core.Mesh(_mesh_file(shape, tmp, name, peer)),
                              pose, COLOUR)
    else:
        raise ValueError(f"{name}: no roboplan geometry for shape kind {kind!r}")
    return [name]


def _mesh_file(shape: Shape, tmp: Path, name: str, peer: PeerScene) -> Path:
    """An STL of a mesh shape (scale applied; its hull when `convex`) or of a cone, for coal's
    loader, which reads it while the geometry is added."""
    import trimesh
    if shape.kind == "cone":      # FCL's cone: base at z = -length/2, apex at +length/2
        mesh = trimesh.creation.cone(shape.radius, shape.length, sections=64)
        mesh.apply_translation((0.0, 0.0, -shape.length / 2))
        peer.notes.append(f"{name}: cone as a 64-sided mesh")
    else:
        mesh = _trimesh(shape)
        if shape.convex:
            peer.notes.append(f"{name}: convex hull as a triangle surface (coal BVH)")
    path = tmp / f"mesh{len(list(tmp.iterdir()))}.stl"
    mesh.export(path)
    return path


def _translation(x: float, y: float, z: float) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, 3] = (x, y, z)
    return pose


def _frame_with_z(n: np.ndarray) -> np.ndarray:
    """A rotation (3, 3) whose z axis is the unit vector n."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, n)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(n, x), n])


# -- is the translation faithful? -------------------------------------------------------------

@dataclass(frozen=True)
class Disagreement:
    """A state the two checkers judge differently: which state (q: rad), each answer,
    zenplan's clearance there (m; <= 0 in contact: a contact within coal's tolerance is near
    0) and the pair it is between."""

    problem: str
    state: str
    zenplan_valid: bool
    roboplan_valid: bool
    clearance: float
    pair: str
    q: tuple[float, ...] = ()


@dataclass
class Agreement:
    """Both checkers' answers on the states of one family: how many were compared and how
    many each found free, the disagreements, and the largest link-frame position difference
    (m) between zenplan's and roboplan's forward kinematics."""

    compared: int = 0
    zenplan_free: int = 0
    roboplan_free: int = 0
    disagreements: list[Disagreement] = field(default_factory=list)
    fk_error_m: float = 0.0

    def judge(self, problem: str, label: str, checker: CollisionChecker, peer: PeerScene,
              q: np.ndarray) -> tuple[bool, bool]:
        """(zenplan valid, roboplan free) at q (dof,) rad, recorded."""
        ours, theirs = checker.is_valid(q), not peer.in_collision(q)
        self.compared += 1
        self.zenplan_free += ours
        self.roboplan_free += theirs
        if ours != theirs:
            near = checker.clearance(q)
            self.disagreements.append(Disagreement(problem, label, ours, theirs,
                                                   float(near.distance),
                                                   f"{near.first} - {near.second}",
                                                   tuple(float(v) for v in q)))
        return ours, theirs

    def frames(self, checker: CollisionChecker, peer: PeerScene, q: np.ndarray) -> None:
        """Compare every link frame's position at q (dof,) rad: a wrong base pose, joint order
        or locked value shows here."""
        robot = checker.robot
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, q)
        full = peer.full(q)
        for link in sorted({g.link for g in robot.geometries}):
            ours = data.oMf[frame_id(robot.model, link)].homogeneous
            theirs = peer.base @ np.asarray(peer.scene.forwardKinematics(full, link))
            self.fk_error_m = max(self.fk_error_m, float(np.abs(ours[:3, 3] - theirs[:3, 3]).max()))


def check_translation(problem: str, checker: CollisionChecker, peer: PeerScene,
                      start: np.ndarray, goal: np.ndarray, rng: np.random.Generator, count: int,
                      into: Agreement) -> None:
    """Both checkers on the start, the goal and `count` uniform random states within
    zenplan's joint limits; link frames compared at the random states."""
    robot = checker.robot
    into.judge(problem, "start", checker, peer, start)
    into.judge(problem, "goal", checker, peer, goal)
    for k in range(count):
        q = rng.uniform(robot.lower, robot.upper)
        into.judge(problem, f"random{k}", checker, peer, q)
        into.frames(checker, peer, q)


def densified(path: np.ndarray, step: float) -> np.ndarray:
    """(M, dof) states along a (N, dof) rad path, at most `step` rad apart (max norm) on
    every edge, the waypoints included."""
    states = [path[:1]]
    for a, b in itertools.pairwise(path):
        n = max(1, int(np.ceil(np.abs(b - a).max() / step)))
        states.append(a + (b - a) * (np.arange(1, n + 1) / n)[:, None])
    return np.concatenate(states)


# -- the two planners --------------------------------------------------------------------------

@dataclass(frozen=True)
class Run:
    """One planner on one problem and seed: solved, ms (the planner's own time; the time limit
    when unsolved), and the error when unsolved. roboplan's paths: rejected when zenplan's
    certified edge check rejects it; colliding_states: states along it (PATH_STEP apart) in
    collision for zenplan, of which roboplan_sees roboplan's own checker finds in collision
    too (its edge check stepped over them); closest_mm: for a rejected path, zenplan's smallest
    clearance along it (states FINE_STEP apart; <= 0: in contact)."""

    planner: str
    problem: str
    seed: int
    solved: bool
    ms: float
    error: str = ""
    rejected: bool = False
    colliding_states: int = 0
    roboplan_sees: int = 0
    closest_mm: float | None = None


def zenplan_run(problem: str, checker: CollisionChecker, start, goal, options, seed: int) -> Run:
    """zenplan's planner on one problem: OMPL's solve time, as bench/planners.py reports it."""
    try:
        result = plan(checker, start, goal, dataclasses.replace(options, seed=seed))
    except ZenplanError as e:
        return Run("zenplan", problem, seed, False, options.time_limit * 1e3, e.message)
    return Run("zenplan", problem, seed, True, result.planning_time * 1e3)


def roboplan_run(problem: str, peer: PeerScene | None, checker: CollisionChecker, start, goal,
                 time_limit: float, seed: int, params: dict,
                 agreement: Agreement) -> Run:
    """roboplan's RRT-Connect on one problem: the wall time of `RRT.plan`. Afterwards, untimed,
    its path is re-checked by zenplan's checker (edges certified), and both checkers judge
    the states along it (PATH_STEP apart; recorded in `agreement`)."""
    if peer is None:
        return Run("roboplan", problem, seed, False, time_limit * 1e3, "no scene")
    core, rrt = _roboplan()
    options = rrt.RRTOptions(group_name=GROUP, max_nodes=MAX_NODES, max_planning_time=time_limit,
                             rrt_connect=True, **params)
    planner = rrt.RRT(peer.scene, options)
    planner.setRngSeed(seed)
    names = list(peer.joint_names)
    t0 = time.perf_counter()
    try:
        path = planner.plan(core.JointConfiguration(names, start), core.JointConfiguration(names, goal))
    except RuntimeError as e:       # roboplan's errors: timeout, start or goal in collision
        return Run("roboplan", problem, seed, False, time_limit * 1e3, str(e))
    ms = (time.perf_counter() - t0) * 1e3
    order = [list(path.joint_names).index(n) for n in names]
    waypoints = np.array([np.asarray(p)[order] for p in path.positions])
    colliding = seen = 0
    for q in densified(waypoints, PATH_STEP):
        ours, theirs = agreement.judge(problem, f"roboplan path seed {seed}", checker, peer, q)
        colliding += not ours
        seen += not ours and not theirs
    rejected = not checker.check_path(waypoints)
    closest = None
    if rejected:
        states = densified(waypoints, FINE_STEP)
        closest = 1e3 * min(checker.clearance(q).distance for q in states)
    return Run("roboplan", problem, seed, True, ms, rejected=rejected, colliding_states=colliding,
               roboplan_sees=seen, closest_mm=closest)


# -- the benchmark -----------------------------------------------------------------------------

@dataclass
class Family:
    """What one family measured: problems (start and goal valid under zenplan), runs,
    translation check counts."""

    name: str
    problems: int = 0
    skipped: list[str] = field(default_factory=list)
    runs: list[Run] = field(default_factory=list)
    agreement: Agreement = field(default_factory=Agreement)
    notes: list[str] = field(default_factory=list)

    def row(self) -> dict:
        """solved counts, median and p95 ms per planner and the zenplan / roboplan ratios."""
        out = {"family": self.name, "problems": self.problems}
        for who in ("zenplan", "roboplan"):
            runs = [r for r in self.runs if r.planner == who]
            ms = [r.ms for r in runs] or [np.nan]
            out[f"{who}_runs"] = len(runs)
            out[f"{who}_solved"] = sum(r.solved for r in runs)
            out[f"{who}_median_ms"], out[f"{who}_p95_ms"] = (float(v) for v in np.percentile(ms, [50, 95]))
        out["roboplan_paths_rejected"] = sum(r.rejected for r in self.runs)
        out["roboplan_paths_through_collision"] = sum(r.colliding_states > 0 for r in self.runs)
        out["ratio_median"] = out["zenplan_median_ms"] / out["roboplan_median_ms"]
        out["ratio_p95"] = out["zenplan_p95_ms"] / out["roboplan_p95_ms"]
        return out


def measure(folder: Path, urdf: Path, srdf: Path | None, args) -> Family:
    """Load the first args.problems of a folder, check each translation, plan each seed."""
    family = Family(folder.name)
    problems = load_problems([str(folder)], urdf=str(urdf), srdf=None if srdf is None else str(srdf))
    problems = problems[: args.problems]
    progress = Progress(f"peers {folder.name}", len(problems))
    rng = np.random.default_rng(args.check_seed)
    planner_block = {"type": "rrtconnect", "attempts": 1, "time_limit": args.time_limit,
                     "simplify": False}
    params = {"collision_check_step_size": args.roboplan_step} if args.roboplan_step else {}
    for p in problems:
        try:
            loaded = load_problem(parse_request({**p.request, "planner": planner_block}))
        except ZenplanError as e:
            family.skipped.append(f"{p.id}: {e.message}")
            progress.advance(f"{p.id} not loaded")
            continue
        if isinstance(loaded.goal, PoseGoal):
            family.skipped.append(f"{p.id}: pose goal (this benchmark takes joint goals)")
            progress.advance(f"{p.id} pose goal")
            continue
        checker = CollisionChecker(loaded.world, resolution=loaded.request.planner.resolution)
        start, goal = loaded.start, loaded.goal
        if not (checker.is_valid(start) and checker.is_valid(goal)):
            family.skipped.append(f"{p.id}: start or goal invalid under zenplan")
            progress.advance(f"{p.id} invalid")
            continue
        family.problems += 1
        try:
            peer = peer_scene(loaded.world, checker, own_meshes=args.roboplan_meshes == "own")
        except (RuntimeError, ValueError) as e:
            peer = None
            family.notes.append(f"{p.id}: roboplan scene failed: {e}")
            print(f"{p.id}: roboplan scene failed: {e}", file=sys.stderr)
        if peer is not None:
            family.notes += [f"{p.id}: {n}" for n in peer.notes]
            check_translation(p.id, checker, peer, start, goal, rng, args.check_states,
                              family.agreement)
        for seed in range(1, args.seeds + 1):
            family.runs.append(zenplan_run(p.id, checker, start, goal, loaded.request.planner, seed))
            run = roboplan_run(p.id, peer, checker, start, goal, args.time_limit, seed, params,
                               family.agreement)
            family.runs.append(run)
            if not run.solved:
                print(f"{p.id} seed {seed}: roboplan: {run.error}", file=sys.stderr)
        progress.advance(p.id)
    return family


def table(families: list[Family]) -> str:
    head = ["family", "problems", "zenplan solved", "roboplan solved", "zenplan ms median",
            "zenplan ms p95", "roboplan ms median", "roboplan ms p95", "ratio median",
            "ratio p95", "roboplan paths rejected"]
    lines = ["| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    for f in families:
        r = f.row()
        lines.append(
            f"| {f.name} | {r['problems']} | {r['zenplan_solved']}/{r['zenplan_runs']} | "
            f"{r['roboplan_solved']}/{r['roboplan_runs']} | {r['zenplan_median_ms']:.1f} | "
            f"{r['zenplan_p95_ms']:.1f} | {r['roboplan_median_ms']:.1f} | {r['roboplan_p95_ms']:.1f} | "
            f"{r['ratio_median']:.2f} | {r['ratio_p95']:.2f} | {r['roboplan_paths_rejected']} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--families", type=Path, nargs="+",
                        help="folders of MoveIt problems (default: the MotionBenchMaker Panda "
                             "families in ../shared/mbm/problems)")
    parser.add_argument("--urdf", type=Path, help="robot of --families (default: the MBM Panda)")
    parser.add_argument("--srdf", type=Path, help="its SRDF")
    parser.add_argument("--problems", type=int, default=20, help="problems per family (default 20)")
    parser.add_argument("--seeds", type=int, default=1, help="seeds 1..k per problem (default 1)")
    parser.add_argument("--time-limit", type=float, default=5.0, help="s per run (default 5)")
    parser.add_argument("--check-states", type=int, default=20,
                        help="random states per problem both checkers judge (default 20)")
    parser.add_argument("--check-seed", type=int, default=0, help="seed of those states")
    parser.add_argument("--roboplan-step", type=float,
                        help="roboplan's collision_check_step_size (rad; default its own, 0.05)")
    parser.add_argument("--roboplan-meshes", choices=("zenplan", "own"), default="zenplan",
                        help="robot meshes roboplan checks: the triangles zenplan loaded "
                             "(default) or the URDF's files read by roboplan's own loader")
    parser.add_argument("--json", type=Path, help="write rows, runs and disagreements here")
    args = parser.parse_args(argv)
    _roboplan()
    folders = args.families or sorted(p for p in (MBM / "problems").iterdir() if p.is_dir())
    urdf = args.urdf or MBM / "panda" / "panda.urdf"
    srdf = args.srdf if args.urdf else (args.srdf or MBM / "panda" / "panda.srdf")
    families = []
    for folder in folders:
        families.append(measure(folder, urdf, srdf, args))
    print(f"RRT-Connect, {args.problems} problems per family, seeds 1..{args.seeds}, time limit "
          f"{args.time_limit} s; ms: the planner's own time, an unsolved run counted at the limit")
    print(table(families))
    for f in families:
        a = f.agreement
        r = f.row()
        print(f"{f.name}: translation check: {len(a.disagreements)} disagreements in {a.compared} "
              f"states (start, goal, {args.check_states} random per problem, roboplan's paths every "
              f"{PATH_STEP} rad; free: zenplan {a.zenplan_free}, roboplan {a.roboplan_free}), "
              f"link frames within {a.fk_error_m:.1e} m; roboplan paths through collision "
              f"{r['roboplan_paths_through_collision']}, rejected by zenplan's edge check "
              f"{r['roboplan_paths_rejected']}; {len(f.skipped)} problems skipped")
        for d in a.disagreements[:SHOWN]:
            print(f"  {d.problem} {d.state}: zenplan {'valid' if d.zenplan_valid else 'colliding'}, "
                  f"roboplan {'free' if d.roboplan_valid else 'colliding'}, "
                  f"zenplan clearance {d.clearance * 1e3:.2f} mm ({d.pair})")
        if len(a.disagreements) > SHOWN:
            print(f"  ... {len(a.disagreements) - SHOWN} more (--json lists them)")
        for run in f.runs:
            if run.rejected:
                print(f"  {run.problem} seed {run.seed}: roboplan's path has {run.colliding_states} "
                      f"colliding states {PATH_STEP} rad apart ({run.roboplan_sees} of them "
                      f"colliding for roboplan's checker too); zenplan's smallest clearance on "
                      f"it {run.closest_mm:.2f} mm ({FINE_STEP} rad steps)")
        for note in sorted(set(f.notes)) + f.skipped:
            print(f"  note: {note}")
    if args.json is not None:
        args.json.write_text(json.dumps({
            "settings": {**{k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()
                            if k != "families"}, "families": [str(f) for f in folders]},
            "families": [{**f.row(), "skipped": f.skipped, "notes": f.notes,
                          "states_compared": f.agreement.compared,
                          "states_free": {"zenplan": f.agreement.zenplan_free,
                                          "roboplan": f.agreement.roboplan_free},
                          "fk_error_m": f.agreement.fk_error_m,
                          "disagreements": [asdict(d) for d in f.agreement.disagreements],
                          "runs": [asdict(r) for r in f.runs]} for f in families]}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
