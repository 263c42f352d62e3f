"""The registered planners of the package: one per optimizer, and the paper's method as published."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from vulturenav.planners.base import register
from vulturenav.planners.metaheuristic.planner import MetaheuristicOptions, MetaheuristicPlanner


def variant(name: str):
    """Register a MetaheuristicPlanner subclass under ``name``, its one mention; its docstring describes it."""

    def deco(cls: type[MetaheuristicPlanner]) -> type[MetaheuristicPlanner]:
        cls.name = name
        cls.description = cls.__doc__.strip().split("\n")[0].rstrip(".")
        return register(name)(cls)

    return deco


@variant("avoa")
class AVOAPlanner(MetaheuristicPlanner):
    """Seed paper: Eq. 5 heading optimised by AVOA (Abdollahzadeh et al. 2021) each step, with our layers."""

    method = "avoa"


@variant("apso")
class APSOPlanner(MetaheuristicPlanner):
    """Eq. 5 heading optimised by adaptive PSO (the seed paper's comparison [14])."""

    method = "apso"


@variant("pso")
class PSOPlanner(MetaheuristicPlanner):
    """Eq. 5 heading optimised by particle swarm optimisation."""

    method = "pso"


@variant("gwo")
class GWOPlanner(MetaheuristicPlanner):
    """Eq. 5 heading optimised by the grey wolf optimizer."""

    method = "gwo"


@variant("wdo")
class WDOPlanner(MetaheuristicPlanner):
    """Eq. 5 heading optimised by wind driven optimization."""

    method = "wdo"


@variant("grid")
class GridPlanner(MetaheuristicPlanner):
    """Eq. 5 heading by exhaustive sampling at the same number of evaluations (reference)."""

    method = "grid"


class PaperOptions(MetaheuristicOptions):
    """``avoa``'s options with every layer the seed paper does not describe off and Table 1's preset."""

    preset: Literal["default", "paper"] = Field("paper", description="'paper' = Table 1: 10 agents, 10 iterations, θ in [-5, 5] rad")
    memory: bool = Field(False, description="layer (not in the paper): remember static points")
    feasibility: bool = Field(False, description="layer (not in the paper): swept-step, bounds and moving-contact filter")
    tracking: bool = Field(False, description="layer (not in the paper): cluster association, velocities, prediction")
    intercept: bool = Field(False, description="layer (not in the paper): aim at a moving target's interception point")
    escape: Literal["map", "none"] = Field("none", description="layer (not in the paper): local-minimum escape")
    straight_when: Literal["no_hit", "clear_reach"] = Field("no_hit", description="head straight when the scan has no hit (the paper) or no point is within reach (ours)")


@variant("avoa-paper")
class AVOAPaperPlanner(MetaheuristicPlanner):
    """Seed paper's method as published (Sec. 4, Fig. 5, Table 1): avoa with every added layer off."""

    method = "avoa"
    Options = PaperOptions
