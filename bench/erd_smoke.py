"""Every example-robot-data arm zenplan names (`erd:` worlds) through the whole pipeline.

    python bench/erd_smoke.py [--problems 3] [--seed 1] [--robots panda,ur5,...]

Needs the optional extra `robots`. Per robot: its world loads (`erd:NAME`, the arm alone,
every actuated joint planning), `--problems` start/goal pairs are drawn uniform in the joint
limits among the states the checker calls valid, and each is answered by the pipeline
(rrtconnect, default options). Prints per robot: joints, the first load's seconds (sphere
models and tables built, or read from the disk cache), the fraction of 400 uniform states
that are valid, problems solved and the median whole answer (ms); failing answers' first
messages. A smoke test for robots zenplan was not tuned on: a new arm's URDF quirks (a
continuous joint, a link and a joint of one name) show up here first.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np

from zenplan.collision import CollisionChecker
from zenplan.pipeline import run
from zenplan.tools.progress import Progress
from zenplan.worlds.erd import ERD_ROBOTS, erd_paths
from zenplan.worlds.moveit import moveit_world

STATES = 400


def smoke(name: str, problems: int, seed: int) -> dict:
    """{joints, load_s, valid, solved, problems, total_ms, failures} of robot erd:NAME."""
    t0 = time.perf_counter()
    urdf, srdf = erd_paths(name)
    world = moveit_world(urdf, srdf)          # as the pipeline loads an erd: world
    checker = CollisionChecker(world)
    load_s = time.perf_counter() - t0
    robot = world.robot
    request = {"world": f"erd:{name}"}
    rng = np.random.default_rng(seed)
    Q = rng.uniform(robot.lower, robot.upper, (STATES, robot.dof))
    valid = Q[checker.check_states(Q)]
    out = {"joints": robot.dof, "load_s": load_s, "valid": len(valid) / STATES, "solved": 0,
           "problems": 0, "total_ms": [], "failures": []}
    for k in range(min(problems, len(valid) // 2)):
        answer = run({**request, "start": valid[2 * k].tolist(), "goal": valid[2 * k + 1].tolist(),
                      "planner": {"type": "rrtconnect", "seed": seed}}).to_dict()
        out["problems"] += 1
        if answer["status"] == "SUCCESS":
            out["solved"] += 1
            out["total_ms"].append(answer["timings_ms"]["total"])
        else:
            out["failures"].append(f"{answer['status']}: {answer.get('message', '')[:120]}")
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--problems", type=int, default=3, help="problems per robot")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--robots", default=",".join(ERD_ROBOTS),
                        help="comma-separated erd names (default: all)")
    args = parser.parse_args(argv)
    names = [n for n in args.robots.split(",") if n]
    progress = Progress("erd", len(names))
    rows = {}
    for name in names:
        rows[name] = smoke(name, args.problems, args.seed)
        progress.advance(name)
    print("| robot | joints | first load s | valid states | solved | whole answer ms median |")
    print("|---|---|---|---|---|---|")
    for name, r in rows.items():
        median = f"{statistics.median(r['total_ms']):.0f}" if r["total_ms"] else "-"
        print(f"| erd:{name} | {r['joints']} | {r['load_s']:.1f} | {100 * r['valid']:.0f}% | "
              f"{r['solved']}/{r['problems']} | {median} |")
    for name, r in rows.items():
        for failure in r["failures"]:
            print(f"  erd:{name}: {failure}")
    return 0 if all(r["solved"] == r["problems"] for r in rows.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
