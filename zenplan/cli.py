"""`zenplan`: plan here or serve over Zenoh, send requests, export the schema, plot and view.

Exit codes: 0 SUCCESS, 1 any other status (or no answer), 2 usage errors.
"""

from __future__ import annotations

import argparse
import faulthandler
import json
import logging
import os
import signal
import sys
import threading
from pathlib import Path

from zenplan.errors import UsageError
from zenplan.service.transport import DEFAULT_ENDPOINT

STOP_POLL = 0.2          # s: how soon `zenplan serve` and `router` act on SIGINT or SIGTERM


def _configuration(text: str):
    """A configuration name, or joint values as '0.1,0.2' or a JSON list."""
    text = text.strip()
    if text.startswith("["):
        try:
            return json.loads(text)
        except json.JSONDecodeError as e:
            raise UsageError(f"cannot read {text!r} as a JSON list: {e}") from None
    if "," in text or _is_number(text):
        try:
            return [float(v) for v in text.split(",") if v.strip()]
        except ValueError:
            raise UsageError(f"cannot read {text!r} as comma-separated joint values") from None
    return text


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _build_request(args) -> bytes | dict:
    """The request of `zenplan plan`: a file, or flags; flags override the file's fields."""
    if args.request:
        try:
            text = Path(args.request).read_text()
        except OSError as e:
            raise UsageError(f"cannot read {args.request}: {e}") from None
        overrides = any(v is not None for v in (args.world, args.start, args.goal, args.planner,
                                                 args.seed, args.time_limit, args.timing, args.urdf,
                                                 args.moveit_request))
        if not overrides:
            return text.encode()
        try:
            request = json.loads(text)
        except json.JSONDecodeError:
            return text.encode()  # let the pipeline report the malformed JSON
        if not isinstance(request, dict):
            return text.encode()
    else:
        if not ((args.world or args.urdf) and ((args.start and args.goal) or args.moveit_request)):
            raise UsageError("give REQUEST.json, or --world (or --urdf ...) with --start and --goal "
                             "(or --moveit-request)")
        request = {}
    if args.world is not None:
        request["world"] = args.world
    if args.urdf is not None:
        request["world"] = {k: v for k, v in (("urdf", args.urdf), ("srdf", args.srdf),
                                               ("moveit_scene", args.moveit_scene)) if v}
    if args.moveit_request is not None:
        request["moveit_request"] = args.moveit_request
    for key in ("start", "goal"):
        if getattr(args, key) is not None:
            request[key] = _configuration(getattr(args, key))
    # a block that is not an object is left as it is for the pipeline to report
    for block, overrides in (("planner", {"type": args.planner, "seed": args.seed,
                                          "time_limit": args.time_limit}),
                             ("timing", {"method": args.timing})):
        given = {k: v for k, v in overrides.items() if v is not None}
        current = request.get(block) or {}
        if given and isinstance(current, dict):
            request[block] = {**current, **given}
    return request


def summary(response: dict) -> str:
    """A few human-readable lines about a response."""
    lines = [f"{response.get('status')}: {response.get('message', '')}"]
    if response.get("id"):
        lines[0] = f"[{response['id']}] " + lines[0]
    traj = response.get("trajectory")
    if traj:
        lines.append(f"  path: {len(response.get('path', []))} waypoints; trajectory: "
                     f"{traj['t'][-1]:.3f} s, {len(traj['t'])} samples")
    feas = response.get("feasibility")
    if feas:
        ratios = ", ".join(f"{r:.2f}" for r in feas["peak_torque_ratio"])
        lines.append(f"  peak |tau| / effort limit per joint: {ratios}")
    track = response.get("tracking")
    if track:
        lines.append(f"  tracking: rms {track['rms_error']:.2e} rad, max {track['max_error']:.2e} rad")
    timings = response.get("timings_ms") or {}
    if timings:
        lines.append("  ms: " + ", ".join(f"{k} {v:.1f}" for k, v in timings.items()))
    return "\n".join(lines)


def _print_response(response: dict, as_json: bool) -> int:
    from zenplan import jsonio

    print(jsonio.dumps(response).decode() if as_json else summary(response))
    return 0 if response.get("status") == "SUCCESS" else 1


def cmd_plan(args) -> int:
    from zenplan import pipeline

    response = pipeline.run(_build_request(args)).to_dict(lists=False)
    return _print_response(response, args.json)


