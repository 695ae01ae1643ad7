"""Task controller: a Command becomes one target (x, y) per agent. numpy/scipy only."""

from tasks.command import KEYS, PLACES, PREPOSITIONS, SHAPES, Command

__all__ = ["KEYS", "PLACES", "PREPOSITIONS", "SHAPES", "Command"]
