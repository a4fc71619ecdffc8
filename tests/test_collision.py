import fcl
import numpy as np
import pytest

from zenplan.collision import CollisionChecker, Contact, fast
from zenplan.worlds import load_world

from dense_check import DenseChecker
from support import plate_world_file, random_edges


@pytest.fixture(scope="module")
def world():
    return load_world("planar2r_wall")


@pytest.fixture(scope="module")
def checker(world):
    return CollisionChecker(world)


def test_named_configurations(world, checker):
    for name in ("start", "goal", "folded"):
        assert checker.is_valid(world.configurations[name]), name


def test_wall_blocks_the_straight_line(world, checker):
    start, goal = world.configurations["start"], world.configurations["goal"]
    assert not checker.check_edge(start, goal)
    q = np.array([np.pi / 4, 0.0])
    assert not checker.is_valid(q)
    assert checker.contacts(q) == [Contact("link2", "wall")]
    assert DenseChecker(world).in_collision(q)


def test_joint_limits(world, checker):
    q = np.array([0.0, 2.9])
    assert not checker.is_valid(q)
    assert checker.limit_violations(q) == ["joint2"]


def test_edges_reported_free_are_free_everywhere(world, checker):
    """Random edges near the wall: every edge the checker passes is free at 1e-3 rad steps."""
    rng = np.random.default_rng(7)
    dense = DenseChecker(world)
    passed = 0
    for _ in range(60):
        qa = rng.uniform(world.robot.lower, world.robot.upper)
        qb = qa + rng.uniform(-0.6, 0.6, size=2)
        if not (checker.is_valid(qa) and checker.within_limits(qb)):
            continue
        if checker.check_edge(qa, qb):
            passed += 1
            assert not dense.path_collides(np.vstack([qa, qb]), 1e-3), (qa, qb)
    assert passed > 10


def test_allowed_link_obstacle_pair_is_never_checked():
    """arm7's base stands on the table (allowed pair): it is neither reported nor the clearance."""
    world = load_world("arm7_table")
    checker = CollisionChecker(world)
    assert frozenset(("arm7_link0", "table")) in world.allowed_collisions
    c = checker.clearance(world.configurations["ready"])
    assert {c.first, c.second} != {"arm7_link0", "table"} and c.distance > 0.005


BASE_URDF = """<robot name="based">
  <link name="base"><collision><origin xyz="0 0 0.025"/><geometry><box size="1.0 0.05 0.05"/></geometry></collision></link>
  <link name="link1"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.25"/><geometry><box size="0.05 0.05 0.5"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
</robot>"""


@pytest.mark.parametrize("beside", [0.04, 0.6])
def test_base_obstacle_clearance_is_exact_whether_measured_at_load_or_when_needed(tmp_path, beside):
    """The base (a 1 m bar, its bounding sphere 0.5 m round) against a box `beside` m to the
    side of its middle (within the bounding sphere's reach at 0.04 m: measured at load;
    beyond it at 0.6 m), a sphere off its end (beyond: measured only when a clearance needs
    it) and a far one: every pair clear is never checked again, and the clearance of states whose arm
    (a mast turning above the base) keeps away is the base's to the nearest obstacle,
    exactly (independent FCL)."""
    import fcl

    from zenplan.collision.shapes import fcl_geometry

    (tmp_path / "based.urdf").write_text(BASE_URDF)
    (tmp_path / "w.toml").write_text(
        '[robot]\nurdf = "based.urdf"\nacceleration_limits = [1.0]\n'
        '[[obstacles]]\nname = "side"\ntype = "box"\nsize = [0.2, 0.2, 0.05]\n'
        f'xyz = [0.0, {0.025 + 0.1 + beside}, 0.025]\n'
        '[[obstacles]]\nname = "end"\ntype = "sphere"\nradius = 0.05\nxyz = [0.62, 0.0, 0.025]\n'
        '[[obstacles]]\nname = "far"\ntype = "sphere"\nradius = 0.1\nxyz = [3.0, 3.0, 0.0]\n')
    world = load_world(str(tmp_path / "w.toml"))
    checker = CollisionChecker(world)
    base = [b for b, body in enumerate(checker.bodies) if body.name == "base"][0]
    assert checker._ignored[base].all(), "the base is clear of every obstacle: never checked"
    beyond = {"end", "far"} | ({"side"} if beside > 0.5 else set())   # the bounding sphere
    assert {world.obstacles[o].name for _, b, o in checker.rigid.deferred} == beyond
    [g] = checker.bodies[base].geometries
    bar = fcl.CollisionObject(fcl_geometry(g.shape), fcl.Transform(g.pose[:3, :3], g.pose[:3, 3]))
    truth = {}
    for o in world.obstacles:
        other = fcl.CollisionObject(fcl_geometry(o.shape), fcl.Transform(o.pose[:3, :3], o.pose[:3, 3]))
        truth[o.name] = fcl.distance(bar, other, fcl.DistanceRequest(), fcl.DistanceResult())
    nearest = min(truth, key=truth.get)
    assert nearest == ("side" if beside < 0.07 else "end")
    states = np.array([[2.0], [2.5], [-2.0]])      # the mast over the base's far half
    best, _ = checker.min_clearance(states)
    assert {best.first, best.second} == {"base", nearest}
    assert best.distance == pytest.approx(truth[nearest], abs=1e-9)