def cmd_check(args) -> int:
    from zenplan import jsonio
    from zenplan.check import check, summary
    from zenplan.errors import ZenplanError
    from zenplan.tools.problems import iter_problems

    try:
        problems = list(iter_problems(args.problems, urdf=args.urdf, srdf=args.srdf))
    except ZenplanError as e:
        raise UsageError(e.message) from None
    failures = 0
    for problem in problems:
        result = check(problem)
        failures += result["status"] != "SUCCESS"
        print(jsonio.dumps(result).decode() if args.json else summary(result), flush=True)
    if not args.json:
        print(f"{len(problems) - failures} of {len(problems)} problems have a valid start and goal")
    return 0 if failures == 0 else 1


def cmd_batch(args) -> int:
    from zenplan.errors import ZenplanError
    from zenplan.tools.batch import BatchOptions, NoServer, run_batch, summary
    from zenplan.tools.problems import load_problems

    if args.local and args.connect:
        raise UsageError("give --connect or --local, not both")
    connect = () if args.local else tuple(args.connect or [DEFAULT_ENDPOINT])
    output = Path(args.output)
    try:
        options = BatchOptions(connect=connect, local=args.local, jobs=args.jobs,
                               resume=args.resume, prefix=args.prefix, timeout=args.timeout)
        problems = load_problems(args.problems, urdf=args.urdf, srdf=args.srdf)
        report = run_batch(problems, output, options)
    except NoServer as e:
        print(f"zenplan batch: {e.message}", file=sys.stderr)
        return 1
    except ZenplanError as e:
        raise UsageError(e.message) from None
    print(summary(report, output))
    return 0 if report.complete else 1


def cmd_request(args) -> int:
    from zenplan import jsonio
    from zenplan.service.client import ServiceError, request

    try:
        payload = Path(args.request_file).read_bytes()
    except OSError as e:
        raise UsageError(f"cannot read {args.request_file}: {e}") from None
    try:
        body = request(payload, connect=args.connect, timeout=args.timeout)
    except ServiceError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    try:
        response = jsonio.loads(body)
    except ValueError:
        print(f"error: the server's reply is not JSON: {body[:200]!r}", file=sys.stderr)
        return 1
    return _print_response(response, args.json)


def _stop_on_signals() -> threading.Event:
    """An event set by SIGINT or SIGTERM: long-running commands wait on it
    (`_wait_for_stop`), then shut down."""
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    return stop


def _wait_for_stop(stop: threading.Event) -> None:
    """stop.wait() in slices of STOP_POLL s. The kernel may deliver a signal to any thread
    (zenoh's, the worker pool's); Python then runs its handler only when the main thread
    next returns to the interpreter, which a wait without timeout never does: a server
    once stayed up 60 s after SIGTERM, its main thread in stop.wait()."""
    while not stop.wait(STOP_POLL):
        pass


def cmd_router(args) -> int:
    import zenoh

    from zenplan.service.transport import session_config

    stop = _stop_on_signals()
    config = session_config(listen=args.listen, connect=args.connect, mode="router",
                            config_file=args.zenoh_config)
    with zenoh.open(config):
        print(f"zenplan router on {', '.join(args.listen)}", file=sys.stderr, flush=True)
        _wait_for_stop(stop)
    return 0


def cmd_serve(args) -> int:
    from zenplan.service.server import PlanningServer

    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(message)s",
                        stream=sys.stderr)
    stop = _stop_on_signals()
    # `kill -USR1 PID` writes every thread's stack to stderr: a server that seems stuck
    # shows where it waits
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    if args.workers is not None and args.workers < 0 or args.max_queue < 1:
        raise UsageError("--workers must be >= 0 and --max-queue >= 1")
    for d in args.world_dir:
        if not Path(d).is_dir():
            raise UsageError(f"--world-dir {d}: not a directory")
    with PlanningServer(listen=args.listen, connect=args.connect, prefix=args.prefix,
                        workers=args.workers, max_queue=args.max_queue,
                        world_dirs=args.world_dir, zenoh_config=args.zenoh_config) as server:
        print(f"zenplan serving on {', '.join(args.listen or []) or '(no listen endpoint)'} "
              f"as {server.id} ({server.pool.workers} worker processes)", file=sys.stderr,
              flush=True)
        _wait_for_stop(stop)
    return 0


def cmd_schema(args) -> int:
    if args.response:
        from zenplan.response import response_schema as schema
    else:
        from zenplan.request import request_schema as schema

    print(json.dumps(schema(), indent=2))
    return 0


