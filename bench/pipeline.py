"""Stage timings of the whole pipeline, per robot and problem family.

    python bench/pipeline.py                                  # built-in worlds, 5 seeds each
    python bench/pipeline.py --mbm ../shared/mbm --limit 30   # + the shared Panda families
    python bench/pipeline.py --folder DIR --urdf U --srdf S   # + any MoveIt problem folder

Every request runs in this process, one at a time, with default options but the planner:
rrtconnect, one attempt (over a MoveIt request's planner_id and num_planning_attempts),
then toppra, torque check, 1 kHz verification, tracking; after one untimed request per world
source (numba's compiled code and the robot loaded, as in a running server). Prints per
family: solved, median and p95 of every stage and of the whole answer (ms), the ratio of the
whole answer's median to the plan stage's and the median trajectory duration (s); then where
the plan stage's collision time went, layer by layer (planner_stats.collision_layers).
--json writes per response: family, id, status, timings_ms, and (solved) the planner's solve
(solve_ms), the path's waypoints and the trajectory's duration_s.
"""

from __future__ import annotations

import argparse
import collections
import json
import sys
from pathlib import Path

import numpy as np

from zenplan.collision.layer_stats import LAYERS
from zenplan.pipeline import run
from zenplan.response import STAGES
from zenplan.service.worker import settle
from zenplan.tools.problems import load_problems
from zenplan.tools.progress import Progress

COLUMNS = (*STAGES, "total")
RRTCONNECT = {"type": "rrtconnect", "attempts": 1}


def builtin_problems(worlds: list[str], runs: int) -> list[tuple[str, dict]]:
    return [(world, {"world": world, "start": "start", "goal": "goal",
                     "planner": {**RRTCONNECT, "seed": seed}})
            for world in worlds for seed in range(1, runs + 1)]


def folder_problems(folder: Path, urdf: Path, srdf: Path | None, limit: int | None,
                    robot: str) -> list[tuple[str, dict]]:
    problems = load_problems([str(folder)], urdf=str(urdf), srdf=None if srdf is None else str(srdf))
    return [(f"{robot}/{p.family}", {**p.request, "planner": dict(RRTCONNECT)})
            for p in problems[:limit]]


def measure(problems: list[tuple[str, dict]]) -> dict[str, list[dict]]:
    """{family: [response dict, ...]}, each request once, in order."""
    warmed, out = set(), collections.defaultdict(list)
    progress = Progress("pipeline", len(problems))
    for family, request in problems:
        source = json.dumps(request.get("world"), sort_keys=True)
        if isinstance(request.get("world"), dict):
            source = json.dumps({k: v for k, v in request["world"].items() if k != "moveit_scene"})
        if source not in warmed:
            warmed.add(source)
            run(request)
            settle()          # as a worker does once warm (service/worker.py)
        out[family].append(run(request).to_dict())
        progress.advance(family)
    return out


