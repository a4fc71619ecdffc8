"""Options of the dynamics stage: torque feasibility check, retiming and tracking simulation."""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType

from zenplan.dynamics.friction import FRICTION_KINDS, check_friction_spec
from zenplan.errors import InvalidRequest
from zenplan.options import option, validate

CONTROLLERS = ("computed_torque", "pd_plus", "none")
INTEGRATORS = ("rk3", "rk4")
"""computed_torque: inverse dynamics control (notes 002, 4.2.2, eqs. 4.27, 4.29);
pd_plus: PD with gravity compensation (notes 002, 4.2.1 and the controller table of ch. 4);
none: zero torque, the arm falls under gravity."""


@dataclass(frozen=True)
class DynamicsOptions:
    """Options of the inverse-dynamics feasibility stage."""

    check_torque: bool = option(
        True, "Compute joint torques along the timed trajectory by inverse dynamics (RNEA, "
              "friction included) and report whether they stay within the URDF effort limits")
    retime: bool = option(
        True, "When the torques exceed the effort limits, retime: TOPP-RA with the torque "
              "constraint along the path, else the smallest uniform slow-down that fits; fail "
              "with TORQUE_INFEASIBLE only when neither helps")
    max_slowdown: float = option(
        10.0, "Largest uniform slow-down factor k (t -> k t) retiming may apply", minimum=1.0,
        exclusive_minimum=True)
    friction: dict[str, dict[str, float]] | None = option(
        None, "Joint friction torque Fv qd + Fs sgn(qd) in the dynamics and the simulated "
              "plant: {\"viscous\": {joint: N m s/rad}, \"coulomb\": {joint: N m}}; joints "
              "left out have none",
        schema={"additionalProperties": False, "properties": {
            kind: {"type": "object", "description": f"{kind} friction per joint name ({unit})",
                   "additionalProperties": {"type": "number", "minimum": 0}}
            for kind, unit in zip(FRICTION_KINDS, ("N m s/rad", "N m"))}})
    payload: dict | None = option(
        None, "A carried point mass for the dynamics: {\"frame\": robot frame, \"mass\": kg, "
              "\"offset\": [x, y, z] m in that frame (default its origin)}; attached objects' "
              "masses are added anyway",
        schema={"required": ["frame", "mass"], "additionalProperties": False, "properties": {
            "frame": {"type": "string", "description": "robot frame carrying the mass"},
            "mass": {"type": "number", "minimum": 0, "description": "kg"},
            "offset": {"type": "array", "items": {"type": "number"}, "minItems": 3,
                       "maxItems": 3, "description": "m, in the frame (default its origin)"}}})

    def __post_init__(self):
        validate(self)
        if self.payload is not None:
            _check_payload(self.payload)
            object.__setattr__(self, "payload", MappingProxyType(dict(self.payload)))
        if self.friction is not None:
            check_friction_spec(self.friction)
            frozen = {kind: MappingProxyType(dict(values)) for kind, values in
                      self.friction.items()}
            object.__setattr__(self, "friction", MappingProxyType(frozen))


def _check_payload(spec: dict) -> None:
    unknown = set(spec) - {"frame", "mass", "offset"}
    if unknown:
        raise InvalidRequest(f"payload.{sorted(unknown)[0]} is not a known field; valid fields: "
                             "frame, mass, offset", field=f"payload.{sorted(unknown)[0]}")
    if not isinstance(spec.get("frame"), str):
        raise InvalidRequest("payload.frame must name a robot frame", field="payload.frame")
    mass = spec.get("mass")
    if isinstance(mass, bool) or not isinstance(mass, (int, float)) or not math.isfinite(mass) \
            or mass < 0:
        raise InvalidRequest(f"payload.mass must be a finite number >= 0 (kg), got {mass!r}",
                             field="payload.mass")
    offset = spec.get("offset", [0.0, 0.0, 0.0])
    if not isinstance(offset, (list, tuple)) or len(offset) != 3 or not all(
            not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v)
            for v in offset):
        raise InvalidRequest("payload.offset must be 3 finite numbers (m)", field="payload.offset")


@dataclass(frozen=True)
class TrackingOptions:
    """Options of the closed-loop tracking simulation (notes 002, ch. 4.2).

    With `controller="computed_torque"` the closed-loop error obeys
    e'' + kd e' + kp e = 0 (notes 4.29); kd = 2 sqrt(kp) is critically damped,
    which the defaults kp = 400 1/s^2, kd = 40 1/s satisfy (natural frequency 20 rad/s).
    `controller="pd_plus"` applies u = g(q) + Kp e + Kd e' with the constant diagonal gain
    matrices Kp = kp D, Kd = kd D, D = diag(M(q_d(0))) (kg m^2, the controller model's
    inertia of each joint at the start), so the same kp, kd set each joint's bandwidth.
    """

    controller: str = option(
        "computed_torque", "Joint torque controller: computed_torque (inverse dynamics control, "
                           "notes 4.2.2), pd_plus (PD with gravity compensation, notes 4.2.1) "
                           "or none (zero torque; the arm falls under gravity)",
        choices=CONTROLLERS)
    dt: float = option(0.001, "Control and integration step (zero-order hold, one fixed "
                              "step of the integrator)",
                       minimum=0.0, exclusive_minimum=True, unit="s")
    integrator: str = option(
        "rk3", "Fixed-step Runge-Kutta method of the plant: rk3 (Ralston's third order, three "
               "forward-dynamics evaluations a step; within 1e-8 rad of a ten times finer rk4 "
               "on MotionBenchMaker answers at dt = 1 ms) or rk4 (the classical fourth order, "
               "four evaluations; the accurate one for an uncontrolled arm, controller none)",
        choices=INTEGRATORS)
    kp: float = option(400.0, "Proportional gain of the PD loop, applied to every joint "
                              "(pd_plus: times the joint's inertia at the start)",
                       minimum=0.0, unit="1/s^2")
    kd: float = option(40.0, "Derivative gain of the PD loop, applied to every joint "
                             "(pd_plus: times the joint's inertia at the start)",
                       minimum=0.0, unit="1/s")
    mass_scale: float = option(1.0, "Model mismatch: the controller's model has every link "
                                    "mass and inertia times this factor; the plant keeps the "
                                    "true model", minimum=0.0, exclusive_minimum=True)
    settle_time: float = option(0.0, "Keep simulating this long after the trajectory ends, "
                                     "the reference held at its final configuration at rest",
                                minimum=0.0, unit="s")

    def __post_init__(self):
        validate(self)
