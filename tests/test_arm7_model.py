"""arm7.urdf against the published Franka Emika Panda parameters, and arm7_table's configurations.

The model is built the way zenplan's loader builds it: pinocchio gets the URDF
text with its <collision> elements removed (capsules are a zenplan extension).
"""

import math
import re
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

DATA = Path(__file__).resolve().parents[1] / "worlds" / "data"
URDF = DATA / "arm7.urdf"
WORLD = DATA / "arm7_table.toml"

JOINTS = [f"arm7_joint{i}" for i in range(1, 8)]
LINKS = [f"arm7_link{i}" for i in range(8)] + ["arm7_hand"]

# Franka documentation, modified (Craig) DH: row i is T_{i-1,i} = Rx(alpha) Tx(a) Rz(q_i) Tz(d)
DH_A = [0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088]
DH_D = [0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0]
DH_ALPHA = [0.0, -math.pi / 2, math.pi / 2, math.pi / 2, -math.pi / 2, math.pi / 2, math.pi / 2]
FLANGE_D = 0.107
HAND_YAW = -math.pi / 4          # Franka Hand mounted on the flange rotated -45 deg about z

# Franka datasheet
LOWER = [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973]
UPPER = [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973]
VELOCITY = [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]
EFFORT = [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0]
ACCELERATION = [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]

# Gaz et al. 2019 identified masses of link1..link7 (kg); their sum is 16.062 kg. With the base
# and the Franka Hand (0.73 kg) the model weighs ~17.4 kg; Franka gives ~18 kg for the arm.
GAZ_MASSES = [4.970684, 0.646926, 3.228604, 3.587895, 1.225946, 1.666555, 0.735522]
TOTAL_MASS_RANGE = (16.0, 19.0)


def _rx(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _rz(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _trans(x=0.0, z=0.0):
    T = np.eye(4)
    T[0, 3], T[2, 3] = x, z
    return T


def dh_hand(q):
    T = np.eye(4)
    for a, d, alpha, qi in zip(DH_A, DH_D, DH_ALPHA, q):
        T = T @ _rx(alpha) @ _trans(x=a) @ _rz(qi) @ _trans(z=d)
    return T @ _trans(z=FLANGE_D) @ _rz(HAND_YAW)


@pytest.fixture(scope="module")
def urdf_root():
    return ET.parse(URDF).getroot()


@pytest.fixture(scope="module")
def model():
    text = re.sub(r"<collision\b.*?</collision>", "", URDF.read_text(), flags=re.S)
    return pin.buildModelFromXML(text)


@pytest.fixture(scope="module")
def world():
    return tomllib.loads(WORLD.read_text())


def test_structure(model, urdf_root):
    assert [l.get("name") for l in urdf_root.findall("link")] == LINKS
    assert list(model.names[1:]) == JOINTS
    assert model.nq == model.nv == 7
    for j in urdf_root.findall("joint"):
        if j.get("type") == "revolute":
            assert j.find("axis").get("xyz").split() == ["0", "0", "1"]
    hand = [j for j in urdf_root.findall("joint") if j.find("child").get("link") == "arm7_hand"]
    assert len(hand) == 1 and hand[0].get("type") == "fixed"
    assert hand[0].find("parent").get("link") == "arm7_link7"


def test_forward_kinematics_matches_modified_dh(model):
    data = model.createData()
    hand = model.getFrameId("arm7_hand")
    rng = np.random.default_rng(7)
    for _ in range(50):
        q = rng.uniform(LOWER, UPPER)
        pin.framesForwardKinematics(model, data, q)
        np.testing.assert_allclose(data.oMf[hand].homogeneous, dh_hand(q), atol=1e-9, rtol=0)


def test_joint_limits_are_the_datasheet_values(model, world):
    np.testing.assert_array_equal(model.lowerPositionLimit, LOWER)
    np.testing.assert_array_equal(model.upperPositionLimit, UPPER)
    np.testing.assert_array_equal(model.velocityLimit, VELOCITY)
    np.testing.assert_array_equal(model.effortLimit, EFFORT)
    assert world["robot"]["acceleration_limits"] == ACCELERATION


def _inertia_ok(I, tol=1e-12):
    e = np.linalg.eigvalsh(I)
    return np.allclose(I, I.T) and e[0] > 0 and e[0] + e[1] >= e[2] - tol


def test_inertias_are_physically_valid_and_masses_published(model, urdf_root):
    masses = {}
    for link in urdf_root.findall("link"):
        inertial = link.find("inertial")
        assert inertial is not None, link.get("name")
        m = float(inertial.find("mass").get("value"))
        i = {k: float(v) for k, v in inertial.find("inertia").attrib.items()}
        I = np.array([[i["ixx"], i["ixy"], i["ixz"]],
                      [i["ixy"], i["iyy"], i["iyz"]],
                      [i["ixz"], i["iyz"], i["izz"]]])
        assert m > 0 and _inertia_ok(I), link.get("name")
        masses[link.get("name")] = m
    np.testing.assert_allclose([masses[f"arm7_link{i}"] for i in range(1, 8)], GAZ_MASSES, rtol=0, atol=1e-9)
    assert masses["arm7_hand"] == pytest.approx(0.73)
    total = sum(masses.values())
    assert TOTAL_MASS_RANGE[0] <= total <= TOTAL_MASS_RANGE[1]
    # pinocchio's bodies (the hand lumped into link7) are valid too, and ABA inverts RNEA
    assert sum(I.mass for I in model.inertias) == pytest.approx(total)
    for I in model.inertias[1:]:
        assert I.mass > 0 and _inertia_ok(I.inertia)
    data = model.createData()
    rng = np.random.default_rng(3)
    q, v, a = rng.uniform(LOWER, UPPER), rng.normal(size=7), rng.normal(size=7)
    tau = pin.rnea(model, data, q, v, a)
    np.testing.assert_allclose(pin.aba(model, data, q, v, tau), a, atol=1e-8)


def test_collision_geometry_is_named_capsules_and_boxes(urdf_root):
    for link in urdf_root.findall("link"):
        collisions = link.findall("collision")
        assert collisions, link.get("name")
        for c in collisions:
            assert c.get("name")
            (shape,) = list(c.find("geometry"))
            assert shape.tag in ("capsule", "box")
            if link.get("name") != "arm7_link0":
                continue
            o = c.find("origin")
            xyz = [float(v) for v in o.get("xyz").split()]
            R = pin.rpy.rpyToMatrix(*[float(v) for v in o.get("rpy").split()])
            if shape.tag == "box":
                half = np.array([float(v) for v in shape.get("size").split()]) / 2
                lowest = xyz[2] - np.abs(R[2]) @ half
            else:
                lowest = xyz[2] - abs(R[2, 2]) * float(shape.get("length")) / 2 - float(shape.get("radius"))
            assert lowest >= 0.005 - 1e-12   # the base is bolted onto the table top (z = 0)


def test_configurations_within_limits(world):
    configs = world["configurations"]
    for name in ("ready", "start", "goal"):
        q = np.asarray(configs[name], dtype=float)
        assert q.shape == (7,)
        assert np.all(q >= LOWER) and np.all(q <= UPPER), name
