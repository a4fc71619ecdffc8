"""The one place that runs the stages in order and turns errors into a status.

Every front end (Zenoh server, `zenplan plan`, batch) calls `run`.
"""

from __future__ import annotations

import dataclasses
import json
import logging
import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from zenplan import budget
from zenplan.collision import CollisionChecker
from zenplan.dynamics import (
    Friction,
    RetimeMethod,
    StopSignal,
    check_torque,
    resampled,
    retime,
    simulate_tracking,
    with_point_mass,
)
from zenplan.errors import (
    InvalidGoal,
    InvalidRequest,
    InvalidStart,
    MoveItCode,
    Status,
    TimingFailed,
    TorqueInfeasible,
    WorldFileError,
    ZenplanError,
    error_code,
)
from zenplan.gil import quick_handoff
from zenplan.planner import PoseGoal, RoadmapCache, plan, solve_pose
from zenplan.planner.options import MAX_TIME_LIMIT
from zenplan.planner.registry import planner_for_id
from zenplan.policy import check_path
from zenplan.provenance import versions, world_hash
from zenplan.request import Request, WorldSpec, parse_request, request_id_of
from zenplan.response import Response, joint_trajectory
from zenplan.timing import applied_limits, limits_block, time_parameterize
from zenplan.verify import verify_trajectory
from zenplan.worlds import World, load_world
from zenplan.worlds.erd import PREFIX as ERD_PREFIX
from zenplan.worlds.erd import erd_paths
from zenplan.worlds.loader import attachment_from
from zenplan.worlds.moveit import MoveItProblem, load_moveit_request, load_moveit_world
from zenplan.worlds.payload import attach

log = logging.getLogger("zenplan")


# PRM roadmaps reused across the requests this process serves (multi-query)
ROADMAPS = RoadmapCache()


@lru_cache(maxsize=16)
def checker_for(world: World, resolution: float) -> CollisionChecker:
    """One checker per (world, resolution) in this process; not shared across threads."""
    return CollisionChecker(world, resolution=resolution)


def run(payload: bytes | str | dict | Request, *,
        on_work: Callable[[float, str], None] | None = None) -> Response:
    """Run a request through load, plan, timing, dynamics and tracking. Never raises.

    on_work: called with the s the rest of the request may take from now and the stage it is
    for, so that a server can extend its deadline: after loading, ("plan") planning
    (`budget.planning_seconds` of the time limit, which a MoveIt request may set) plus a
    margin; once a trajectory is known, after the time law and again after the dynamics
    stage (a retimed trajectory runs longer), ("trajectory") the work of checking its
    torques, verifying and tracking it (`budget.work_seconds`)."""
    timings: dict[str, float] = {}
    t_total = time.perf_counter()
    response = Response(status=Status.INTERNAL_ERROR, timings_ms=timings, stage="load")
    try:
        request = payload if isinstance(payload, Request) else parse_request(payload)
        response.id = request.id
        _run_stages(request, response, timings, on_work)
        response.stage = None
        response.error_code = int(MoveItCode.SUCCESS)
    except ZenplanError as e:
        response.status, response.message, response.field = e.status, e.message, e.field
        response.error_code = int(error_code(e))
    except Exception as e:  # noqa: BLE001 - the pipeline must answer, never crash the caller
        log.exception("internal error")
        response.status = Status.INTERNAL_ERROR
        response.message = f"internal error: {type(e).__name__}: {e}"
        response.error_code = int(MoveItCode.FAILURE)
    if response.id is None and not isinstance(payload, Request):
        response.id = request_id_of(payload)
    timings["total"] = (time.perf_counter() - t_total) * 1e3
    return response


def _timed(timings: dict, stage: str, response: Response | None = None):
    """Time a stage into timings (ms); the response records it as the stage running."""
    class _Timer:
        def __enter__(self):
            if response is not None:
                response.stage = stage
            self.t0 = time.perf_counter()

        def __exit__(self, *exc):
            timings[stage] = (time.perf_counter() - self.t0) * 1e3
            return False

    return _Timer()