RIGID_URDF = """<robot name="tooled">
  <link name="base"/>
  <link name="link1"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.25 0 0"/><geometry><box size="0.5 0.05 0.05"/></geometry></collision></link>
  <link name="link2"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0.25 0 0"/><geometry><box size="0.5 0.05 0.05"/></geometry></collision></link>
  <link name="tool"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <link name="sensor"><collision><geometry><sphere radius="0.02"/></geometry></collision></link>
  <link name="clamp"><collision><geometry><box size="0.04 0.04 0.04"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/><origin xyz="0.5 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="10" velocity="1"/></joint>
  <joint name="tool_mount" type="fixed"><parent link="link2"/><child link="tool"/><origin xyz="0.6 0 0"/></joint>
  <joint name="sensor_mount" type="fixed"><parent link="link2"/><child link="sensor"/><origin xyz="0.6 0.1 0"/></joint>
  <joint name="clamp_mount" type="fixed"><parent link="link2"/><child link="clamp"/><origin xyz="0.65 0 0"/></joint>
</robot>"""


def test_rigidly_attached_parts_are_checked_once(tmp_path):
    """A tool, a sensor and a clamp on fixed joints of the last link: their pairs never move
    relative to each other, so they are evaluated once (the clamp overlapping the tool is the
    robot's own overlap, not a collision) and their clearance is the same in every state
    (checked against independent FCL at random states)."""
    import fcl
    import pinocchio as pin

    from zenplan.collision.shapes import fcl_geometry

    (tmp_path / "tooled.urdf").write_text(RIGID_URDF)
    (tmp_path / "w.toml").write_text('[robot]\nurdf = "tooled.urdf"\nacceleration_limits = [1.0, 1.0]\n')
    world = load_world(str(tmp_path / "w.toml"))
    checker = CollisionChecker(world)
    names = {frozenset((checker.bodies[i].name, checker.bodies[j].name)) for i, j in checker.rigid.pairs}
    assert names == {frozenset(p) for p in (("tool", "sensor"), ("tool", "clamp"), ("sensor", "clamp"))}
    assert checker.rigid.touching in ((("tool", "clamp"),), (("clamp", "tool"),))
    assert not {frozenset((checker.bodies[i].name, checker.bodies[j].name))
                for i, j in checker.checked_pairs} & names
    rng = np.random.default_rng(0)
    model, data = world.robot.model, world.robot.model.createData()
    for q in rng.uniform(world.robot.lower, world.robot.upper, (5, 2)):
        pin.framesForwardKinematics(model, data, q)
        objects = {}
        for body in checker.bodies:
            if body.name in ("tool", "sensor"):
                [g] = body.geometries
                pose = data.oMf[body.frame].homogeneous @ g.pose
                objects[body.name] = fcl.CollisionObject(fcl_geometry(g.shape),
                                                         fcl.Transform(pose[:3, :3], pose[:3, 3]))
        d = fcl.distance(objects["tool"], objects["sensor"], fcl.DistanceRequest(), fcl.DistanceResult())
        assert d == pytest.approx(checker.rigid.clearance.distance, abs=1e-9)
        assert checker.clearance(q).distance <= d + 1e-12
    assert checker.is_valid(np.array([0.0, 0.0]))   # the clamp's overlap is not a collision
    again = CollisionChecker(world)           # its pairs' distances remembered: the same answer
    assert (again.rigid.clearance, again.rigid.touching) == (checker.rigid.clearance,
                                                             checker.rigid.touching)


