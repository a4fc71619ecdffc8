import shutil

import numpy as np
import pytest

from zenplan.errors import UnknownWorld, WorldFileError
from zenplan.worlds import builtin_worlds, load_world
from zenplan.worlds.builtin import DATA_DIR


def test_builtin_worlds_load():
    assert {"planar2r_wall", "arm7_table"} <= set(builtin_worlds())
    for name in builtin_worlds():
        world = load_world(name)
        robot = world.robot
        assert robot.dof == len(robot.joint_names) == robot.model.nq
        for q in world.configurations.values():
            assert q.shape == (robot.dof,)
            assert np.all(q >= robot.lower) and np.all(q <= robot.upper)


def test_planar2r_matches_the_notes_conventions():
    robot = load_world("planar2r_wall").robot
    import pinocchio as pin

    data = robot.model.createData()
    q = np.array([0.4, -0.9])
    pin.framesForwardKinematics(robot.model, data, q)
    tip = data.oMf[robot.model.getFrameId("tip")].translation
    # q1 from the horizontal, q2 relative to link 1, vertical x-z plane
    expected = [np.cos(0.4) + np.cos(0.4 - 0.9), 0.0, np.sin(0.4) + np.sin(0.4 - 0.9)]
    np.testing.assert_allclose(tip, expected, atol=1e-12)
    np.testing.assert_allclose(robot.effort_limit, [80.0, 40.0])


def test_unknown_world_lists_builtins():
    with pytest.raises(UnknownWorld, match="planar2r_wall"):
        load_world("no_such_world")


def _write_world(tmp_path, text):
    shutil.copy(DATA_DIR / "planar2r.urdf", tmp_path / "planar2r.urdf")
    path = tmp_path / "w.toml"
    path.write_text(text)
    return str(path)


GOOD = """
[robot]
urdf = "planar2r.urdf"
acceleration_limits = [5.0, 5.0]
[[obstacles]]
name = "ball"
type = "sphere"
radius = 0.1
xyz = [1.5, 0.0, 1.0]
[configurations]
home = [0.0, 0.0]
"""


def test_world_file_from_path(tmp_path):
    world = load_world(_write_world(tmp_path, GOOD))
    assert world.obstacles[0].name == "ball"
    np.testing.assert_allclose(world.obstacles[0].pose[:3, 3], [1.5, 0, 1])


@pytest.mark.parametrize("bad, needle", [
    (GOOD.replace('radius = 0.1', 'radius = "big"'), "obstacles[0].radius"),
    (GOOD.replace('type = "sphere"', 'type = "blob"'), "obstacles[0].type"),
    ("colour = 3\n" + GOOD, "colour: unknown key"),
    (GOOD.replace("[robot]", "[robot]\nbase = 1"), "robot.base: unknown key"),
    (GOOD.replace("home = [0.0, 0.0]", "home = [0.0]"), "configurations.home"),
    (GOOD.replace('urdf = "planar2r.urdf"', 'urdf = "missing.urdf"'), "missing.urdf"),
    (GOOD.replace("[robot]", "[robot\n"), "cannot read world file"),
    (GOOD.replace("xyz = [1.5, 0.0, 1.0]", "xyz = [1.5, nan, 1.0]"), "obstacles[0].xyz"),
])
def test_bad_world_files_name_file_and_key(tmp_path, bad, needle):
    path = _write_world(tmp_path, bad)
    with pytest.raises(WorldFileError) as err:
        load_world(path)
    assert needle in err.value.message
    assert "w.toml" in err.value.message or "missing.urdf" in err.value.message


def test_world_file_errors_give_the_line(tmp_path):
    bad = GOOD.replace('radius = 0.1', 'radius = "big"')
    with pytest.raises(WorldFileError, match=r"obstacles\[0\]\.radius .* \(line 8\)"):
        load_world(_write_world(tmp_path, bad))
    with pytest.raises(WorldFileError, match=r"robot\.base: unknown key.*\(line 3\)"):
        load_world(_write_world(tmp_path, GOOD.replace("[robot]", "[robot]\nbase = 1")))


