"""What it takes to reproduce a result: software versions and a hash of the world's sources."""

from __future__ import annotations

import hashlib
import importlib.metadata
import os
import stat
from collections.abc import Iterable
from functools import lru_cache
from pathlib import Path

_PACKAGES = {"zenplan": "zenplan", "ompl": "ompl", "fcl": "python-fcl", "pinocchio": "pin",
             "toppra": "toppra", "ruckig": "ruckig", "zenoh": "eclipse-zenoh"}


@lru_cache(maxsize=1)
def versions() -> dict[str, str]:
    """Installed versions of zenplan and the components whose answers it depends on."""
    out = {}
    for name, dist in _PACKAGES.items():
        try:
            out[name] = importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "unknown"
    return out


def world_hash(files: Iterable[str | Path], extra: str = "") -> str:
    """sha256 (first 16 hex digits) over the bytes of the world's source files (world file,
    URDF, SRDF, scene, request; each once, in sorted order, those that are not regular
    files left out) and `extra` text (attached objects, group). One stat a file: a file's
    digest is read again only once its modification time changes."""
    digest = hashlib.sha256(extra.encode())
    for path in sorted({os.path.normpath(os.fspath(f)) for f in files}):
        try:
            status = os.stat(path)
        except OSError:
            continue
        if stat.S_ISREG(status.st_mode):
            digest.update(os.path.basename(path).encode())
            digest.update(_file_digest(path, status.st_mtime_ns))
    return digest.hexdigest()[:16]


@lru_cache(maxsize=128)
def _file_digest(path: str, _mtime_ns: int) -> bytes:
    return hashlib.sha256(Path(path).read_bytes()).digest()