INERTIA = '<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>'
CLOSE_URDF = f"""<robot name="close">
  <link name="base">
    <collision><origin xyz="0 0 0.05"/><geometry><box size="1.4 1.4 0.1"/></geometry></collision>
    <collision><origin xyz="0.1 0.1 0.125"/><geometry><box size="0.02 0.02 0.05"/></geometry></collision>
  </link>
  <link name="shoulder">{INERTIA}
    <collision><origin xyz="0 0 0.2"/><geometry><box size="0.04 0.04 0.04"/></geometry></collision></link>
  <link name="link1">{INERTIA}
    <collision><origin xyz="0.075 0 0.025"/><geometry><box size="0.15 0.05 0.05"/></geometry></collision>
    <collision><origin xyz="0.375 0 0.055"/><geometry><box size="0.45 0.05 0.05"/></geometry></collision></link>
  <link name="link2">{INERTIA}
    <collision><origin xyz="0.1 0 0.025"/><geometry><box size="0.2 0.04 0.04"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="shoulder"/><origin xyz="0 0 0.105"/>
    <axis xyz="0 0 1"/><limit lower="-1.5" upper="1.5" effort="10" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="shoulder"/><child link="link1"/>
    <axis xyz="0 0 1"/><limit lower="-0.5" upper="0.5" effort="10" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="link1"/><child link="link2"/><origin xyz="0.6 0 0.065"/>
    <axis xyz="0 0 1"/><limit lower="-2.5" upper="2.5" effort="10" velocity="1"/></joint>
</robot>"""


def _close_world(tmp_path, urdf: str = CLOSE_URDF):
    (tmp_path / "close.urdf").write_text(urdf)
    (tmp_path / "w.toml").write_text('[robot]\nurdf = "close.urdf"\nacceleration_limits = [1.0, 1.0, 1.0]\n')
    return load_world(str(tmp_path / "w.toml"))


def test_a_pair_close_by_design_is_cleared_by_the_fast_layer_and_edges_stay_exact(tmp_path):
    """link1 (two joints from the base, as a UR arm's upper arm) sweeps its inner part 5 mm
    above the base plate in every configuration, and hits a bump on the plate near
    j1 + j2 = pi/4. The spheres bulge out by
    more than 5 mm, so only the pair's clearance table from convex pieces lets the sphere
    layer clear that pair without the exact one (TABLE_WEAK = 1 turns it off: this test
    then fails); states and edges agree with independent FCL checked every 1 mrad."""
    world = _close_world(tmp_path)
    checker = CollisionChecker(world)
    dense = DenseChecker(world)
    names = [b.name for b in checker.bodies]
    pair = checker.checked_pairs.index(tuple(sorted((names.index("base"), names.index("link1")))))
    rng = np.random.default_rng(3)
    Q = rng.uniform(world.robot.lower, world.robot.upper, (400, 3))
    valid = checker.check_states(Q)
    assert list(valid) == [not dense.in_collision(q) for q in Q]
    assert 0 < (~valid).sum() < 0.3 * len(Q)
    flags = np.empty((len(Q), len(checker.bodies) + len(checker.checked_pairs)), dtype=np.uint8)
    fast.states_flags(np.ascontiguousarray(Q), *checker._args, flags)
    assert flags[valid, len(checker.bodies) + pair].mean() < 0.2
    free = Q[valid]
    outcomes = []
    for qa, qb in zip(free[:60], free[1:61]):
        ok = checker.check_edge(qa, qb)
        if ok:
            assert not dense.path_collides(np.array([qa, qb]), 1e-3), (qa, qb)
        outcomes.append(ok)
    assert 5 < sum(outcomes) < len(outcomes) - 5


def _base_link1_table(checker):
    """(pair index, meta, grid, nodes) of the close robot's base/link1 clearance table."""
    names = [b.name for b in checker.bodies]
    p = checker.checked_pairs.index(tuple(sorted((names.index("base"), names.index("link1")))))
    meta, grid, nodes = (fast.unpacked(*checker._args, name)
                         for name in ("t_meta", "t_grid", "t_nodes"))
    assert meta[p, 0] == 1, "the pair close by design has a clearance table"
    return p, meta[p], grid[p], nodes


# the close robot with j1 and j2 turning twice round (as a UR arm's): its base/link1 table
# covers one turn of each and wraps
CLOSE_TURNING_URDF = (CLOSE_URDF.replace('lower="-1.5" upper="1.5"', 'lower="-6.2832" upper="6.2832"')
                      .replace('lower="-0.5" upper="0.5"', 'lower="-6.2832" upper="6.2832"'))


