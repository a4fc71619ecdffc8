"""Clearance against analytic distances between primitives."""

import numpy as np
import pytest

from zenplan import compiling
from zenplan.collision import CollisionChecker
from zenplan.worlds import load_world

from support import MBM, ROOT, missing_robots_extra

ROBOTS = ROOT / "tests" / "data" / "robots"     # bench/robots.py's test robots and problems

URDF = """<robot name="probe">
  <link name="base"/>
  <link name="tool">
    <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><geometry>{geometry}</geometry></collision>
  </link>
  <joint name="slide" type="prismatic">
    <parent link="base"/><child link="tool"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
  </joint>
</robot>"""

WORLD = """
padding = {padding}
[robot]
urdf = "probe.urdf"
acceleration_limits = [1.0]
[[obstacles]]
name = "thing"
{obstacle}
"""


def clearance(tmp_path, geometry, obstacle, padding=0.0, q=0.0):
    (tmp_path / "probe.urdf").write_text(URDF.format(geometry=geometry))
    (tmp_path / "w.toml").write_text(WORLD.format(obstacle=obstacle, padding=padding))
    checker = CollisionChecker(load_world(str(tmp_path / "w.toml")))
    return checker, checker.clearance(np.array([q]))


SPHERE = '<sphere radius="0.1"/>'
BOX = '<box size="0.2 0.2 0.2"/>'


@pytest.mark.parametrize("geometry, obstacle, expected", [
    (SPHERE, 'type = "sphere"\nradius = 0.2\nxyz = [1.0, 0.0, 0.0]', 0.7),
    (SPHERE, 'type = "box"\nsize = [0.2, 0.2, 0.2]\nxyz = [1.0, 0.0, 0.0]', 0.8),
    (SPHERE, 'type = "box"\nsize = [0.2, 0.2, 0.2]\nxyz = [1.0, 1.0, 0.0]', np.hypot(0.9, 0.9) - 0.1),
    (BOX, 'type = "box"\nsize = [0.4, 0.4, 0.4]\nxyz = [1.0, 0.0, 0.0]', 0.7),
    (BOX, 'type = "box"\nsize = [0.4, 0.4, 0.4]\nxyz = [0.0, -0.9, 0.3]', 0.6),
])
def test_clearance_is_the_analytic_distance(tmp_path, geometry, obstacle, expected):
    checker, c = clearance(tmp_path, geometry, obstacle)
    assert c.distance == pytest.approx(expected, abs=1e-6)
    assert (c.first, c.second) == ("tool", "thing")
    assert checker.is_valid(np.array([0.0]))


def test_padding_shrinks_clearance_and_makes_close_states_invalid(tmp_path):
    obstacle = 'type = "sphere"\nradius = 0.2\nxyz = [0.35, 0.0, 0.0]'   # 0.05 m away
    checker, c = clearance(tmp_path, SPHERE, obstacle, padding=0.0)
    assert c.distance == pytest.approx(0.05, abs=1e-6) and checker.is_valid(np.array([0.0]))
    checker, c = clearance(tmp_path, SPHERE, obstacle, padding=0.08)
    assert c.distance == pytest.approx(-0.03, abs=1e-6)
    assert not checker.is_valid(np.array([0.0]))


def test_edges_sliding_past_an_obstacle(tmp_path):
    """The tool slides along z past a sphere 1 cm off its path: free; 1 cm into it: blocked."""
    checker, _ = clearance(tmp_path, SPHERE, 'type = "sphere"\nradius = 0.2\nxyz = [0.31, 0.0, 0.0]')
    assert checker.check_edge(np.array([-0.9]), np.array([0.9]))
    checker, _ = clearance(tmp_path, SPHERE, 'type = "sphere"\nradius = 0.2\nxyz = [0.29, 0.0, 0.0]')
    assert not checker.check_edge(np.array([-0.9]), np.array([0.9]))
    assert checker.is_valid(np.array([-0.9])) and checker.is_valid(np.array([0.9]))


def _exhaustive_clearance(world, q) -> float:
    """min over every robot geometry / obstacle and checked link pair of python-fcl's signed
    distance at q, padding subtracted: no bounds, no stand-ins (meshes read by trimesh)."""
    import fcl
    import pinocchio as pin

    from zenplan.collision.shapes import fcl_geometry

    checker = CollisionChecker(world)
    model, data = world.robot.model, world.robot.model.createData()
    pin.framesForwardKinematics(model, data, q)
    objects = {}
    for body in checker.bodies:
        placed = []
        for g in body.geometries:
            pose = data.oMf[body.frame].homogeneous @ g.pose
            placed.append(fcl.CollisionObject(fcl_geometry(g.shape),
                                              fcl.Transform(pose[:3, :3], pose[:3, 3])))
        objects[body.name] = placed

    def signed(a, b):
        d = fcl.distance(a, b, fcl.DistanceRequest(), fcl.DistanceResult())
        if d > 0:
            return d
        result = fcl.CollisionResult()
        if fcl.collide(a, b, fcl.CollisionRequest(num_max_contacts=16, enable_contact=True), result):
            return -max((c.penetration_depth for c in result.contacts), default=0.0)
        return 0.0

    best = np.inf
    for b, body in enumerate(checker.bodies):
        for o, obstacle in enumerate(world.obstacles):
            if checker._ignored[b, o] or obstacle.shape.kind in ("halfspace", "plane"):
                continue
            exact = fcl.CollisionObject(fcl_geometry(obstacle.shape),
                                        fcl.Transform(obstacle.pose[:3, :3], obstacle.pose[:3, 3]))
            best = min(best, *(signed(g, exact) - world.padding for g in objects[body.name]))
    for i, j in checker.checked_pairs:
        a, b = checker.bodies[i].name, checker.bodies[j].name
        best = min(best, *(signed(x, y) for x in objects[a] for y in objects[b]))
    return best


