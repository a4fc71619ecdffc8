"""The dynamics stage's hot loops, numba kernels against the pinocchio loops they replaced.

    python bench/dynamics.py                                  # arm7_table, planar2r_wall
    python bench/dynamics.py --mbm ../shared/mbm --limit 3    # + shared Panda problems per family
    python bench/dynamics.py --repeats 9 --seeds 3

Each problem is planned once (`zenplan.plan`, default options) and its path timed as the
pipeline times it (TOPP-RA, timing defaults). Then, on that trajectory, with the robot's
model and effort limits and default tracking options:
  tracking:  simulate_tracking (computed torque, RK3 at 1 ms);
  torque:    check_torque at the trajectory's samples (100 Hz);
  torque 1k: check_torque on the law resampled at 1 kHz (the verification rate; the
             resampling itself is not timed).
"old" runs inside `dynamics.kernels.pinocchio_only()` (the Python loops over pinocchio the
kernels replaced, which stay as the path for models the kernels cannot pack), "new" with the
kernels. Both run once untimed first (numba's cached code loaded); the figures are medians
over --repeats runs, in ms, and old / new.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path


import zenplan
from zenplan.dynamics import check_torque, kernels, resampled, simulate_tracking
from zenplan.pipeline import load_problem
from zenplan.timing import TimingOptions, time_parameterize

FAMILIES = ("box_panda", "table_pick_panda", "bookshelf_small_panda")


def builtin_requests(seeds: int) -> list[tuple[str, dict]]:
    return [(f"{world}/seed{seed}", {"world": world, "start": "start", "goal": "goal",
                                     "planner": {"seed": seed}})
            for world in ("arm7_table", "planar2r_wall") for seed in range(1, seeds + 1)]


def mbm_requests(mbm: Path, limit: int) -> list[tuple[str, dict]]:
    panda = mbm / "panda"
    out = []
    for family in FAMILIES:
        for k in range(1, limit + 1):
            folder = mbm / "problems" / family
            out.append((f"{family}/{k:04d}", {
                "world": {"urdf": str(panda / "panda.urdf"), "srdf": str(panda / "panda.srdf"),
                          "moveit_scene": str(folder / f"scene{k:04d}.yaml")},
                "moveit_request": str(folder / f"request{k:04d}.yaml")}))
    return out


def median_ms(function, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def old_and_new(function, repeats: int) -> tuple[float, float]:
    """(old, new) median ms of `function()` on the pinocchio path and with the kernels."""
    function()
    new = median_ms(function, repeats)
    with kernels.pinocchio_only():
        function()
        old = median_ms(function, repeats)
    return old, new


def measure(name: str, request: dict, repeats: int) -> dict | None:
    response = zenplan.plan(request)
    if response.status.value != "SUCCESS":
        print(f"{name}: {response.status.value} {response.message}")
        return None
    world = load_problem(zenplan.parse_request(request)).world
    robot = world.robot
    traj = time_parameterize(response.path, robot.velocity_limit, robot.acceleration_limit,
                             TimingOptions())
    dense = resampled(traj, 1e-3)
    model, limit = robot.model, robot.effort_limit
    row = {"problem": name, "dof": model.nv, "duration": traj.duration,
           "samples": traj.t.size}
    for column, function in (
            ("tracking", lambda: simulate_tracking(model, limit, traj)),
            ("torque", lambda: check_torque(model, limit, traj)),
            ("torque 1k", lambda: check_torque(model, limit, dense))):
        row[column] = old_and_new(function, repeats)
    return row


COLUMNS = ("tracking", "torque", "torque 1k")


def table(rows: list[dict]) -> str:
    head = ["problem", "dof", "duration s"] + [f"{c} old / new ms (x)" for c in COLUMNS]
    lines = ["| " + " | ".join(head) + " |", "|---" * len(head) + "|"]
    for row in rows:
        cells = [row["problem"], str(row["dof"]), f"{row['duration']:.2f}"]
        cells += [f"{row[c][0]:.2f} / {row[c][1]:.2f} ({row[c][0] / row[c][1]:.1f})"
                  for c in COLUMNS]
        lines.append("| " + " | ".join(cells) + " |")
    cells = ["median", "", f"{statistics.median(r['duration'] for r in rows):.2f}"]
    for c in COLUMNS:
        old = statistics.median(r[c][0] for r in rows)
        new = statistics.median(r[c][1] for r in rows)
        ratio = statistics.median(r[c][0] / r[c][1] for r in rows)
        cells.append(f"{old:.2f} / {new:.2f} ({ratio:.1f})")
    lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(args: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7, help="timed runs per figure (median)")
    parser.add_argument("--seeds", type=int, default=2, help="planner seeds per built-in world")
    parser.add_argument("--mbm", type=Path, default=None,
                        help="the shared MotionBenchMaker folder (panda/, problems/)")
    parser.add_argument("--limit", type=int, default=2, help="MBM problems per family")
    options = parser.parse_args(args)
    requests = builtin_requests(options.seeds)
    if options.mbm is not None:
        requests += mbm_requests(options.mbm, options.limit)
    rows = [row for name, request in requests
            if (row := measure(name, request, options.repeats)) is not None]
    print(table(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