@pytest.mark.parametrize("turning", [False, True])
def test_a_table_walk_proves_only_stretches_along_which_the_pair_is_apart(tmp_path, turning):
    """fast._table_walk on random lines through the close pair's table (base and link1,
    5 mm apart by design, with a bump they hit): every state of the stretch a walk proves
    has the table's pointwise bound above 0 and the pair's exact distance (independent FCL)
    above 0; and walks prove most short lines whole, not just a start. With joints of two
    turns (turning) the table is periodic in both, and lines cross its wrap."""
    world = _close_world(tmp_path, CLOSE_TURNING_URDF if turning else CLOSE_URDF)
    checker = CollisionChecker(world)
    _, meta, grid, nodes = _base_link1_table(checker)
    assert tuple(meta[6:8]) == ((1, 1) if turning else (0, 0))
    dense = DenseChecker(world)
    base = [dense.objects[k] for k, link in enumerate(dense.links) if link == "base"]
    link1 = [dense.objects[k] for k, link in enumerate(dense.links) if link == "link1"]
    lower, upper = world.robot.lower, world.robot.upper
    rng = np.random.default_rng(11)
    whole = 0
    for k in range(120):
        qa = rng.uniform(lower, upper)
        qb = rng.uniform(lower, upper) if k % 2 else np.clip(qa + rng.uniform(-0.3, 0.3, 3),
                                                              lower, upper)
        r = fast._table_walk(qa, qb, 0.0, 1.0, meta, grid, nodes)
        assert 0.0 <= r <= 1.0
        whole += r == 1.0 and k % 2 == 0
        for s in np.linspace(0.0, r, 40, endpoint=r == 1.0) if r > 0 else ():
            q = qa + s * (qb - qa)
            assert fast._table_clearance(q, meta, grid, nodes) > 0, (qa, qb, s)
            dense._place(q)
            assert min(fcl.distance(a, b, fcl.DistanceRequest(), fcl.DistanceResult())
                       for a in base for b in link1) > 0, (qa, qb, s)
    assert whole >= (25 if turning else 35)   # of 60 short lines (measured: 33 turning)


@pytest.mark.parametrize("turning", [False, True])
def test_the_sphere_pass_carries_a_table_walk_along_an_edge(tmp_path, turning):
    """With link2 raised clear of the base, only the base/link1 pair is close by design:
    its spheres touch the base's wherever link1 goes, so without the table walk the sphere
    pass leaves every piece of an edge to the exact layer for that pair (the table bound at
    a piece is within the spheres' growth over it). Along edges whose walk proves the pair
    apart end to end, no piece the pass leaves is flagged for it; and every edge the pass
    alone calls free is free under independent FCL every 1 mrad. Also with joints of two
    turns, whose table wraps (edges of up to four turns cross it)."""
    urdf = CLOSE_TURNING_URDF if turning else CLOSE_URDF
    world = _close_world(tmp_path, urdf.replace('<origin xyz="0.6 0 0.065"/>',
                                                '<origin xyz="0.6 0 0.4"/>'))
    checker = CollisionChecker(world)
    p, meta, grid, nodes = _base_link1_table(checker)
    column = len(checker.bodies) + p
    dense = DenseChecker(world)
    rng = np.random.default_rng(7)
    Q = rng.uniform(world.robot.lower, world.robot.upper, (400, 3))
    free = Q[checker.check_states(Q)]
    # two turns' edges between random states are too long for a walk to prove whole:
    # steps of up to 0.5 rad there, anywhere on the turns (the table wraps at -2 pi + 2 pi k)
    edges = (random_edges(checker, 7, 400, 0.5, 80) if turning else
             ((qa.copy(), qb.copy()) for qa, qb in zip(free[:80], free[1:81])))
    proven = cleared = 0
    for qa, qb in edges:
        count = fast.edge_check(qa, qb, checker._lower, checker._upper, checker.resolution,
                                False, checker._sweep, *checker._args, checker._pieces,
                                checker._piece_flags)
        half = 0.5 / max(int(np.ceil(np.abs(qb - qa).max() / checker.resolution)), 1)
        # as the pass walks: from its first piece's start to a piece past the edge's end
        if fast._table_walk(qa, qb, -half, 1.0 + 2 * half, meta, grid, nodes) == 1.0 + 2 * half:
            proven += 1
            assert not checker._piece_flags[:max(count, 0), column].any(), (qa, qb)
        if count == 0:
            cleared += 1
            assert not dense.path_collides(np.array([qa, qb]), 1e-3), (qa, qb)
    assert proven >= 20 and cleared >= 20


