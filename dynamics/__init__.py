"""Dynamics stage: inverse-dynamics torque feasibility and closed-loop tracking simulation."""

from dynamics.inverse import FeasibilityReport, check_torque, inverse_dynamics
from dynamics.options import CONTROLLERS, DynamicsOptions, TrackingOptions
from dynamics.tracking import TrackingReport, simulate_tracking

__all__ = [
    "CONTROLLERS",
    "DynamicsOptions",
    "FeasibilityReport",
    "TrackingOptions",
    "TrackingReport",
    "check_torque",
    "inverse_dynamics",
    "simulate_tracking",
]
