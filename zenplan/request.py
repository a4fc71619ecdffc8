"""The planning request: one type for the CLI, Zenoh and batch front ends.

`parse_request` turns JSON bytes (or an already-decoded object) into a
`Request`, raising `InvalidRequest` with the offending field named.
`request_schema` exports the same definition as JSON Schema.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

from zenplan.budget import MAX_DEADLINE
from zenplan.dynamics.options import DynamicsOptions, TrackingOptions
from zenplan.errors import InvalidRequest
from zenplan.response import OutputOptions
from zenplan.options import from_json, json_schema
from zenplan.planner.goals import PoseGoal, pose_goal_from_json
from zenplan.planner.options import PlannerOptions
from zenplan.timing.options import TimingOptions
from zenplan.verify.options import VerifyOptions

MAX_REQUEST_BYTES = 1 << 20

Configuration = tuple[float, ...] | str | dict[str, float]


@dataclass(frozen=True)
class WorldSpec:
    """A world assembled from files: a URDF, an optional SRDF and MoveIt planning scene,
    and the SRDF planning group (default: every actuated joint)."""

    urdf: str
    srdf: str | None = None
    moveit_scene: str | None = None
    group: str | None = None

_BLOCKS = {"planner": PlannerOptions, "timing": TimingOptions, "dynamics": DynamicsOptions,
           "output": OutputOptions,
           "verify": VerifyOptions, "tracking": TrackingOptions}


@dataclass(frozen=True)
class Request:
    """What to plan: a world, a start and a goal, and options per stage.

    world: built-in name, world file path, or a WorldSpec. start, goal: joint vectors (rad),
    names of configurations the world defines, or {joint name: value} maps; the goal may
    also be an end-effector pose (solved by IK); both may come from `moveit_request`
    (a MotionPlanRequest YAML path) instead.
    """

    world: str | WorldSpec
    start: Configuration | None
    goal: Configuration | PoseGoal | None
    id: str | None = None
    moveit_request: str | None = None
    attached: tuple[str, ...] = ()   # JSON text of each attached object (hashable, for caching)
    deadline_s: float | None = None  # s a server gives the request (None: zenplan.budget's rule)
    # MoveIt's MotionPlanRequest fields, inline (they override the moveit_request file's)
    max_velocity_scaling_factor: float | None = None
    max_acceleration_scaling_factor: float | None = None
    planner_id: str | None = None
    num_planning_attempts: int | None = None
    explicit: frozenset[str] = frozenset()   # dotted option fields the JSON gave itself
    planner: PlannerOptions = None
    timing: TimingOptions = None
    dynamics: DynamicsOptions = None
    verify: VerifyOptions = None
    tracking: TrackingOptions = None
    output: OutputOptions = None

    def __post_init__(self):
        for name, cls in _BLOCKS.items():
            if getattr(self, name) is None:
                object.__setattr__(self, name, cls())


def parse_request(payload: bytes | str | dict) -> Request:
    """Decode and validate a request; every error names its field."""
    if isinstance(payload, (bytes, bytearray)):
        if len(payload) > MAX_REQUEST_BYTES:
            raise InvalidRequest(f"request is {len(payload)} bytes; the limit is "
                                 f"{MAX_REQUEST_BYTES}", field="request")
        try:
            payload = payload.decode("utf-8")
        except UnicodeDecodeError:
            raise InvalidRequest("request is not UTF-8 text", field="request") from None
    if isinstance(payload, str):
        try:
            payload = json.loads(payload)  # NaN/Infinity decode, then fail validation by field
        except (json.JSONDecodeError, RecursionError) as e:
            raise InvalidRequest(f"request is not valid JSON: {e}", field="request") from None
    if not isinstance(payload, dict):
        raise InvalidRequest("request must be a JSON object", field="request")
    known = {"id", "world", "start", "goal", "moveit_request", "attached", "deadline_s",
             *MOVEIT_FIELDS, *_BLOCKS}
    for key in payload:
        if key not in known:
            raise InvalidRequest(f"{key} is not a known request field; valid fields: "
                                 f"{', '.join(sorted(known))}", field=str(key))
    request_id = payload.get("id")
    if request_id is not None and not isinstance(request_id, str):
        raise InvalidRequest("id must be a string", field="id")
    world = _world(payload.get("world"))
    moveit_request = payload.get("moveit_request")
    if moveit_request is not None and (not isinstance(moveit_request, str) or not moveit_request):
        raise InvalidRequest("moveit_request must be a path to a MoveIt MotionPlanRequest YAML",
                             field="moveit_request")
    attached = payload.get("attached", [])
    if not isinstance(attached, list) or not all(isinstance(a, dict) for a in attached):
        raise InvalidRequest("attached must be a list of objects", field="attached")
    blocks = {name: from_json(cls, payload.get(name), name) for name, cls in _BLOCKS.items()}
    optional = moveit_request is not None
    return Request(world=world, start=_configuration(payload, "start", optional),
                   goal=_configuration(payload, "goal", optional), id=request_id,
                   moveit_request=moveit_request,
                   attached=tuple(json.dumps(a, sort_keys=True) for a in attached),
                   deadline_s=deadline_of(payload),
                   **{name: scaling_factor(payload.get(name), name) if name in payload else None
                      for name in SCALING_FACTORS},
                   planner_id=_planner_id(payload.get("planner_id")),
                   num_planning_attempts=(planning_attempts(payload["num_planning_attempts"],
                                                            "num_planning_attempts")
                                          if "num_planning_attempts" in payload else None),
                   explicit=frozenset(f"{name}.{key}" for name in _BLOCKS
                                      if isinstance(payload.get(name), dict)
                                      for key in payload[name]), **blocks)


SCALING_FACTORS = ("max_velocity_scaling_factor", "max_acceleration_scaling_factor")
MOVEIT_FIELDS = (*SCALING_FACTORS, "planner_id", "num_planning_attempts")


def _planner_id(value) -> str | None:
    """A MoveIt planner_id (checked against the planners when it is used)."""
    if value is None:
        return None
    if not isinstance(value, str) or not value:
        raise InvalidRequest("planner_id must be a non-empty string (an OMPL planner or MoveIt "
                             "planner configuration name)", field="planner_id")
    return value


def planning_attempts(value, field: str) -> int:
    """MoveIt's num_planning_attempts: 0 or absent (None) means 1; else 1..100, else
    InvalidRequest naming `field`."""
    if value is None or (not isinstance(value, bool) and value == 0):
        return 1
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 100:
        raise InvalidRequest(f"{field} must be an integer in 1..100 (0 or absent: 1), got "
                             f"{value!r}", field=field)
    return value


def scaling_factor(value, field: str) -> float:
    """A MoveIt velocity or acceleration scaling factor as MoveIt reads it: 0 or absent (None)
    means 1.0; otherwise in (0, 1], else InvalidRequest naming `field`."""
    if value is None or (not isinstance(value, bool) and value == 0):
        return 1.0
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
            math.isfinite(value) and 0 < value <= 1):
        raise InvalidRequest(f"{field} must be in (0, 1] (0 or absent: 1.0), got {value!r}",
                             field=field)
    return float(value)


def deadline_of(payload: dict) -> float | None:
    """The request's `deadline_s` (s, in (0, MAX_DEADLINE]) or None; InvalidRequest otherwise."""
    value = payload.get("deadline_s")
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
            math.isfinite(value) and 0 < value <= MAX_DEADLINE):
        raise InvalidRequest(f"deadline_s must be a number of seconds in (0, {MAX_DEADLINE:g}], "
                             f"got {value!r}", field="deadline_s")
    return float(value)