def _run_stages(request: Request, response: Response, timings: dict, on_work) -> None:
    with _timed(timings, "load", response):
        budget.check_request(request)
        loaded = load_problem(request)
        request, world, start, goal = loaded.request, loaded.world, loaded.start, loaded.goal
        checker = checker_for(world, request.planner.resolution)
        response.provenance = {**versions(), "world_hash": world_hash_of(request, world)}
        response.joint_names = list(world.robot.joint_names)
        _require_valid(checker, start, "start", InvalidStart)
        if not isinstance(goal, PoseGoal):
            _require_valid(checker, goal, "goal", InvalidGoal)
    robot = world.robot
    if on_work is not None:
        on_work(budget.planning_seconds(request.planner.time_limit, isinstance(goal, PoseGoal))
                + budget.DEADLINE_MARGIN, "plan")

    with _timed(timings, "plan", response):
        ik_stats = {}
        layers = checker.layer_stats.snapshot()
        try:
            if isinstance(goal, PoseGoal):
                t0 = time.perf_counter()
                goal = goal_states(checker, goal, start, request)
                ik_stats = {"ik_solutions": len(goal), "ik_time_s": time.perf_counter() - t0}
            result = plan(checker, start, goal, request.planner, ROADMAPS)
        finally:       # a request that fails to plan explains its time too
            response.planner_stats = {"planner": request.planner.type, **ik_stats,
                                      "collision_layers": checker.layer_stats.since(layers)}
    response.seed = result.seed
    response.provenance["seed"] = result.seed
    response.path = result.path
    response.planner_stats.update(planning_time_s=result.planning_time,
                                  simplify_time_s=result.simplify_time, **result.stats)

    with _timed(timings, "timing", response):
        scaled = applied_limits(robot.velocity_limit, robot.acceleration_limit, request.timing)
        budget.check_path(request, result.path, scaled.velocity, scaled.acceleration)
        traj = _time_law(result.path, robot, request.timing)
        budget.check_duration(request, traj.duration, "timing.dt")
    response.limits = _limits(robot, request.timing)

    def report_work(traj) -> None:
        if on_work is not None:
            on_work(budget.work_seconds(traj.duration, request.timing.dt, request.verify.rate,
                                        request.tracking.dt, request.tracking.settle_time)
                    + budget.DEADLINE_MARGIN, "trajectory")

    report_work(traj)

    # verification and the tracking simulation both take the final trajectory and nothing
    # from each other: tracking runs on its own thread meanwhile (its kernel releases the
    # GIL), begun already in the dynamics stage on a trajectory that is final unless its
    # torque check on the verification grid fails (see _torque_check)
    tracking_run = None
    try:
        with _timed(timings, "dynamics", response):
            robot, friction = _dynamics_model(robot, request)
            tracking_run = _TrackingRun(robot, request.tracking, friction)

            def likely_final(candidate, samples=None):
                if budget.within_caps(request, candidate.duration):
                    tracking_run.start(candidate, samples)

            traj, report, on_grid = _torque_check(robot, traj, request, result.path, friction,
                                                  response, likely_final)
            budget.check_duration(request, traj.duration, "dynamics.max_slowdown")
        report_work(traj)
        tracking_run.start(traj)      # kept when it began on this very trajectory
        _verify_and_track(request, response, timings, robot, checker, result, friction,
                          traj, report, on_grid, tracking_run)
    finally:
        if tracking_run is not None:   # also on a failure: no simulation outlives its request
            tracking_run.join()


