"""Planning: OMPL planners and a potential-field planner over our collision checker."""

from planner.ik import PoseGoal, pose_goal_from_json, solve_pose
from planner.ompl_planner import RoadmapCache
from planner.options import PLANNER_TYPES, PlannerOptions
from planner.planning import plan
from planner.result import PlanResult

__all__ = ["PLANNER_TYPES", "PlanResult", "PlannerOptions", "PoseGoal", "RoadmapCache", "plan",
           "pose_goal_from_json", "solve_pose"]
