"""The planning response, its JSON form and its JSON Schema."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from zenplan import jsonio
from zenplan.collision.layer_stats import LAYERS
from zenplan.errors import STATUS_CODES, MoveItCode, Status
from zenplan.options import option, validate

STAGES = ("load", "plan", "timing", "dynamics", "verify", "tracking")
# stages an error answer may name: the pipeline's, and the server's own (queue, deadline)
ERROR_STAGES = (*STAGES, "service")


@dataclass(frozen=True)
class OutputOptions:
    """Extra forms of the answer, as in the request's `output` block."""

    joint_trajectory: bool = option(False, "also answer the trajectory as a ROS 2 "
                                           "trajectory_msgs/JointTrajectory: joint_names and "
                                           "points (positions, velocities, accelerations, "
                                           "effort, time_from_start {sec, nanosec})")

    def __post_init__(self):
        validate(self)


@dataclass
class Response:
    """Outcome of one request. Arrays are (N, dof) in rad, rad/s, rad/s^2, N m; times in s.

    Stage results are filled in as far as the pipeline got; `joint_names` orders every
    per-joint array once the robot is loaded.
    """

    status: Status
    message: str = ""
    error_code: int | None = None     # moveit_msgs/msg/MoveItErrorCodes value (errors.MoveItCode)
    id: str | None = None
    field: str | None = None
    stage: str | None = None
    seed: int | None = None
    joint_names: list[str] | None = None
    path: np.ndarray | None = None
    trajectory: dict[str, np.ndarray] | None = None
    feasibility: dict | None = None
    tracking: dict | None = None
    planner_stats: dict | None = None
    limits: dict | None = None
    verification: dict | None = None
    timing_fallback: str | None = None
    retimed: dict | None = None
    joint_trajectory: dict | None = None
    provenance: dict | None = None
    served_by: str | None = None
    timings_ms: dict[str, float] = dataclasses.field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status is Status.SUCCESS

    def to_dict(self, *, lists: bool = True) -> dict:
        """Plain JSON-ready dict; keys with no value are left out, except the always-present
        ones (id, status, message, error_code, timings_ms). With lists=False the arrays
        (path, trajectory, tracking's) stay C-contiguous numpy arrays, as zenplan.jsonio
        writes them."""
        arrays = _plain if lists else _contiguous
        out = {"id": self.id, "status": self.status.value, "message": self.message,
               "error_code": int(self.error_code if self.error_code is not None
                                 else STATUS_CODES[self.status])}
        optional = {
            "field": self.field,
            "stage": self.stage,
            "detail": None if self.field is None else {"field": self.field},
            "seed": self.seed,
            "joint_names": self.joint_names,
            "path": None if self.path is None else arrays(np.asarray(self.path)),
            "trajectory": None if self.trajectory is None else
            {k: arrays(np.asarray(v)) for k, v in self.trajectory.items()},
            "feasibility": self.feasibility,
            "tracking": None if self.tracking is None else arrays(self.tracking),
            "planner_stats": self.planner_stats,
            "limits": self.limits,
            "verification": self.verification,
            "timing_fallback": self.timing_fallback,
            "retimed": self.retimed,
            "joint_trajectory": self.joint_trajectory,
            "provenance": self.provenance,
            "served_by": self.served_by,
        }
        out.update({k: v for k, v in optional.items() if v is not None})
        out["timings_ms"] = {k: round(v, 3) for k, v in self.timings_ms.items()}
        return out

    def to_json(self) -> bytes:
        """`to_dict`'s JSON text (UTF-8), its arrays written straight from numpy
        (zenplan.jsonio)."""
        return jsonio.dumps(self.to_dict(lists=False))

    @classmethod
    def from_dict(cls, data: dict) -> "Response":
        """The response of a JSON answer (as `to_dict` writes it, e.g. from a server); path
        and trajectory become float64 arrays, keys this version does not know are dropped."""
        names = {f.name for f in dataclasses.fields(cls)}
        values = {k: v for k, v in data.items() if k in names}
        values["status"] = Status(data["status"])
        if values.get("path") is not None:
            values["path"] = np.asarray(values["path"], dtype=float)
        if values.get("trajectory") is not None:
            values["trajectory"] = {k: np.asarray(v, dtype=float)
                                    for k, v in values["trajectory"].items()}
        return cls(**values)