def _world(name: str):
    """A built-in world; "mbm:FAMILY", the first shared MBM problem's; "robot:ROBOT/FAMILY",
    the first fixed problem of a test robot (tests/data/robots), with its goal (rad), a
    state close to the obstacles."""
    if not name.startswith(("mbm:", "robot:")):
        return load_world(name), None
    from zenplan.worlds.moveit import load_moveit_request, moveit_world

    if name.startswith("mbm:"):
        family = MBM / "problems" / name[4:]
        urdf, srdf = MBM / "panda" / "panda.urdf", MBM / "panda" / "panda.srdf"
    else:
        robot, family_name = name[6:].split("/")
        urdf, srdf = ROBOTS / robot / f"{robot}.urdf", ROBOTS / robot / f"{robot}.srdf"
        family = ROBOTS / "problems" / f"{family_name}_{robot}"
    problem = load_moveit_request(family / "request0001.yaml")
    world = moveit_world(urdf, srdf, family / "scene0001.yaml", group=problem.group,
                         joint_values=problem.start)
    return world, np.array([problem.goal[j] for j in world.robot.joint_names])


@pytest.mark.parametrize("world_name", [
    "arm7_table", "planar2r_wall",
    pytest.param("mbm:box_panda", marks=pytest.mark.mbm),
    pytest.param("mbm:bookshelf_small_panda", marks=pytest.mark.mbm),
    pytest.param("robot:kinova_j2s6s200/cage", marks=pytest.mark.skipif(
        missing_robots_extra() is not None,
        reason="the test robots' meshes need the optional extra (pip install 'zenplan[robots]')"))])
def test_branch_and_bound_clearance_is_the_exhaustive_minimum(world_name, monkeypatch):
    """min_clearance over many states equals the exhaustive minimum of exact FCL distances
    over every state, obstacle and link pair (bounds only decide what is skipped: bounding
    spheres, the sphere layer's spheres, hulls, convex pieces)."""
    world, close = _world(world_name)
    checker = CollisionChecker(world)
    rng = np.random.default_rng(3)
    states = [q for q in rng.uniform(world.robot.lower, world.robot.upper, (60, world.robot.dof))
              if checker.is_valid(q)][:12]
    if close is not None:        # the goal in its cage, and states about it
        states += [q for q in close + rng.normal(0.0, 0.02, (12, world.robot.dof))
                   if checker.is_valid(q)][:4] + [close]
    assert len(states) >= 8
    best, where = checker.min_clearance(np.array(states))
    truth = [_exhaustive_clearance(world, q) for q in states]
    assert best.distance == pytest.approx(min(truth), abs=1e-6)
    assert truth[where] == pytest.approx(min(truth), abs=1e-6)
    for q, d in zip(states[:4], truth):
        assert checker.clearance(q).distance == pytest.approx(d, abs=1e-6)
    # while a first use's background compiler is on the spheres' bounds: the same answer
    monkeypatch.setattr(compiling, "ready", lambda part: part != "clearance")
    assert checker.min_clearance(np.array(states)) == (best, where)


def test_far_pairs_keep_their_bounding_spheres_gap(monkeypatch):
    """min_clearance's sphere bounds stop at the links' bounding spheres beyond
    CLEARANCE_REFINE_BELOW: each such bound is the bounding spheres' gap, no higher than the
    spheres' own, and every nearer bound is the spheres' own."""
    from zenplan.collision import checker as checker_module

    world, _ = _world("arm7_table")
    checker = CollisionChecker(world)
    rng = np.random.default_rng(5)
    states = rng.uniform(world.robot.lower, world.robot.upper, (40, world.robot.dof))
    coarse = checker._sphere_bounds(states)
    refine_below = checker_module.CLEARANCE_REFINE_BELOW
    monkeypatch.setattr(checker_module, "CLEARANCE_REFINE_BELOW", np.inf)
    fine = checker._sphere_bounds(states)
    far = 0
    for c, f in zip(coarse, fine):
        assert (c <= f).all()
        assert (c[c < refine_below] == f[c < refine_below]).all()
        far += int((c < f).sum())
    assert far > 0                       # some pairs were far, and kept the coarser bound
