"""Escape motions: the arm's tip taken straight out of a confined start or goal.

A goal inside a box, a cage or a shelf compartment is reached through an opening a few
centimetres wider than the hand. RRT-Connect's tree from such a goal grows only through
that opening, rarely, and the trees seldom meet (the Panda's generated cage family: 4 of 20
solved within 5 s, roboplan 5 of 20; 16 with escape motions). The way a gripper comes in is known, though: along
its own axis. An escape motion moves the tip of the arm (the child link of the last joint,
with everything fixed to it: hand, fingers, tool, attached objects) along a straight line
in the world with its orientation kept, first back along the last joint's axis (away from
where the tip's geometry lies), else straight up. It goes in steps of STEP m, each solved
by damped least squares (notes 2.79) in which a joint's motion towards a limit within
LIMIT_ZONE is weighted down (weighted least norm; motion away from it is not) and
certified by the checker's edge check, until the lower bound on the tip's
clearance to the world (its convex stand-ins) reaches CLEARANCE m. A direction stopped
before that (its next step collides or leaves the line, or DISTANCE m covered) still
counts when it went PARTIAL_STEPS steps: the clearest such escape is taken, a shorter way
through the opening.

The planner plans to the escape's end as well as to the goal itself (an extra goal state,
tried first) and the path comes back along the escape (planner/ompl_planner.py); every
edge of it is certified like any other. Nothing here depends on a robot: only the last
joint's axis and the tip's geometry.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pinocchio as pin

from zenplan.collision.hulls import bounding_sphere
from zenplan.worlds.model import joint_axes

STEP = 0.01            # m of tip travel per step
DISTANCE = 0.3         # m, the longest escape tried in one direction
CLEARANCE = 0.05       # m, the tip's clearance bound at which it is out
PARTIAL_STEPS = 4      # steps: an escape that gets no further than this is none
DAMPING = 1e-2         # m or rad: lambda of the damped least-squares step
LIMIT_ZONE = 0.3       # rad (m): a joint closer than this to a limit is weighted down
LINE_TOLERANCE = 1e-3  # m, rad: a step whose tip pose misses its target by more fails
CONVERGED = 1e-6       # m, rad: a step's iterations stop this close to the target
NEWTON_ITERATIONS = 4  # least-squares iterations per step


def escape_path(checker, q: np.ndarray, deadline: float = math.inf) -> np.ndarray | None:
    """(K, dof) rad from q (first row, exactly) to a state whose tip is CLEARANCE m clear
    of the world, every edge certified by `checker.check_edge`: along the first direction
    that gets out, else the one that got clearest when it went PARTIAL_STEPS steps or more
    (a shorter way through the opening still helps); None when q's tip is clear already or
    no direction goes that far. Past `deadline` (time.perf_counter() s) no step is taken."""
    q = np.array(q, dtype=float)
    if not confined(checker, q):
        return None
    model = checker.robot.model
    data = model.createData()
    tip_joint = model.njoints - 1
    tips = tip_bodies(checker)
    pin.forwardKinematics(model, data, q)
    pin.updateFramePlacements(model, data)
    tip_pose = data.oMi[tip_joint].copy()
    axis = tip_pose.rotation @ joint_axes(model)[0][tip_joint]
    # the side of the joint the tip's geometry lies on: the tool points that way
    centres = [bounding_sphere(g.shape, data.oMf[checker.bodies[b].frame].homogeneous @ g.pose)[:3]
               for b in tips for g in checker.bodies[b].geometries]
    ahead = float(np.mean([(c - tip_pose.translation) @ axis for c in centres]))
    back = -axis if ahead >= 0.0 else axis
    best, best_clearance = None, -np.inf
    for direction in (back, np.array([0.0, 0.0, 1.0])):
        path, clearance = _straight_out(checker, model, data, tip_joint, tips, q, tip_pose,
                                        direction, deadline)
        if clearance >= CLEARANCE:
            return path
        if len(path) > PARTIAL_STEPS and clearance > best_clearance:
            best, best_clearance = path, clearance
    return best


def tip_bodies(checker) -> list[int]:
    """Indices into checker.bodies of the tip: the bodies on the last joint's child link."""
    model = checker.robot.model
    return [b for b, body in enumerate(checker.bodies)
            if model.frames[body.frame].parentJoint == model.njoints - 1]


