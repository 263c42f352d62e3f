"""The seed paper's planner, by concept: sensing, Eq. 5 cost, feasibility, escape, the planner, variants."""

from vulturenav.planners.metaheuristic.feasibility import PENALTY
from vulturenav.planners.metaheuristic.planner import LAYERS, MetaheuristicOptions, MetaheuristicPlanner
from vulturenav.planners.metaheuristic.variants import (
    APSOPlanner,
    AVOAPaperPlanner,
    AVOAPlanner,
    GridPlanner,
    GWOPlanner,
    PaperOptions,
    PSOPlanner,
    WDOPlanner,
)

__all__ = ["LAYERS", "PENALTY", "APSOPlanner", "AVOAPaperPlanner", "AVOAPlanner", "GWOPlanner", "GridPlanner",
           "MetaheuristicOptions", "MetaheuristicPlanner", "PSOPlanner", "PaperOptions", "WDOPlanner"]
