"""Interleaved A/B of two request variants, problem by problem, in one process.

    python bench/ab.py --worlds "" --mbm ../shared/mbm --b '{"planner": {"escape": false}}'
    python bench/ab.py --worlds "" --folder DIR --urdf U --srdf S --b '{"planner": {...}}'

The problems are bench/pipeline.py's (the same options choose them; its requests:
rrtconnect, one attempt). Each runs once per round under each variant, the order of the
two alternating from round to round, so that the machine's drift falls on both alike. A
variant is JSON merged into each request (nested objects merged key by key). Prints per
family and variant: solved, and the median and p95 of the plan stage and of the whole
answer (ms, over the solved runs).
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
                    if answer.status.value == "SUCCESS":
                        runs[name].append((answer.timings_ms["plan"], answer.timings_ms["total"]))
                progress.advance(family)
        for name, done in runs.items():
            plan, total = np.array(done).reshape(-1, 2).T
            cells = [f"{np.percentile(v, 50):.1f} / {np.percentile(v, 95):.1f}" if v.size else "-"
                     for v in (plan, total)]
            print(f"| {family} | {name} {json.dumps(variants[name])} | "
                  f"{len(done)}/{args.rounds * len(requests)} | {cells[0]} | {cells[1]} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
