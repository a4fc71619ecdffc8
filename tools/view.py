"""3D playback of an answer: the robot's visual meshes (its collision geometry for links
without readable visuals) moving along the trajectory through the scene's obstacles, with the
end-effector trail. Built on viser (the `[viz]` extra), imported only where it is used.

`write_page` records the animation with viser's scene serializer, one recorded frame per
trajectory sample, and writes it with `StateSerializer.as_html`: viser's single-file client
build (its scripts, styles, icons and default environment map, inlined and compressed) with
the recording (meshes as float32/uint32 buffers, zstd-compressed, base64) injected as a
script. The page fetches nothing: it opens from disk, offline. viser's playback bar gives
play/pause, the time, a time slider and the speed. `serve_live` shows the same scene from a
viser server on localhost, with play/pause and a time slider in its panel.

The world comes from the request (`--request`), loaded by zenplan's own loaders; without one,
from the built-in world whose joint names and world hash match the response's (a response
names no world, only the hash of its sources).
"""

from __future__ import annotations

import contextlib
import html
import io
import threading
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from zenplan.errors import UsageError, ZenplanError
from zenplan.worlds.model import frame_id

if TYPE_CHECKING:
    from zenplan.worlds import World

# colours (RGB 0..255) and opacities of what the view draws
VISUAL_RGB = (205, 205, 215)          # a visual without a URDF material colour
COLLISION_RGB = (120, 165, 225)       # robot links drawn with their collision geometry
ATTACHED_RGB = (90, 200, 120)         # objects carried by the robot
OBSTACLE_RGB, OBSTACLE_OPACITY = (235, 150, 70), 0.75
PLANE_RGB, PLANE_OPACITY = (160, 160, 160), 0.35
PLANE_SIZE = 3.0                      # m, edge of the square that stands for a plane or halfspace
TRAIL_RGB, PATH_RGB = (220, 40, 120), (150, 150, 150)
TRAIL_PX, PATH_PX = 3.0, 1.5          # line widths, screen pixels
END_HOLD_S = 1.0                      # s the page holds the last sample before looping
ROBOT, TRAIL, PATH, OBSTACLES = "/robot", "/ee_trail", "/ee_path", "/obstacles"


def _viser():
    """The viser package; UsageError naming the optional extra when it is not installed."""
    try:
        import viser
    except ImportError:
        raise UsageError("zenplan view needs viser: pip install 'zenplan[viz]'") from None
    return viser


# ------------------------------------------------------------------------------ what to show

@dataclass(frozen=True, eq=False)
class Playback:
    """What a view shows: the world, the trajectory and the end-effector trail.

    t: (N,) s; q: (N, dof) rad in `world.robot.joint_names` order; ee_frame: the model frame
    the trail follows; ee_positions: (N, 3) m, that frame's origin in the world frame at each
    sample; title: names the answer (its id, else the world).
    """

    world: World
    t: np.ndarray
    q: np.ndarray
    ee_frame: str
    ee_positions: np.ndarray
    title: str


def playback_of(response: dict, request: dict | None = None) -> Playback:
    """The playback of a response carrying a trajectory (`tools.responses`), in the world of
    `request` (a request as JSON data) or, without one, in the built-in world the response
    matches. The trail follows the pose goal's frame when the request has one, else the end
    of the robot's chain (`chain_end`). UsageError when the world cannot be found or its
    joints are not the response's."""
    from zenplan.pipeline import load_problem
    from zenplan.planner import PoseGoal
    from zenplan.request import parse_request

    names = list(response["joint_names"])
    if request is None:
        request = _builtin_request(response)
    try:
        problem = load_problem(parse_request(request))
    except ZenplanError as e:
        raise UsageError(f"cannot load the request's world: {e.message}") from None
    world = problem.world
    if list(world.robot.joint_names) != names:
        raise UsageError(f"the response's joints ({', '.join(names)}) are not those of world "
                         f"{world.name} ({', '.join(world.robot.joint_names)}): give the "
                         f"request the response answers (--request)")
    frames = {f.name for f in world.robot.model.frames}
    goal = problem.goal
    ee = goal.frame if isinstance(goal, PoseGoal) and goal.frame in frames else \
        chain_end(world.robot.model)
    t = np.asarray(response["trajectory"]["t"], dtype=float)
    q = np.asarray(response["trajectory"]["q"], dtype=float).reshape(len(t), len(names))
    ee_positions = np.array([pose[:3, 3] for pose in frame_poses(world.robot.model, q, [ee])[ee]])
    return Playback(world=world, t=t, q=q, ee_frame=ee, ee_positions=ee_positions,
                    title=response.get("id") or world.name)


