"""Options of the dynamics stage: torque feasibility check and tracking simulation."""

from __future__ import annotations

from dataclasses import dataclass

from worlds.options import option, validate

CONTROLLERS = ("computed_torque", "none")


@dataclass(frozen=True)
class DynamicsOptions:
    """Options of the inverse-dynamics feasibility stage."""

    check_torque: bool = option(
        True, "Compute joint torques along the timed trajectory by inverse dynamics (RNEA) "
              "and report whether they stay within the URDF effort limits")

    def __post_init__(self):
        validate(self)


@dataclass(frozen=True)
class TrackingOptions:
    """Options of the closed-loop tracking simulation (notes 002, ch. 4.2.2).

    With `controller="computed_torque"` the closed-loop error obeys
    e'' + kd e' + kp e = 0 (notes 4.29); kd = 2 sqrt(kp) is critically damped,
    which the defaults kp = 400 1/s^2, kd = 40 1/s satisfy (natural frequency 20 rad/s).
    """

    controller: str = option(
        "computed_torque", "Joint torque controller: computed_torque (inverse dynamics control, "
                           "notes 4.2.2) or none (zero torque; the arm falls under gravity)",
        choices=CONTROLLERS)
    dt: float = option(0.001, "Control and integration step (zero-order hold, fixed-step RK4)",
                       minimum=0.0, exclusive_minimum=True, unit="s")
    kp: float = option(400.0, "Proportional gain of the outer PD loop, applied to every joint",
                       minimum=0.0, unit="1/s^2")
    kd: float = option(40.0, "Derivative gain of the outer PD loop, applied to every joint",
                       minimum=0.0, unit="1/s")

    def __post_init__(self):
        validate(self)
