"""End-effector pose goals solved by damped least-squares differential IK (notes 2.4.2).

A `PoseGoal` (planner/goals.py: frame, world position, optional orientation, tolerances) becomes a few
joint configurations: from several seeded starts, iterate

    dq = J^T (J J^T + lambda^2 I)^-1 e,    q <- clip(q + dq, lower, upper)

with e the pose error of the frame and J its Jacobian, both in LOCAL_WORLD_ALIGNED
(origin of the frame, world axes): e = [p* - p, log3(R* R^T)]. This is notes (2.79) with
the pseudo-inverse damped so that steps stay bounded near singularities. Only solutions
within tolerance and valid under the collision checker are returned.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pinocchio as pin

from zenplan.errors import InvalidGoal, InvalidRequest, MoveItCode
from zenplan.planner.goals import PoseGoal
from zenplan.worlds.model import frame_id

# damping lambda of the least-squares step (m or rad): bounds steps near singularities
DAMPING = 0.05
# largest joint step per iteration (rad, Euclidean norm over joints)
MAX_STEP = 0.5
# iterations per restart
MAX_ITERATIONS = 200
# a restart stops once both errors are below this fraction of their tolerance ...
POLISH = 1e-2
# ... or when its error has not dropped by this factor over STALL_WINDOW iterations
STALL_RATIO = 0.999
STALL_WINDOW = 15
# solutions closer than this in every joint (rad) are one solution
DEDUPE = 1e-3
# while no restart has given a collision-free solution, restarts go on past `restarts` up to
# this many in all (within the time limit): a pose the hand reaches among obstacles is often
# reached first by configurations that collide (of 90 MotionBenchMaker Panda goal poses, 12
# had none in 16 restarts)
MAX_RESTARTS = 256


def solve_pose(checker, goal: PoseGoal, *, seed: int, restarts: int = 16,
               near: np.ndarray | None = None, max_solutions: int = 4,
               time_limit: float = 1.0) -> list[np.ndarray]:
    """Joint configurations (dof,) rad that put `goal.frame` at the goal pose.

    Damped least squares from `restarts` starts: `near` first when given (e.g. the start
    state, clipped to the limits), then uniform in the joint limits drawn from `seed`; while
    none has given a solution, further starts drawn alike, up to MAX_RESTARTS in all.
    Solutions are within tolerance, within limits and valid under `checker.is_valid`,
    deduplicated, at most `max_solutions`, sorted by joint distance to `near` (found order
    without it). Same seed, same solutions, unless `time_limit` (s) cuts the restarts short.
    Raises InvalidRequest for an unknown frame, InvalidGoal when nothing is found.
    """
    if restarts < 1 or max_solutions < 1 or not time_limit > 0:
        raise ValueError("restarts and max_solutions must be >= 1 and time_limit > 0")
    robot = checker.robot
    model = robot.model
    lower, upper = np.asarray(robot.lower, float), np.asarray(robot.upper, float)
    fid = _frame_id(model, goal.frame)
    if near is not None:
        near = np.asarray(near, dtype=float)
        if near.shape != (robot.dof,) or not np.isfinite(near).all():
            raise ValueError(f"near must be a finite ({robot.dof},) configuration")
    rng = np.random.default_rng(seed)
    first = rng.uniform(lower, upper, size=(restarts, robot.dof))
    if near is not None:
        first[0] = np.clip(near, lower, upper)

    target = _target(goal)
    data = model.createData()
    deadline = time.monotonic() + time_limit
    solutions: list[np.ndarray] = []
    best = (math.inf, math.inf)
    tried = converged = 0
    while tried < restarts or (not solutions and tried < MAX_RESTARTS):
        if time.monotonic() > deadline or len(solutions) >= max_solutions:
            break
        q0 = first[tried] if tried < restarts else rng.uniform(lower, upper)
        tried += 1
        q, errors = _descend(model, data, fid, target, goal, q0, lower, upper, deadline)
        if _score(errors, goal) < _score(best, goal):
            best = errors
        if errors[0] > goal.position_tolerance or errors[1] > goal.orientation_tolerance:
            continue
        converged += 1
        if not checker.is_valid(q):
            continue
        if not any(np.max(np.abs(q - s)) < DEDUPE for s in solutions):
            solutions.append(q)
    if not solutions:
        what = "position" if goal.orientation_xyzw is None else "pose"
        detail = (f"{converged} restart(s) reached the {what}, all in collision"
                  if converged else
                  f"no restart reached it within tolerance (best error {best[0]:.3g} m"
                  + ("" if goal.orientation_xyzw is None else f", {best[1]:.3g} rad") + ")")
        raise InvalidGoal(f"goal pose of frame {goal.frame} at {np.round(goal.position, 4).tolist()} "
                          f"is unreachable or in collision: {detail} "
                          f"({tried} restarts run, seed {seed})", field="goal.pose",
                          code=MoveItCode.GOAL_IN_COLLISION if converged else
                          MoveItCode.NO_IK_SOLUTION)
    if near is not None:
        solutions.sort(key=lambda s: float(np.linalg.norm(s - near)))
    return solutions


def descend(robot, goal: PoseGoal, q: np.ndarray) -> np.ndarray | None:
    """One damped least-squares run from q ((dof,) rad) to the goal pose, no restarts: the
    configuration it ends at, within the limits, when within the goal's tolerance, else
    None. No collision check. For following a pose that moves in small steps (each run from
    the step before's solution stays on its branch), as solve_pose's restarts would not."""
    model = robot.model
    lower, upper = np.asarray(robot.lower, float), np.asarray(robot.upper, float)
    q, errors = _descend(model, model.createData(), _frame_id(model, goal.frame), _target(goal),
                         goal, np.clip(np.asarray(q, dtype=float), lower, upper), lower, upper,
                         math.inf)
    if errors[0] > goal.position_tolerance or errors[1] > goal.orientation_tolerance:
        return None
    return q


def _target(goal: PoseGoal) -> pin.SE3:
    target = pin.SE3.Identity()
    target.translation = goal.position
    if goal.orientation_xyzw is not None:
        x, y, z, w = goal.orientation_xyzw
        target.rotation = pin.Quaternion(w, x, y, z).toRotationMatrix()
    return target


def _descend(model, data, fid, target: pin.SE3, goal: PoseGoal, q: np.ndarray,
             lower: np.ndarray, upper: np.ndarray, deadline: float):
    """One damped least-squares run from q; returns (q, (position error m, angle rad))."""
    position_only = goal.orientation_xyzw is None
    rows = 3 if position_only else 6
    damping = DAMPING**2 * np.eye(rows)
    q = q.copy()
    history: list[float] = []
    for k in range(MAX_ITERATIONS + 1):
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacement(model, data, fid)
        M = data.oMf[fid]
        e = np.empty(rows)
        e[:3] = target.translation - M.translation
        if not position_only:
            e[3:] = pin.log3(target.rotation @ M.rotation.T)
        errors = (float(np.linalg.norm(e[:3])), float(np.linalg.norm(e[3:])) if rows == 6 else 0.0)
        if (errors[0] <= POLISH * goal.position_tolerance
                and errors[1] <= POLISH * goal.orientation_tolerance):
            break
        score = _score(errors, goal)
        history.append(score)
        if len(history) > STALL_WINDOW and score > STALL_RATIO * history[-1 - STALL_WINDOW]:
            break
        if k == MAX_ITERATIONS or (k % 10 == 0 and time.monotonic() > deadline):
            break
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:rows]
        dq = J.T @ np.linalg.solve(J @ J.T + damping, e)
        norm = np.linalg.norm(dq)
        if norm > MAX_STEP:
            dq *= MAX_STEP / norm
        q = np.clip(q + dq, lower, upper)
    return q, errors


def _score(errors: tuple[float, float], goal: PoseGoal) -> float:
    """Error in units of tolerance: <= 1 in both means within tolerance."""
    return max(errors[0] / goal.position_tolerance, errors[1] / goal.orientation_tolerance)


def _frame_id(model, name: str) -> int:
    if model.existFrame(name):
        return frame_id(model, name)
    links = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
    shown = links if len(links) <= 10 else [*links[:4], "...", *links[-4:]]
    raise InvalidRequest(f"goal.pose.frame: robot {model.name} has no frame {name!r}; "
                         f"valid frames include {', '.join(shown)}", field="goal.pose.frame",
                         code=MoveItCode.INVALID_LINK_NAME)