def _world(value) -> str | WorldSpec:
    if isinstance(value, str) and value:
        return value
    if isinstance(value, dict):
        known = {"urdf", "srdf", "moveit_scene", "group"}
        for key, v in value.items():
            if key not in known:
                raise InvalidRequest(f"world.{key} is not a known field; valid fields: "
                                     f"{', '.join(sorted(known))}", field=f"world.{key}")
            if not isinstance(v, str) or not v:
                raise InvalidRequest(f"world.{key} must be a non-empty string", field=f"world.{key}")
        if "urdf" not in value:
            raise InvalidRequest("world.urdf is required when world is an object", field="world.urdf")
        return WorldSpec(**value)
    raise InvalidRequest("world is required: a built-in world name, a world file path, or "
                         "{urdf, srdf, moveit_scene, group}", field="world")


def _configuration(payload: dict, name: str, optional: bool = False) -> Configuration | None:
    value = payload.get(name)
    if value is None and optional:
        return None
    if isinstance(value, str) and value:
        return value
    if name == "goal" and isinstance(value, dict) and "pose" in value:
        return pose_goal_from_json(value, "goal")
    if isinstance(value, dict) and value:
        for joint, v in value.items():
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InvalidRequest(f"{name}.{joint} must be a finite number, got {v!r}",
                                     field=f"{name}.{joint}")
        return {str(k): float(v) for k, v in value.items()}
    if not isinstance(value, list) or not value:
        raise InvalidRequest(f"{name} is required: a list of joint positions in rad, a "
                             "{joint: value} object, or the name of a configuration of the world",
                             field=name)
    for k, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise InvalidRequest(f"{name}[{k}] must be a finite number, got {v!r}",
                                 field=f"{name}[{k}]")
    return tuple(float(v) for v in value)


