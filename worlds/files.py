"""The files a world is read from, and a cache of what is read from files that reads again
once one of them is rewritten.

A long-running server keeps the worlds it loaded. Its users edit the files: a URDF, an
SRDF, a mesh under an unchanged URDF, a world file or the URDF it names. Every cached
world and robot records the files it was read from, and a cache hit is taken only while
each of them has the (mtime_ns, size) it had when it was read.
"""

from __future__ import annotations

import os
import threading
from collections import OrderedDict
from collections.abc import Callable, Hashable, Iterable
from pathlib import Path
from typing import TypeVar

from zenplan.worlds.model import Robot, Shape

T = TypeVar("T")


def stamp(path: str | Path | None) -> tuple[int, int] | None:
    """(mtime_ns, size) of a file; None when there is none (or no path)."""
    if not path:
        return None
    try:
        stat = os.stat(path)
    except OSError:
        return None
    return stat.st_mtime_ns, stat.st_size


def robot_files(robot: Robot, srdf: str | Path | None = None) -> tuple[str, ...]:
    """The robot's URDF, its SRDF (when given) and the meshes of its collision geometry."""
    return world_files(None, robot, srdf)


def world_files(source: str | Path | None, robot: Robot, srdf: str | Path | None = None,
                shapes: Iterable[Shape] = ()) -> tuple[str, ...]:
    """Every file a world is read from, each once: its world file or scene (`source`), the
    robot's URDF and SRDF, and the meshes of the robot's geometry and of `shapes` (the
    obstacles' and attached objects')."""
    named = [str(f) for f in (source, robot.source, srdf) if f]
    meshes = [s.source for s in (*(g.shape for g in robot.geometries), *shapes)
              if s.kind == "mesh" and s.source]
    return tuple(dict.fromkeys([*named, *meshes]))


class FileCache:
    """Values read from files, by key, the least recently used dropped beyond `size`. A
    value is kept while every file it was read from (`files_of(value)`, taken when it is
    read) has the stamp it had then; a hit stats them again (microseconds a file). A file
    rewritten while it is being read may go unnoticed until its next rewrite.
    Thread-safe; two threads missing the same key at once may both read it."""

    def __init__(self, size: int):
        self.size = size
        self._items: OrderedDict[Hashable, tuple[object, tuple]] = OrderedDict()
        self._lock = threading.Lock()

    def get(self, key: Hashable, read: Callable[[], T],
            files_of: Callable[[T], Iterable[str]]) -> T:
        with self._lock:
            hit = self._items.get(key)
        if hit is not None:
            value, stamps = hit
            if all(stamp(f) == s for f, s in stamps):
                with self._lock:
                    if key in self._items:
                        self._items.move_to_end(key)
                return value
        value = read()
        stamps = tuple((f, stamp(f)) for f in files_of(value))
        with self._lock:
            self._items[key] = (value, stamps)
            self._items.move_to_end(key)
            while len(self._items) > self.size:
                self._items.popitem(last=False)
        return value