def _builtin_request(response: dict) -> dict:
    """A request rebuilt from a response alone: the built-in world with the response's joint
    names whose world hash is the response's `provenance.world_hash` (every answer that
    loaded its world has one), from the trajectory's first to its last sample. UsageError
    when none matches: only the request can say which world it was."""
    from zenplan.pipeline import load_problem, world_hash_of
    from zenplan.request import parse_request
    from zenplan.worlds import builtin_worlds, load_world

    names = list(response["joint_names"])
    q = response["trajectory"]["q"]
    wanted = (response.get("provenance") or {}).get("world_hash")
    candidates = [w for w in builtin_worlds() if list(load_world(w).robot.joint_names) == names]
    for world in candidates if wanted is not None else ():
        request = {"world": world, "start": q[0], "goal": q[-1]}
        parsed = parse_request(request)
        if world_hash_of(parsed, load_problem(parsed).world) == wanted:
            return request
    raise UsageError("the response does not name its world (only a hash of its sources), and "
                     "no built-in world matches its joints and hash: give the request it "
                     "answers with --request REQUEST.json")


def chain_end(model) -> str:
    """The end of a robot's kinematic chain: from the link the last joint moves, down the
    links fixed below it as long as the chain does not branch (a Panda's hand, below which
    the fingers branch; a bare arm's last link). A frame name of `model` (pinocchio; its
    BODY frames are the links)."""
    import pinocchio as pin

    frames = model.frames
    links = [i for i, f in enumerate(frames) if f.type == pin.FrameType.BODY]

    def parent_link(i: int) -> int | None:
        """The link frame above frame i (None at the root)."""
        j = frames[i].parentFrame
        while j != 0 and frames[j].type != pin.FrameType.BODY:
            j = frames[j].parentFrame
        return j if j != i and frames[j].type == pin.FrameType.BODY else None

    children = {i: [] for i in links}
    for i in links:
        if (p := parent_link(i)) is not None:
            children[p].append(i)
    last_joint = model.njoints - 1
    moved = [i for i in links if frames[i].parentJoint == last_joint]
    if not moved:
        return frames[links[-1]].name
    end = next(i for i in moved if parent_link(i) is None
               or frames[parent_link(i)].parentJoint != last_joint)
    while len(children[end]) == 1:
        end = children[end][0]
    return frames[end].name


def frame_poses(model, q: np.ndarray, names) -> dict[str, np.ndarray]:
    """{frame: (N, 4, 4)} world poses (m) of the named model frames at each row of q (N, dof)
    rad (pinocchio forward kinematics)."""
    import pinocchio as pin

    data = model.createData()
    ids = {name: frame_id(model, name) for name in names}
    out = {name: np.empty((len(q), 4, 4)) for name in names}
    for k, qk in enumerate(q):
        pin.framesForwardKinematics(model, data, qk)
        for name, fid in ids.items():
            out[name][k] = data.oMf[fid].homogeneous
    return out


# ------------------------------------------------------------------------------ geometry

@dataclass(frozen=True, eq=False)
class Part:
    """One mesh the view draws. vertices (V, 3) m and faces (F, 3) in the part's frame; pose:
    4x4 in its parent (a robot link's frame, or the world for obstacles); rgb 0..255;
    opacity in (0, 1]; link: the robot link it moves with ('' for the scene)."""

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    pose: np.ndarray
    rgb: tuple[int, int, int]
    opacity: float = 1.0
    link: str = ""
    double_sided: bool = False