def table(results: dict[str, list[dict]]) -> str:
    head = ["family", "solved"] + [f"{c} p50/p95" for c in COLUMNS] + ["total / plan",
                                                                       "trajectory s p50"]
    lines = ["| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    for family, answers in results.items():
        solved = sum(a["status"] == "SUCCESS" for a in answers)
        cells = [family, f"{solved}/{len(answers)}"]
        medians = {}
        for c in COLUMNS:
            values = [a["timings_ms"][c] for a in answers if a["status"] == "SUCCESS"]
            if values:
                p50, p95 = np.percentile(values, [50, 95])
                medians[c] = p50
                cells.append(f"{p50:.1f} / {p95:.1f}")
            else:
                cells.append("-")
        ratio = medians.get("total", np.nan) / medians.get("plan", np.nan)
        cells.append(f"{ratio:.2f}")
        durations = [d for d in map(_duration, answers) if d is not None]
        cells.append(f"{np.median(durations):.2f}" if durations else "-")
        lines.append("| " + " | ".join(cells) + " |")
        failed = collections.Counter(a["status"] for a in answers if a["status"] != "SUCCESS")
        if failed:
            lines.append(f"|  | not solved: {dict(failed)} |" + " |" * (len(head) - 2))
            first = {}
            for a in answers:                     # the first message of each status, to say why
                if a["status"] != "SUCCESS":
                    first.setdefault(a["status"], a.get("message", "")[:160])
            for status, message in first.items():
                lines.append(f"|  | {status}: {message} |" + " |" * (len(head) - 2))
    return "\n".join(lines)


def layer_table(results: dict[str, list[dict]]) -> str:
    """Per family, where the plan stage's collision time went: each layer's share of the
    time in all layers, and its median entries and ms per request (all requests, solved or
    not: planner_stats.collision_layers)."""
    head = ["family", "layers ms p50"] + [f"{layer} share, calls, ms" for layer in LAYERS]
    lines = ["| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    for family, answers in results.items():
        rows = [a["planner_stats"]["collision_layers"] for a in answers
                if (a.get("planner_stats") or {}).get("collision_layers")]
        if not rows:
            continue
        seconds = {layer: [r[layer]["time_s"] for r in rows] for layer in LAYERS}
        whole = sum(sum(v) for v in seconds.values()) or 1.0
        cells = [family, f"{1e3 * np.median([sum(r[l]['time_s'] for l in LAYERS) for r in rows]):.1f}"]
        for layer in LAYERS:
            calls = np.median([r[layer]["calls"] for r in rows])
            cells.append(f"{100 * sum(seconds[layer]) / whole:.0f}%, {calls:.0f}, "
                         f"{1e3 * np.median(seconds[layer]):.1f}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def add_problem_arguments(parser: argparse.ArgumentParser) -> None:
    """The options choosing the problems (built-in worlds, MBM families, MoveIt folders)."""
    parser.add_argument("--runs", type=int, default=5, help="seeds per built-in world")
    parser.add_argument("--worlds", default="planar2r_wall,arm7_table",
                        help="built-in worlds (comma-separated; empty for none)")
    parser.add_argument("--mbm", type=lambda value: Path(value) if value else None,
                        help="the shared MotionBenchMaker folder: its Panda families ('' for "
                        "none)")
    parser.add_argument("--folder", type=Path, action="append", default=[],
                        help="a folder of MoveIt sceneNNNN/requestNNNN.yaml problems (repeatable)")
    parser.add_argument("--urdf", type=Path, help="robot URDF of the --folder problems")
    parser.add_argument("--srdf", type=Path, help="robot SRDF of the --folder problems")
    parser.add_argument("--robot", default="robot", help="name for the --folder robot")
    parser.add_argument("--limit", type=int, help="the first N problems of each folder")


def chosen_problems(args: argparse.Namespace, parser: argparse.ArgumentParser
                    ) -> list[tuple[str, dict]]:
    """(family, request) of the problems `add_problem_arguments`' options chose, in order."""
    problems = builtin_problems([w for w in args.worlds.split(",") if w], args.runs)
    if args.mbm is not None:
        panda = args.mbm / "panda"
        for family in sorted((args.mbm / "problems").iterdir()):
            problems += folder_problems(family, panda / "panda.urdf", panda / "panda.srdf",
                                        args.limit, "panda")
    if args.folder and args.urdf is None:
        parser.error("--folder needs --urdf")
    for folder in args.folder:
        problems += folder_problems(folder, args.urdf, args.srdf, args.limit, args.robot)
    return problems


def _duration(answer: dict) -> float | None:
    """The answer's trajectory duration (s), None without a trajectory."""
    t = (answer.get("trajectory") or {}).get("t")
    return float(t[-1]) if t is not None and len(t) else None


def _row(family: str, answer: dict) -> dict:
    """The --json line of one answer."""
    row = {"family": family, "id": answer.get("id"), "status": answer["status"],
           "timings_ms": answer["timings_ms"]}
    if answer["status"] == "SUCCESS":
        row.update(solve_ms=1e3 * answer["planner_stats"]["planning_time_s"],
                   waypoints=len(answer["path"]), duration_s=_duration(answer))
    return row


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_problem_arguments(parser)
    parser.add_argument("--json", type=Path, help="also write every response's status, "
                        "timings, solve, waypoints and duration here (JSONL)")
    args = parser.parse_args(argv)
    problems = chosen_problems(args, parser)
    results = measure(problems)
    print(table(results))
    print()
    print(layer_table(results))
    if args.json is not None:
        with args.json.open("w") as f:
            for family, answers in results.items():
                for a in answers:
                    f.write(json.dumps(_row(family, a)) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
