"""Robots from example-robot-data by name (optional extra `robots`)."""

import importlib.metadata

import pytest

from zenplan.check import check
from zenplan.errors import Status
from zenplan.pipeline import run

try:
    importlib.metadata.distribution("example-robot-data")
    HAVE_ERD = True
except importlib.metadata.PackageNotFoundError:
    HAVE_ERD = False


@pytest.mark.skipif(not HAVE_ERD, reason="example-robot-data not installed (pip install 'zenplan[robots]')")
# panda: finger 2 mimics 1; z1: its gripper joint plans too, and a link and a fixed joint
# share the name gripperStator
@pytest.mark.parametrize("name, dof", [("erd:panda", 8), ("erd:ur5", 6), ("erd:z1", 7)])
def test_erd_robots_load_and_check(name, dof):
    zero = [0.0] * dof
    result = check({"world": name, "start": zero, "goal": zero})
    assert result["status"] in ("SUCCESS", "INVALID_START"), result["message"]
    assert len(result["joint_names"]) == dof


def test_unknown_erd_robot_lists_the_known_ones():
    response = run({"world": "erd:robby", "start": [0.0], "goal": [0.0]})
    assert response.status is Status.UNKNOWN_WORLD and "erd:panda" in response.message