def cmd_bench(args) -> int:
    """Exit codes: 0 benchmark complete (whatever the runs' statuses), 1 it could not finish
    (no server, REPORT_DIR holds other results), 2 usage errors, 130 interrupted."""
    import shlex

    from zenplan.errors import InvalidRequest, ZenplanError
    from zenplan.tools.bench import RESULTS_CSV, BenchError, BenchOptions, bench

    try:
        if args.limit is not None and args.limit < 1:
            raise InvalidRequest(f"--limit must be >= 1, got {args.limit}", field="limit")
        options = BenchOptions(
            planners=tuple(p.strip() for p in args.planners.split(",") if p.strip()),
            runs=args.runs, time_limit=args.time_limit, timing=args.timing, seed=args.seed,
            jobs=args.jobs, connect=tuple(args.connect) if args.connect else None,
            timeout=args.timeout)
        records, page = bench(args.problems, args.out, options, urdf=args.urdf, srdf=args.srdf,
                              limit=args.limit, command=shlex.join(["zenplan", *args.argv]))
    except BenchError as e:
        print(f"zenplan bench: {e.message}", file=sys.stderr)
        return 1
    except ZenplanError as e:
        raise UsageError(e.message) from None
    except KeyboardInterrupt:
        print(f"\nzenplan bench: interrupted; the finished runs are in {args.out / RESULTS_CSV}: "
              f"run the same command to resume", file=sys.stderr)
        return 130
    solved = sum(r.solved for r in records)
    print(f"{solved} of {len(records)} runs solved; report: {page}")
    return 0


def cmd_plot(args) -> int:
    """Exit codes: 0 the PNG is written, 1 the response has no trajectory (an error answer),
    2 usage errors (unreadable file, matplotlib not installed)."""
    from zenplan.tools.plots import plot_trajectory
    from zenplan.tools.responses import NoTrajectory, read_trajectory_response

    try:
        response = read_trajectory_response(Path(args.response))
    except NoTrajectory as e:
        print(f"zenplan plot: {e.message}", file=sys.stderr)
        return 1
    out = plot_trajectory(response, response["joint_names"], Path(args.output))
    print(f"wrote {out}")
    return 0


def cmd_view(args) -> int:
    """Exit codes: 0 the page is written (or the live view was stopped with Ctrl-C), 1 the
    response has no trajectory (an error answer), 2 usage errors (unreadable files, a world
    that cannot be found, viser not installed)."""
    from zenplan.tools.responses import NoTrajectory, read_json_object, read_trajectory_response
    from zenplan.tools.view import playback_of, serve_live, write_page

    if (args.output is None) == (not args.live):
        raise UsageError("give -o VIEW.html, or --live")
    try:
        response = read_trajectory_response(Path(args.response))
    except NoTrajectory as e:
        print(f"zenplan view: {e.message}", file=sys.stderr)
        return 1
    request = read_json_object(Path(args.request), "request") if args.request else None
    playback = playback_of(response, request)

    def report(scene) -> None:
        if scene.collision_links:
            links = ", ".join(sorted(scene.collision_links))
            why = next(iter(scene.collision_links.values()))
            print(f"zenplan view: drawn with collision geometry, their visuals cannot be read: "
                  f"{links} (e.g. {why})", file=sys.stderr)

    if not args.live:
        out, scene = write_page(playback, Path(args.output))
        report(scene)
        print(f"wrote {out} ({out.stat().st_size / 1e6:.1f} MB, {len(playback.t)} frames, "
              f"{len(scene.frames)} links, trail of {playback.ee_frame})")
        return 0

    def ready(url: str, scene) -> None:
        report(scene)
        print(f"zenplan view: {url} (Ctrl-C stops)", flush=True)

    serve_live(playback, _stop_on_signals(), host=args.host, port=args.port, on_ready=ready)
    return 0


def _session_flags(p: argparse.ArgumentParser, connect_help: str) -> None:
    """--listen, --connect and --zenoh-config of the commands that open a Zenoh endpoint."""
    p.add_argument("--listen", action="append", help=f"endpoint to listen on "
                   f"(repeatable; default {DEFAULT_ENDPOINT})")
    p.add_argument("--connect", action="append", default=[], help=connect_help)
    p.add_argument("--zenoh-config", help="Zenoh JSON5 config file (TLS, access control)")


def _problems_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("problems", nargs="+", help="request JSON, JSONL of requests, or folders of "
                                              "MoveIt sceneNNNN.yaml/requestNNNN.yaml pairs")


def _world_file_flags(p: argparse.ArgumentParser) -> None:
    p.add_argument("--urdf", help="robot URDF, for worlds given as files")
    p.add_argument("--srdf", help="robot SRDF (disabled collision pairs, groups)")