def request_id_of(payload: Any) -> str | None:
    """Best-effort id of a request that failed to parse, so the error can echo it."""
    if isinstance(payload, (bytes, bytearray, str)):
        try:
            payload = json.loads(payload)
        except (ValueError, UnicodeDecodeError, RecursionError):
            return None
    if isinstance(payload, dict) and isinstance(payload.get("id"), str):
        return payload["id"]
    return None


def request_schema() -> dict:
    """JSON Schema of the request, generated from the option dataclasses."""
    configuration = {"oneOf": [
        {"type": "array", "items": {"type": "number"}, "minItems": 1,
         "description": "joint positions, rad, in the robot's joint order"},
        {"type": "object", "additionalProperties": {"type": "number"},
         "description": "joint positions by joint name, rad"},
        {"type": "string", "description": "name of a configuration the world defines"}]}
    pose_goal = {"type": "object", "required": ["pose"], "additionalProperties": False,
                 "description": "end-effector pose goal, solved by damped least-squares IK",
                 "properties": {
                     "pose": {"type": "object", "required": ["frame", "position"],
                              "additionalProperties": False, "properties": {
                                  "frame": {"type": "string", "description": "robot frame (link)"},
                                  "position": {"type": "array", "items": {"type": "number"},
                                               "minItems": 3, "maxItems": 3,
                                               "description": "m, world frame"},
                                  "orientation_xyzw": {"type": ["array", "null"],
                                                       "items": {"type": "number"},
                                                       "minItems": 4, "maxItems": 4,
                                                       "description": "unit quaternion; omit "
                                                                      "for position only"}}},
                     "tolerance": {"type": "object", "additionalProperties": False,
                                   "properties": {
                                       "position": {"type": "number", "exclusiveMinimum": 0,
                                                    "description": "m, default 0.001"},
                                       "orientation": {"type": "number", "exclusiveMinimum": 0,
                                                       "description": "rad, default 0.01"}}}}}
    world_files = {"type": "object", "required": ["urdf"], "additionalProperties": False,
                   "properties": {
                       "urdf": {"type": "string", "description": "robot URDF path"},
                       "srdf": {"type": "string", "description": "SRDF path (disabled collision "
                                                                 "pairs, groups)"},
                       "moveit_scene": {"type": "string", "description": "MoveIt planning scene "
                                                                         "YAML path"},
                       "group": {"type": "string", "description": "SRDF planning group"}}}
    props = {
        "id": {"type": "string", "description": "echoed back in the response"},
        "world": {"oneOf": [{"type": "string", "description": "built-in world name or path to a "
                                                              "world file"}, world_files]},
        "moveit_request": {"type": "string", "description": "MoveIt MotionPlanRequest YAML path: "
                                                            "start, goal, group and time limit"},
        "attached": {"type": "array", "description": "objects carried by robot links",
                     "items": attached_schema()},
        "start": {**configuration, "description": "start configuration"},
        **{name: {"type": ["number", "null"], "minimum": 0, "maximum": 1,
                  "description": f"MoveIt's {name} (0 or null: 1.0): the time law's "
                                 f"{kind} scale is the smaller of this and timing.{kind}_scale"}
           for name, kind in zip(SCALING_FACTORS, ("velocity", "acceleration"))},
        "planner_id": {"type": ["string", "null"], "description": "MoveIt planner_id: an OMPL "
                       "class or MoveIt configuration name (RRTConnectkConfigDefault, ...), "
                       "used unless planner.type is given"},
        "num_planning_attempts": {"type": ["integer", "null"], "minimum": 0, "maximum": 100,
                                  "description": "MoveIt's attempts (0: 1), used unless "
                                                 "planner.attempts is given"},
        "deadline_s": {"type": ["number", "null"], "exclusiveMinimum": 0,
                       "maximum": MAX_DEADLINE, "description": "s a server waits for the "
                       "answer from when a worker takes the request (default: planning time "
                       "+ margin + the work the trajectory asks for)"},
        "goal": {"oneOf": [*configuration["oneOf"], pose_goal],
                 "description": "goal configuration, or end-effector pose"},
    }
    for name, cls in _BLOCKS.items():
        props[name] = json_schema(cls)
    props["planner"]["allOf"] = planner_params_schema()
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": "zenplan planning request", "type": "object",
            "required": ["world"], "properties": props,
            "anyOf": [{"required": ["start", "goal"]}, {"required": ["moveit_request"]}],
            "additionalProperties": False}


