"""Planner figures on the shared MotionBenchMaker Panda problems, per family and planner.

Usage: python bench/planners.py [--planners rrtconnect] [--problems 10] [--time-limit 5]
       [--mbm ../shared/mbm]

Prints solved count (of the problems whose start and goal are valid), median and
95th-percentile planning time (planner only, then with simplification), and median joint-space
path length after simplification. Each problem is planned once with seed 1.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from collision import CollisionChecker  # noqa: E402
from planner import PlannerOptions, plan  # noqa: E402
from worlds.errors import ZenplanError  # noqa: E402
from worlds.moveit import load_moveit_request, moveit_world  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mbm", type=Path, default=ROOT.parent / "shared" / "mbm")
    parser.add_argument("--planners", default="rrtconnect")
    parser.add_argument("--problems", type=int, default=10, help="problems per family")
    parser.add_argument("--time-limit", type=float, default=5.0)
    args = parser.parse_args(argv)
    urdf, srdf = args.mbm / "panda" / "panda.urdf", args.mbm / "panda" / "panda.srdf"
    print(f"{args.problems} problems per family, time limit {args.time_limit} s, seed 1")
    print("| family | planner | solved | plan ms median | plan ms p95 | with simplify ms median | "
          "path length median (rad) |")
    print("|---|---|---|---|---|---|---|")
    for family in sorted((args.mbm / "problems").iterdir()):
        for name in args.planners.split(","):
            times, totals, lengths, valid = [], [], [], 0
            for request in sorted(family.glob("request*.yaml"))[: args.problems]:
                problem = load_moveit_request(request)
                scene = request.parent / request.name.replace("request", "scene")
                world = moveit_world(urdf, srdf, scene, group=problem.group, joint_values=problem.start)
                checker = CollisionChecker(world)
                start = np.array([problem.start[j] for j in world.robot.joint_names])
                goal = np.array([problem.goal[j] for j in world.robot.joint_names])
                if not (checker.is_valid(start) and checker.is_valid(goal)):
                    continue
                valid += 1
                try:
                    result = plan(checker, start, goal, PlannerOptions(
                        type=name, time_limit=args.time_limit, seed=1, stop_on_first_solution=True))
                except ZenplanError:
                    continue
                times.append(result.planning_time * 1e3)
                totals.append((result.planning_time + result.simplify_time) * 1e3)
                lengths.append(float(np.linalg.norm(np.diff(result.path, axis=0), axis=1).sum()))
            if not times:
                print(f"| {family.name} | {name} | 0/{valid} | - | - | - | - |")
                continue
            print(f"| {family.name} | {name} | {len(times)}/{valid} | {np.median(times):.1f} | "
                  f"{np.percentile(times, 95):.1f} | {np.median(totals):.1f} | {np.median(lengths):.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
