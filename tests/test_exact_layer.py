"""The shortcuts in front of exact FCL against independent checks.

Witnesses (fast.first_witness): a robot surface point strictly inside a padded obstacle is a
collision, so every state they reject must collide by a separate pairwise FCL check of the
meshes against the padded primitives, for every obstacle kind they handle. Hulls: the convex
hull distances the checker certifies edges with never exceed the mesh distances.
"""

from __future__ import annotations

import fcl
import numpy as np
import pinocchio as pin
import pytest

from zenplan.collision import CollisionChecker, fast
from zenplan.collision.checker import _surface_arrays
from zenplan.worlds.model import Placed, Shape, World
from zenplan.worlds.moveit import moveit_world

from dense_check import DenseChecker
from support import MBM

pytestmark = pytest.mark.mbm
PAD = 0.02


def _pose(xyz, axis=None) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = xyz
    if axis is not None:         # local z along axis
        T[:3, :3] = pin.Quaternion.FromTwoVectors(np.array([0, 0, 1.0]), np.asarray(axis, float)
                                                 ).toRotationMatrix()
    return T


OBSTACLES = (
    Placed("box", Shape("box", size=(0.3, 0.2, 0.4)), _pose((0.5, 0.0, 0.4), (1, 1, 0))),
    Placed("ball", Shape("sphere", radius=0.15), _pose((0.0, 0.5, 0.5))),
    Placed("post", Shape("cylinder", radius=0.08, length=0.6), _pose((-0.4, -0.3, 0.5), (0, 1, 1))),
    Placed("rail", Shape("capsule", radius=0.06, length=0.5), _pose((0.2, -0.5, 0.7), (1, 0, 0))),
    Placed("ceiling", Shape("halfspace", normal=(0, 0, -1.0), offset=-1.1), np.eye(4)),
)


def _padded(o: Placed) -> fcl.CollisionObject:
    s = o.shape
    geometry = {"box": lambda: fcl.Box(*(np.asarray(s.size) + 2 * PAD)),
                "sphere": lambda: fcl.Sphere(s.radius + PAD),
                "cylinder": lambda: fcl.Cylinder(s.radius + PAD, s.length + 2 * PAD),
                "capsule": lambda: fcl.Capsule(s.radius + PAD, s.length),
                "halfspace": lambda: fcl.Halfspace(np.asarray(s.normal), s.offset + PAD)}[s.kind]()
    return fcl.CollisionObject(geometry, fcl.Transform(o.pose[:3, :3], o.pose[:3, 3]))


@pytest.fixture(scope="module")
def panda():
    bare = moveit_world(MBM / "panda" / "panda.urdf", MBM / "panda" / "panda.srdf")
    world = World(name="witness", robot=bare.robot, obstacles=OBSTACLES, padding=PAD)
    return world, CollisionChecker(world)


