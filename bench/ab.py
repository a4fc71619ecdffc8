"""Interleaved A/B of two request variants, problem by problem, in one process.

    python bench/ab.py --mbm ../shared/mbm --b '{"planner": {"escape": false}}'
    python bench/ab.py --folder DIR --urdf U --srdf S --a '{}' --b '{"planner": {...}}'

Every problem of bench/pipeline.py's set (its requests: rrtconnect, one attempt) runs once
per round under each variant, the order of the two alternating from round to round, so
that the machine's drift falls on both alike. A variant is JSON merged into each request
(nested objects merged key by key). Prints per family and variant: solved, and the median
and p95 of the plan stage and of the whole answer (ms, over the solved runs).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from pipeline import folder_problems
from zenplan.pipeline import run
from zenplan.tools.progress import Progress


def merged(base: dict, extra: dict) -> dict:
    out = dict(base)
    for key, value in extra.items():
        out[key] = merged(out.get(key) or {}, value) if isinstance(value, dict) else value
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mbm", help="the shared MotionBenchMaker folder: its Panda families")
    parser.add_argument("--folder", action="append", default=[],
                        help="a folder of MoveIt problems (repeatable)")
    parser.add_argument("--urdf", help="robot URDF of the --folder problems")
    parser.add_argument("--srdf", help="robot SRDF of the --folder problems")
    parser.add_argument("--limit", type=int, default=100, help="the first N problems of each")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--a", default="{}", help="variant A (JSON merged into each request)")
    parser.add_argument("--b", default="{}", help="variant B")
    args = parser.parse_args(argv)
    variants = {"A": json.loads(args.a), "B": json.loads(args.b)}
    sets = []
    if args.mbm:
        mbm = Path(args.mbm)
        sets += [(d, mbm / "panda" / "panda.urdf", mbm / "panda" / "panda.srdf")
                 for d in sorted((mbm / "problems").iterdir()) if d.is_dir()]
    sets += [(Path(f), Path(args.urdf), Path(args.srdf) if args.srdf else None)
             for f in args.folder]
    for folder, urdf, srdf in sets:
        problems = folder_problems(folder, urdf, srdf, args.limit, "robot")
        run(problems[0][1])            # compiled code and the robot loaded, as in a server
        runs = {name: [] for name in variants}
        progress = Progress(folder.name, args.rounds * len(problems))
        for k in range(args.rounds):
            for _, request in problems:
                for name in (("A", "B") if k % 2 == 0 else ("B", "A")):
                    answer = run(merged(request, variants[name]))
                    if answer.status.value == "SUCCESS":
                        runs[name].append((answer.timings_ms["plan"], answer.timings_ms["total"]))
                progress.advance(folder.name)
        for name, done in runs.items():
            plan, total = np.array(done).reshape(-1, 2).T
            cells = [f"{np.percentile(v, 50):.1f} / {np.percentile(v, 95):.1f}" if v.size else "-"
                     for v in (plan, total)]
            print(f"| {folder.name} | {name} {json.dumps(variants[name])} | "
                  f"{len(done)}/{args.rounds * len(problems)} | {cells[0]} | {cells[1]} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
