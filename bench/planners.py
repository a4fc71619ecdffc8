"""Planner figures on the shared MotionBenchMaker Panda problems, per family and planner,
and the multi-query PRM figure on a built-in world.

Usage: python bench/planners.py [--planners rrtconnect,rrtstar] [--problems 100]
       [--time-limit 5] [--mbm ../shared/mbm] [--roadmap-queries 10]

Prints solved count (of the problems whose start and goal are valid), median and
95th-percentile planning time (planner only, then with simplification), and median joint-space
path length after simplification, per family and over all. Each problem is planned once with
seed 1; optimizing planners stop at their first solution. Then the multi-query figure: PRM
on one scene, the same task with its ends varied per query, planned with a new roadmap per
query and with one roadmap reused (and grown) by every query.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

from zenplan.collision import CollisionChecker
from zenplan.errors import ZenplanError
from zenplan.planner import PlannerOptions, RoadmapCache, plan
from zenplan.worlds import load_world
from zenplan.worlds.moveit import load_moveit_request, moveit_world


def mbm_table(args) -> None:
    urdf, srdf = args.mbm / "panda" / "panda.urdf", args.mbm / "panda" / "panda.srdf"
    print(f"{args.problems} problems per family, time limit {args.time_limit} s, seed 1")
    print("| family | planner | solved | plan ms median | plan ms p95 | with simplify ms median | "
          "path length median (rad) |")
    print("|---|---|---|---|---|---|---|")
    rows = {}
    for family in sorted((args.mbm / "problems").iterdir()):
        problems = []
        for request in sorted(family.glob("request*.yaml"))[: args.problems]:
            problem = load_moveit_request(request)
            scene = request.parent / request.name.replace("request", "scene")
            world = moveit_world(urdf, srdf, scene, group=problem.group, joint_values=problem.start)
            problems.append((world, problem))
        for name in args.planners.split(","):
            row = rows.setdefault((family.name, name), {"times": [], "totals": [], "lengths": [], "valid": 0})
            for world, problem in problems:
                checker = CollisionChecker(world)
                start = np.array([problem.start[j] for j in world.robot.joint_names])
                goal = np.array([problem.goal[j] for j in world.robot.joint_names])
                if not (checker.is_valid(start) and checker.is_valid(goal)):
                    continue
                row["valid"] += 1
                try:
                    result = plan(checker, start, goal, PlannerOptions(
                        type=name, time_limit=args.time_limit, seed=1, stop_on_first_solution=True))
                except ZenplanError:
                    continue
                row["times"].append(result.planning_time * 1e3)
                row["totals"].append((result.planning_time + result.simplify_time) * 1e3)
                row["lengths"].append(float(np.linalg.norm(np.diff(result.path, axis=0), axis=1).sum()))
            _print_row(family.name, name, row)
    for name in args.planners.split(","):
        merged = {"times": [], "totals": [], "lengths": [], "valid": 0}
        for (_, planner), row in rows.items():
            if planner == name:
                for key in merged:
                    merged[key] += row[key]
        _print_row("all", name, merged)


def _print_row(family: str, planner: str, row: dict) -> None:
    if not row["times"]:
        print(f"| {family} | {planner} | 0/{row['valid']} | - | - | - | - |")
        return
    print(f"| {family} | {planner} | {len(row['times'])}/{row['valid']} | "
          f"{np.median(row['times']):.1f} | {np.percentile(row['times'], 95):.1f} | "
          f"{np.median(row['totals']):.1f} | {np.median(row['lengths']):.2f} |", flush=True)


def roadmap_figure(args) -> None:
    """PRM on one MBM table_pick scene (arm7_table without the shared data): the problem's
    start -> goal with both ends varied by up to 0.05 rad per query, planned with a new
    roadmap each time and with one roadmap reused by every query."""
    if args.mbm.is_dir():
        request = sorted((args.mbm / "problems" / "table_pick_panda").glob("request*.yaml"))[1]
        problem = load_moveit_request(request)
        world = moveit_world(args.mbm / "panda" / "panda.urdf", args.mbm / "panda" / "panda.srdf",
                             request.parent / request.name.replace("request", "scene"),
                             group=problem.group, joint_values=problem.start)
        where = f"MBM {request.parent.name}/{request.stem}"
        ends = np.array([[problem.start[j] for j in world.robot.joint_names],
                         [problem.goal[j] for j in world.robot.joint_names]])
    else:
        world, where = load_world("arm7_table"), "arm7_table"
        ends = np.array([world.configurations["start"], world.configurations["goal"]])
    checker = CollisionChecker(world)
    rng = np.random.default_rng(0)
    pairs = [ends]
    while len(pairs) < args.roadmap_queries:
        q = ends + rng.uniform(-0.05, 0.05, size=ends.shape)
        if checker.is_valid(q[0]) and checker.is_valid(q[1]):
            pairs.append(q)
    roadmaps = RoadmapCache()
    options = PlannerOptions(type="prm", time_limit=args.time_limit, seed=1)
    fresh, reused, sizes, failed = [], [], [], {"new": 0, "reused": 0}

    def timed(start, goal, store, kind):
        """(whole plan() call, the planner's own time) in s; both at the limit if unsolved."""
        t0 = time.perf_counter()
        try:
            result = plan(checker, start, goal, options, store)
        except ZenplanError:   # counted, at the time limit
            failed[kind] += 1
            return (time.perf_counter() - t0,) * 2, None
        return (time.perf_counter() - t0, result.planning_time), result

    for k, (start, goal) in enumerate(pairs):
        fresh.append(timed(start, goal, None, "new")[0])          # no store: a new roadmap
        spent, result = timed(start, goal, roadmaps, "reused")     # the first query builds it
        if k > 0:
            reused.append(spent)
        if result is not None and "roadmap_milestones" in result.stats:   # not a direct edge
            sizes.append(result.stats["roadmap_milestones"])
    (fresh_total, fresh_plan), (reused_total, reused_plan) = (np.median(fresh, axis=0) * 1e3,
                                                              np.median(reused, axis=0) * 1e3)
    print(f"PRM on {where}, {len(pairs)} queries (ends varied by up to 0.05 rad), medians: new "
          f"roadmap per query {fresh_plan:.1f} ms planning, {fresh_total:.0f} ms with simplification "
          f"and re-validation; reused roadmap, queries 2-{len(pairs)}, {reused_plan:.1f} ms planning "
          f"({fresh_plan / reused_plan:.1f}x faster), {reused_total:.0f} ms in all "
          f"({fresh_total / reused_total:.1f}x); roadmap "
          f"{f'{sizes[0]} -> {sizes[-1]}' if sizes else 'no'} milestones; "
          f"unsolved within {args.time_limit} s: {failed['new']} new, {failed['reused']} reused")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mbm", type=Path, default=ROOT.parent / "shared" / "mbm")
    parser.add_argument("--planners", default="rrtconnect")
    parser.add_argument("--problems", type=int, default=10, help="problems per family")
    parser.add_argument("--time-limit", type=float, default=5.0)
    parser.add_argument("--roadmap-queries", type=int, default=10,
                        help="PRM queries of the multi-query figure (0: skip)")
    args = parser.parse_args(argv)
    if args.mbm.is_dir() and args.problems > 0:
        mbm_table(args)
    if args.roadmap_queries > 1:
        roadmap_figure(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
