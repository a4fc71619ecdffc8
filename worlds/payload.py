"""Attached objects: geometry that moves with a link, and mass the dynamics must carry."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin

from zenplan.worlds.model import Attachment, Robot, World, frame_id


def with_payload(robot: Robot, attachments: tuple[Attachment, ...]) -> Robot:
    """The robot with each attachment's mass added as a point mass at the attachment's origin
    to the joint that carries its link (a copy; the original stays untouched)."""
    heavy = [a for a in attachments if a.mass > 0]
    if not heavy:
        return robot
    model = pin.Model(robot.model)
    for a in heavy:
        frame = model.frames[frame_id(model, a.link)]
        at = frame.placement * pin.SE3(a.pose[:3, :3], a.pose[:3, 3])
        joint = frame.parentJoint
        model.inertias[joint] = model.inertias[joint] + pin.Inertia(a.mass, at.translation,
                                                                    np.zeros((3, 3)))
    return dataclasses.replace(robot, model=model)


def attach(world: World, attachments: tuple[Attachment, ...]) -> World:
    """The world with more attached objects, their masses reaching the robot model."""
    if not attachments:
        return world
    every = world.attachments + tuple(attachments)
    names = [a.name for a in every]
    if len(set(names)) != len(names):
        from zenplan.errors import InvalidRequest

        raise InvalidRequest(f"attached object names must be unique, got {names}", field="attached")
    return dataclasses.replace(world, robot=with_payload(world.robot, tuple(attachments)),
                               attachments=every)
