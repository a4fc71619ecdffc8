"""The reported clearance's cost: CollisionChecker.min_clearance as verification calls it,
with the spheres' bounds stopped at CLEARANCE_REFINE_BELOW against refined everywhere.

    python bench/clearance.py --worlds "" --mbm ../shared/mbm --limit 15
    python bench/clearance.py --worlds "" --mbm "" --folder DIR --urdf U --srdf S --limit 12

Runs each problem through the pipeline once (bench/pipeline.py's problem options), keeping
the states every min_clearance call was given, then replays those calls in this process,
both ways alternately (--rounds each): per family, the calls, the median clearance, the
least ms per call over the rounds of each way and their ratio. The answers of both ways must
be the same (clearance, pair and state), or the script stops.
"""

from __future__ import annotations

import argparse
import collections
import statistics
import sys
import time

import numpy as np

from pipeline import add_problem_arguments, chosen_problems
from zenplan.collision import checker as checker_module
from zenplan.pipeline import run
from zenplan.tools.progress import Progress


def recorded_calls(problems) -> dict[str, list]:
    """Per family, the (checker, states) of every min_clearance call the pipeline made."""
    calls: dict[str, list] = collections.defaultdict(list)
    original = checker_module.CollisionChecker.min_clearance
    family = [None]

    def recording(checker, states):
        calls[family[0]].append((checker, np.array(states)))
        return original(checker, states)

    checker_module.CollisionChecker.min_clearance = recording
    progress = Progress("pipeline", len(problems))
    try:
        for name, request in problems:
            family[0] = name
            run(request)
            progress.advance(name)
    finally:
        checker_module.CollisionChecker.min_clearance = original
    return calls


def replay(calls, refine_below: float) -> tuple[float, list]:
    """ms per call and the answers, with the bounds refined below `refine_below`."""
    saved = checker_module.CLEARANCE_REFINE_BELOW
    checker_module.CLEARANCE_REFINE_BELOW = refine_below
    try:
        t0 = time.perf_counter()
        answers = [checker.min_clearance(states) for checker, states in calls]
        return (time.perf_counter() - t0) / len(calls) * 1e3, answers
    finally:
        checker_module.CLEARANCE_REFINE_BELOW = saved


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_problem_arguments(parser)
    parser.add_argument("--rounds", type=int, default=3, help="replays of each way")
    args = parser.parse_args(argv)
    calls = recorded_calls(chosen_problems(args, parser))
    stopped = checker_module.CLEARANCE_REFINE_BELOW
    print(f"| family | calls | clearance p50 (mm) | refined everywhere (ms/call) | "
          f"stopped at {stopped:g} m (ms/call) | ratio |")
    print("|---|---|---|---|---|---|")
    for family, family_calls in calls.items():
        times = {np.inf: [], stopped: []}
        answers = {}
        for k in range(args.rounds):
            for way in (np.inf, stopped) if k % 2 == 0 else (stopped, np.inf):
                ms, answers[way] = replay(family_calls, way)
                times[way].append(ms)
        if answers[np.inf] != answers[stopped]:
            print(f"{family}: the answers differ", file=sys.stderr)
            return 1
        before, after = min(times[np.inf]), min(times[stopped])
        clearance = 1e3 * statistics.median(c.distance for c, _ in answers[stopped])
        print(f"| {family} | {len(family_calls)} | {clearance:.1f} | {before:.2f} | {after:.2f} "
              f"| {after / before:.2f}x |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
