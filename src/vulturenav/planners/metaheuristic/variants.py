"""The registered planners of the package: one per optimizer, and the paper's method as published."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from vulturenav.planners.base import register
from vulturenav.planners.metaheuristic.planner import MetaheuristicOptions, MetaheuristicPlanner


@register("avoa")
class AVOAPlanner(MetaheuristicPlanner):
    """Eq. 5 heading optimised by AVOA (Abdollahzadeh et al. 2021) each step, with our layers (seed paper)."""

    name = "avoa"
    method = "avoa"
    description = "seed paper's Eq. 5 heading by AVOA each step, with our layers (memory, feasibility, tracking, escape)"


@register("apso")
class APSOPlanner(MetaheuristicPlanner):
    """Eq. 5 heading optimised by adaptive PSO (the seed paper's comparison [14])."""

    name = "apso"
    method = "apso"
    description = "Eq. 5 heading optimised by adaptive PSO (the seed paper's comparison [14])"


@register("pso")
class PSOPlanner(MetaheuristicPlanner):
    """Eq. 5 heading optimised by particle swarm optimisation."""

    name = "pso"
    method = "pso"
    description = "Eq. 5 heading optimised by particle swarm optimisation"


@register("gwo")
class GWOPlanner(MetaheuristicPlanner):
    """Eq. 5 heading optimised by the grey wolf optimizer."""

    name = "gwo"
    method = "gwo"
    description = "Eq. 5 heading optimised by the grey wolf optimizer"


@register("wdo")
class WDOPlanner(MetaheuristicPlanner):
    """Eq. 5 heading optimised by wind driven optimization."""

    name = "wdo"
    method = "wdo"
    description = "Eq. 5 heading optimised by wind driven optimization"


@register("grid")
class GridPlanner(MetaheuristicPlanner):
    """Eq. 5 heading by exhaustive sampling at the same number of evaluations (reference)."""

    name = "grid"
    method = "grid"
    description = "Eq. 5 heading by exhaustive sampling at the same number of evaluations (reference)"


class PaperOptions(MetaheuristicOptions):
    """``avoa``'s options with every layer the seed paper does not describe off and Table 1's preset."""

    preset: Literal["default", "paper"] = Field("paper", description="'paper' = Table 1: 10 agents, 10 iterations, θ in [-5, 5] rad")
    memory: bool = Field(False, description="layer (not in the paper): remember static points")
    feasibility: bool = Field(False, description="layer (not in the paper): swept-step, bounds and moving-contact filter")
    tracking: bool = Field(False, description="layer (not in the paper): cluster association, velocities, prediction")
    intercept: bool = Field(False, description="layer (not in the paper): aim at a moving target's interception point")
    escape: Literal["map", "none"] = Field("none", description="layer (not in the paper): local-minimum escape")


@register("avoa-paper")
class AVOAPaperPlanner(MetaheuristicPlanner):
    """The seed paper's method as published (Sec. 4, Fig. 5, Table 1): ``avoa`` with every layer off."""

    name = "avoa-paper"
    method = "avoa"
    description = "seed paper's method as published (Sec. 4, Fig. 5, Table 1): avoa with every added layer off"
    Options = PaperOptions
