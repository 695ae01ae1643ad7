"""``PlannerOptions.paper()`` is the source paper's planner: on the simulator, with lidar gating,
every action the controller sends is what ``cml.CognitiveMapLearner.act`` chooses for the same
nodes, the masked target observation's node and the gate's mask."""

from __future__ import annotations

import numpy as np

from cml import CognitiveMapLearner
from nlswarm_mj.app import training
from nlswarm_mj.app.evaluation import random_targets
from nlswarm_mj.control.controller import PIECE_ORDER, PlannerOptions
from nlswarm_mj.sim.env import parallel_env
from nlswarm_mj.sim.world import Obstacle

TYPES = ("holonomic", "tank", "bicycle")
PER_TYPE = 4
STEPS = 40
BOXES = tuple(Obstacle(x, y) for x, y in ((-2.0, 2.0), (2.0, 2.0), (-2.0, -2.0), (2.0, -2.0)))


def _paper_actions(controller, states: np.ndarray, targets: np.ndarray, masks: np.ndarray) -> tuple[np.ndarray, int]:
    """The paper's planner written out: discretise, goal = the target observation with every other
    component the robot's own, gate, eq. 5 winner-take-all; stop once in the goal node (or when no
    motion is permitted: ``stop`` is not a CML code). Also returns how many robots the gate turned
    away from their ungated choice."""
    disc, coding, model = controller.discretiser, controller.coding, controller.model
    nodes = disc.nodes(states)
    goal_observation = states.copy()
    goal_observation[:, :2] = targets
    goal_nodes = disc.nodes(goal_observation)
    actions = np.full(len(states), coding.n_motion, dtype=np.int64)
    going = np.flatnonzero(nodes != goal_nodes)
    code_mask = coding.code_mask(nodes[going], masks[going])
    free = code_mask.any(axis=1)
    rows = going[free]
    gated = CognitiveMapLearner.act(model, nodes[rows], goal_nodes[rows], code_mask[free])
    ungated = CognitiveMapLearner.act(model, nodes[rows], goal_nodes[rows], coding.code_mask(nodes[rows]))
    actions[rows] = coding.actions(gated)
    return actions, int((gated != ungated).sum())


def test_the_paper_options_switch_every_piece_off() -> None:
    paper = PlannerOptions.paper()
    assert (paper.goal, paper.readout, paper.lookahead, paper.revisit_memory) == ("paper", "cell", 1, 0)
    controller = training.load_default("tank", "kinematic").with_options(paper).controller
    assert controller.pieces == ()
    shipped = training.load_default("tank", "kinematic").controller
    # settle, hold, approach, close_in where fenced in, close_in, commit, detour
    assert len(shipped.pieces) == 7 and PIECE_ORDER.index("hold") < PIECE_ORDER.index("commit")


def test_the_controller_with_paper_options_is_the_papers_planner_on_the_simulator() -> None:
    agent_types = [t for t in TYPES for _ in range(PER_TYPE)]
    controllers = {t: training.load_default(t, "kinematic").with_options(PlannerOptions.paper()).controller
                   for t in TYPES}
    rows = {t: np.flatnonzero(np.array(agent_types) == t) for t in TYPES}
    env = parallel_env(agent_types=agent_types, n_agents=len(agent_types), backend="kinematic", gating=True,
                       obstacles=BOXES, max_cycles=STEPS)
    try:
        obs, infos = env.reset(seed=3)
        targets = random_targets(np.random.default_rng(103), len(agent_types), env.config.arena_size, obstacles=BOXES)
        env.set_targets(targets)
        moved = dict.fromkeys(TYPES, 0)
        turned_by_gate = 0
        for _ in range(STEPS):
            actions = np.zeros(len(agent_types), dtype=np.int64)
            for t, r in rows.items():
                states = np.stack([obs[env.possible_agents[i]] for i in r]).astype(np.float64)
                masks = np.stack([infos[env.possible_agents[i]]["action_mask"] for i in r])
                ours = controllers[t].act(states, targets[r], masks)
                paper, turned = _paper_actions(controllers[t], states, targets[r], masks)
                np.testing.assert_array_equal(ours, paper)
                moved[t] += int((ours != controllers[t].stop_action).sum())
                turned_by_gate += turned
                actions[r] = ours
            obs, _, _, _, infos = env.step(dict(zip(env.possible_agents, actions.tolist())))
    finally:
        env.close()
    assert all(n >= STEPS for n in moved.values()), moved  # every type drove, not only stopped
    assert turned_by_gate > 0  # the gate changed some decision: the masks really reached the planner