def _choices() -> str:
    """The planners, time laws and built-in worlds, for --help."""
    from zenplan.planner.options import PLANNER_TYPES
    from zenplan.timing.options import TIMING_METHODS
    from zenplan.worlds.builtin import builtin_worlds

    return (f"planners: {', '.join(PLANNER_TYPES)}\n"
            f"time laws: {', '.join(TIMING_METHODS)}\n"
            f"built-in worlds: {', '.join(builtin_worlds())}")


def parser() -> argparse.ArgumentParser:
    from zenplan import __version__

    choices = _choices()
    top = argparse.ArgumentParser(prog="zenplan", description=__doc__.splitlines()[0],
                                  epilog=choices, formatter_class=argparse.RawDescriptionHelpFormatter)
    top.add_argument("--version", action="version", version=f"zenplan {__version__}")
    sub = top.add_subparsers(dest="command", required=True)

    def command(name: str, help: str, func, *, listed: bool = False, epilog: str = ""):
        p = sub.add_parser(name, help=help, description=help,
                           epilog="\n".join(e for e in (epilog, choices if listed else "") if e),
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        p.set_defaults(func=func)
        return p

    p = command("plan", "run a request through the pipeline in this process", cmd_plan,
                listed=True)
    p.add_argument("request", nargs="?", help="request JSON file")
    p.add_argument("--world", help="built-in world name or world file")
    p.add_argument("--start", help="configuration name, or joint values '0.1,0.2' (rad)")
    p.add_argument("--goal", help="configuration name, or joint values (rad)")
    p.add_argument("--planner", help="planner.type")
    p.add_argument("--seed", type=int, help="planner.seed")
    p.add_argument("--time-limit", type=float, help="planner.time_limit, s")
    p.add_argument("--timing", help="timing.method")
    _world_file_flags(p)
    p.add_argument("--moveit-scene", help="MoveIt planning scene YAML (with --urdf)")
    p.add_argument("--moveit-request", help="MoveIt MotionPlanRequest YAML: start, goal, group")
    p.add_argument("--json", action="store_true", help="print the full response as JSON")

    p = command("check", "say whether problems' start and goal states are valid, and why not",
                cmd_check)
    _problems_arg(p)
    _world_file_flags(p)
    p.add_argument("--json", action="store_true", help="one JSON result per line")

    p = command("batch", "run a problem set through servers (or here), one JSON result line "
                         "per problem", cmd_batch, listed=True,
                epilog="exit status: 0 when every problem has a result line (whatever its "
                       "status: see the summary and RESULTS.jsonl), 1 when some have none (no "
                       "server reachable, or every server went away), 2 usage errors")
    _problems_arg(p)
    p.add_argument("-o", "--output", required=True, help="results JSONL, appended to as "
                                                         "answers arrive")
    p.add_argument("--connect", action="append", help=f"server endpoint (repeatable; default "
                                                      f"{DEFAULT_ENDPOINT})")
    p.add_argument("--local", action="store_true", help="plan in this process, no servers")
    p.add_argument("--jobs", type=int, help="requests in flight (default: 2 per live server); "
                                            "with --local, processes (default 1)")
    p.add_argument("--resume", action="store_true", help="skip problems already in --output")
    _world_file_flags(p)
    p.add_argument("--prefix", default="zenplan", help="key prefix (default zenplan)")
    p.add_argument("--timeout", type=float, default=120.0,
                   help="seconds to wait for one answer before sending it elsewhere")

    p = command("serve", "serve planning requests over Zenoh", cmd_serve, listed=True)
    _session_flags(p, "endpoint to connect to, e.g. a router (repeatable)")
    p.add_argument("--workers", type=int, default=None,
                   help="planning worker processes (default: one per core; 0: a thread here)")
    p.add_argument("--max-queue", type=int, default=64,
                   help="requests waiting or running beyond which new ones get OVERLOADED")
    p.add_argument("--prefix", default="zenplan", help="key prefix (default zenplan)")
    p.add_argument("--world-dir", action="append", default=[],
                   help="directory whose world, URDF, SRDF, scene and request files requests may "
                        "name (repeatable; the built-in worlds always)")

    p = command("router", "run a Zenoh router that servers and clients on other machines "
                          "connect to (one planning pool)", cmd_router)
    _session_flags(p, "other routers (repeatable)")

    p = command("request", "send a request file to a server and print its answer", cmd_request)
    p.add_argument("request_file", help="request JSON file, sent as is")
    p.add_argument("--connect", action="append", help=f"server endpoint (default {DEFAULT_ENDPOINT})")
    p.add_argument("--timeout", type=float, default=60.0, help="seconds to wait for the answer")
    p.add_argument("--json", action="store_true", help="print the full response as JSON")

    p = command("bench", "benchmark planners and time laws on problem sets and write a report "
                         "(results.csv, report.md/html, OMPL logs)", cmd_bench, listed=True,
                epilog="exit status: 0 benchmark complete (whatever the runs' statuses), 1 it "
                       "could not finish (no server, REPORT_DIR holds other results), 2 usage "
                       "errors, 130 interrupted (run the same command to resume)")
    p.add_argument("problems", nargs="+", help="JSONL of requests (one family per file), or "
                   "folders of MoveIt sceneNNNN.yaml/requestNNNN.yaml pairs (one family each)")
    p.add_argument("--planners", required=True, help="comma-separated planner types")
    p.add_argument("--timing", default="toppra", help="time law (default toppra)")
    p.add_argument("--runs", type=int, default=5, help="runs per problem and planner (seeds "
                                                       "SEED .. SEED + RUNS - 1)")
    p.add_argument("--time-limit", type=float, default=5.0, help="planner.time_limit, s per run")
    p.add_argument("--out", required=True, type=Path, help="report directory (results.csv, "
                   "report.md, report.html, ompl/*.log); runs already in it are skipped")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--local", action="store_true", help="run the pipeline in this process "
                                                            "(default)")
    where.add_argument("--connect", action="append", metavar="ENDPOINT",
                       help="zenplan server endpoint, e.g. tcp/127.0.0.1:7447 (repeatable)")
    p.add_argument("--jobs", type=int, default=1, help="runs at once (local: worker processes; "
                   "remote: requests in flight)")
    p.add_argument("--limit", type=int, help="the first N problems of each family")
    _world_file_flags(p)
    p.add_argument("--seed", type=int, default=1, help="planner.seed of run 0 (run k: SEED + k)")
    p.add_argument("--timeout", type=float, help="remote: s to wait for an answer (default "
                   "time limit + 60)")

    p = command("plot", "plot a response's trajectory against its limits (q, qd, qdd, jerk, "
                        "tau) and its tracking error over time, as a PNG", cmd_plot,
                epilog="exit status: 0 written, 1 the response has no trajectory (an error "
                       "answer), 2 usage errors")
    p.add_argument("response", help="response JSON (zenplan plan --json, zenplan request --json)")
    p.add_argument("-o", "--output", required=True, help="PNG file to write")

    p = command("view", "3D playback of a response: the robot moving through the scene, as "
                        "one self-contained HTML page that opens offline, or live on localhost",
                cmd_view,
                epilog="without --request the world is the built-in world whose joints and "
                       "world hash match the response's (a response names no world)\n"
                       "exit status: 0 written (or the live view stopped with Ctrl-C), 1 the "
                       "response has no trajectory (an error answer), 2 usage errors")
    p.add_argument("response", help="response JSON (zenplan plan --json, zenplan request --json)")
    p.add_argument("--request", help="the request JSON the response answers (names the world)")
    p.add_argument("-o", "--output", help="HTML file to write")
    p.add_argument("--live", action="store_true", help="serve the view on localhost instead "
                                                       "(prints the URL; Ctrl-C stops)")
    p.add_argument("--host", default="127.0.0.1", help="--live: address to listen on "
                                                       "(default 127.0.0.1)")
    p.add_argument("--port", type=int, default=8080, help="--live: port (default 8080; a "
                                                          "taken one: the next free)")

    p = command("schema", "print the JSON Schema of the request (or of the response)", cmd_schema)
    p.add_argument("--response", action="store_true", help="the response's schema instead")
    return top


# commands that leave at once when run from the command line: tearing the interpreter down
# (numba, pinocchio, OMPL) takes longer than many a request
QUICK_EXIT = ("plan", "check", "request", "schema", "plot", "view")


def main(argv: list[str] | None = None) -> int:
    """Run one command and return its exit code; from the command line (argv None) the
    QUICK_EXIT commands leave the process at once instead, output flushed."""
    argv_given = argv is not None
    argv = list(argv) if argv_given else sys.argv[1:]
    args = parser().parse_args(argv)
    args.argv = argv
    code = _run(args)
    if not argv_given and args.command in QUICK_EXIT:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    return code


def _run(args) -> int:
    if args.command in ("serve", "router") and not args.listen:
        args.listen = [DEFAULT_ENDPOINT]
    if args.command == "request" and not args.connect:
        args.connect = [DEFAULT_ENDPOINT]
    try:
        return args.func(args)
    except UsageError as e:
        print(f"zenplan {args.command}: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
