"""Test robots beyond the Panda, built from example-robot-data descriptions: URDF + SRDF
written into a folder given on the command line (never into the repo's packages).

Usage: python bench/robots.py --out /tmp/zenplan-robots [--robot ur5_gripper ...]
       [--samples 10000] [--seed 1] [--mesh-uris package|absolute]

Robots (ROBOTS below), each written as OUT/NAME/NAME.urdf and OUT/NAME/NAME.srdf:

- ur5_gripper: the UR5 of example-robot-data (6 revolute joints, limits as shipped) with a
  force-torque sensor link (a cylinder on a fixed joint at the tool flange), a Franka hand
  on a fixed joint after it and the hand's two prismatic finger joints (outside the planning
  group, so locked). Collision geometry is the high-resolution visual meshes of the arm, the
  hand and the fingers (COLLADA, thousands to tens of thousands of triangles per link).
- ur5_gripper_coarse: the same links, joints and frames with the shipped collision meshes
  (a few hundred triangles per link) and the Franka fingers' collision boxes: the same
  problems run on both tell what fine meshes cost.
- kinova_j2s6s200: the Kinova Jaco2 6-DoF arm with its two-finger hand (the hand mesh alone
  has tens of thousands of triangles). The shipped URDF's continuous joints become revolute
  within their stated limits (+-2 pi rad, what zenplan reads a continuous joint as too:
  worlds/urdf.py) and its fixed finger joints revolute again as on the real hand, outside the planning group.

Every robot gets a `tcp` link on a fixed joint: z along the approach direction, y along the
fingers' opening, at the grasp point. The SRDF holds the planning group `arm` (a chain from
the base to `tcp`: the arm joints only), a `gripper` group and end effector, the group
states `home` (arm) and `open` (fingers), and disable_collisions for: pairs joined by a joint
(through links without geometry too: "Adjacent"), pairs in collision in at least 95% of the
sampled states ("Always") and pairs never in collision in any sampled state ("Never"). The
states are sampled as MoveIt's setup assistant does (uniform in the limits of every joint,
finger joints included, mimic joints following), `--samples` of them (its default density:
10000), from `--seed`, checked with exact python-fcl on the collision geometry as zenplan
loads it; the same arguments give the same files.

Meshes stay in the installed example-robot-data package: `package://example-robot-data/...`
URIs (zenplan resolves them against the installed package, see worlds/urdf.py) or, with
`--mesh-uris absolute`, absolute paths on this machine.
"""

from __future__ import annotations

import argparse
import copy
import math
import sys
import time
import xml.etree.ElementTree as ET
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from zenplan.worlds.erd import erd_robots_dir
from zenplan.worlds.model import frame_id

ERD_PACKAGE = "package://example-robot-data/robots/"
# a pair colliding in at least this fraction of the sampled states is "Always" in collision
ALWAYS_FRACTION = 0.95
DEFAULT_SAMPLES = 10_000


@dataclass(frozen=True)
class RobotSpec:
    """How one test robot is built and what its SRDF says.

    build(erd) returns the URDF root element (erd: the installed robots/ folder), meshes
    named by package://example-robot-data/robots/... URIs. base_link: the arm chain's root; home: rad per arm joint; open: finger joint values (rad or m) the
    problems lock them at; gripper_links: the end effector's links.
    """

    name: str
    summary: str
    build: Callable[[Path], ET.Element]
    base_link: str
    home: dict[str, float]
    open: dict[str, float]
    gripper_links: tuple[str, ...]


