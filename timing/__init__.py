"""Time laws: turn a geometric path into a sampled trajectory."""

from timing.options import TIMING_METHODS, TimingOptions
from timing.toppra_law import toppra_trajectory
from timing.trajectory import Trajectory

__all__ = ["TIMING_METHODS", "TimingOptions", "Trajectory", "time_parameterize",
           "toppra_trajectory"]


def time_parameterize(path, velocity_limit, acceleration_limit, options: TimingOptions) -> Trajectory:
    """Apply the law `options.method` with the scaled limits (rad/s, rad/s^2)."""
    return toppra_trajectory(path, velocity_limit * options.velocity_scale,
                             acceleration_limit * options.acceleration_scale, options.dt)
