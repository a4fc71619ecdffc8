"""Time-law options, as in the request's `timing` block."""

from __future__ import annotations

from dataclasses import dataclass

from worlds.options import option, validate

TIMING_METHODS = ("toppra",)


@dataclass(frozen=True)
class TimingOptions:
    """How the geometric path becomes a trajectory."""

    method: str = option("toppra", "time law", choices=TIMING_METHODS)
    velocity_scale: float = option(1.0, "fraction of the URDF velocity limits to use",
                                   minimum=0.0, exclusive_minimum=True, maximum=1.0)
    acceleration_scale: float = option(1.0, "fraction of the world's acceleration limits to use",
                                       minimum=0.0, exclusive_minimum=True, maximum=1.0)
    dt: float = option(0.01, "sampling period of the returned trajectory", minimum=1e-4,
                       maximum=1.0, unit="s")

    def __post_init__(self):
        validate(self)