def _ur5_with_hand(erd: Path, fine: bool) -> ET.Element:
    """The UR5, a force-torque sensor link and a Franka hand (fine: visual meshes collide)."""
    root = ET.parse(erd / "ur_description" / "urdf" / "ur5_robot.urdf").getroot()
    _drop(root, ("gazebo", "transmission"))
    if fine:
        for mesh in root.iterfind("link/collision/geometry/mesh"):
            visual = mesh.get("filename").replace("/collision/", "/visual/").replace(".stl", ".dae")
            mesh.set("filename", visual)
    root.set("name", "ur5_gripper" if fine else "ur5_gripper_coarse")

    # force-torque sensor: 75 mm across, 37.5 mm high, on the tool flange (tool0, z out)
    sensor_length, sensor_radius = 0.0375, 0.0375
    sensor = _link(root, "ft_sensor", mass=0.3, com=(0, 0, sensor_length / 2))
    for tag in ("visual", "collision"):
        element = ET.SubElement(sensor, tag)
        ET.SubElement(element, "origin", xyz=_xyz(0, 0, sensor_length / 2), rpy="0 0 0")
        ET.SubElement(ET.SubElement(element, "geometry"), "cylinder",
                      radius=repr(sensor_radius), length=repr(sensor_length))
    _fixed(root, "tool0-ft_sensor", "tool0", "ft_sensor", (0, 0, 0), (0, 0, 0))

    panda = ET.parse(erd / "panda_description" / "urdf" / "panda.urdf").getroot()
    for name in ("panda_hand", "panda_leftfinger", "panda_rightfinger"):
        link = copy.deepcopy(_find(panda, "link", name))
        if fine:
            for collision in link.findall("collision"):
                link.remove(collision)
            for visual in link.findall("visual"):
                collision = copy.deepcopy(visual)
                collision.tag = "collision"
                link.insert(list(link).index(visual) + 1, collision)
        root.append(link)
    _fixed(root, "ft_sensor-panda_hand", "ft_sensor", "panda_hand", (0, 0, sensor_length), (0, 0, 0))
    for name in ("panda_finger_joint1", "panda_finger_joint2"):
        root.append(copy.deepcopy(_find(panda, "joint", name)))
    _link(root, "tcp")
    _fixed(root, "panda_hand-tcp", "panda_hand", "tcp", (0, 0, 0.1034), (0, 0, 0))
    return root


def _kinova(erd: Path) -> ET.Element:
    """The Kinova Jaco2 j2s6s200 with its two-finger hand, joints made plannable."""
    root = ET.parse(erd / "kinova_description" / "robots" / "kinova.urdf").getroot()
    _drop(root, ("gazebo", "transmission"))
    for joint in root.findall("joint"):
        if joint.find("parent") is None:       # the transmission stubs' <joint name=...>
            root.remove(joint)
    for joint in root.findall("joint"):
        continuous = joint.get("type") == "continuous"
        fixed_finger = joint.get("type") == "fixed" and "finger" in joint.get("name")
        if continuous or fixed_finger:
            joint.set("type", "revolute")
    root.set("name", "kinova_j2s6s200")
    # the grasp point between the finger tips, 160 mm from the wrist along -z of link 6
    # (where the shipped end-effector frame sits); z along the approach, y along the
    # fingers' opening (the fingers sit at +-y of link 6)
    _link(root, "tcp")
    _fixed(root, "j2s6s200_link_6-tcp", "j2s6s200_link_6", "tcp", (0, 0, -0.16), (math.pi, 0, 0))
    return root


