"""The convex-pieces layer (collision/pieces.py) against independent truth: its distance
bounds never exceed python-fcl's exact distances (meshes read by trimesh) and are tight near
contact; what certify_pair and certify_world_pieces certify of an edge is free at 1e-3 rad
steps by independent FCL."""

from __future__ import annotations

import fcl
import numpy as np
import pytest
from test_exact_layer import OBSTACLES, PAD, _padded, _pose

from zenplan.collision import CollisionChecker
from zenplan.collision.pieces import (
    PieceSet,
    certify_pair,
    certify_world_pieces,
    distance_bound,
    pair_table,
    shape_pieces,
)
from zenplan.worlds.model import Shape, World
from zenplan.worlds.moveit import moveit_world

from dense_check import DenseChecker
from support import MBM


def _fcl_object(shape: Shape, pose: np.ndarray) -> fcl.CollisionObject:
    from dense_check import _geometry

    return fcl.CollisionObject(_geometry(shape), fcl.Transform(pose[:3, :3], pose[:3, 3]))


@pytest.mark.parametrize("a, b", [
    (Shape("box", size=(0.2, 0.1, 0.3)), Shape("sphere", radius=0.05)),
    (Shape("capsule", radius=0.04, length=0.2), Shape("cylinder", radius=0.05, length=0.3)),
    (Shape("cone", radius=0.06, length=0.2), Shape("box", size=(0.1, 0.1, 0.1)))])
def test_primitive_bounds_never_exceed_the_exact_distance(a, b):
    rng = np.random.default_rng(4)
    gaps = []
    for _ in range(200):
        axis = rng.normal(size=3)
        Ta = _pose(rng.uniform(-0.05, 0.05, 3), axis)
        Tb = _pose(rng.uniform(-0.4, 0.4, 3), rng.normal(size=3))
        exact = fcl.distance(_fcl_object(a, Ta), _fcl_object(b, Tb), fcl.DistanceRequest(),
                             fcl.DistanceResult())
        bound = distance_bound(shape_pieces(a), Ta, shape_pieces(b), Tb)
        # python-fcl answers -1 for any penetration: the bound must then not be positive
        assert bound <= (exact if exact >= 0 else 0.0) + 1e-9
        if exact > 0:
            gaps.append(exact - bound)
    # cylinders and cones stand in as circumscribed 16-gon prisms: within 2 % of their radius
    assert np.median(gaps) < 2e-3


@pytest.fixture(scope="module")
def panda():
    bare = moveit_world(MBM / "panda" / "panda.urdf", MBM / "panda" / "panda.srdf")
    world = World(name="pieces", robot=bare.robot, obstacles=OBSTACLES, padding=PAD)
    return world, CollisionChecker(world)


@pytest.mark.mbm
def test_mesh_bounds_never_exceed_the_exact_distance_and_are_tight_near_contact(panda):
    world, checker = panda
    dense = DenseChecker(World(name="robot only", robot=world.robot, obstacles=()))
    pieces = PieceSet.of([shape_pieces(g.shape) for g in world.robot.geometries])
    rng = np.random.default_rng(2)
    near = []
    for q in rng.uniform(world.robot.lower, world.robot.upper, (150, world.robot.dof)):
        dense._place(q)
        for i, j in dense.pairs:
            exact = fcl.distance(dense.objects[i], dense.objects[j], fcl.DistanceRequest(),
                                 fcl.DistanceResult())
            Ti = dense.data.oMf[dense.frames[i]].homogeneous @ dense.local[i]
            Tj = dense.data.oMf[dense.frames[j]].homogeneous @ dense.local[j]
            bound = pieces.bound(i, Ti, j, Tj)
            assert bound <= (exact if exact >= 0 else 0.0) + 1e-9, (i, j, bound, exact)
            if 0 < exact < 0.03:
                near.append(exact - bound)
    assert len(near) > 50 and np.median(near) < 1.5e-3


def _states(checker, n, seed):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        q = rng.uniform(checker.robot.lower, checker.robot.upper)
        if checker.is_valid(q):
            out.append(q)
    return out


@pytest.mark.mbm
def test_pair_certification_by_pieces_holds_densely(panda):
    """certify_pair: over the part of an edge it certifies for a checked pair, the pair's
    meshes do not touch, by independent FCL at 1e-3 rad steps."""
    world, checker = panda
    dense = DenseChecker(World(name="robot only", robot=world.robot, obstacles=()))
    by_link = {link: [k for k, l in enumerate(dense.links) if l == link] for link in dense.links}
    request = fcl.CollisionRequest()
    rng = np.random.default_rng(5)
    certified = 0
    for qa in _states(checker, 10, seed=6):
        qb = np.clip(qa + rng.normal(0.0, 0.3, qa.shape), checker.robot.lower, checker.robot.upper)
        least = 1e-4 / (2 * np.abs(qb - qa).max())
        for p, (i, j) in enumerate(checker.checked_pairs):
            reached = min(certify_pair(qa, qb, 0.0, 1.0, i, j, checker._pair_joint[p],
                                       checker._body_geometries[i], checker._body_geometries[j],
                                       least, *checker._chain, *checker._geometry_frames,
                                       checker._carried,
                                       *checker._convex.arrays()), 1.0)
            if reached <= 0.0:
                continue
            certified += 1
            a, b = by_link[checker.bodies[i].name], by_link[checker.bodies[j].name]
            steps = max(int(np.ceil(np.abs(qb - qa).max() * reached / 1e-3)), 1)
            for s in np.linspace(0.0, reached, steps + 1):
                dense._place(qa + s * (qb - qa))
                assert not any(fcl.collide(dense.objects[x], dense.objects[y], request,
                                           fcl.CollisionResult()) for x in a for y in b), (i, j, s)
    assert certified > 30


