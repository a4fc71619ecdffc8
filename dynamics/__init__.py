"""Dynamics stage: inverse-dynamics torque feasibility, retiming and closed-loop tracking."""

from zenplan._lazy import lazy_exports

__getattr__, __dir__, __all__ = lazy_exports(__name__, {
    "FRICTION_KINDS": ".friction", "Friction": ".friction",
    "FeasibilityReport": ".inverse", "check_torque": ".inverse", "inverse_dynamics": ".inverse",
    "with_mass_scale": ".models", "with_point_mass": ".models",
    "CONTROLLERS": ".options", "DynamicsOptions": ".options", "TrackingOptions": ".options",
    "CHECK_DT": ".retiming", "RetimeMethod": ".retiming", "Retimed": ".retiming",
    "resampled": ".retiming", "retime": ".retiming", "slowed_down": ".retiming",
    "StopSignal": ".tracking", "TrackingReport": ".tracking",
    "simulate_tracking": ".tracking"})