def shape_mesh(shape) -> tuple[np.ndarray, np.ndarray]:
    """A zenplan Shape as a triangle mesh in its own frame: vertices (V, 3) m, faces (F, 3).
    Primitives as the checker sees them (cylinder, capsule and cone along local z, centred on
    the origin; a cone's apex at +length/2); a convex mesh as its hull; a plane or halfspace
    as a PLANE_SIZE square through normal * offset."""
    import trimesh

    kind = shape.kind
    if kind == "box":
        mesh = trimesh.creation.box(extents=shape.size)
    elif kind == "sphere":
        mesh = trimesh.creation.icosphere(subdivisions=3, radius=shape.radius)
    elif kind == "cylinder":
        mesh = trimesh.creation.cylinder(radius=shape.radius, height=shape.length, sections=32)
    elif kind == "capsule":
        mesh = trimesh.creation.capsule(height=shape.length, radius=shape.radius, count=[24, 24])
    elif kind == "cone":
        mesh = trimesh.creation.cone(radius=shape.radius, height=shape.length, sections=32)
        mesh.apply_translation([0.0, 0.0, -shape.length / 2])
    elif kind in ("plane", "halfspace"):
        return _square(np.asarray(shape.normal, dtype=float), float(shape.offset))
    elif kind == "mesh":
        mesh = trimesh.Trimesh(shape.vertices, shape.faces, process=False)
        if shape.convex:
            mesh = mesh.convex_hull
    else:
        raise ValueError(f"no mesh for shape kind {kind!r}")
    return np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int64)


def _square(normal: np.ndarray, offset: float) -> tuple[np.ndarray, np.ndarray]:
    """A PLANE_SIZE square in the plane normal . x = offset, centred at normal * offset."""
    n = normal / np.linalg.norm(normal)
    u = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    h = PLANE_SIZE / 2
    centre = n * offset
    vertices = np.array([centre + h * (a * u + b * v) for a, b in ((-1, -1), (1, -1), (1, 1),
                                                                  (-1, 1))])
    return vertices, np.array([[0, 1, 2], [0, 2, 3]])


def robot_parts(world) -> tuple[list[Part], dict[str, str]]:
    """The robot's meshes: each link's URDF visuals (`worlds.urdf.link_visuals`), its
    collision geometry for links with no visual or unreadable ones, and the attached objects;
    and {link: why it is drawn with collision geometry} for links that have visuals the
    view could not read."""
    from zenplan.worlds.urdf import link_visuals

    robot = world.robot
    links = {f.name for f in robot.model.frames}
    visuals, unreadable = link_visuals(Path(robot.source)) if robot.source else ((), {})
    visuals = [v for v in visuals if v.link in links]
    with_visuals = {v.link for v in visuals}
    parts = []
    for v in visuals:
        rgba = v.rgba or (*(c / 255 for c in VISUAL_RGB), 1.0)
        vertices, faces = shape_mesh(v.shape)
        parts.append(Part(v.name, vertices, faces, v.pose, tuple(round(255 * c) for c in rgba[:3]),
                          opacity=rgba[3] if rgba[3] > 0 else 1.0, link=v.link))
    for g in robot.geometries:
        if g.link not in with_visuals:
            vertices, faces = shape_mesh(g.shape)
            parts.append(Part(g.name, vertices, faces, g.pose, COLLISION_RGB, link=g.link))
    for a in world.attachments:
        vertices, faces = shape_mesh(a.shape)
        parts.append(Part(a.name, vertices, faces, a.pose, ATTACHED_RGB, link=a.link))
    return parts, {link: why for link, why in unreadable.items() if link in links}


def obstacle_parts(world) -> list[Part]:
    """The world's obstacles as meshes posed in the world frame."""
    parts = []
    for o in world.obstacles:
        vertices, faces = shape_mesh(o.shape)
        flat = o.shape.kind in ("plane", "halfspace")
        parts.append(Part(o.name, vertices, faces, o.pose,
                          PLANE_RGB if flat else OBSTACLE_RGB,
                          opacity=PLANE_OPACITY if flat else OBSTACLE_OPACITY, double_sided=flat))
    return parts


