"""Variants of a robot's pinocchio model for the dynamics: a payload, a mass mismatch.

Each returns a copy; the model passed in is never changed (it is shared, STYLE rule 7).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from zenplan.errors import InvalidRequest
from zenplan.worlds.model import frame_id


def with_point_mass(model: pin.Model, frame: str, mass: float, offset=None) -> pin.Model:
    """A copy of `model` carrying a point mass `mass` kg at `offset` in frame `frame`.

    frame: name of a frame of the model (a link, joint or tool frame); offset: (3,) m in
    that frame's axes, default its origin. The mass is added to the spatial inertia of the
    joint that moves the frame (as worlds/payload.py does for attached objects); a point
    mass has no rotational inertia about its own centre. A frame fixed to the base (parent
    joint 0) carries it without effect on the joint torques. mass 0 returns an unchanged copy.
    """
    if not isinstance(frame, str) or not model.existFrame(frame):
        names = ", ".join(f.name for f in model.frames if f.name != "universe")
        raise InvalidRequest(f"payload frame {frame!r} is not a frame of model {model.name!r}; "
                             f"frames: {names}", field="payload.frame")
    if isinstance(mass, bool) or not isinstance(mass, (int, float)) or not (
            math.isfinite(mass) and mass >= 0.0):
        raise InvalidRequest(f"payload mass must be a finite number >= 0 kg, got {mass!r}",
                             field="payload.mass")
    at = np.zeros(3) if offset is None else np.asarray(offset, dtype=np.float64)
    if at.shape != (3,) or not np.isfinite(at).all():
        raise InvalidRequest(f"payload offset must be a finite (3,) vector in m, got {offset!r}",
                             field="payload.offset")
    heavy = pin.Model(model)
    if mass == 0.0:
        return heavy
    f = heavy.frames[frame_id(heavy, frame)]
    lever = f.placement.act(at)        # in the parent joint's frame
    joint = f.parentJoint
    heavy.inertias[joint] = heavy.inertias[joint] + pin.Inertia(float(mass), lever,
                                                                np.zeros((3, 3)))
    return heavy


def with_mass_scale(model: pin.Model, scale: float) -> pin.Model:
    """A copy of `model` with every body's mass and rotational inertia times `scale` (> 0).

    Centres of mass stay put, so M(q), c(q, qd) and g(q) all scale by `scale`: the
    controller's model in a mass-mismatch experiment (scale 0.8 underestimates by 20 %).
    """
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not (
            math.isfinite(scale) and scale > 0.0):
        raise InvalidRequest(f"mass_scale must be a finite number > 0, got {scale!r}",
                             field="mass_scale")
    scaled = pin.Model(model)
    for j in range(scaled.njoints):
        inertia = scaled.inertias[j]
        scaled.inertias[j] = pin.Inertia(inertia.mass * scale, inertia.lever.copy(),
                                         inertia.inertia * scale)
    return scaled