def _verify_and_track(request, response, timings, robot, checker, result, friction, traj,
                      report, on_grid, tracking_run):
    with _timed(timings, "verify", response):
        verification = verify_trajectory(traj, checker, response.limits, request.verify,
                                         model=robot.model, friction=friction, path=result.path,
                                         effort=on_grid)
        if not verification.collision_free and request.timing.method in LAWS_LEAVING_THE_PATH:
            # the corner-cutting law's motion collides: follow the certified path exactly
            fallback = dataclasses.replace(request.timing, method="toppra")
            try:
                traj = _time_law(result.path, robot, fallback)
            except InvalidRequest as e:     # what the request asks of the law toppra cannot
                raise TimingFailed(
                    f"the {request.timing.method} motion collides at t = "
                    f"{verification.collision_time:.3f} s, and the motion along the certified "
                    f"path that replaces it cannot keep it: {e.message}",
                    field=e.field or "timing.method") from None
            response.limits = _limits(robot, fallback)
            traj, report, on_grid = _torque_check(robot, traj, request, result.path, friction,
                                                  response)
            tracking_run.start(traj)
            verification = verify_trajectory(traj, checker, response.limits, request.verify,
                                             model=robot.model, friction=friction,
                                             path=result.path, effort=on_grid)
            response.timing_fallback = "toppra"
    response.trajectory = {"t": traj.t, "q": traj.q, "qd": traj.qd, "qdd": traj.qdd,
                           "tau": report.tau}
    if traj.qddd is not None:
        response.trajectory["qddd"] = traj.qddd
    response.feasibility = report.as_dict(robot.joint_names)
    response.verification = verification.as_dict()
    if not verification.collision_free:
        raise TimingFailed(f"the timed motion collides at t = {verification.collision_time:.3f} s",
                           field="timing.method")
    if verification.violation is not None:
        kind, joint, at = verification.violation
        error = TorqueInfeasible if kind == "effort" else TimingFailed
        if kind != "effort" or request.dynamics.check_torque:
            raise error(f"joint {joint} exceeds its {kind} limit at t = {at:.4f} s (verified at "
                        f"{request.verify.rate:g} Hz)", field="verify")

    response.stage = "tracking"
    try:
        tracking = tracking_run.result(traj)
    finally:
        timings["tracking"] = tracking_run.ms
    if not (math.isfinite(tracking.max_error) and math.isfinite(tracking.rms_error)):
        raise TimingFailed(
            f"the tracking simulation diverged (its error is not finite): tracking.dt = "
            f"{request.tracking.dt:g} s is too long a step for this arm with kp = "
            f"{request.tracking.kp:g}, kd = {request.tracking.kd:g}", field="tracking.dt",
            code=MoveItCode.CONTROL_FAILED)
    response.tracking = tracking.as_dict()
    # max-abs joint error over time, at the trajectory's own samples (for plots)
    response.tracking["error_trace"] = {
        "t": traj.t, "max_abs_error": np.interp(traj.t, tracking.t, np.abs(tracking.error).max(axis=1))}
    if request.output.joint_trajectory:
        response.joint_trajectory = joint_trajectory(robot.joint_names, response.trajectory)
    response.status = Status.SUCCESS
    response.message = (f"planned {len(result.path)} waypoints, trajectory {traj.duration:.3f} s, "
                        f"peak torque ratio {float(np.max(report.peak_torque_ratio)):.2f}, "
                        f"tracking max error {tracking.max_error:.2e} rad")


