"""A conservative sphere model of each robot link, built from its collision geometry.

Primitives get exact covers (a capsule or cylinder: spheres along its axis; a box: a
grid of cells, each inside its circumscribed sphere). Meshes are sampled (vertices
plus a barycentric grid on every triangle) and the samples clustered; each sphere
is grown by the sampling slack, so the whole surface lies inside the union.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from collision.shapes import mesh_surface_points
from worlds.model import Placed, Shape

MESH_SPACING = 0.005      # m, sampling step on mesh triangles
SPHERE_SIZE = 0.05        # m, target spacing of spheres along a link


@dataclass(frozen=True, eq=False)
class LinkSpheres:
    """Spheres of one link in the link frame: centers (S, 3) m, radii (S,) m."""

    link: str
    centers: np.ndarray
    radii: np.ndarray


def primitive_spheres(shape: Shape) -> tuple[np.ndarray, np.ndarray]:
    """Spheres (centers (S, 3), radii (S,)) whose union contains a primitive, in its frame."""
    if shape.kind == "sphere":
        return np.zeros((1, 3)), np.array([shape.radius])
    if shape.kind in ("capsule", "cylinder", "cone"):
        r, length = shape.radius, shape.length
        if shape.kind == "capsule":
            # centres from end to end: caps are covered by the end spheres
            m = max(int(np.ceil(length / SPHERE_SIZE)), 1)
            z = np.linspace(-length / 2, length / 2, m + 1)
        else:
            m = max(int(np.ceil(length / SPHERE_SIZE)), 1)
            z = -length / 2 + (np.arange(m) + 0.5) * (length / m)
        step = length / m
        radius = np.hypot(r, step / 2)
        return np.column_stack([np.zeros_like(z), np.zeros_like(z), z]), np.full(len(z), radius)
    if shape.kind == "box":
        size = np.asarray(shape.size)
        cell = max(min(size.min(), SPHERE_SIZE * 1.5), 1e-3)
        counts = np.maximum(np.ceil(size / cell).astype(int), 1)
        step = size / counts
        axes = [-size[k] / 2 + (np.arange(counts[k]) + 0.5) * step[k] for k in range(3)]
        x, y, z = np.meshgrid(*axes, indexing="ij")
        centers = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
        return centers, np.full(len(centers), 0.5 * float(np.linalg.norm(step)))
    raise ValueError(f"no sphere cover for {shape.kind}")


def mesh_spheres(shape: Shape, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Spheres covering a mesh surface: k-means clusters of surface samples, radius = farthest
    member + sampling slack."""
    points, slack = mesh_surface_points(shape, MESH_SPACING)
    extent = points.max(axis=0) - points.min(axis=0)
    # roughly one sphere per SPHERE_SIZE of length along the two largest dimensions
    dims = np.sort(extent)[::-1]
    k = int(np.clip(np.ceil(dims[0] / SPHERE_SIZE) * max(1, np.ceil(dims[1] / (2.5 * SPHERE_SIZE))),
                    1, 32))
    # cluster a 1 cm voxel subsample; radii are measured over every sample
    voxel = np.unique(np.floor(points / 0.01).astype(np.int64), axis=0, return_index=True)[1]
    centers = _kmeans(points[voxel], k, rng)
    label = _nearest(points, centers)
    radii = np.zeros(len(centers))
    for i in range(len(centers)):
        members = points[label == i]
        if len(members):
            radii[i] = np.linalg.norm(members - centers[i], axis=1).max()
    keep = radii > 0
    return centers[keep], radii[keep] + slack


def _nearest(points: np.ndarray, centers: np.ndarray) -> np.ndarray:
    d = (points ** 2).sum(axis=1)[:, None] - 2 * points @ centers.T + (centers ** 2).sum(axis=1)[None, :]
    return d.argmin(axis=1)


def _kmeans(points: np.ndarray, k: int, rng: np.random.Generator, iterations: int = 25) -> np.ndarray:
    """k-means with farthest-point initialisation (deterministic given `rng`)."""
    centers = [points[rng.integers(len(points))]]
    dist = np.linalg.norm(points - centers[0], axis=1)
    for _ in range(1, k):
        centers.append(points[dist.argmax()])
        dist = np.minimum(dist, np.linalg.norm(points - centers[-1], axis=1))
    centers = np.array(centers)
    for _ in range(iterations):
        label = _nearest(points, centers)
        moved = np.array([points[label == i].mean(axis=0) if np.any(label == i) else centers[i]
                          for i in range(k)])
        if np.allclose(moved, centers):
            break
        centers = moved
    return centers


def link_spheres(link: str, geometries: list[Placed], seed: int = 0) -> LinkSpheres:
    """The sphere model of one link from its collision geometries (poses in the link frame)."""
    rng = np.random.default_rng(seed)
    all_c, all_r = [], []
    for g in geometries:
        if g.shape.kind == "mesh":
            c, r = mesh_spheres(g.shape, rng)
        else:
            c, r = primitive_spheres(g.shape)
        all_c.append(c @ g.pose[:3, :3].T + g.pose[:3, 3])
        all_r.append(r)
    return LinkSpheres(link=link, centers=np.vstack(all_c), radii=np.concatenate(all_r))
