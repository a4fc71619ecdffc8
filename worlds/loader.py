"""World files (TOML) and the built-in worlds.

A world file names a robot URDF (optional SRDF and planning group) with its base
pose and acceleration limits, obstacles of any shape with poses, attached
objects, named configurations, extra allowed collision pairs and a padding.
See README "World files" for the format.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path
from types import MappingProxyType

import numpy as np

from zenplan.errors import WorldFileError
from zenplan.worlds.builtin import resolve_world
from zenplan.worlds.files import FileCache, world_files
from zenplan.worlds.geometry import SHAPE_KEYS, number, pose_from, shape_from, vector
from zenplan.worlds.model import Attachment, Placed, World
from zenplan.worlds.payload import with_payload
from zenplan.worlds.srdf import load_srdf, named_states
from zenplan.worlds.urdf import load_robot

_TOP_KEYS = {"name", "description", "robot", "obstacles", "attached", "configurations", "padding"}
_ROBOT_KEYS = {"urdf", "srdf", "group", "base_xyz", "base_rpy", "base_quat_xyzw",
               "acceleration_limits", "allowed_collisions", "convex_meshes"}
_POSE_KEYS = {"xyz", "rpy", "quat_xyzw"}
_OBSTACLE_KEYS = {"name", *SHAPE_KEYS, *_POSE_KEYS}
_ATTACHED_KEYS = {"name", "link", "mass", "touch_links", *SHAPE_KEYS, *_POSE_KEYS}


# worlds loaded from world files, kept while none of their files is rewritten
_WORLDS = FileCache(32)


def load_world(name_or_path: str) -> World:
    """Load a world by built-in name or file path, kept for the process and read again once
    one of its files (the world file, URDF, SRDF, meshes) is rewritten."""
    path = resolve_world(name_or_path)
    return _WORLDS.get(str(path), lambda: _load_world_file(path), lambda w: w.files)


def _load_world_file(path: Path) -> World:
    try:
        text = path.read_text()
        data = tomllib.loads(text)
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as e:
        raise WorldFileError(f"{path}: cannot read world file: {e}") from None
    try:
        return _world(path, data)
    except WorldFileError as e:
        line = _line_of(text, e.message[len(f"{path}: "):]) if e.message.startswith(f"{path}: ") else None
        if line is None:
            raise
        raise WorldFileError(f"{e.message} (line {line})") from None


def _line_of(text: str, message: str) -> int | None:
    """Line number of the key a loader message starts with ("obstacles[2].radius must ...",
    "robot.base: unknown key"), searched inside its table; None when not found."""
    m = re.match(r"(?:(\w+)(?:\[(\d+)\])?\.)?(\w+)", message)
    if not m:
        return None
    table, index, key = m.group(1), int(m.group(2) or 0), m.group(3)
    lines = text.splitlines()
    start, seen = 0, -1
    if table:
        header = re.compile(rf"^\s*\[\[?\s*{re.escape(table)}\s*\]\]?\s*(#.*)?$")
        for n, line in enumerate(lines):
            if header.match(line):
                seen += 1
                if seen == index:
                    start = n + 1
                    break
        else:
            return None
    key_line = re.compile(rf"^\s*{re.escape(key)}\s*=")
    for n in range(start, len(lines)):
        if table and n > start and re.match(r"^\s*\[", lines[n]):
            return None
        if key_line.match(lines[n]):
            return n + 1
    return None


def _world(path: Path, data: dict) -> World:
    check_keys(data, _TOP_KEYS, f"{path}: ")
    robot_data = data.get("robot")
    if not isinstance(robot_data, dict) or "urdf" not in robot_data:
        raise WorldFileError(f"{path}: [robot] table with 'urdf' is required")
    where = f"{path}: robot."
    check_keys(robot_data, _ROBOT_KEYS, where)
    base = pose_from({"xyz": robot_data.get("base_xyz", [0, 0, 0]),
                      **({"quat_xyzw": robot_data["base_quat_xyzw"]} if "base_quat_xyzw" in robot_data
                         else {"rpy": robot_data.get("base_rpy", [0, 0, 0])})}, where)
    srdf_path = (path.parent / str(robot_data["srdf"])).resolve() if "srdf" in robot_data else None
    srdf = load_srdf(srdf_path) if srdf_path else None
    convex = robot_data.get("convex_meshes", False)
    if not isinstance(convex, bool):
        raise WorldFileError(f"{where}convex_meshes must be true or false")
    robot = load_robot((path.parent / str(robot_data["urdf"])).resolve(), base_pose=base,
                       acceleration_limit=robot_data.get("acceleration_limits"), srdf=srdf,
                       group=robot_data.get("group"), convex=convex)

    obstacles = []
    for i, o in enumerate(_tables(data, "obstacles", path)):
        where = f"{path}: obstacles[{i}]."
        check_keys(o, _OBSTACLE_KEYS, where)
        obstacles.append(Placed(name=str(o.get("name", f"obstacle{i}")),
                                shape=shape_from(o, where, path.parent), pose=pose_from(o, where)))
    names = [o.name for o in obstacles]
    if len(set(names)) != len(names):
        raise WorldFileError(f"{path}: obstacle names must be unique, got {names}")

    links = {g.link for g in robot.geometries} | {f.name for f in robot.model.frames}
    attachments = tuple(attachment_from(a, f"{path}: attached[{i}].", path.parent, links)
                        for i, a in enumerate(_tables(data, "attached", path)))

    configurations = {}
    for name in (data.get("configurations") or {}):
        q = np.asarray(vector(data["configurations"], name, robot.dof, f"{path}: configurations."))
        q.setflags(write=False)
        configurations[name] = q
    if srdf is not None:        # the SRDF's group states that set every planning joint
        for name, q in named_states(srdf, robot_data.get("group"), robot.joint_names).items():
            configurations.setdefault(name, q)

    allowed = set()
    for pair in robot_data.get("allowed_collisions", []):
        if not (isinstance(pair, list) and len(pair) == 2 and all(isinstance(p, str) for p in pair)):
            raise WorldFileError(f"{path}: robot.allowed_collisions entry {pair!r} must be two names "
                                 "(links, attached objects or obstacles)")
        allowed.add(frozenset(pair))
    padding = number(data, "padding", f"{path}: ", default=0.0)
    if padding < 0:
        raise WorldFileError(f"{path}: padding must be >= 0, got {padding}")
    return World(name=str(data.get("name", path.stem)), robot=with_payload(robot, attachments),
                 obstacles=tuple(obstacles),
                 configurations=MappingProxyType(configurations),
                 allowed_collisions=frozenset(allowed), attachments=attachments, padding=padding,
                 source=str(path),
                 files=world_files(path, robot, srdf_path,
                                   [*(o.shape for o in obstacles), *(a.shape for a in attachments)]))


def attachment_from(table: dict, where: str, base_dir: Path | None, links: set[str]) -> Attachment:
    """An attached object from its table: link, shape, pose in the link frame, mass, touch_links."""
    if not isinstance(table, dict):
        raise WorldFileError(f"{where.rstrip('.')} must be a table/object")
    check_keys(table, _ATTACHED_KEYS, where)
    link = table.get("link")
    if link not in links:
        raise WorldFileError(f"{where}link must name a robot link, got {link!r}")
    touch = table.get("touch_links", [])
    if not isinstance(touch, list) or not all(isinstance(t, str) for t in touch):
        raise WorldFileError(f"{where}touch_links must be a list of link names")
    mass = number(table, "mass", where, default=0.0)
    if mass < 0:
        raise WorldFileError(f"{where}mass must be >= 0, got {mass}")
    return Attachment(name=str(table.get("name", f"attached_{link}")), link=link,
                      shape=shape_from(table, where, base_dir), pose=pose_from(table, where),
                      touch_links=tuple(touch), mass=mass)


def check_keys(table: dict, known: set[str], where: str) -> None:
    for key in table:
        if key not in known:
            raise WorldFileError(f"{where}{key}: unknown key; known keys: "
                                 f"{', '.join(sorted(known))}")


def _tables(data: dict, key: str, path: Path) -> list[dict]:
    value = data.get(key, [])
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise WorldFileError(f"{path}: {key} must be an array of tables ([[{key}]])")
    return value