ROBOTS = {spec.name: spec for spec in (
    RobotSpec(
        name="ur5_gripper",
        summary="UR5 + force-torque sensor + Franka hand, high-resolution meshes collide",
        build=lambda erd: _ur5_with_hand(erd, fine=True),
        base_link="base_link",
        home={"shoulder_pan_joint": 0.0, "shoulder_lift_joint": -math.pi / 2,
              "elbow_joint": math.pi / 2, "wrist_1_joint": -math.pi / 2,
              "wrist_2_joint": -math.pi / 2, "wrist_3_joint": 0.0},
        open={"panda_finger_joint1": 0.04},
        gripper_links=("ft_sensor", "panda_hand", "panda_leftfinger", "panda_rightfinger", "tcp")),
    RobotSpec(
        name="ur5_gripper_coarse",
        summary="ur5_gripper with the shipped low-resolution collision meshes",
        build=lambda erd: _ur5_with_hand(erd, fine=False),
        base_link="base_link",
        home={"shoulder_pan_joint": 0.0, "shoulder_lift_joint": -math.pi / 2,
              "elbow_joint": math.pi / 2, "wrist_1_joint": -math.pi / 2,
              "wrist_2_joint": -math.pi / 2, "wrist_3_joint": 0.0},
        open={"panda_finger_joint1": 0.04},
        gripper_links=("ft_sensor", "panda_hand", "panda_leftfinger", "panda_rightfinger", "tcp")),
    RobotSpec(
        name="kinova_j2s6s200",
        summary="Kinova Jaco2 6-DoF with its two-finger hand, shipped high-resolution meshes",
        build=_kinova,
        base_link="base",
        home={"j2s6s200_joint_1": 4.8047, "j2s6s200_joint_2": 2.9248,
              "j2s6s200_joint_3": 1.0020, "j2s6s200_joint_4": 4.2032,
              "j2s6s200_joint_5": 1.4459, "j2s6s200_joint_6": 1.3234},
        open={"j2s6s200_joint_finger_1": 0.0, "j2s6s200_joint_finger_tip_1": 0.0,
              "j2s6s200_joint_finger_2": 0.0, "j2s6s200_joint_finger_tip_2": 0.0},
        gripper_links=("j2s6s200_link_finger_1", "j2s6s200_link_finger_tip_1",
                       "j2s6s200_link_finger_2", "j2s6s200_link_finger_tip_2", "tcp")),
)}


def build(name: str, out: Path, *, samples: int = DEFAULT_SAMPLES, seed: int = 1,
          mesh_uris: str = "package", log=None) -> tuple[Path, Path]:
    """Write OUT/NAME/NAME.urdf and .srdf for robot `name` of ROBOTS; returns their paths.

    samples: random states for the "Never"/"Always" collision pairs, drawn from `seed`.
    mesh_uris: "package" (package://example-robot-data/...) or "absolute" (file paths).
    """
    if name not in ROBOTS:
        raise SystemExit(f"unknown robot {name!r}; known: {', '.join(ROBOTS)}")
    spec = ROBOTS[name]
    erd = erd_robots_dir(f"robot {name}")
    folder = Path(out) / name
    folder.mkdir(parents=True, exist_ok=True)
    urdf_path, srdf_path = folder / f"{name}.urdf", folder / f"{name}.srdf"
    root = spec.build(erd)
    for mesh in root.iter("mesh"):
        filename = mesh.get("filename")
        if not filename.startswith(ERD_PACKAGE):
            raise SystemExit(f"{name}: mesh {filename} is not in example-robot-data")
        if mesh_uris == "absolute":
            mesh.set("filename", str(erd / filename.removeprefix(ERD_PACKAGE)))
    _write(root, urdf_path, f"{name}: {spec.summary}. Written by bench/robots.py from "
                            "example-robot-data; do not edit by hand.")
    started = time.monotonic()
    reasons = disabled_collisions(urdf_path, samples=samples, seed=seed)
    if log:
        log(f"{name}: {samples} sampled states, {len(reasons)} disabled pairs "
            f"({time.monotonic() - started:.1f} s)")
    _write(_srdf(spec, root, reasons), srdf_path,
           f"{name}: planning group, states and disabled collisions. Written by "
           f"bench/robots.py ({samples} samples, seed {seed}); do not edit by hand.")
    return urdf_path, srdf_path