def joint_trajectory(joint_names: list[str], trajectory: dict[str, np.ndarray]) -> dict:
    """The trajectory as a ROS 2 trajectory_msgs/msg/JointTrajectory (header left to the
    bridge): one point per sample, time_from_start as builtin_interfaces/Duration."""
    t = np.asarray(trajectory["t"], dtype=float)
    nanoseconds = np.round(t * 1e9).astype(np.int64)
    q, qd, qdd, tau = (np.asarray(trajectory[k], dtype=float) for k in ("q", "qd", "qdd", "tau"))
    points = [{"positions": q[k].tolist(), "velocities": qd[k].tolist(),
               "accelerations": qdd[k].tolist(), "effort": tau[k].tolist(),
               "time_from_start": {"sec": int(ns // 1_000_000_000),
                                   "nanosec": int(ns % 1_000_000_000)}}
              for k, ns in enumerate(nanoseconds)]
    return {"joint_names": list(joint_names), "points": points}


def _plain(value):
    """Arrays inside nested dicts as lists."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value.tolist() if isinstance(value, np.ndarray) else value


def _contiguous(value):
    """Arrays inside nested dicts as C-contiguous arrays (as orjson writes them)."""
    if isinstance(value, dict):
        return {k: _contiguous(v) for k, v in value.items()}
    return np.ascontiguousarray(value) if isinstance(value, np.ndarray) else value


# ------------------------------------------------------------------------------ JSON Schema

def _array(items: dict, description: str | None = None, **extra) -> dict:
    out = {"type": "array", "items": items, **extra}
    if description:
        out["description"] = description
    return out


_NUMBER = {"type": "number"}
_PER_JOINT = _array(_NUMBER, "one value per joint, in joint_names order")
_PER_JOINT_OR_NULL = {"oneOf": [_PER_JOINT, {"type": "null"}]}
_SAMPLES = _array(_PER_JOINT, "(N, dof): one row per sample")


def _object(properties: dict, required=(), *, extra: bool = False, description: str = "") -> dict:
    out = {"type": "object", "properties": properties, "additionalProperties": extra}
    if required:
        out["required"] = list(required)
    if description:
        out["description"] = description
    return out


def response_schema() -> dict:
    """JSON Schema (draft 2020-12) of every answer the pipeline and the server give."""
    limits_usage = _object({k: _PER_JOINT_OR_NULL for k in
                            ("position", "velocity", "acceleration", "jerk", "effort")})
    props = {
        "id": {"type": ["string", "null"], "description": "the request's id, echoed"},
        "status": {"enum": [s.value for s in Status]},
        "error_code": {"enum": [int(c) for c in MoveItCode],
                       "description": "moveit_msgs/msg/MoveItErrorCodes value of the status "
                                      "and cause"},
        "message": {"type": "string", "description": "what happened, for people"},
        "field": {"type": ["string", "null"], "description": "the request field at fault"},
        "detail": _object({"field": {"type": "string"}}),
        "stage": {"enum": list(ERROR_STAGES), "description": "on errors: the stage that failed"},
        "seed": {"type": "integer", "description": "the planner's seed"},
        "joint_names": _array({"type": "string"}, "the robot's planning joints: the order of "
                              "every per-joint array"),
        "path": _array(_PER_JOINT, "(N, dof) rad: the planned waypoints"),
        "trajectory": _object({
            "t": _array(_NUMBER, "s, sample times"),
            "q": {**_SAMPLES, "description": "rad"}, "qd": {**_SAMPLES, "description": "rad/s"},
            "qdd": {**_SAMPLES, "description": "rad/s^2"},
            "qddd": {**_SAMPLES, "description": "rad/s^3, for laws with a defined jerk"},
            "tau": {**_SAMPLES, "description": "N m, inverse dynamics"}},
            required=("t", "q", "qd", "qdd", "tau")),
        "feasibility": _object({
            "torque_ok": {"type": "boolean"},
            "peak_torque_ratio": {**_PER_JOINT, "description": "max |tau| / effort limit"},
            "first_violation": {"oneOf": [{"type": "null"}, _object(
                {"time": _NUMBER, "joint": {"type": "string"}})]},
            "margin": {**_PER_JOINT, "description": "1 - peak |tau| / effort limit"}},
            required=("torque_ok", "peak_torque_ratio", "first_violation")),
        "tracking": _object({
            "rms_error": _NUMBER, "max_error": _NUMBER, "final_error": _NUMBER,
            "saturated_fraction": _NUMBER, "max_joint_error": _PER_JOINT_OR_NULL,
            "controller": {"type": "string"}, "mass_scale": _NUMBER, "settle_time": _NUMBER,
            "integrator": {"type": "string", "description": "tracking.integrator"},
            "error_trace": _object({"t": _array(_NUMBER), "max_abs_error": _array(_NUMBER)})},
            required=("rms_error", "max_error", "final_error", "saturated_fraction"),
            description="rad; the simulated controller tracking the trajectory"),
        "planner_stats": _object({
            "planner": {"type": "string", "description": "the planner that ran (planner.type, "
                        "or what a MoveIt planner_id named)"},
            "attempts": {"type": "integer"}, "attempt_seed": {"type": "integer"},
            "planning_time_s": _NUMBER, "simplify_time_s": _NUMBER,
            "states_checked": {"type": "integer"}, "edges_checked": {"type": "integer"},
            "waypoints": {"type": "integer"}, "simplify_passes": {"type": "integer"},
            "shortcuts_over_budget": {"type": "integer", "minimum": 0, "description":
                                      "shortcuts refused uncertified: their certification "
                                      "needed more exact-layer queries than allowed"},
            "collision_layers": _object(
                {layer: _object({"calls": {"type": "integer", "minimum": 0},
                                 "time_s": {"type": "number", "minimum": 0}},
                                required=("calls", "time_s")) for layer in LAYERS},
                required=LAYERS,
                description="the plan stage's entries into each collision layer (spheres, "
                            "separating planes, convex hulls, convex pieces, exact FCL) and "
                            "the s spent there; also on a request that failed to plan")},
            extra=True,
            description="times in s and counts; planners add their own (roadmap_*, ik_*, "
                        "iterations, escapes, ...)"),
        "limits": _object({
            "method": {"type": "string"}, "velocity": _PER_JOINT,
            "acceleration": _PER_JOINT_OR_NULL, "jerk": _PER_JOINT_OR_NULL,
            "effort": _PER_JOINT_OR_NULL,
            "position": _object({"lower": _PER_JOINT, "upper": _PER_JOINT})},
            description="the limits applied after scaling: rad/s, rad/s^2, rad/s^3, N m, rad"),
        "verification": _object({
            "ok": {"type": "boolean"}, "rate_hz": _NUMBER, "samples": {"type": "integer"},
            "limit_usage": limits_usage,
            "violation": {"oneOf": [{"type": "null"}, _object(
                {"limit": {"type": "string"}, "joint": {"type": "string"}, "time": _NUMBER})]},
            "collision_free": {"type": "boolean"}, "collision_time": {"type": ["number", "null"]},
            "min_clearance": {"type": ["number", "null"], "description": "m"},
            "min_clearance_pair": _array({"type": "string"})}, extra=True),
        "timing_fallback": {"type": "string"},
        "joint_trajectory": _object({
            "joint_names": _array({"type": "string"}),
            "points": _array(_object({
                "positions": _PER_JOINT, "velocities": _PER_JOINT, "accelerations": _PER_JOINT,
                "effort": _PER_JOINT,
                "time_from_start": _object({"sec": {"type": "integer"},
                                            "nanosec": {"type": "integer", "minimum": 0,
                                                        "maximum": 999_999_999}},
                                           required=("sec", "nanosec"))},
                required=("positions", "velocities", "accelerations", "effort",
                          "time_from_start")))},
            required=("joint_names", "points"),
            description="with output.joint_trajectory: trajectory_msgs/msg/JointTrajectory"),
        "retimed": _object({"method": {"type": "string"}, "scale": _NUMBER, "duration": _NUMBER,
                            "toppra_failure": {"type": ["string", "null"]}}, extra=True),
        "provenance": _object({"world_hash": {"type": "string"}, "seed": {"type": "integer"}},
                              extra=True, description="versions of zenplan and its components"),
        "served_by": {"type": "string", "description": "id of the server that answered"},
        "timings_ms": _object({}, extra=True, description="wall-clock ms per stage and total"),
    }
    props["timings_ms"]["additionalProperties"] = _NUMBER
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": "zenplan planning response", "type": "object",
            "required": ["id", "status", "message", "error_code"], "properties": props,
            "additionalProperties": False}