class _TrackingRun:
    """`simulate_tracking` on a thread of its own, one trajectory at a time.

    start(traj, samples) begins it on traj (samples: traj's law on the verification grid,
    which the simulation's reference reuses when its instants are those: simulate_tracking),
    first stopping a run begun on another trajectory (within kernels.STOP_POLL of its
    steps; one begun on traj itself is kept); result(traj) waits for the run
    and returns its TrackingReport or raises what it raised; ms is the simulation's own
    wall time (the "tracking" entry of timings_ms, which therefore overlaps "verify"'s);
    join() waits without raising."""

    def __init__(self, robot, options, friction):
        self._robot, self._options, self._friction = robot, options, friction
        self._thread, self._trajectory, self._stop = None, None, None

    def start(self, traj, samples=None) -> None:
        if self._thread is not None:
            if traj is self._trajectory:
                return
            self._stop.set()
            self._thread.join()
        self._trajectory, self._stop = traj, StopSignal()
        self._report, self._error, self.ms = None, None, 0.0
        self._thread = threading.Thread(target=self._simulate, args=(traj, samples, self._stop),
                                        daemon=True, name="zenplan-tracking")
        self._thread.start()

    def _simulate(self, traj, samples, stop) -> None:
        t0 = time.perf_counter()
        try:
            with quick_handoff():     # the GIL back soon after each kernel call (zenplan.gil)
                self._report = simulate_tracking(self._robot.model, self._robot.effort_limit,
                                                 traj, self._options, friction=self._friction,
                                                 stop=stop, samples=samples)
        except BaseException as e:        # re-raised by result(), in the request's thread
            self._error = e
        finally:
            self.ms = (time.perf_counter() - t0) * 1e3

    def join(self) -> None:
        if self._thread is not None:
            self._thread.join()

    def result(self, traj):
        """The report of the run on traj (RuntimeError if the last run began on another)."""
        if traj is not self._trajectory:
            raise RuntimeError("the tracking simulation ran on another trajectory")
        self._thread.join()
        if self._error is not None:
            raise self._error
        return self._report


# time laws whose motion leaves the planner's straight segments (corners cut or rounded)
LAWS_LEAVING_THE_PATH = ("cubic", "quintic", "trapezoidal")


def _time_law(path: np.ndarray, robot, options):
    return time_parameterize(path, robot.velocity_limit, robot.acceleration_limit, options)


def _limits(robot, options) -> dict:
    """The per-joint limits applied (after scaling) and checked, for the response."""
    block = limits_block(robot.velocity_limit, robot.acceleration_limit, options)
    block["effort"] = [float(x) for x in robot.effort_limit]
    block["position"] = {"lower": robot.lower.tolist(), "upper": robot.upper.tolist()}
    return block


def goal_states(checker: CollisionChecker, goal: PoseGoal, start: np.ndarray,
                request: Request) -> np.ndarray:
    """(k, dof) rad: the IK solutions of a pose goal, nearest the start first (InvalidGoal
    when there is none); seeded and bounded by the request's planner block."""
    return np.array(solve_pose(checker, goal, seed=request.planner.seed or 1, near=start,
                               time_limit=request.planner.time_limit))


def _dynamics_model(robot, request):
    """(robot with the dynamics model, friction): the request's payload added to the model
    (the collision model is unchanged), friction per joint from dynamics.friction."""
    friction = Friction.from_dict(request.dynamics.friction, robot.joint_names)
    payload = request.dynamics.payload
    if payload is None:
        return robot, friction
    try:
        model = with_point_mass(robot.model, payload["frame"], float(payload["mass"]),
                                payload.get("offset"))
    except InvalidRequest as e:
        raise InvalidRequest(e.message, field=f"dynamics.{e.field}") from None
    return dataclasses.replace(robot, model=model), friction


def _torque_check(robot, traj, request, path, friction, response, likely_final=None):
    """(trajectory, torque report at its samples, torque report on the verification grid or
    None: what the verification reuses). With dynamics.check_torque the torques
    are judged where the verification will judge them, every 1 / verify.rate s along the
    law, not only at the returned samples; when they exceed the limits there and
    dynamics.retime is on, the trajectory is retimed (TOPP-RA with the torque constraint,
    else the smallest uniform slow-down), otherwise TorqueInfeasible.

    likely_final (or None) is called with a trajectory that will likely be the answer
    before it is judged (retime's on_candidate; without the torque check, the input): the
    caller starts the tracking simulation on it."""
    check_dt = 1.0 / request.verify.rate
    if request.dynamics.check_torque and request.dynamics.retime:
        lim = applied_limits(robot.velocity_limit, robot.acceleration_limit, request.timing)
        out = retime(traj, robot.model, robot.effort_limit, friction=friction, path=path,
                     velocity_limit=lim.velocity, acceleration_limit=lim.acceleration,
                     dt=request.timing.dt, max_slowdown=request.dynamics.max_slowdown,
                     check_dt=check_dt, joint_names=robot.joint_names,
                     on_candidate=likely_final)  # TorqueInfeasible if nothing helps
        if out.method is not RetimeMethod.UNCHANGED:
            response.retimed = out.as_dict()
        return out.trajectory, out.report, out.verified
    report = check_torque(robot.model, robot.effort_limit, traj, friction=friction)
    if not request.dynamics.check_torque:
        if likely_final is not None:
            likely_final(traj)
        return traj, report, None
    dense = check_torque(robot.model, robot.effort_limit, resampled(traj, check_dt),
                         friction=friction)
    if dense.torque_ok:
        return traj, report, dense
    t_bad, joint = dense.first_violation
    raise TorqueInfeasible(f"joint {robot.joint_names[joint]} exceeds its effort limit "
                           f"({robot.effort_limit[joint]:g} N m) at t = {t_bad:.3f} s; "
                           f"dynamics.retime is off", field="dynamics.check_torque")