def disabled_collisions(urdf_path: Path, *, samples: int, seed: int) -> dict[tuple[str, str], str]:
    """{(link1, link2) sorted: reason} for the SRDF: "Adjacent", "Always" or "Never".

    Every joint, finger joints included, is sampled uniformly in its limits (mimic joints
    follow their master); each pair of links with geometry is checked with exact
    python-fcl at every state.
    """
    import fcl
    import pinocchio as pin

    from zenplan.collision.shapes import fcl_geometry
    from zenplan.worlds.urdf import load_robot

    root = ET.parse(urdf_path).getroot()
    geometries = load_robot(urdf_path).geometries
    links = sorted({g.link for g in geometries})
    stripped = copy.deepcopy(root)
    for link in stripped.findall("link"):
        for tag in ("visual", "collision"):
            for element in link.findall(tag):
                link.remove(element)
    model = pin.buildModelFromXML(ET.tostring(stripped, encoding="unicode"))
    data = model.createData()
    mimic = {}
    for joint in root.findall("joint"):
        m = joint.find("mimic")
        if m is not None:
            mimic[joint.get("name")] = (m.get("joint"), float(m.get("multiplier", 1.0)),
                                        float(m.get("offset", 0.0)))
    idx = {model.names[j]: model.joints[j].idx_q for j in range(1, model.njoints)}
    free = [j for j in range(1, model.njoints) if model.names[j] not in mimic]

    reasons = {pair: "Adjacent" for pair in _adjacent(root, set(links))}
    pairs = [(a, b) for i, a in enumerate(links) for b in links[i + 1:] if (a, b) not in reasons]
    objects = {link: [] for link in links}
    for g in geometries:
        objects[g.link].append((fcl.CollisionObject(fcl_geometry(g.shape)), g.pose,
                                frame_id(model, g.link)))
    hits = dict.fromkeys(pairs, 0)
    rng = np.random.default_rng(seed)
    request = fcl.CollisionRequest()
    for _ in range(samples):
        q = pin.neutral(model)
        for j in free:
            k = model.joints[j].idx_q
            q[k] = rng.uniform(model.lowerPositionLimit[k], model.upperPositionLimit[k])
        for name, (master, multiplier, offset) in mimic.items():
            q[idx[name]] = multiplier * q[idx[master]] + offset
        pin.framesForwardKinematics(model, data, q)
        for parts in objects.values():
            for obj, local, frame in parts:
                T = data.oMf[frame].homogeneous @ local
                obj.setTransform(fcl.Transform(T[:3, :3], T[:3, 3]))
        for a, b in pairs:
            if any(fcl.collide(x, y, request, fcl.CollisionResult())
                   for x, _, _ in objects[a] for y, _, _ in objects[b]):
                hits[(a, b)] += 1
    for pair, n in hits.items():
        if n == 0:
            reasons[pair] = "Never"
        elif n >= ALWAYS_FRACTION * samples:
            reasons[pair] = "Always"
    return dict(sorted(reasons.items()))


def _adjacent(root: ET.Element, with_geometry: set[str]) -> set[tuple[str, str]]:
    """Link pairs joined by one joint, where links without geometry are passed through (as
    MoveIt's setup assistant does): each link with geometry and its nearest relatives with
    geometry up and down the tree."""
    parent = {j.find("child").get("link"): j.find("parent").get("link") for j in root.findall("joint")}
    pairs = set()
    for link in with_geometry:
        up = parent.get(link)
        while up is not None and up not in with_geometry:
            up = parent.get(up)
        if up is not None:
            pairs.add(tuple(sorted((link, up))))
    return pairs


def _srdf(spec: RobotSpec, urdf: ET.Element, reasons: dict) -> ET.Element:
    root = ET.Element("robot", name=urdf.get("name"))
    arm = ET.SubElement(root, "group", name="arm")
    ET.SubElement(arm, "chain", base_link=spec.base_link, tip_link="tcp")
    gripper = ET.SubElement(root, "group", name="gripper")
    for link in spec.gripper_links:
        ET.SubElement(gripper, "link", name=link)
    for name, group, values in (("home", "arm", spec.home), ("open", "gripper", spec.open)):
        state = ET.SubElement(root, "group_state", name=name, group=group)
        for joint, value in values.items():
            ET.SubElement(state, "joint", name=joint, value=repr(float(value)))
    parent = _find(urdf, "joint", None, child=spec.gripper_links[0]).find("parent").get("link")
    ET.SubElement(root, "end_effector", name="gripper", parent_link=parent, group="gripper",
                  parent_group="arm")
    for (a, b), reason in reasons.items():
        ET.SubElement(root, "disable_collisions", link1=a, link2=b, reason=reason)
    return root