def _wxyz(pose: np.ndarray) -> np.ndarray:
    """The rotation of a 4x4 pose as a unit quaternion (w, x, y, z)."""
    import pinocchio as pin

    quat = pin.Quaternion(pose[:3, :3])
    quat.normalize()
    return np.array([quat.w, quat.x, quat.y, quat.z])


def _node(name: str) -> str:
    """A scene-tree name from a link or obstacle name ('/' separates levels in viser)."""
    return name.replace("/", "_") or "_"


# ------------------------------------------------------------------------------ the scene

class RobotScene:
    """The scene of a playback on a viser scene API: obstacles, the robot's parts under one
    frame per link (ROBOT/<link>), the whole end-effector path (faint), a grid under it all
    and the initial camera. `show(k)` poses the links at sample k; only links that move are
    sent."""

    def __init__(self, server, playback: Playback):
        self.server = server
        self.playback = playback
        scene = server.scene
        world = playback.world
        parts, self.collision_links = robot_parts(world)
        obstacles = obstacle_parts(world)
        self.links = sorted({p.link for p in parts})
        self.link_poses = frame_poses(world.robot.model, playback.q, self.links)
        self.mesh_count = len(parts)
        for p in obstacles:
            scene.add_mesh_simple(f"{OBSTACLES}/{_node(p.name)}", p.vertices, p.faces,
                                  color=p.rgb, opacity=p.opacity if p.opacity < 1 else None,
                                  side="double" if p.double_sided else "front",
                                  wxyz=_wxyz(p.pose), position=p.pose[:3, 3])
        self.frames = {}
        for link in self.links:
            pose = self.link_poses[link][0]
            self.frames[link] = scene.add_frame(f"{ROBOT}/{_node(link)}", show_axes=False,
                                                wxyz=_wxyz(pose), position=pose[:3, 3])
        for k, p in enumerate(parts):
            scene.add_mesh_simple(f"{ROBOT}/{_node(p.link)}/{k:03d}_{_node(p.name)}",
                                  p.vertices, p.faces, color=p.rgb,
                                  opacity=p.opacity if p.opacity < 1 else None,
                                  wxyz=_wxyz(p.pose), position=p.pose[:3, 3])
        ee = playback.ee_positions
        if len(ee) > 1:
            scene.add_line_segments(PATH, np.stack([ee[:-1], ee[1:]], axis=1), PATH_RGB,
                                    thickness=PATH_PX, thickness_units="screen")
        self._grid_and_camera(parts, obstacles)
        self.shown = {link: self.link_poses[link][0] for link in self.links}

    def _grid_and_camera(self, robot: list[Part], obstacles: list[Part]) -> None:
        """A grid at the lowest point of the robot (at the first sample) and the bounded
        obstacles, and the camera looking at their middle from +x, -y and above."""
        points = [self.playback.ee_positions]
        for p in robot:
            pose = self.link_poses[p.link][0] @ p.pose
            points.append(p.vertices @ pose[:3, :3].T + pose[:3, 3])
        for p in obstacles:
            if not p.double_sided:
                points.append(p.vertices @ p.pose[:3, :3].T + p.pose[:3, 3])
        points = np.concatenate(points)
        lo, hi = points.min(axis=0), points.max(axis=0)
        centre, extent = (lo + hi) / 2, max(float(np.max(hi - lo)), 0.5)
        self.server.scene.add_grid("/grid", width=2 * extent, height=2 * extent,
                                   position=(centre[0], centre[1], lo[2] - 1e-3),
                                   cell_size=0.1, section_size=0.5)
        camera = self.server.initial_camera
        camera.look_at = tuple(centre)
        camera.position = tuple(centre + extent * np.array([0.9, -1.1, 0.7]))

    def show(self, k: int) -> None:
        """Pose every moving link at sample k (0 <= k < N)."""
        for link, handle in self.frames.items():
            pose = self.link_poses[link][k]
            if np.array_equal(pose, self.shown[link]):
                continue
            handle.position = pose[:3, 3]
            handle.wxyz = _wxyz(pose)
            self.shown[link] = pose


