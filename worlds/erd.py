"""Robots from the optional `example-robot-data` package, by name: `erd:panda`, `erd:ur5`, ...

The package ships URDF/SRDF files (and meshes) under its data prefix; install it with
`pip install 'zenplan[robots]'`.
"""

from __future__ import annotations

from importlib import metadata
from pathlib import Path

from zenplan.errors import UnknownWorld

# name -> (description folder, URDF, SRDF or None; paths within the folder)
ERD_ROBOTS = {
    "panda": ("panda_description", "urdf/panda.urdf", "srdf/panda.srdf"),
    "ur3": ("ur_description", "urdf/ur3_robot.urdf", None),
    "ur5": ("ur_description", "urdf/ur5_robot.urdf", "srdf/ur5.srdf"),
    "ur10": ("ur_description", "urdf/ur10_robot.urdf", None),
    "xarm7": ("xarm_description", "urdf/xarm7.urdf", "srdf/xarm7.srdf"),
    "z1": ("z1_description", "urdf/z1.urdf", "srdf/z1.srdf"),
    "so100": ("so_arm_description", "urdf/so100.urdf", None),
    "so101": ("so_arm_description", "urdf/so101.urdf", None),
}
PREFIX = "erd:"


def erd_paths(name: str) -> tuple[Path, Path | None]:
    """URDF and SRDF paths of an example-robot-data robot, e.g. erd_paths('ur5')."""
    if name not in ERD_ROBOTS:
        raise UnknownWorld(f"unknown example-robot-data robot {name!r}; known: "
                           f"{', '.join(PREFIX + n for n in ERD_ROBOTS)}", field="world")
    robots = erd_robots_dir(f"{PREFIX}{name}")
    folder, urdf, srdf = ERD_ROBOTS[name]
    return robots / folder / urdf, (robots / folder / srdf) if srdf else None


def erd_robots_dir(needed_by: str = "this") -> Path:
    """The installed example-robot-data `robots/` folder (one `<robot>_description/` folder
    per robot, which the package's `package://example-robot-data/robots/...` URIs name).

    Raises UnknownWorld naming `needed_by` when the package is not installed.
    """
    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError:
        raise UnknownWorld(f"{needed_by} needs the example-robot-data package: "
                           "pip install 'zenplan[robots]'", field="world") from None
    return Path(dist.locate_file("cmeel.prefix/share/example-robot-data/robots"))
