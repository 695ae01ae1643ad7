"""A fairer path-length reference for gated robots: shortest paths that see the other robots.

Why. ``nlswarm evaluate``'s path-length ratio divides a robot's node-to-node steps by the shortest
path on the graph its exploration revealed, in the empty arena. With gating, a robot may not drive
into another robot: the gate vetoes a move whose covering lidar rays read less than
``radius + clearance`` from the robot's centre, i.e. whenever the centres would come within
``2 × radius + clearance``. A path straight through where another robot stands is no path a gated
robot could take, so part of the ratio above 1 is the reference's, not the controller's.

What. The *standing-robots* reference: the same BFS on the same graph, with every node whose cell
centre lies within ``blocked_radius`` = 2 × robot radius + gate clearance (0.75 m for run's gate:
0.2 m robots, 0.35 m clearance) of another robot's start position removed, as the robots stood
when the episode began. The robot's own start node and its goal nodes are never removed (a target
may lie beside another robot's start; the robot starts where it is). The other robots move during
the episode, so this reference is not a bound either: a robot whose way opened up may beat it (a
ratio below 1); where blocked cells cut the robot off from its goal, there is no standing-robots
path and the empty-arena steps stand in (counted as ``unreachable``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from cml.reference import shortest_path_lengths
from nlswarm_mj.sim.env import ARGUMENTS

DEFINITION = (
    "BFS steps on the graph the exploration revealed, with every node whose cell centre lies within "
    "blocked_radius_m (2 x robot radius + gate clearance) of another robot's start position removed "
    "(the robot's own start node and its goal nodes kept); where that cuts the robot off, the "
    "empty-arena steps (counted in standing_unreachable)"
)
"""What ``path_length_ratio_standing`` divides by, for the JSON of ``nlswarm evaluate``."""


def blocked_radius(agent_radius: float, clearance: float) -> float:
    """Centre distance (m) within which the gate keeps two robots apart: 2 × radius + clearance."""
    return 2.0 * float(agent_radius) + float(clearance)


def reference_arguments(node_centres: NDArray[np.float64], agent_radius: float, world: dict, gating: bool) -> dict:
    """``evaluate``'s ``node_xy`` and ``blocked_radius`` for a gated run in ``world`` (the env's
    arguments; the env's default clearance where it names none); {} without gating."""
    if not gating:
        return {}
    clearance = world.get("clearance", ARGUMENTS["clearance"])
    return {"node_xy": np.asarray(node_centres)[:, :2], "blocked_radius": blocked_radius(agent_radius, clearance)}


def standing_robot_steps(
    graph: NDArray[np.int64],
    node_xy: NDArray[np.float64],
    starts: NDArray[np.float64],
    robots: NDArray[np.int64],
    start_nodes: NDArray[np.int64],
    goal_sets: NDArray[np.int64],
    radius: float,
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Per measured robot, the BFS steps to its goal set with the cells near the others' starts removed.

    Args:
        graph: (n_nodes, n_actions) transition table, −1 = no edge.
        node_xy: (n_nodes, 2) centre of each node's cell (m).
        starts: (N, 2) start positions of every robot of the swarm (m).
        robots: (B,) the measured robots' rows of ``starts``.
        start_nodes: (B,) their start nodes.
        goal_sets: (B, k) their acceptable goal nodes.
        radius: :func:`blocked_radius` (m).

    Returns:
        ``(steps, unreachable)``, both (B,): the standing-robots steps, and True where the removed
        cells cut the robot off from its goal (its steps there are the empty-arena ones).
    """
    graph = np.asarray(graph, dtype=np.int64)
    gaps = np.linalg.norm(node_xy[:, None, :2] - np.asarray(starts)[None, :, :2], axis=2)  # nodes × N
    near = gaps < radius
    steps = np.empty(len(robots))
    unreachable = np.zeros(len(robots), dtype=bool)
    for row, (robot, start, goals) in enumerate(zip(robots, start_nodes, goal_sets)):
        blocked = np.delete(near, robot, axis=1).any(axis=1)
        blocked[start] = False
        blocked[goals] = False
        table = np.where((graph >= 0) & blocked[np.maximum(graph, 0)], -1, graph)
        table[blocked] = -1
        around = shortest_path_lengths(table, [start])[0, goals].min()
        if np.isfinite(around):
            steps[row] = around
        else:
            unreachable[row] = True
            steps[row] = shortest_path_lengths(graph, [start])[0, goals].min()
    return steps, unreachable