@dataclass(frozen=True)
class Problem:
    """What a request asks once its files are read: the request with what its MoveIt
    MotionPlanRequest sets (`with_moveit`), the world, and the start and goal (rad; a pose
    goal stays a PoseGoal: IK needs the checker)."""

    request: Request
    world: World
    start: np.ndarray
    goal: np.ndarray | PoseGoal


def with_moveit(request: Request, problem: MoveItProblem | None) -> Request:
    """The request with MoveIt's semantics applied: the time law's velocity (acceleration)
    scale is the smaller of timing.velocity_scale and max_velocity_scaling_factor (inline in
    the request, else from the MotionPlanRequest; 0 or absent: 1.0), and the request's
    allowed_planning_time is planner.time_limit, its planner_id (inline, else the file's)
    planner.type and its num_planning_attempts planner.attempts, each unless the request gives
    the planner field itself."""
    factors = []
    for name, own in (("velocity_scaling", request.max_velocity_scaling_factor),
                      ("acceleration_scaling", request.max_acceleration_scaling_factor)):
        factors.append(own if own is not None else
                       getattr(problem, name) if problem is not None else 1.0)
    timing = dataclasses.replace(
        request.timing, velocity_scale=min(request.timing.velocity_scale, factors[0]),
        acceleration_scale=min(request.timing.acceleration_scale, factors[1]))
    changes = {}
    if (problem is not None and problem.time_limit is not None
            and "planner.time_limit" not in request.explicit):
        changes["time_limit"] = min(problem.time_limit, MAX_TIME_LIMIT)
    planner_id = request.planner_id or (problem.planner_id if problem else None)
    if planner_id is not None and "planner.type" not in request.explicit:
        field = "planner_id" if request.planner_id else "moveit_request.planner_id"
        changes["type"] = planner_for_id(planner_id, field)
        if changes["type"] != request.planner.type:
            changes["params"] = None      # the request's params were for its own type
    attempts = request.num_planning_attempts or (problem.attempts if problem else None)
    if attempts is not None and "planner.attempts" not in request.explicit:
        changes["attempts"] = attempts
    planner = dataclasses.replace(request.planner, **changes) if changes else request.planner
    return dataclasses.replace(request, timing=timing, planner=planner)


def load_problem(request: Request) -> Problem:
    """Read what the request names (world, robot, MoveIt files) and resolve its start and
    goal."""
    problem = None
    for field, value in _named_files(request):
        check_path(value, field)
    if request.moveit_request is not None:
        problem = load_moveit_request(Path(request.moveit_request))
    request = with_moveit(request, problem)
    spec = request.world
    if isinstance(spec, str) and spec.startswith(ERD_PREFIX):
        urdf, srdf = erd_paths(spec[len(ERD_PREFIX):])
        spec = WorldSpec(urdf=str(urdf), srdf=str(srdf) if srdf else None)
    if isinstance(spec, WorldSpec):
        group = spec.group or (problem.group if problem else None)
        values = problem.start if problem else (request.start if isinstance(request.start, dict) else None)
        world = load_moveit_world(spec.urdf, spec.srdf, spec.moveit_scene, group, values)
    else:
        world = load_world(spec)
    if request.attached:
        world = _with_attached(world, request.attached)
    start = request.start if request.start is not None else problem.start
    goal = request.goal if request.goal is not None else problem.goal
    return Problem(request, world, _resolve(world, start, "start"), _resolve(world, goal, "goal"))