def _find(root: ET.Element, tag: str, name: str | None, child: str | None = None) -> ET.Element:
    for element in root.findall(tag):
        if (name is None or element.get("name") == name) and (
                child is None or element.find("child").get("link") == child):
            return element
    raise SystemExit(f"no <{tag}> {name or child} in the example-robot-data description")


def _drop(root: ET.Element, tags: tuple[str, ...]) -> None:
    for tag in tags:
        for element in root.findall(tag):
            root.remove(element)


def _xyz(*values: float) -> str:
    return " ".join(repr(float(v)) for v in values)


def _link(root: ET.Element, name: str, mass: float = 0.0, com=(0.0, 0.0, 0.0)) -> ET.Element:
    """A link with a point-like inertial: mass kg at com (m); inertia of a 2 cm solid ball."""
    link = ET.SubElement(root, "link", name=name)
    inertial = ET.SubElement(link, "inertial")
    ET.SubElement(inertial, "origin", xyz=_xyz(*com), rpy="0 0 0")
    ET.SubElement(inertial, "mass", value=repr(mass))
    i = repr(0.4 * mass * 0.02**2)
    ET.SubElement(inertial, "inertia", ixx=i, ixy="0", ixz="0", iyy=i, iyz="0", izz=i)
    return link


def _fixed(root: ET.Element, name: str, parent: str, child: str, xyz, rpy) -> None:
    joint = ET.SubElement(root, "joint", name=name, type="fixed")
    ET.SubElement(joint, "parent", link=parent)
    ET.SubElement(joint, "child", link=child)
    ET.SubElement(joint, "origin", xyz=_xyz(*xyz), rpy=_xyz(*rpy))


def _write(root: ET.Element, path: Path, note: str) -> None:
    root = copy.deepcopy(root)
    for element in root.iter():
        element.tail = None
        if element.text is not None and not element.text.strip():
            element.text = None
    ET.indent(root, space="  ")
    text = ET.tostring(root, encoding="unicode")
    if "--" in note:
        raise ValueError("an XML comment cannot hold '--'")
    path.write_text(f'<?xml version="1.0"?>\n<!-- {note} -->\n{text}\n')


def triangle_counts(urdf_path: Path) -> dict[str, int]:
    """Triangles of each link's collision geometry as zenplan loads it (meshes only)."""
    from zenplan.worlds.urdf import load_robot

    counts: dict[str, int] = {}
    for g in load_robot(urdf_path).geometries:
        if g.shape.kind == "mesh":
            counts[g.link] = counts.get(g.link, 0) + len(g.shape.faces)
    return counts


def main(args=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, required=True, help="folder to write NAME/NAME.urdf, .srdf into")
    parser.add_argument("--robot", action="append", choices=sorted(ROBOTS),
                        help="robot to build (repeatable; default: all)")
    parser.add_argument("--samples", type=int, default=DEFAULT_SAMPLES,
                        help=f"sampled states for the disabled collision pairs (default {DEFAULT_SAMPLES})")
    parser.add_argument("--seed", type=int, default=1, help="seed of the sampled states")
    parser.add_argument("--mesh-uris", choices=("package", "absolute"), default="package",
                        help="package://example-robot-data/... (default) or absolute file paths")
    args = parser.parse_args(args)

    def log(message: str) -> None:
        print(message, file=sys.stderr, flush=True)

    for name in args.robot or list(ROBOTS):
        urdf, srdf = build(name, args.out, samples=args.samples, seed=args.seed,
                           mesh_uris=args.mesh_uris, log=log)
        counts = triangle_counts(urdf)
        finest = ", ".join(f"{link} {n}" for link, n in sorted(counts.items(), key=lambda kv: -kv[1])[:3])
        log(f"{name}: {urdf} and {srdf.name}; {sum(counts.values())} mesh triangles, finest: {finest}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