def _server(host: str, port: int, title: str):
    """A viser server on host:port, without the banner viser prints to stdout."""
    viser = _viser()
    with contextlib.redirect_stdout(io.StringIO()):
        return viser.ViserServer(host=host, port=port, label=f"zenplan view: {title}",
                                 verbose=False)


def _stop(server) -> None:
    with contextlib.redirect_stdout(io.StringIO()):     # viser prints "Server stopped"
        server.stop()


def write_page(playback: Playback, out: Path) -> tuple[Path, RobotScene]:
    """Write the self-contained HTML page of a playback (see the module docstring): one
    recorded frame per trajectory sample, spaced by the trajectory's own time steps (s), each
    adding the trail segment ending at that sample (TRAIL/<k>; sample 0's has zero length),
    then END_HOLD_S on the last one. Returns the file and the scene (its parts, links)."""
    # viser records through a server: one on a free loopback port that nothing connects to
    server = _server("127.0.0.1", 0, playback.title)
    try:
        scene = RobotScene(server, playback)
        recording = server.get_scene_serializer()
        t, ee = playback.t, playback.ee_positions
        for k in range(len(t)):
            if k:
                recording.insert_sleep(max(float(t[k] - t[k - 1]), 0.0))
            scene.show(k)
            server.scene.add_line_segments(f"{TRAIL}/{k:06d}", ee[[max(k - 1, 0), k]][None],
                                           TRAIL_RGB, thickness=TRAIL_PX,
                                           thickness_units="screen")
        recording.insert_sleep(END_HOLD_S)
        title = f"<title>zenplan view: {html.escape(playback.title)}</title>"
        page = recording.as_html().replace("<title>Viser</title>", title, 1)
    finally:
        _stop(server)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(page, encoding="utf-8")
    return out, scene


def serve_live(playback: Playback, stop: threading.Event, *, host: str = "127.0.0.1",
               port: int = 8080, on_ready=None) -> None:
    """Serve the playback from a viser server on host:port (a taken port: the next free one)
    until `stop` is set: the scene of `write_page`, with the trail drawn up to the shown
    sample, and Play/Pause and a time slider (s) in the panel. on_ready(url, scene) is
    called once the server listens."""
    server = _server(host, port, playback.title)
    try:
        scene = RobotScene(server, playback)
        t, ee = playback.t, playback.ee_positions
        trail = server.scene.add_line_segments(TRAIL, np.zeros((1, 2, 3)), TRAIL_RGB,
                                               thickness=TRAIL_PX, thickness_units="screen")
        duration = float(t[-1] - t[0])
        step = float(np.median(np.diff(t))) if len(t) > 1 else 0.01   # timing.dt
        play = server.gui.add_button("Pause")
        slider = server.gui.add_slider("time [s]", min=0.0, max=max(duration, step),
                                       step=step, initial_value=0.0)
        state = {"playing": True, "k": -1, "clock": 0.0}   # clock: s into the loop
        lock = threading.Lock()

        def show_time(seconds: float) -> None:
            k = int(np.clip(np.searchsorted(t - t[0], seconds + 1e-9, side="right") - 1,
                            0, len(t) - 1))
            with lock:
                if k == state["k"]:
                    return
                state["k"] = k
                scene.show(k)
                trail.points = np.stack([ee[:k], ee[1:k + 1]], axis=1) if k else \
                    np.zeros((1, 2, 3))

        @play.on_click
        def _(_event) -> None:
            state["playing"] = not state["playing"]
            play.label = "Pause" if state["playing"] else "Play"

        @slider.on_update
        def _(event) -> None:
            if event.client is not None:          # moved by a person: pause there
                state["clock"] = slider.value
                state["playing"] = False
                play.label = "Play"
            show_time(slider.value)

        show_time(0.0)
        url = f"http://{host}:{server.get_port()}"
        if on_ready is not None:
            on_ready(url, scene)
        last = time.monotonic()
        while not stop.wait(1 / 30):
            now = time.monotonic()
            if state["playing"]:
                state["clock"] += now - last
                if state["clock"] > duration + END_HOLD_S:
                    state["clock"] = 0.0
                slider.value = min(state["clock"], duration)
            last = now
    finally:
        _stop(server)
