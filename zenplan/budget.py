"""What a request may cost: sample caps, checked before anything is allocated, and the
deadline a server gives a request, sized from the work it asks for.

Caps (README "Request"): the returned trajectory holds at most MAX_TRAJECTORY_SAMPLES
samples (duration / timing.dt), the verification at most MAX_VERIFY_SAMPLES (duration x
verify.rate), the tracking simulation at most MAX_SIMULATION_STEPS steps ((duration +
tracking.settle_time) / tracking.dt). A request over a cap is INVALID_REQUEST naming the
field that makes it so: checked from the request alone where it fixes the duration
(timing.duration, tracking.settle_time), then from a lower bound on the duration once the
path is known (the slowest joint of each segment at its scaled velocity and acceleration
limits), then from the time law's duration before it is sampled.

Deadline (from the moment a worker takes the request): `deadline_s` when the request gives
one; otherwise planning (planner.time_limit, twice for a pose goal: IK and planning each get
it) plus DEADLINE_MARGIN, pushed later as the request reveals its work: once loaded, the
planning time it will use (a MoveIt request's allowed_planning_time included) plus the
margin; once its trajectory is known, `work_seconds` of it plus the margin.
"""

from __future__ import annotations

import math

import numpy as np

from zenplan.errors import InvalidRequest

MAX_TRAJECTORY_SAMPLES = 200_000
MAX_VERIFY_SAMPLES = 2_000_000
MAX_SIMULATION_STEPS = 2_000_000
DEADLINE_MARGIN = 5.0          # s beyond the planning time, for loading and the first stages
MAX_DEADLINE = 3600.0          # s, the most `deadline_s` may ask
# s of post-planning work per unit, generous for a busy 2-core machine: per returned and
# verified sample, and per simulation step
SECONDS_PER_SAMPLE = 2e-4
SECONDS_PER_VERIFY_SAMPLE = 2e-4
SECONDS_PER_SIMULATION_STEP = 1e-4
# the options' defaults, which a cap is judged against to tell which knob breaks it
DEFAULT_DT, DEFAULT_RATE, DEFAULT_TRACKING_DT = 0.01, 1000.0, 0.001


def check_request(request) -> None:
    """The caps a request breaks before any planning (timing.duration, tracking.settle_time)."""
    duration = request.timing.duration
    check_duration(request, 0.0 if duration is None else duration, "timing.duration")


def within_caps(request, duration: float) -> bool:
    """True when a trajectory of `duration` s breaks none of check_duration's caps."""
    try:
        check_duration(request, duration, "")
    except InvalidRequest:
        return False
    return True


def check_duration(request, duration: float, field: str) -> None:
    """InvalidRequest when a trajectory of `duration` s breaks a cap. It names the knob of
    the cap (timing.dt, verify.rate, tracking.dt or tracking.settle_time) when the cap would
    hold with that knob at its default, else `field`, what made the trajectory that long."""
    timing, tracking = request.timing, request.tracking
    caps = (
        ("returned trajectory", duration / timing.dt, duration / DEFAULT_DT, "timing.dt",
         MAX_TRAJECTORY_SAMPLES, f"sampled every timing.dt = {timing.dt:g} s", "samples"),
        ("verification", duration * request.verify.rate, duration * DEFAULT_RATE,
         "verify.rate", MAX_VERIFY_SAMPLES, f"at verify.rate = {request.verify.rate:g} Hz",
         "samples"),
        ("tracking simulation", (duration + tracking.settle_time) / tracking.dt,
         (duration + tracking.settle_time) / DEFAULT_TRACKING_DT, "tracking.dt",
         MAX_SIMULATION_STEPS, f"plus tracking.settle_time = {tracking.settle_time:g} s in "
         f"steps of tracking.dt = {tracking.dt:g} s", "steps"),
    )
    for what, count, at_default, knob, cap, how, unit in caps:
        if count <= cap:
            continue
        culprit = knob if at_default <= cap else (
            "tracking.settle_time" if what == "tracking simulation"
            and tracking.settle_time > duration else field)
        raise InvalidRequest(f"{culprit}: the {what} of a {duration:.6g} s trajectory "
                             f"{how} needs {count:.3g} {unit}, over the cap of {cap}",
                             field=culprit)


def check_path(request, path: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray) -> None:
    """Caps against a lower bound on the duration of any time law along `path` (N, dof) rad
    with the scaled limits (rad/s, rad/s^2): every segment takes at least its slowest
    joint's distance over its velocity limit, and twice the square root of its distance over
    its acceleration limit (rest to rest). The field named is the scale that makes it long."""
    steps = np.abs(np.diff(np.asarray(path, dtype=float), axis=0))
    if not len(steps):
        return
    with np.errstate(over="ignore"):
        by_velocity = float(np.sum(np.max(steps / velocity, axis=1)))
        by_acceleration = float(np.sum(np.max(2.0 * np.sqrt(steps / acceleration), axis=1)))
    field = ("timing.velocity_scale" if by_velocity >= by_acceleration
             else "timing.acceleration_scale")
    bound = max(by_velocity, by_acceleration)
    if request.timing.duration is None and math.isfinite(bound):
        check_duration(request, bound, field)
    elif not math.isfinite(bound):
        raise InvalidRequest(f"{field}: the trajectory would never end", field=field)


def planning_seconds(time_limit: float, pose_goal: bool) -> float:
    """s the planning stage may take: the time limit, twice for a pose goal."""
    return time_limit * (2.0 if pose_goal else 1.0)


def work_seconds(duration: float, dt: float, verify_rate: float, tracking_dt: float | None,
                 settle_time: float = 0.0) -> float:
    """s of work after planning for a trajectory of `duration` s: its samples, its
    verification and its simulation (tracking_dt None: no simulation)."""
    work = duration / dt * SECONDS_PER_SAMPLE + duration * verify_rate * SECONDS_PER_VERIFY_SAMPLE
    if tracking_dt is not None:
        work += (duration + settle_time) / tracking_dt * SECONDS_PER_SIMULATION_STEP
    return work
