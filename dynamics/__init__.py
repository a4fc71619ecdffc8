"""Dynamics stage: inverse-dynamics torque feasibility, retiming and closed-loop tracking."""

from dynamics.friction import FRICTION_KINDS, Friction
from dynamics.inverse import FeasibilityReport, check_torque, inverse_dynamics
from dynamics.models import with_mass_scale, with_point_mass
from dynamics.options import CONTROLLERS, DynamicsOptions, TrackingOptions
from dynamics.retime import CHECK_DT, RetimeMethod, Retimed, resampled, retime, slowed_down
from dynamics.tracking import TrackingReport, simulate_tracking

__all__ = [
    "CHECK_DT",
    "CONTROLLERS",
    "DynamicsOptions",
    "FRICTION_KINDS",
    "FeasibilityReport",
    "Friction",
    "RetimeMethod",
    "Retimed",
    "TrackingOptions",
    "TrackingReport",
    "check_torque",
    "inverse_dynamics",
    "resampled",
    "retime",
    "simulate_tracking",
    "slowed_down",
    "with_mass_scale",
    "with_point_mass",
]