def _states(checker, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(checker.robot.lower, checker.robot.upper, (n, checker.robot.dof))


def test_witnessed_states_collide_by_independent_fcl(panda):
    world, checker = panda
    dense = DenseChecker(World(name="robot only", robot=world.robot, obstacles=()))
    padded = [_padded(o) for o in world.obstacles]
    request = fcl.CollisionRequest()
    every_link = np.ones((1, len(checker.bodies) + len(checker.checked_pairs)), dtype=np.uint8)
    witnessed = {o.name: 0 for o in world.obstacles}
    colliding = 0
    for q in _states(checker, 600, seed=3):
        dense._place(q)
        hits = {o.name for o, obstacle in zip(world.obstacles, padded)
                if any(fcl.collide(obj, obstacle, request, fcl.CollisionResult()) for obj in dense.objects)}
        colliding += bool(hits)
        if fast.first_witness(q[None, :], every_link, *checker._args) < 0:
            continue
        assert hits, f"witness without a collision at {q.tolist()}"
        assert not checker.is_valid(q)
        for name in hits:
            witnessed[name] += 1
    # the witnesses do find collisions, against every obstacle kind
    assert all(witnessed.values()), witnessed
    assert sum(witnessed.values()) >= 0.3 * colliding


def test_witness_points_lie_within_their_links_bounding_spheres(panda):
    """The witness passes an obstacle apart from a link's bounding sphere (fast._witness):
    sound only because every witness point of the link lies within that sphere."""
    _, checker = panda
    floats, ints = checker._args
    centre, radius, points = (fast.unpacked(floats, ints, name) for name in
                              ("l_local", "l_radius", "v_local"))
    first, last, *_ = _surface_arrays(checker._model, checker.bodies)
    assert (last > first).sum() >= 8
    for link in np.flatnonzero(last > first):
        reach = np.linalg.norm(points[first[link]:last[link]] - centre[link], axis=1).max()
        assert reach <= radius[link] + 1e-9, (checker.bodies[link].name, reach, radius[link])


def test_witness_clusters_cover_each_links_points_within_their_spheres(panda):
    """The witness passes a cluster of points whose sphere holds no point inside an
    obstacle: sound only because the clusters of a link hold each of its points once, each
    within its cluster's sphere."""
    _, checker = panda
    floats, ints = checker._args
    points = fast.unpacked(floats, ints, "v_local")
    first, last, *_ = _surface_arrays(checker._model, checker.bodies)
    centre, radius, c_first, c_last, l_first, l_last = (
        fast.unpacked(floats, ints, name) for name in
        ("vc_local", "vc_radius", "vc_first", "vc_last", "l_vcfirst", "l_vclast"))
    for link in range(len(first)):
        clusters = range(l_first[link], l_last[link])
        rows = np.concatenate([np.arange(c_first[k], c_last[k]) for k in clusters] or [[]])
        assert np.array_equal(rows, np.arange(first[link], last[link])), link
        for k in clusters:
            reach = np.linalg.norm(points[c_first[k]:c_last[k]] - centre[k], axis=1).max()
            assert reach <= radius[k] and c_last[k] - c_first[k] <= 32, (link, k)


def test_the_witness_finds_every_state_with_a_surface_point_inside_an_obstacle(panda):
    """fast.first_witness against every witness point placed by pinocchio and tested
    against every padded obstacle in numpy: the same verdict at every state (the clusters
    pass no point that is inside)."""
    world, checker = panda
    model, data = checker._model, checker._model.createData()
    floats, ints = checker._args
    points, joint = (fast.unpacked(floats, ints, name) for name in ("v_local", "l_joint"))
    first, last, *_ = _surface_arrays(checker._model, checker.bodies)
    every_link = np.ones((1, len(checker.bodies) + len(checker.checked_pairs)), dtype=np.uint8)
    found = 0
    for q in _states(checker, 300, seed=4):
        pin.forwardKinematics(model, data, q)
        inside = False
        for link in range(len(first)):
            pose = data.oMi[int(joint[link])]
            world_points = points[first[link]:last[link]] @ pose.rotation.T + pose.translation
            for o in world.obstacles:
                local = (world_points - o.pose[:3, 3]) @ o.pose[:3, :3]
                inside |= bool(_strictly_inside(o.shape, local).any())
        found += inside
        assert (fast.first_witness(q[None, :], every_link, *checker._args) == 0) == inside, q
    assert found >= 30


def _strictly_inside(shape: Shape, p: np.ndarray) -> np.ndarray:
    """Which points p (N, 3), in the obstacle's frame, lie inside it padded by PAD, by more
    than the witness's 1e-9 m."""
    e = 1e-9
    if shape.kind == "box":
        return np.all(np.abs(p) < np.asarray(shape.size) / 2 + PAD - e, axis=1)
    if shape.kind == "sphere":
        return np.linalg.norm(p, axis=1) < shape.radius + PAD - e
    if shape.kind == "cylinder":
        return ((np.abs(p[:, 2]) < shape.length / 2 + PAD - e)
                & (np.hypot(p[:, 0], p[:, 1]) < shape.radius + PAD - e))
    if shape.kind == "capsule":
        z = np.maximum(np.abs(p[:, 2]) - shape.length / 2, 0.0)
        return np.sqrt(p[:, 0] ** 2 + p[:, 1] ** 2 + z ** 2) < shape.radius + PAD - e
    return p @ np.asarray(shape.normal) < shape.offset + PAD - e          # halfspace


def test_separated_states_are_apart_by_independent_fcl(panda):
    """fast.separated: a plane between every obstacle and a link's hull vertices means the
    link touches no (padded) obstacle; it finds such planes for most free states."""
    world, checker = panda
    dense = DenseChecker(World(name="robot only", robot=world.robot, obstacles=()))
    padded = [_padded(o) for o in world.obstacles]
    request = fcl.CollisionRequest()
    links_only = np.zeros((1, len(checker.bodies) + len(checker.checked_pairs)), dtype=np.uint8)
    links_only[0, :len(checker.bodies)] = 1
    free = apart = 0
    for q in _states(checker, 400, seed=6):
        dense._place(q)
        hit = any(fcl.collide(obj, obstacle, request, fcl.CollisionResult())
                  for obj in dense.objects for obstacle in padded)
        found = fast.separated(q[None, :], links_only, *checker._args)[0]
        assert not (found and hit), q.tolist()
        free += not hit
        apart += bool(found)
    assert apart >= 0.5 * free, (apart, free)
    # a marked link pair leaves the state undecided (self collision is not its business)
    both = np.ones_like(links_only)
    assert not fast.separated(_states(checker, 1, seed=1), both, *checker._args)[0]


def test_validity_matches_independent_fcl(panda):
    """Spheres, witnesses and hulls in front of FCL change no answer."""
    world, checker = panda
    dense = DenseChecker(World(name="robot only", robot=world.robot, obstacles=()))
    padded = [_padded(o) for o in world.obstacles]
    request = fcl.CollisionRequest()
    answers = []
    for q in _states(checker, 400, seed=4):
        dense._place(q)
        hit = any(fcl.collide(obj, obstacle, request, fcl.CollisionResult())
                  for obj in dense.objects for obstacle in padded) or any(
            fcl.collide(dense.objects[i], dense.objects[j], request, fcl.CollisionResult())
            for i, j in dense.pairs)
        assert checker.is_valid(q) == (not hit), q.tolist()
        answers.append(hit)
    assert 0.2 < np.mean(answers) < 0.8       # both answers are exercised


def test_hull_distances_bound_mesh_distances(panda):
    _, checker = panda
    bodies, pairs = list(range(len(checker.bodies))), list(range(len(checker.checked_pairs)))
    for q in _states(checker, 40, seed=5):
        hull_world, hull_pairs = checker._body_clearances(q, bodies, pairs, exact=False)
        mesh_world, mesh_pairs = checker._body_clearances(q, bodies, pairs, exact=True)
        for b in bodies:
            if mesh_world[b] > 0:
                assert hull_world[b] <= mesh_world[b] + 1e-9
        for p in pairs:
            if mesh_pairs[p] > 0:
                assert hull_pairs[p] <= mesh_pairs[p] + 1e-9


def test_motion_bound_holds_within_its_span(panda):
    """fast.link_motion(span): between any two states within `span` (edge parameter) of q,
    no surface point of a link moves further than the bound times their distance, in the
    world (column 0) and relative to the frame of a deeper joint (the pair columns); by
    pinocchio's kinematics at hull vertices."""
    world, checker = panda
    model, data = checker._model, checker._model.createData()
    joints = [model.frames[body.frame].parentJoint for body in checker.bodies]
    v_first, v_last, v_local, *_ = _surface_arrays(model, checker.bodies)
    points = [v_local[a:b] for a, b in zip(v_first, v_last)]
    rng = np.random.default_rng(7)
    lower, upper = checker.robot.lower, checker.robot.upper
    for _ in range(30):
        qa, qb = rng.uniform(lower, upper), rng.uniform(lower, upper)
        t, span = rng.uniform(0.2, 0.8), rng.choice([0.0, 0.05, 0.5])
        g = fast.link_motion(qa + t * (qb - qa), np.abs(qb - qa), *checker._chain,
                             *checker._links[:3], checker._carried, float(span))
        s = t + span * np.array([-1.0, -0.3, 0.4, 1.0]) if span else np.array([t, t + 1e-6])
        placed = []
        for si in s:
            pin.forwardKinematics(model, data, qa + si * (qb - qa))
            placed.append([data.oMi[j].copy() for j in range(model.njoints)])
        for l, (j, p) in enumerate(zip(joints, points)):
            for c in (0, 2, 5):                # the world, and frames of joints 2 and 5
                if c and not checker._carried[l, c]:
                    continue
                for a in range(len(s)):
                    for b in range(a + 1, len(s)):
                        A = placed[a][c].inverse() * placed[a][j] if c else placed[a][j]
                        B = placed[b][c].inverse() * placed[b][j] if c else placed[b][j]
                        moved = np.linalg.norm((A.rotation - B.rotation) @ p.T + (A.translation - B.translation)[:, None], axis=0).max()
                        assert moved <= g[l, c] * abs(s[b] - s[a]) * (1 + 1e-6) + 1e-12, (l, c, span)


@pytest.mark.slow
def test_world_certification_by_separating_planes_holds_densely(panda):
    """fast.certify_world: over the part of an edge it certifies for a link, the link touches
    no (padded) obstacle, by independent FCL at 1e-3 rad steps; most (edge, link) it
    certifies whole."""
    world, checker = panda
    dense = DenseChecker(World(name="robot only", robot=world.robot, obstacles=()))
    padded = [_padded(o) for o in world.obstacles]
    request = fcl.CollisionRequest()
    rng = np.random.default_rng(8)
    whole = 0
    for qa in _states(checker, 60, seed=9):
        qb = np.clip(qa + rng.normal(0.0, 0.15, qa.shape), checker.robot.lower, checker.robot.upper)
        least = 1e-4 / (2 * np.abs(qb - qa).max())
        for b, body in enumerate(checker.bodies):
            if not checker._whole[b]:
                continue
            reached = min(fast.certify_world(qa, qb, 0.0, 1.0, b, least, checker._carried,
                                             *checker._args), 1.0)
            whole += reached >= 1.0
            if reached <= 0.0:         # nothing certified (it may start in contact)
                continue
            steps = max(int(np.ceil(np.abs(qb - qa).max() * reached / 1e-3)), 1)
            objects = [obj for obj, link in zip(dense.objects, dense.links) if link == body.name]
            for s in np.linspace(0.0, reached, steps + 1):
                dense._place(qa + s * (qb - qa))
                assert not any(fcl.collide(obj, obstacle, request, fcl.CollisionResult())
                               for obj in objects for obstacle in padded), (b, s, reached)
    assert whole > 100


def test_an_exact_budget_refuses_only_what_it_cannot_afford(panda):
    """check_edge with exact_budget never accepts an edge the unbudgeted check refuses; a
    budget of 0 refuses free edges that need the exact layer (counted in over_budget), and
    an ample budget answers as the unbudgeted check does."""
    world, checker = panda
    rng = np.random.default_rng(3)
    lo, hi = world.robot.lower, world.robot.upper
    refused_free, before = 0, checker.over_budget
    for _ in range(2000):
        qa = rng.uniform(lo, hi)
        qb = np.clip(qa + rng.normal(scale=0.3, size=qa.shape), lo, hi)
        if not (checker.is_valid(qa) and checker.is_valid(qb)):
            continue
        free = checker.check_edge(qa, qb)
        assert checker.check_edge(qa, qb, exact_budget=10**6) == free
        afforded = checker.check_edge(qa, qb, exact_budget=0)
        assert free or not afforded
        refused_free += free and not afforded
    assert refused_free >= 1
    assert checker.over_budget - before >= refused_free
