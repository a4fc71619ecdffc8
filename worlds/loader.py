"""World files (TOML) and the built-in worlds.

A world file names a robot URDF with its base pose and acceleration limits,
obstacles with poses, named configurations and extra allowed collision pairs.
See README "World files" for the format.
"""

from __future__ import annotations

import math
import tomllib
from functools import lru_cache
from pathlib import Path
from types import MappingProxyType

import numpy as np

from worlds.errors import UnknownWorld, WorldFileError
from worlds.model import SHAPE_KINDS, Placed, Shape, World
from worlds.urdf import load_robot, pose_matrix

DATA_DIR = Path(__file__).resolve().parent / "data"

_TOP_KEYS = {"name", "description", "robot", "obstacles", "configurations"}
_ROBOT_KEYS = {"urdf", "base_xyz", "base_rpy", "acceleration_limits", "allowed_collisions"}
_OBSTACLE_KEYS = {"name", "type", "size", "radius", "length", "xyz", "rpy"}


def builtin_worlds() -> list[str]:
    """Names of the worlds shipped in worlds/data."""
    return sorted(p.stem for p in DATA_DIR.glob("*.toml"))


def resolve_world(name_or_path: str) -> Path:
    """A built-in world name or a path to a .toml world file."""
    if name_or_path in builtin_worlds():
        return DATA_DIR / f"{name_or_path}.toml"
    path = Path(name_or_path)
    if path.suffix == ".toml" and path.is_file():
        return path.resolve()
    raise UnknownWorld(f"unknown world {name_or_path!r}; built-in worlds: "
                       f"{', '.join(builtin_worlds())}, or a path to a .toml world file",
                       field="world")


def load_world(name_or_path: str) -> World:
    """Load (and cache) a world by built-in name or file path."""
    path = resolve_world(name_or_path)
    return _load_world_file(str(path), path.stat().st_mtime_ns)


@lru_cache(maxsize=32)
def _load_world_file(path_str: str, _mtime_ns: int) -> World:
    path = Path(path_str)
    try:
        data = tomllib.loads(path.read_text())
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as e:
        raise WorldFileError(f"{path}: cannot read world file: {e}") from None
    _check_keys(data, _TOP_KEYS, path, "")
    robot_data = data.get("robot")
    if not isinstance(robot_data, dict) or "urdf" not in robot_data:
        raise WorldFileError(f"{path}: [robot] table with 'urdf' is required")
    _check_keys(robot_data, _ROBOT_KEYS, path, "robot.")
    base = pose_matrix(_vector(robot_data, "base_xyz", 3, path, "robot.", [0, 0, 0]),
                       _vector(robot_data, "base_rpy", 3, path, "robot.", [0, 0, 0]))
    urdf = (path.parent / str(robot_data["urdf"])).resolve()
    if "acceleration_limits" not in robot_data:
        raise WorldFileError(f"{path}: robot.acceleration_limits is required (rad/s^2 per joint)")
    robot = load_robot(urdf, base, robot_data["acceleration_limits"])

    obstacles = tuple(_obstacle(o, i, path) for i, o in enumerate(data.get("obstacles", [])))
    names = [o.name for o in obstacles]
    if len(set(names)) != len(names):
        raise WorldFileError(f"{path}: obstacle names must be unique, got {names}")

    configurations = {}
    for name, q in (data.get("configurations") or {}).items():
        q = np.asarray(_vector(data["configurations"], name, robot.dof, path, "configurations."))
        configurations[name] = q
        q.setflags(write=False)

    links = {g.link for g in robot.geometries}
    allowed = set()
    for pair in robot_data.get("allowed_collisions", []):
        if not (isinstance(pair, list) and len(pair) == 2 and set(pair) <= links):
            raise WorldFileError(f"{path}: robot.allowed_collisions entry {pair!r} must name two "
                                 f"links with collision geometry")
        allowed.add(frozenset(pair))
    return World(name=str(data.get("name", path.stem)), robot=robot, obstacles=obstacles,
                 configurations=MappingProxyType(configurations),
                 allowed_collisions=frozenset(allowed), source=str(path))


def _check_keys(table: dict, known: set[str], path: Path, prefix: str) -> None:
    for key in table:
        if key not in known:
            raise WorldFileError(f"{path}: unknown key {prefix}{key}; known keys: "
                                 f"{', '.join(sorted(known))}")


def _vector(table: dict, key: str, n: int, path: Path, prefix: str, default=None) -> list[float]:
    value = table.get(key, default)
    if (not isinstance(value, list) or len(value) != n
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                       for v in value)):
        raise WorldFileError(f"{path}: {prefix}{key} must be a list of {n} finite numbers, "
                             f"got {value!r}")
    return [float(v) for v in value]


def _positive(table: dict, key: str, path: Path, prefix: str) -> float:
    value = table.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0 \
            or not math.isfinite(value):
        raise WorldFileError(f"{path}: {prefix}{key} must be a positive number, got {value!r}")
    return float(value)


def _obstacle(data: dict, index: int, path: Path) -> Placed:
    prefix = f"obstacles[{index}]."
    if not isinstance(data, dict):
        raise WorldFileError(f"{path}: obstacles[{index}] must be a table")
    _check_keys(data, _OBSTACLE_KEYS, path, prefix)
    kind = data.get("type")
    if kind not in SHAPE_KINDS:
        raise WorldFileError(f"{path}: {prefix}type must be one of {', '.join(SHAPE_KINDS)}, "
                             f"got {kind!r}")
    if kind == "box":
        size = _vector(data, "size", 3, path, prefix)
        if min(size) <= 0:
            raise WorldFileError(f"{path}: {prefix}size must be positive, got {size}")
        shape = Shape("box", size=tuple(size))
    elif kind == "sphere":
        shape = Shape("sphere", radius=_positive(data, "radius", path, prefix))
    else:
        shape = Shape(kind, radius=_positive(data, "radius", path, prefix),
                      length=_positive(data, "length", path, prefix))
    pose = pose_matrix(_vector(data, "xyz", 3, path, prefix, [0, 0, 0]),
                       _vector(data, "rpy", 3, path, prefix, [0, 0, 0]))
    return Placed(name=str(data.get("name", f"obstacle{index}")), shape=shape, pose=pose)