def test_gaps_carried_from_groups_and_spheres_keep_thin_obstacles_found(tmp_path):
    """The sphere pass carries a link's clearance from piece to piece also when only its
    groups or spheres clear an obstacle its bounding sphere reaches (fast._run). With one
    4 mm plate that the planar arm's links sweep through, every edge the pass alone calls
    free is free under independent FCL every 1 mrad (a carried gap 10 m too large, from
    the groups or the spheres, clears 18 colliding edges here)."""
    world = load_world(str(plate_world_file(tmp_path)))
    checker = CollisionChecker(world)
    dense = DenseChecker(world)
    cleared = colliding = 0
    for qa, qb in random_edges(checker, 4, 2000, 0.4, 400):
        collides = dense.path_collides(np.array([qa, qb]), 1e-3)
        colliding += collides
        count = fast.edge_check(qa, qb, checker._lower, checker._upper, checker.resolution,
                                False, checker._sweep, *checker._args, checker._pieces,
                                checker._piece_flags)
        if count == 0:
            cleared += 1
            assert not collides, (qa, qb)
    assert cleared > 300 and colliding > 0


def test_a_lazy_edge_check_finishes_as_check_edge_answers(tmp_path):
    """check_edge_lazily disproves or certifies what it can without certifying the pieces
    the spheres leave uncertain, and finish_edge certifies those: together they answer as
    check_edge does, on edges grazing a 4 mm plate, and among them are pending edges that
    fail (the case planner.lazy repairs)."""
    from zenplan.collision.checker import PendingEdge

    world = load_world(str(plate_world_file(tmp_path)))
    checker = CollisionChecker(world)
    pending = failed = 0
    for qa, qb in random_edges(checker, 4, 4000, 0.6, 1000):
        lazy, eager = checker.check_edge_lazily(qa, qb), checker.check_edge(qa, qb)
        if isinstance(lazy, PendingEdge):
            pending += 1
            finished = checker.finish_edge(lazy)
            failed += not finished
            assert finished == eager, (qa, qb)
        else:
            assert lazy == eager, (qa, qb)
    assert pending >= 3 and failed >= 1


@pytest.mark.parametrize("joints, periodic", [(1, False), (2, False), (1, True), (2, True)])
def test_a_table_walk_stops_only_where_the_tables_bound_fails(joints, periodic):
    """fast._table_walk on random tables of one and two joints (nodes' clearances around
    zero, random slopes) against the table's own pointwise bound (fast._table_clearance),
    on lines that may leave the table's range: the bound is positive all along the stretch
    a walk proves, and where a walk stops, the bound fails (or the table ends) within the
    next cell along the line. A periodic table (nodes round one turn of each joint) on
    lines of up to two turns: its bound repeats every turn."""
    rng = np.random.default_rng(joints + 2 * periodic)
    n1, n2 = 21, (15 if joints == 2 else 1)
    meta = np.array([1, 1, n1, 2 if joints == 2 else 0, n2, 0, periodic, periodic and joints == 2])
    h1, h2 = (2 * np.pi / n1, 2 * np.pi / n2) if periodic else (0.1, 0.1)
    grid = np.array([-1.0, h1, h1 / 2] + ([-0.7, h2, h2 / 2] if joints == 2 else [0, 0, 0]))
    reach = 2 * np.pi if periodic else 1.2
    whole = stopped = 0
    for _ in range(40):
        clearance = rng.uniform(0.004, 0.03, n1 * n2)
        clearance[rng.random(n1 * n2) < 0.02] = -0.001           # a few nodes in contact
        slope1 = rng.uniform(0.0, 0.1, n1 * n2)
        slope2 = rng.uniform(0.0, 0.1, n1 * n2) if joints == 2 else np.zeros(n1 * n2)
        nodes = np.column_stack([clearance, slope1, slope2])
        for _ in range(10):
            qa = rng.uniform(-reach, reach, 3)
            qb = qa + rng.uniform(-1.2, 1.2, 3) if periodic else rng.uniform(-reach, reach, 3)
            if periodic:
                turned = qa + 2 * np.pi * rng.integers(-2, 3, 3)
                assert fast._table_clearance(turned, meta, grid, nodes) == pytest.approx(
                    fast._table_clearance(qa, meta, grid, nodes), abs=1e-9)
            r = fast._table_walk(qa, qb, 0.0, 1.0, meta, grid, nodes)
            assert 0.0 <= r <= 1.0

            def bound(s):
                return fast._table_clearance(qa + s * (qb - qa), meta, grid, nodes)

            if r > 0:
                assert all(bound(s) > 0 for s in np.linspace(0.0, r, 200, endpoint=r == 1.0))
            if r == 1.0:
                whole += 1
                continue
            stopped += 1
            speed = np.abs((qb - qa)[:joints]).max()
            cell = max(h1, h2) if joints == 2 else h1
            ahead = np.linspace(r, min(1.0, r + cell / speed), 400)    # a cell along the line
            assert min(bound(s) for s in ahead) <= 1e-4, (qa, qb, r)
    assert whole > 30 and stopped > 100
