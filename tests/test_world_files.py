"""The loaders' caches read a world again once any file it was read from is rewritten: the
world file, the URDF it names, a mesh under an unchanged URDF (a server keeps what it
loaded; its users edit these files between requests)."""

import os
from pathlib import Path

import numpy as np
import trimesh

from zenplan.worlds.loader import load_world
from zenplan.worlds.moveit import load_moveit_world

DATA = Path(__file__).resolve().parents[1] / "worlds" / "data"


def _touch_later(path: Path) -> None:
    """Move the file's mtime on, as a coarse clock may not between two writes."""
    stat = path.stat()
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns + 1_000_000))


def _mesh_arm(tmp_path: Path, size: float) -> Path:
    """planar2r.urdf with link2's capsule replaced by a box mesh of edge `size` (m)."""
    trimesh.creation.box(extents=[size] * 3).export(tmp_path / "hand.stl")
    urdf = (DATA / "planar2r.urdf").read_text().replace(
        '<geometry><capsule radius="0.05" length="1.0"/></geometry>\n    </collision>\n  </link>\n'
        '  <link name="tip"/>',
        '<geometry><mesh filename="hand.stl"/></geometry>\n    </collision>\n  </link>\n'
        '  <link name="tip"/>')
    assert "hand.stl" in urdf
    (tmp_path / "arm.urdf").write_text(urdf)
    return tmp_path / "arm.urdf"


def _mesh_extent(world) -> float:
    (mesh,) = [g.shape for g in world.robot.geometries if g.shape.kind == "mesh"]
    return round(float(np.ptp(mesh.vertices[:, 0])), 6)     # STL stores float32


def test_a_world_file_is_read_again_when_its_urdf_or_a_mesh_is_rewritten(tmp_path):
    urdf = _mesh_arm(tmp_path, 0.1)
    toml = tmp_path / "w.toml"
    toml.write_text((DATA / "planar2r_wall.toml").read_text().replace("planar2r.urdf", "arm.urdf"))
    first = load_world(str(toml))
    assert load_world(str(toml)) is first                       # kept while nothing changed
    assert set(first.files) == {str(toml), str(urdf), str(tmp_path / "hand.stl")}
    assert first.robot.effort_limit[1] == 40.0

    urdf.write_text(urdf.read_text().replace('effort="40.0"', 'effort="30.0"'))
    _touch_later(urdf)
    second = load_world(str(toml))
    assert second is not first and second.robot.effort_limit[1] == 30.0

    trimesh.creation.box(extents=[0.2] * 3).export(tmp_path / "hand.stl")
    _touch_later(tmp_path / "hand.stl")
    third = load_world(str(toml))
    assert _mesh_extent(second) == 0.1 and _mesh_extent(third) == 0.2


def test_a_moveit_world_is_read_again_when_a_mesh_of_its_urdf_is_rewritten(tmp_path):
    urdf = _mesh_arm(tmp_path, 0.1)
    first = load_moveit_world(urdf)
    assert load_moveit_world(urdf) is first
    trimesh.creation.box(extents=[0.3] * 3).export(tmp_path / "hand.stl")
    _touch_later(tmp_path / "hand.stl")
    again = load_moveit_world(urdf)
    assert _mesh_extent(first) == 0.1 and _mesh_extent(again) == 0.3


def test_the_world_hash_follows_every_file_the_world_was_read_from(tmp_path):
    """provenance.world_hash covers the meshes too: an answer planned before a mesh was
    rewritten does not claim the world of one planned after."""
    from zenplan.pipeline import load_problem, world_hash_of
    from zenplan.request import parse_request

    _mesh_arm(tmp_path, 0.1)
    toml = tmp_path / "w.toml"
    toml.write_text((DATA / "planar2r_wall.toml").read_text().replace("planar2r.urdf", "arm.urdf"))
    request = parse_request({"world": str(toml), "start": "start", "goal": "goal"})

    def current() -> str:
        return world_hash_of(request, load_problem(request).world)

    first = current()
    assert current() == first
    trimesh.creation.box(extents=[0.2] * 3).export(tmp_path / "hand.stl")
    _touch_later(tmp_path / "hand.stl")
    assert current() != first