def test_mesh_halfspace_and_quaternion_obstacles(tmp_path):
    """A mesh file (STL via trimesh), a halfspace floor and a quaternion pose all load and collide."""
    import trimesh

    from zenplan.collision import CollisionChecker

    trimesh.creation.box(extents=[0.4, 0.4, 0.4]).export(tmp_path / "crate.stl")
    text = GOOD.replace('''[configurations]''', '''[[obstacles]]
name = "crate"
type = "mesh"
mesh = "crate.stl"
scale = 0.5
xyz = [0.0, 0.0, 1.9]
quat_xyzw = [0.0, 0.0, 0.3826834, 0.9238795]
[[obstacles]]
name = "floor"
type = "halfspace"
normal = [0.0, 0.0, 1.0]
offset = -0.3
[configurations]''')
    world = load_world(_write_world(tmp_path, text))
    crate = world.obstacles[1]
    assert crate.shape.kind == "mesh" and np.allclose(np.ptp(crate.shape.vertices, axis=0), 0.2)
    np.testing.assert_allclose(crate.pose[:3, :3] @ [1, 0, 0], [np.cos(np.pi / 4), np.sin(np.pi / 4), 0],
                               atol=1e-6)
    checker = CollisionChecker(world)
    assert checker.is_valid(np.array([0.0, 0.0]))
    up = np.array([np.pi / 2, 0.0])            # arm straight up: tip at z = 2 inside the crate
    assert [c.second for c in checker.contacts(up)] == ["crate"] and not checker.is_valid(up)
    down = np.array([-0.3, 0.0])               # tip at z = -0.59, below the floor
    assert "floor" in [c.second for c in checker.contacts(down)] and not checker.is_valid(down)
    assert not checker.check_edge(np.array([0.0, 0.0]), up)


def test_package_uris_resolve_beside_the_urdf_then_in_installed_package_roots(tmp_path, monkeypatch):
    """`package://pkg/...` is looked up beside the URDF first, then under ROS_PACKAGE_PATH
    entries, AMENT_PREFIX_PATH entries' share/ folders and the cmeel prefix's share/."""
    from zenplan.worlds.urdf import package_roots, resolve_mesh_path

    ros, ament = tmp_path / "ros", tmp_path / "ament"
    for mesh in (ros / "crates" / "meshes" / "crate.stl",
                 ament / "share" / "bins" / "meshes" / "bin.stl"):
        mesh.parent.mkdir(parents=True)
        mesh.write_text("solid empty\nendsolid empty\n")
    urdf_dir = tmp_path / "robot" / "urdf"
    urdf_dir.mkdir(parents=True)
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(ros))
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(ament))
    assert package_roots()[:2] == [ros, ament / "share"]
    assert resolve_mesh_path("package://crates/meshes/crate.stl", urdf_dir) == \
        ros / "crates" / "meshes" / "crate.stl"
    assert resolve_mesh_path("package://bins/meshes/bin.stl", urdf_dir) == \
        ament / "share" / "bins" / "meshes" / "bin.stl"
    beside = urdf_dir.parent / "meshes" / "crate.stl"     # package layout beside the URDF wins
    beside.parent.mkdir()
    beside.write_text("solid empty\nendsolid empty\n")
    assert resolve_mesh_path("package://crates/meshes/crate.stl", urdf_dir) == beside
    # not found anywhere: the first candidate, beside the URDF, for the error message
    assert resolve_mesh_path("package://nowhere/m.stl", urdf_dir) == urdf_dir / "nowhere" / "m.stl"


VISUAL_URDF = """<robot name="two">
  <material name="steel"><color rgba="0.2 0.4 0.6 1"/></material>
  <link name="base">
    <visual><origin xyz="0 0 0.05"/><geometry><box size="0.2 0.2 0.1"/></geometry>
      <material name="steel"/></visual>
    <collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <link name="arm">
    <visual name="arm_mesh"><origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><mesh filename="meshes/arm.stl" scale="2 2 2"/></geometry>
      <material name="red"><color rgba="1 0 0 0.5"/></material></visual>
    <visual><geometry><sphere radius="0.03"/></geometry></visual>
  </link>
  <link name="tool">
    <visual><geometry><mesh filename="package://meshes/missing.dae"/></geometry></visual>
    <collision><geometry><capsule radius="0.02" length="0.1"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
  <joint name="j2" type="fixed"><parent link="arm"/><child link="tool"/></joint>
</robot>"""


