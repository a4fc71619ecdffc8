"""Planning: OMPL planners over our collision checker."""

from planner.ompl_planner import PlanResult, plan
from planner.options import PLANNER_TYPES, PlannerOptions

__all__ = ["PLANNER_TYPES", "PlanResult", "PlannerOptions", "plan"]
