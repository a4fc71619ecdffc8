"""Poses and shapes from plain data (TOML tables, JSON objects, YAML maps), and meshes from files.

Errors name the file or request field and the key at fault: `where` is a prefix ending in
". " or "." (e.g. "world.toml: obstacles[2].") that messages continue with the key.
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np
import pinocchio as pin

from zenplan.errors import WorldFileError
from zenplan.worlds.files import stamp
from zenplan.worlds.model import SHAPE_KINDS, Shape

MESH_SUFFIXES = (".stl", ".obj", ".ply", ".glb", ".gltf", ".off", ".dae")


def pose_matrix(xyz, rpy=None, quat_xyzw=None) -> np.ndarray:
    """4x4 transform from a translation (m) and roll-pitch-yaw (rad) or a quaternion (x, y, z, w)."""
    T = np.eye(4)
    if quat_xyzw is not None:
        x, y, z, w = map(float, quat_xyzw)
        norm = math.sqrt(x * x + y * y + z * z + w * w)
        T[:3, :3] = pin.Quaternion(w / norm, x / norm, y / norm, z / norm).toRotationMatrix()
    elif rpy is not None:
        T[:3, :3] = pin.rpy.rpyToMatrix(*map(float, rpy))
    T[:3, 3] = np.asarray(xyz, dtype=float)
    return T


def number(table: dict, key: str, where: str, *, default=None, positive: bool = False) -> float:
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or (positive and not value > 0):
        kind = "a positive number" if positive else "a finite number"
        raise WorldFileError(f"{where}{key} must be {kind}, got {value!r}")
    return float(value)


def vector(table: dict, key: str, n: int, where: str, default=None) -> list[float]:
    value = table.get(key, default)
    if (not isinstance(value, (list, tuple)) or len(value) != n
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                       for v in value)):
        raise WorldFileError(f"{where}{key} must be a list of {n} finite numbers, got {value!r}")
    return [float(v) for v in value]


def pose_from(table: dict, where: str) -> np.ndarray:
    """Pose from `xyz` plus either `rpy` (rad) or `quat_xyzw`; both default to identity."""
    if "rpy" in table and "quat_xyzw" in table:
        raise WorldFileError(f"{where}rpy and {where}quat_xyzw: give one, not both")
    xyz = vector(table, "xyz", 3, where, [0.0, 0.0, 0.0])
    if "quat_xyzw" in table:
        quat = vector(table, "quat_xyzw", 4, where)
        if math.sqrt(sum(v * v for v in quat)) < 1e-9:
            raise WorldFileError(f"{where}quat_xyzw must not be zero")
        return pose_matrix(xyz, quat_xyzw=quat)
    return pose_matrix(xyz, rpy=vector(table, "rpy", 3, where, [0.0, 0.0, 0.0]))


SHAPE_KEYS = {"type", "size", "radius", "length", "normal", "offset", "mesh", "scale", "convex"}


def shape_from(table: dict, where: str, base_dir: Path | None) -> Shape:
    """A shape from its `type` and parameters (see README, World files)."""
    kind = table.get("type")
    if kind not in SHAPE_KINDS:
        raise WorldFileError(f"{where}type must be one of {', '.join(SHAPE_KINDS)}, got {kind!r}")
    if kind == "box":
        size = vector(table, "size", 3, where)
        if min(size) <= 0:
            raise WorldFileError(f"{where}size must be positive, got {size}")
        return Shape("box", size=tuple(size))
    if kind == "sphere":
        return Shape("sphere", radius=number(table, "radius", where, positive=True))
    if kind in ("cylinder", "capsule", "cone"):
        return Shape(kind, radius=number(table, "radius", where, positive=True),
                     length=number(table, "length", where, positive=True))
    if kind in ("halfspace", "plane"):
        normal = np.array(vector(table, "normal", 3, where, [0.0, 0.0, 1.0]))
        if np.linalg.norm(normal) < 1e-9:
            raise WorldFileError(f"{where}normal must not be zero")
        return Shape(kind, normal=tuple(normal / np.linalg.norm(normal)),
                     offset=number(table, "offset", where, default=0.0))
    mesh = table.get("mesh")
    if not isinstance(mesh, str) or not mesh:
        raise WorldFileError(f"{where}mesh must be a file path, got {mesh!r}")
    path = Path(mesh) if base_dir is None else base_dir / mesh
    scale = table.get("scale", 1.0)
    scale = [float(scale)] * 3 if isinstance(scale, (int, float)) and not isinstance(scale, bool) \
        else vector(table, "scale", 3, where)
    convex = table.get("convex", False)
    if not isinstance(convex, bool):
        raise WorldFileError(f"{where}convex must be true or false, got {convex!r}")
    return load_mesh(path, tuple(scale), convex, where)


def load_mesh(path: Path, scale=(1.0, 1.0, 1.0), convex: bool = False, where: str = "") -> Shape:
    """A triangle mesh (STL, OBJ, PLY, GLB, ...) as a mesh Shape, scale applied."""
    path = Path(path).resolve()
    stamped = stamp(path)
    if stamped is None:
        raise WorldFileError(f"{where}mesh file {path} not found")
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise WorldFileError(f"{where}mesh {path.name} is not a supported mesh format "
                             f"({', '.join(MESH_SUFFIXES)})")
    if not all(s > 0 and math.isfinite(s) for s in scale):
        raise WorldFileError(f"{where}scale must be positive, got {list(scale)}")
    vertices, faces = _read_mesh(str(path), stamped, where or str(path))
    vertices = vertices * np.asarray(scale)
    vertices.setflags(write=False)
    return Shape("mesh", vertices=vertices, faces=faces, convex=convex, source=str(path))


@lru_cache(maxsize=256)
def _read_mesh(path: str, _stamp: tuple[int, int], where: str):
    import trimesh

    try:
        mesh = trimesh.load(path, force="mesh", process=False)
    except Exception as e:  # noqa: BLE001 - trimesh raises many kinds on bad files
        raise WorldFileError(f"{where}mesh: cannot read {path}: {e}") from None
    vertices = np.asarray(mesh.vertices, dtype=float)
    faces = np.asarray(mesh.faces, dtype=np.int32)
    if len(vertices) == 0 or len(faces) == 0 or not np.isfinite(vertices).all():
        raise WorldFileError(f"{where}mesh {path} has no usable triangles")
    vertices.setflags(write=False)
    faces.setflags(write=False)
    return vertices, faces