def test_link_visuals_read_shapes_poses_and_colours_and_name_unreadable_links(tmp_path):
    import trimesh

    from zenplan.worlds.urdf import link_visuals

    (tmp_path / "meshes").mkdir()
    trimesh.creation.box(extents=[0.1, 0.02, 0.02]).export(tmp_path / "meshes" / "arm.stl")
    (tmp_path / "two.urdf").write_text(VISUAL_URDF)
    visuals, unreadable = link_visuals(tmp_path / "two.urdf")
    by_name = {v.name: v for v in visuals}
    assert sorted(by_name) == ["arm/visual1", "arm_mesh", "base/visual0"]
    base, mesh, sphere = by_name["base/visual0"], by_name["arm_mesh"], by_name["arm/visual1"]
    assert base.link == "base" and base.shape.size == (0.2, 0.2, 0.1)
    assert base.rgba == (0.2, 0.4, 0.6, 1.0)                      # the robot-level material
    np.testing.assert_allclose(base.pose[:3, 3], [0.0, 0.0, 0.05])
    assert mesh.rgba == (1.0, 0.0, 0.0, 0.5) and mesh.shape.kind == "mesh"
    np.testing.assert_allclose(np.ptp(mesh.shape.vertices, axis=0), [0.2, 0.04, 0.04])  # scale 2
    np.testing.assert_allclose(mesh.pose[:3, :3] @ [0, 0, 1], [1, 0, 0], atol=1e-12)
    assert sphere.rgba is None and sphere.shape.radius == 0.03
    assert list(unreadable) == ["tool"] and "missing.dae not found" in unreadable["tool"]


# a planar arm on a wheeled base: the wheel (continuous, outside the group) is locked, j1
# (continuous) plans over two turns each way, j2 is revolute; a post in front of the base
# (at j1 = 0) blocks the way round through 0
CONTINUOUS_URDF = """<robot name="endless">
  <link name="base"><collision><origin xyz="0 0 -0.05"/><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
  <link name="wheel">{inertia}<collision><geometry><sphere radius="0.02"/></geometry></collision></link>
  <link name="l1">{inertia}<collision><origin xyz="0.25 0 0"/><geometry><box size="0.5 0.05 0.05"/></geometry></collision></link>
  <link name="l2">{inertia}<collision><origin xyz="0.2 0 0"/><geometry><box size="0.4 0.05 0.05"/></geometry></collision></link>
  <joint name="wheel_joint" type="continuous"><parent link="base"/><child link="wheel"/>
    <origin xyz="0 0.3 0"/><axis xyz="0 1 0"/></joint>
  <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/>{limit}</joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.5 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
</robot>"""
INERTIA = ('<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" '
           'ixz="0" iyz="0"/></inertial>')


def _continuous_world(tmp_path, limit='<limit effort="10" velocity="1"/>'):
    (tmp_path / "endless.urdf").write_text(CONTINUOUS_URDF.format(inertia=INERTIA, limit=limit))
    (tmp_path / "endless.srdf").write_text(
        '<robot name="endless"><group name="arm"><joint name="j1"/><joint name="j2"/></group>'
        '</robot>')
    (tmp_path / "w.toml").write_text(
        'name = "endless"\n[robot]\nurdf = "endless.urdf"\nsrdf = "endless.srdf"\n'
        'group = "arm"\n[[obstacles]]\nname = "post"\ntype = "box"\nsize = [0.1, 0.1, 1.0]\n'
        'xyz = [0.6, 0.0, 0.3]\n')
    return tmp_path / "w.toml"


def test_continuous_joints_plan_as_revolute_over_two_turns_and_lock_outside_the_group(tmp_path):
    """A continuous joint plans as a revolute one within +-2 pi (its velocity and effort
    kept); one outside the group is locked. A motion from j1 = 2.5 to j1 = 3.8 rad crosses
    pi (the arm pointing away from the post; the way round through 0 hits it); a continuous
    planning joint without velocity and effort limits is named."""
    from zenplan.pipeline import run

    world = load_world(str(_continuous_world(tmp_path)))
    robot = world.robot
    assert robot.joint_names == ("j1", "j2")
    np.testing.assert_allclose(robot.lower, [-2 * np.pi, -2.0])
    np.testing.assert_allclose(robot.upper, [2 * np.pi, 2.0])
    np.testing.assert_allclose(robot.velocity_limit, [1.0, 1.0])
    assert dict(robot.locked) == {"wheel_joint": 0.0}
    answer = run({"world": str(tmp_path / "w.toml"), "start": [2.5, 0.3], "goal": [3.8, -0.3],
                  "planner": {"seed": 1}}).to_dict()
    assert answer["status"] == "SUCCESS", answer["message"]
    q = np.asarray(answer["trajectory"]["q"])
    np.testing.assert_allclose(q[-1], [3.8, -0.3], atol=1e-9)
    assert q[:, 0].min() >= 2.5 - 1e-6 and q[:, 0].max() <= 3.8 + 1e-6
    with pytest.raises(WorldFileError, match="joint j1 needs <limit>"):
        load_world(str(_continuous_world(tmp_path, limit="")))