def confined(checker, q: np.ndarray) -> bool:
    """True if the tip at q (dof,) rad may be in a confined place: its clearance bound is
    below CLEARANCE m (an escape motion is then looked for)."""
    tips = tip_bodies(checker)
    return bool(tips) and checker.world_clearance_bound(q, tips) < CLEARANCE


def _straight_out(checker, model, data, tip_joint: int, tips: list[int], q: np.ndarray,
                  tip_pose: pin.SE3, direction: np.ndarray, deadline: float
                  ) -> tuple[np.ndarray, float]:
    """(path from q along direction as far as it goes, the tip's clearance bound at its
    end): out once the bound reaches CLEARANCE, else stopped by a step that fails."""
    lower, upper = checker.robot.lower, checker.robot.upper
    path, clearance = [q], -np.inf
    for k in range(1, int(round(DISTANCE / STEP)) + 1):
        if time.perf_counter() >= deadline:
            break
        target = pin.SE3(tip_pose.rotation, tip_pose.translation + direction * (k * STEP))
        nxt = _solve_step(model, data, tip_joint, target, path[-1], lower, upper)
        if nxt is None or not checker.check_edge(path[-1], nxt):
            break
        path.append(nxt)
        clearance = checker.world_clearance_bound(nxt, tips)
        if clearance >= CLEARANCE:
            break
    return np.array(path), clearance


def _solve_step(model, data, joint: int, target: pin.SE3, q: np.ndarray, lower, upper):
    """q moved so that `joint`'s frame is at `target` (within LINE_TOLERANCE), or None."""
    q = q.copy()
    for _ in range(NEWTON_ITERATIONS):
        pin.computeJointJacobians(model, data, q)       # forward kinematics on the way
        error = _pose_error(data, joint, target)
        if np.abs(error).max() <= CONVERGED:
            return q
        jacobian = pin.getJointJacobian(model, data, joint, pin.LOCAL_WORLD_ALIGNED)
        margin = np.minimum(q - lower, upper - q)
        weight = np.clip(margin / LIMIT_ZONE, 1e-3, 1.0) ** 2
        step = _weighted_step(jacobian, weight, error)
        # only motion towards the nearer limit is weighted down (weighted least norm): a
        # joint at its limit that the step takes away from it moves freely (a folded arm
        # in a cage leaves it by unfolding a joint that sits at its limit)
        away = step * (0.5 * (lower + upper) - q) > 0
        if (weight[away] < 1.0).any():
            step = _weighted_step(jacobian, np.where(away, 1.0, weight), error)
        q = np.clip(q + step, lower, upper)
    pin.forwardKinematics(model, data, q)
    return q if np.abs(_pose_error(data, joint, target)).max() <= LINE_TOLERANCE else None


def _weighted_step(jacobian: np.ndarray, weight: np.ndarray, error: np.ndarray) -> np.ndarray:
    """The damped least-squares joint step (dof,) towards the pose error (6,), joint i's
    motion weighted by weight[i] (small: it hardly moves)."""
    weighted = jacobian * weight
    return weighted.T @ np.linalg.solve(weighted @ jacobian.T + DAMPING ** 2 * np.eye(6), error)


def _pose_error(data, joint: int, target: pin.SE3) -> np.ndarray:
    """(6,) m, rad: `target` less the pose of `joint`'s frame (data.oMi, as last computed),
    in world axes (the LOCAL_WORLD_ALIGNED Jacobian's): position difference, then log3 of
    the rotation."""
    here = data.oMi[joint]
    return np.concatenate([target.translation - here.translation,
                           pin.log3(target.rotation @ here.rotation.T)])
