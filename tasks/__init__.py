"""Task controller: a Command becomes one target (x, y) per agent. numpy/scipy only."""

from tasks.assignment import assign, travel_costs
from tasks.command import KEYS, PLACES, PREPOSITIONS, SHAPES, Command
from tasks.config import ASSIGNMENTS, FormationConfig
from tasks.formation import Formation, formation_targets
from tasks.observation import target_observation
from tasks.shapes import MIN_POINTS, STAR_INNER_RATIO, outline, shape_points
from tasks.tracking import FormationTracker

__all__ = [
    "ASSIGNMENTS",
    "KEYS",
    "MIN_POINTS",
    "PLACES",
    "PREPOSITIONS",
    "SHAPES",
    "STAR_INNER_RATIO",
    "Command",
    "Formation",
    "FormationConfig",
    "FormationTracker",
    "assign",
    "formation_targets",
    "outline",
    "shape_points",
    "target_observation",
    "travel_costs",
]