def test_a_link_and_a_joint_of_one_name_load_and_the_link_is_meant(tmp_path):
    """Some URDFs name a fixed joint after its child link (the Unitree Z1's gripperStator);
    pinocchio then has two frames of that name. The link's is the one zenplan uses: the
    checker's bodies, a payload, IK to the frame."""
    from zenplan.collision import CollisionChecker
    from zenplan.planner.goals import PoseGoal
    from zenplan.planner.ik import solve_pose

    urdf = CONTINUOUS_URDF.format(inertia=INERTIA, limit='<limit effort="10" velocity="1"/>')
    wheel = urdf[urdf.index('  <link name="wheel">'):urdf.index('  <link name="l1">')]
    wheel_joint = urdf[urdf.index('  <joint name="wheel_joint"'):urdf.index('  <joint name="j1"')]
    urdf = urdf.replace(wheel, "").replace(wheel_joint, "")      # every joint plans here
    urdf = urdf.replace("</robot>", '<link name="tool"><collision><geometry><sphere radius="0.03"/>'
                        '</geometry></collision></link><joint name="tool" type="fixed">'
                        '<parent link="l2"/><child link="tool"/><origin xyz="0.45 0 0"/></joint></robot>')
    (tmp_path / "named.urdf").write_text(urdf)
    (tmp_path / "w.toml").write_text('[robot]\nurdf = "named.urdf"\n')
    world = load_world(str(tmp_path / "w.toml"))
    checker = CollisionChecker(world)
    assert "tool" in [b.name for b in checker.bodies]
    assert checker.is_valid(np.array([0.0, 1.0]))
    # the tool 0.95 m out along the stretched arm (j1 = j2 = 0): IK finds a state putting it there
    goal = PoseGoal("tool", np.array([0.5 + 0.45, 0.0, 0.3]))
    [q, *_] = solve_pose(checker, goal, seed=1)
    import pinocchio as pin
    model, data = world.robot.model, world.robot.model.createData()
    pin.framesForwardKinematics(model, data, q)
    tool = [f for f in range(len(model.frames)) if model.frames[f].name == "tool"
            and model.frames[f].type == pin.FrameType.BODY][0]
    np.testing.assert_allclose(data.oMf[tool].translation, goal.position, atol=2e-3)


def test_srdf_group_states_name_configurations_of_a_urdf_world(tmp_path):
    """A world given as URDF + SRDF ({"urdf", "srdf"}, and so erd:NAME) offers the SRDF's
    group states as named starts and goals: those of its planning group that set every
    planning joint (any group's without a group); a state setting only some is not one."""
    from zenplan.pipeline import load_problem
    from zenplan.request import parse_request

    arm = [f"arm7_joint{i}" for i in range(1, 8)]
    ready = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
    bent = [0.3, -0.5, 0.2, -2.0, 0.1, 1.8, 0.6]

    def state(group, name, values, joints=arm):
        body = "".join(f'<joint name="{j}" value="{v}"/>' for j, v in zip(joints, values))
        return f'<group_state name="{name}" group="{group}">{body}</group_state>'

    srdf = tmp_path / "arm7.srdf"
    srdf.write_text(
        '<robot name="arm7"><group name="arm"><chain base_link="arm7_link0" '
        'tip_link="arm7_link7"/></group><group name="other"><joint name="arm7_joint1"/>'
        f'</group>{state("arm", "ready", ready)}{state("other", "bent", bent)}'
        f'{state("arm", "wrist", [0.5], ["arm7_joint7"])}</robot>')
    urdf = str(DATA_DIR / "arm7.urdf")
    for group, names in (("arm", {"ready"}), (None, {"ready", "bent"})):
        world = {"urdf": urdf, "srdf": str(srdf), **({"group": group} if group else {})}
        problem = load_problem(parse_request({"world": world, "start": "ready", "goal": "ready"}))
        assert set(problem.world.configurations) == names
        np.testing.assert_array_equal(problem.start, ready)
    with pytest.raises(Exception, match="no configuration 'wrist'; it defines: bent, ready"):
        load_problem(parse_request({"world": {"urdf": urdf, "srdf": str(srdf)},
                                    "start": "wrist", "goal": "ready"}))
