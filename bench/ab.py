"""Interleaved A/B of two request variants, problem by problem, in one process.

    python bench/ab.py --worlds "" --mbm ../shared/mbm --b '{"planner": {"escape": false}}'
    python bench/ab.py --worlds "" --folder DIR --urdf U --srdf S --b '{"planner": {...}}'

The problems are bench/pipeline.py's (the same options choose them; its requests:
rrtconnect, one attempt). Each runs once per round under each variant, the order of the
two alternating from round to round, so that the machine's drift falls on both alike. A
variant is JSON merged into each request (nested objects merged key by key). Prints per
family and variant: solved, the median and p95 of the plan stage and of the whole answer
(ms, over the solved runs), and for B the geometric mean over the runs both solved of B's
time over A's (plan, whole answer).
"""

from __future__ import annotations

import argparse
import collections
import json
import sys

import numpy as np

from pipeline import add_problem_arguments, chosen_problems
from zenplan.pipeline import run
from zenplan.tools.progress import Progress


def merged(base: dict, extra: dict) -> dict:
    out = dict(base)
    for key, value in extra.items():
        out[key] = merged(out.get(key) or {}, value) if isinstance(value, dict) else value
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    add_problem_arguments(parser)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--a", default="{}", help="variant A (JSON merged into each request)")
    parser.add_argument("--b", default="{}", help="variant B")
    args = parser.parse_args(argv)
    variants = {"A": json.loads(args.a), "B": json.loads(args.b)}
    families = collections.defaultdict(list)
    for family, request in chosen_problems(args, parser):
        families[family].append(request)
    for family, requests in families.items():
        run(requests[0])            # compiled code and the robot loaded, as in a server
        runs = {name: [] for name in variants}
        progress = Progress(family, args.rounds * len(requests))
        for k in range(args.rounds):
            for request in requests:
                for name in (("A", "B") if k % 2 == 0 else ("B", "A")):
                    answer = run(merged(request, variants[name]))
                    runs[name].append((answer.timings_ms["plan"], answer.timings_ms["total"])
                                      if answer.status.value == "SUCCESS" else None)
                progress.advance(family)
        # per run solved by both: the geometric mean of B / A, plan stage and whole answer
        both = [(a, b) for a, b in zip(runs["A"], runs["B"]) if a is not None and b is not None]
        ratios = (np.exp(np.mean(np.log(np.array([b for _, b in both]) / [a for a, _ in both]),
                                 axis=0)) if both else (np.nan, np.nan))
        for name, answers in runs.items():
            done = [t for t in answers if t is not None]
            plan, total = np.array(done).reshape(-1, 2).T
            cells = [f"{np.percentile(v, 50):.1f} / {np.percentile(v, 95):.1f}" if v.size else "-"
                     for v in (plan, total)]
            ratio = "" if name == "A" else f"{ratios[0]:.3f} / {ratios[1]:.3f}"
            print(f"| {family} | {name} {json.dumps(variants[name])} | "
                  f"{len(done)}/{len(answers)} | {cells[0]} | {cells[1]} | {ratio} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