@pytest.mark.mbm
def test_world_certification_by_pieces_holds_densely(panda):
    """certify_world_pieces: over the part of an edge it certifies for a link, the link
    touches no padded obstacle, by independent FCL at 1e-3 rad steps."""
    world, checker = panda
    dense = DenseChecker(World(name="robot only", robot=world.robot, obstacles=()))
    padded = [_padded(o) for o in world.obstacles]
    request = fcl.CollisionRequest()
    rng = np.random.default_rng(7)
    whole = 0
    for qa in _states(checker, 15, seed=8):
        qb = np.clip(qa + rng.normal(0.0, 0.15, qa.shape), checker.robot.lower, checker.robot.upper)
        least = 1e-4 / (2 * np.abs(qb - qa).max())
        for b, body in enumerate(checker.bodies):
            reached = min(certify_world_pieces(
                qa, qb, 0.0, 1.0, b, checker._body_geometries[b], least, *checker._chain,
                *checker._geometry_frames, checker._carried,
                *checker._convex.arrays(), *checker._world_pieces, checker._ignored_rows[b]), 1.0)
            whole += reached >= 1.0
            if reached <= 0.0:
                continue
            objects = [obj for obj, link in zip(dense.objects, dense.links) if link == body.name]
            steps = max(int(np.ceil(np.abs(qb - qa).max() * reached / 1e-3)), 1)
            for s in np.linspace(0.0, reached, steps + 1):
                dense._place(qa + s * (qb - qa))
                assert not any(fcl.collide(obj, obstacle, request, fcl.CollisionResult())
                               for obj in objects for obstacle in padded), (b, s, reached)
    assert whole > 40


@pytest.mark.mbm
def test_piece_table_cells_bound_the_exact_distance(panda):
    """pieces.pair_table: within each cell, the pair's exact mesh distance (independent FCL)
    is at least D - |dq1| L1 - |dq2| L2, the other joints anywhere (the cell's corners
    included); and its nodes are tight near contact. Cells of 0.04 rad around settings of
    the pair's two joints where it is within 2 cm."""
    world, checker = panda
    dense = DenseChecker(World(name="robot only", robot=world.robot, obstacles=()))
    names = [b.name for b in checker.bodies]
    a, b = names.index("panda_link5"), names.index("panda_link7")
    joints = checker._pair_joints(a, b)
    assert len(joints) == 2
    lip = checker._piece_lip(a, b, joints)
    parent, placement, axis, prismatic = checker._chain
    rng = np.random.default_rng(11)
    rho = np.array([0.02, 0.02])
    lower, upper = checker.robot.lower, checker.robot.upper
    objects_a = [o for o, link in zip(dense.objects, dense.links) if link == "panda_link5"]
    objects_b = [o for o, link in zip(dense.objects, dense.links) if link == "panda_link7"]
    request = fcl.DistanceRequest()

    def exact(q):
        dense._place(q)
        return min(fcl.distance(x, y, request, fcl.DistanceResult())
                   for x in objects_a for y in objects_b)

    corners = [np.array([sa, sb]) * rho for sa in (-1, 1) for sb in (-1, 1)]
    cells, useful, tight = 0, 0, []
    while cells < 25:
        x = rng.uniform(lower, upper)
        at_node = exact(x)
        if not 0 < at_node < 0.02:
            continue
        cells += 1
        lo = np.array([x[j - 1] for j in joints])
        nodes = pair_table(parent, placement, axis, prismatic, *checker._geometry_frames,
                           checker._body_geometries[a], checker._body_geometries[b],
                           np.array(joints, dtype=np.int64), lo, np.ones(2),
                           np.ones(2, dtype=np.int64), rho, lip, 0.1, *checker._convex.arrays())
        D, L1, L2 = nodes[0]
        assert D <= at_node + 1e-9
        tight.append(at_node - D)
        useful += D - rho @ (L1, L2) > 0
        for offset in corners + [rng.uniform(-rho, rho) for _ in range(4)]:
            q = rng.uniform(lower, upper)
            for m, j in enumerate(joints):
                q[j - 1] = lo[m] + offset[m]
            d = exact(q)
            claim = D - abs(offset[0]) * L1 - abs(offset[1]) * L2
            assert claim <= max(d, 0.0) + 1e-9, (x, offset, claim, d)
    assert useful > 5 and np.median(tight) < 3e-3