def _named_files(request: Request) -> list[tuple[str, str]]:
    """(field, path) of every file a request names (built-in world names are not files)."""
    files = []
    if isinstance(request.world, str) and ("/" in request.world or request.world.endswith(".toml")):
        files.append(("world", request.world))     # a world file; other names are built-ins
    if isinstance(request.world, WorldSpec):
        files += [(f"world.{k}", v) for k in ("urdf", "srdf", "moveit_scene")
                  if (v := getattr(request.world, k)) is not None]
    if request.moveit_request is not None:
        files.append(("moveit_request", request.moveit_request))
    return files


def world_hash_of(request: Request, world: World) -> str:
    """The `provenance.world_hash` of an answer to `request` planned in `world` (its loaded
    world): a hash of the files the request names and the world was read from (world file
    or scene, URDF, SRDF, meshes: `World.files`), its name and attached objects."""
    paths = [v for _, v in _named_files(request)] + list(world.files)
    if world.robot.source:
        paths.append(world.robot.source)   # the URDF of a world built in code
    extra = json.dumps([request.world if isinstance(request.world, str) else None,
                        list(request.attached), list(world.robot.joint_names)])
    return world_hash(paths, extra)


@lru_cache(maxsize=64)
def _with_attached(world: World, attached: tuple[str, ...]) -> World:
    links = {f.name for f in world.robot.model.frames}
    items = []
    for k, text in enumerate(attached):
        try:
            items.append(attachment_from(json.loads(text), f"attached[{k}].", None, links))
        except WorldFileError as e:
            raise InvalidRequest(e.message, field=f"attached[{k}]") from None
    return attach(world, tuple(items))


def _resolve(world: World, value, name: str) -> np.ndarray:
    """A configuration from a joint vector, a {joint: value} map or a name the world defines."""
    if isinstance(value, PoseGoal):
        return value
    dof = world.robot.dof
    if isinstance(value, dict):
        missing = [j for j in world.robot.joint_names if j not in value]
        if missing:
            raise InvalidRequest(f"{name} has no value for joints {', '.join(missing)}", field=name)
        return np.array([value[j] for j in world.robot.joint_names], dtype=float)
    if isinstance(value, str):
        if value not in world.configurations:
            known = ", ".join(sorted(world.configurations)) or "none"
            raise InvalidRequest(f"{name}: world {world.name} has no configuration {value!r}; "
                                 f"it defines: {known}", field=name)
        return np.array(world.configurations[value], dtype=float)
    q = np.asarray(value, dtype=float)
    if q.shape != (dof,):
        raise InvalidRequest(f"{name} has {q.size} joint values; world {world.name}'s robot has "
                             f"{dof} joints ({', '.join(world.robot.joint_names)})", field=name)
    return q


def _require_valid(checker: CollisionChecker, q: np.ndarray, name: str, error) -> None:
    out = checker.limit_violations(q)
    if out:
        robot = checker.robot
        details = ", ".join(f"{j} = {q[robot.joint_names.index(j)]:.4f} not in "
                            f"[{robot.lower[robot.joint_names.index(j)]:.4f}, "
                            f"{robot.upper[robot.joint_names.index(j)]:.4f}]" for j in out)
        raise error(f"{name} is outside joint limits: {details}", field=name)
    if checker.is_valid(q):        # the fast layers first: every exact pair only to name them
        return
    contacts = checker.contacts(q)
    if contacts:
        pairs = "; ".join(f"{c.first} - {c.second}" for c in contacts)
        code = (MoveItCode.START_STATE_IN_COLLISION if error is InvalidStart
                else MoveItCode.GOAL_IN_COLLISION)
        raise error(f"{name} is in collision: {pairs}", field=name, code=code)