# shape parameters each shape type needs, as in world files (worlds/geometry.py)
_SHAPE_FIELDS = {"box": ("size",), "sphere": ("radius",), "cylinder": ("radius", "length"),
                 "capsule": ("radius", "length"), "cone": ("radius", "length"),
                 "halfspace": ("normal", "offset"), "plane": ("normal", "offset"),
                 "mesh": ("mesh",)}


def attached_schema() -> dict:
    """JSON Schema of one attached object (the keys `worlds.loader.attachment_from` takes)."""
    vec3 = {"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3}
    props = {
        "name": {"type": "string", "description": "object name (default attached_<link>)"},
        "link": {"type": "string", "description": "robot link carrying it"},
        "type": {"enum": list(_SHAPE_FIELDS), "description": "shape type"},
        "size": {**vec3, "description": "box: full edge lengths, m"},
        "radius": {"type": "number", "exclusiveMinimum": 0, "description": "m"},
        "length": {"type": "number", "exclusiveMinimum": 0, "description": "m, along local z"},
        "normal": {**vec3, "description": "halfspace, plane: normal (link frame)"},
        "offset": {"type": "number", "description": "halfspace, plane: m along the normal"},
        "mesh": {"type": "string", "description": "mesh file (STL, OBJ, PLY, ...)"},
        "scale": {"oneOf": [{"type": "number"}, vec3], "description": "mesh scale"},
        "convex": {"type": "boolean", "description": "use the mesh's convex hull"},
        "xyz": {**vec3, "description": "m, position in the link frame"},
        "rpy": {**vec3, "description": "rad, orientation in the link frame"},
        "quat_xyzw": {"type": "array", "items": {"type": "number"}, "minItems": 4,
                      "maxItems": 4, "description": "orientation as a unit quaternion"},
        "mass": {"type": "number", "minimum": 0, "description": "kg, reaches the dynamics"},
        "touch_links": {"type": "array", "items": {"type": "string"},
                        "description": "links it may touch"},
    }
    return {"type": "object", "required": ["link", "type"], "additionalProperties": False,
            "properties": props, "not": {"required": ["rpy", "quat_xyzw"]},
            "allOf": [{"if": {"properties": {"type": {"const": kind}}},
                       "then": {"required": list(fields)}} for kind, fields in
                      _SHAPE_FIELDS.items()]}


def planner_params_schema() -> list[dict]:
    """`planner.params` per planner type: the names each takes, typed (JSON Schema `allOf`
    of if/then on `planner.type`; no type means the default, rrtconnect)."""
    from zenplan.planner.options import (
        MAY_BE_ZERO,
        POTENTIAL_FIELD,
        POTENTIAL_FIELD_PARAMS,
        PlannerOptions,
    )
    from zenplan.planner.registry import PARAM_BOUNDS, PLANNERS

    json_type = {float: "number", int: "integer", bool: "boolean"}

    def typed(name: str, kind: type) -> dict:
        out = {"type": json_type[kind]}
        if name in PARAM_BOUNDS:
            low, high, excluded = PARAM_BOUNDS[name]
            out["exclusiveMinimum" if excluded else "minimum"] = low
            if math.isfinite(high):
                out["maximum"] = high
        return out

    tables = {name: {k: typed(k, kind) for k, (_, kind) in spec.params.items()}
              for name, spec in PLANNERS.items()}
    tables[POTENTIAL_FIELD] = {
        k: {"type": json_type[kind], "description": doc,
            ("minimum" if k in MAY_BE_ZERO else "exclusiveMinimum"): 0}
        for k, (kind, _, doc) in POTENTIAL_FIELD_PARAMS.items()}
    default = PlannerOptions.__dataclass_fields__["type"].default
    out = []
    for name, props in tables.items():
        chosen = {"properties": {"type": {"const": name}}, "required": ["type"]}
        if name == default:
            chosen = {"anyOf": [chosen, {"not": {"required": ["type"]}}]}
        out.append({"if": chosen, "then": {"properties": {"params": {
            "type": ["object", "null"], "properties": props, "additionalProperties": False}}}})
    return out
