"""The benchmark scripts in bench/ run, on the smallest problems they take: each is a user's
instrument (README, BENCHMARKS.md), and one that no longer runs after an interface change
(bench/dynamics.py did) is found here rather than by the next person measuring."""

import importlib.util
import json
import signal
import subprocess
import sys
import time

import pytest

from support import MBM, ROOT, missing_robots_extra

ROBOTS = ROOT / "tests" / "data" / "robots"      # bench/robots.py's robots, fixed problems
UR5 = ROBOTS / "ur5_gripper"


def bench(script: str, *args: str, timeout: float = 180) -> str:
    """stdout of `python bench/SCRIPT ARGS`, which must exit 0. A script still running
    after `timeout` s gets SIGUSR1 first (a script that registers faulthandler for it, as
    bench/service.py does, writes its thread stacks) and fails the test with its stderr."""
    process = subprocess.Popen([sys.executable, str(ROOT / "bench" / script), *args],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               cwd=ROOT)
    try:
        stdout, stderr = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        process.send_signal(signal.SIGUSR1)
        time.sleep(1.0)
        process.kill()
        stdout, stderr = process.communicate()
        pytest.fail(f"bench/{script} still ran after {timeout:g} s; stdout:\n{stdout}\n"
                    f"stderr (thread stacks last):\n{stderr[-6000:]}")
    assert process.returncode == 0, stderr[-3000:]
    return stdout


def test_pipeline_prints_every_stage_of_a_built_in_world(tmp_path):
    rows = tmp_path / "rows.jsonl"
    out = bench("pipeline.py", "--worlds", "planar2r_wall", "--runs", "1", "--mbm", "",
                "--json", str(rows))
    assert "| planar2r_wall | 1/1 |" in out
    assert "total / plan" in out and "trajectory s p50" in out and "spheres share" in out
    (row,) = [json.loads(line) for line in rows.read_text().splitlines()]
    assert row["status"] == "SUCCESS" and row["timings_ms"]["total"] > 0
    assert row["solve_ms"] > 0 and row["waypoints"] >= 3 and row["duration_s"] > 0


def test_pipeline_says_why_requests_were_not_solved(tmp_path):
    out = bench("pipeline.py", "--worlds", "", "--folder", str(ROBOTS / "problems" / "box_ur5_gripper"),
                "--urdf", str(tmp_path / "missing.urdf"), "--limit", "1")
    assert "not solved: {'INVALID_REQUEST': 1}" in out
    assert "missing.urdf" in out


def test_ab_compares_two_variants_problem_by_problem():
    out = bench("ab.py", "--worlds", "planar2r_wall", "--runs", "1", "--mbm", "",
                "--b", '{"planner": {"escape": false}}')
    assert "| planar2r_wall | A {} |" in out and '| planar2r_wall | B {"planner"' in out


def test_clearance_replays_verifications_calls_both_ways():
    out = bench("clearance.py", "--worlds", "arm7_table", "--runs", "2", "--mbm", "", "--rounds", "1")
    assert "| arm7_table | 2 |" in out and "stopped at 0.1 m" in out


def test_dynamics_times_the_kernels_against_pinocchio():
    out = bench("dynamics.py", "--repeats", "1", "--seeds", "1", "--mbm", "")
    assert "| arm7_table/seed1 | 7 |" in out and "| median |" in out


@pytest.mark.skipif(missing_robots_extra() is not None,
                    reason="the test robots' meshes need the optional robots extra "
                           "(pip install 'zenplan[robots]')")
def test_collision_measures_a_test_robots_scenes():
    out = bench("collision.py", "--mbm", "", "--folder", str(ROBOTS / "problems" / "box_ur5_gripper"),
                "--urdf", str(UR5 / "ur5_gripper.urdf"), "--srdf", str(UR5 / "ur5_gripper.srdf"),
                "--scenes", "1", "--states", "20", "--edges", "5")
    assert "| box_ur5_gripper |" in out


@pytest.mark.skipif(missing_robots_extra() is not None,
                    reason="the example-robot-data arms need the optional robots extra "
                           "(pip install 'zenplan[robots]')")
def test_erd_smoke_runs_an_arm_through_the_pipeline():
    out = bench("erd_smoke.py", "--robots", "z1", "--problems", "1")
    assert "| erd:z1 | 7 |" in out and "| 1/1 |" in out


@pytest.mark.mbm
def test_planners_and_the_prm_roadmap_figure():
    # the roadmap figure's PRM queries once hung for ever (goals after the first taken on
    # PRM's own thread: tests/test_planner.py)
    out = bench("planners.py", "--mbm", str(MBM), "--problems", "1", "--roadmap-queries", "2")
    assert "| all | rrtconnect | 3/3 |" in out
    assert "PRM on MBM table_pick_panda" in out


@pytest.mark.slow
def test_service_round_trip_and_throughput():
    out = bench("service.py", "--requests", "2", "--batch", "4")
    assert "round trip" in out and "throughput" in out


@pytest.mark.mbm
def test_service_round_trip_of_a_panda_answer():
    out = bench("service.py", "--requests", "1", "--batch", "2", "--mbm", str(MBM), "--problems", "1")
    assert "round trip, 1 Panda box problems" in out and " kB" in out


@pytest.mark.skipif(importlib.util.find_spec("roboplan") is None,
                    reason="roboplan (the bench extra) is not installed")
def test_peers_runs_zenplan_beside_roboplan():
    out = bench("peers.py", "--families", str(ROBOTS / "problems" / "box_ur5_gripper"),
                "--urdf", str(UR5 / "ur5_gripper.urdf"), "--srdf", str(UR5 / "ur5_gripper.srdf"),
                "--problems", "1", "--check-states", "2")
    assert "| box_ur5_gripper | 1 |" in out
