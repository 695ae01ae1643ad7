"""The CML as the swarm's controller: observations and targets in, one env action per agent out.

This is where the layers meet (docs/architecture.md): the discretiser turns each robot's
observation into a graph node, the task controller's target becomes a goal in the CML's latent
space, the lidar's action mask gates the codes, and the CML (``cml.Planner``) decides for all
robots of one type in one call.

The source paper's planner is the bare composition, :meth:`PlannerOptions.paper`:

    discretise -> goal state s* (target observation, the rest masked to the robot's own values)
    -> eq. 5 gated by the lidar's mask, winner-take-all (``cml.Planner``, greedy) -> env action,

with a robot arrived (``stop``) once its node is its target's. A robot with no target (NaN, e.g.
the object agent of "around agent K") stops too, and so does one whose every motion is gated
(it waits rather than crash into something; ``stop`` is not a CML code).

Every departure is one named choice of :class:`PlannerOptions`. Three change a stage of the bare
composition: the goal state (``goal``) and the read-out s = W_q o (``readout``,
``nlswarm_mj.control.latent_goal``), and the planner's lookahead and revisit memory (``cml.Planner``).
The others are pieces (``nlswarm_mj.control.piece``), built in the order of :data:`PIECE_ORDER`,
whose hooks run in that order every period: arrival by distance, settling, hold, approach,
closing in where a tank is fenced in, closing in, commit, unstick, detour.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from nlswarm_mj.control.action_coding import ActionCoding
from nlswarm_mj.control.approach import Approach
from nlswarm_mj.control.arrays import as_numpy
from nlswarm_mj.control.arrive_stalled import ArriveStalled
from nlswarm_mj.control.arrive_within import ArriveWithin
from nlswarm_mj.control.bicycle_close_in import BicycleCloseIn
from nlswarm_mj.control.close_in import CloseIn
from nlswarm_mj.control.commit import Commit
from nlswarm_mj.control.detour import DetourPiece
from nlswarm_mj.control.fenced_close_in import FencedCloseIn
from nlswarm_mj.control.hold import Hold
from nlswarm_mj.control.latent_goal import GOALS, READOUTS, LatentGoal
from nlswarm_mj.control.located import Located
from nlswarm_mj.control.piece import Decision, Period, Piece
from nlswarm_mj.control.settle import Settle
from nlswarm_mj.control.tank_detour import TankDetour
from nlswarm_mj.control.unstick import Unstick

if TYPE_CHECKING:
    from cml import CognitiveMapLearner

__all__ = ["GOALS", "PIECE_ORDER", "READOUTS", "CMLController", "PlannerOptions"]

PIECE_ORDER: tuple[str, ...] = ("arrive_radius", "arrive_stalled", "settle", "hold", "approach", "close_in_fenced", "close_in",
                                 "commit", "unstick", "detour")
"""The options that add a piece, in the order the pieces' hooks run: arrival (by distance, where
the gate holds a robot, then settling, which widens it and keeps it) must be known before the hold decides who asks the CML (approach and commit refine the hold's decision), a
tank fenced in counts as arrived before the close-in moves arrived tanks, and the
unstick memory narrows the gate's mask before the detour narrows it to one move."""


@dataclass(frozen=True)
class PlannerOptions:
    """How the CML plans (all options keep it a CML: W_q, W_v and eq. 5 only).

    A checkpoint saves every field; the defaults stay as they are so that a checkpoint missing a
    field loads as it was trained. :meth:`paper` is the source paper's planner exactly.
    """

    lookahead: int = 1
    """Action sequences of this length imagined in latent space (1 = the paper's greedy planner)."""
    revisit_memory: int = 0
    """Decisions each robot remembers to break loops (0 = off, the paper)."""
    goal: str = "cell"
    """``cell`` (any heading at the target cell, mean embedding), ``nearest`` (the same as a goal set),
    ``paper`` (target obs masked to current values) or ``bearing`` (masked, heading towards the target)."""
    reverse_beyond: float | None = None
    """With goal ``bearing``: a target more than this many degrees off a robot's heading gets the goal heading
    away from it, so the robot backs up to it rather than turn round (``nlswarm_mj.control.reverse_goal``);
    None = the heading towards the target, always."""
    reverse_within: float | None = None
    """With ``reverse_beyond``: only targets no farther than this (m) get the heading away (None = at any distance)."""
    readout: str = "cell"
    """Observation code: ``cell`` (one-hot node, the paper) or ``interpolated`` (bilinear population code)."""
    arrive_radius: float | None = None
    """Distance to the target (m) at which a robot stops; None = on entering the target's cell
    (``nlswarm_mj.control.arrive_within``)."""
    arrive_stalled: float | None = None
    """Distance (m) to the target within which a robot that has got no closer for a while has
    arrived where it is: the gate holds it there (``nlswarm_mj.control.arrive_stalled``); None = off."""
    settle: float | None = None
    """Distance (m) to the target within which a robot has arrived wherever its cell; an arrived
    robot then stays arrived until pushed ``settle.MARGIN`` beyond where it arrived
    (``nlswarm_mj.control.settle``); None = off, the paper."""
    hold: bool = False
    """Decide once per node: hold each action until the node changes, as exploration does
    (``nlswarm_mj.control.hold``); False = re-plan every control period."""
    align: bool = False
    """With ``hold``: a turn in place is held until the heading reaches a bin centre."""
    edge_margin: float | None = None
    """With ``hold``: a node change ends a hold only once the robot is this fraction of a bin past the edge of the
    node where the hold began (cells: of ``cell_size``, headings: of a heading bin), so it decides inside the new
    node (``nlswarm_mj.control.edge_margin``); None = at the edge, as exploration does."""
    approach: bool = False
    """With ``hold``: a robot entering its goal cell keeps driving while it closes in on the target
    (``nlswarm_mj.control.approach``)."""
    close_in: float | None = None
    """Tanks and bicycles: an arrived robot farther than this (m) from its target closes in on it — a tank
    faces it and drives up to it (``nlswarm_mj.control.close_in``), a bicycle drives an arc through it,
    reversing first where none fits (``nlswarm_mj.control.bicycle_close_in``); None = off, it stays where
    the cell arrival left it."""
    close_in_fenced: bool = False
    """Tanks, with ``close_in`` and ``detour`` (ignored without them): a tank whose detour has seen all four ways of its cell blocked closes
    in along the target's bearing, between the heading bins, until it leaves the cell or that drive is vetoed
    (``nlswarm_mj.control.fenced_close_in``); False = it waits for a way along a bin."""
    commit: bool = False
    """With ``hold``: at a new node a robot keeps the drive it holds while that drive still closes
    in on the goal in latent space (``nlswarm_mj.control.commit``)."""
    unstick: int = 0
    """Periods for which a motion that left the robot where it was stays ruled out at that node
    (``nlswarm_mj.control.unstick``; 0 = off)."""
    detour: bool = False
    """Gated: when the CML's best move is vetoed, follow the obstacle until the CML's latent distance
    to the goal is below the hit's (holonomic: ``nlswarm_mj.control.detour``; tank, with ``hold`` and
    4 heading bins: ``nlswarm_mj.control.tank_detour``); False = the paper."""

    def __post_init__(self) -> None:
        if self.goal not in GOALS:
            raise ValueError(f"unknown goal mode {self.goal!r}; allowed: {', '.join(GOALS)}")
        if self.readout not in READOUTS:
            raise ValueError(f"unknown read-out {self.readout!r}; allowed: {', '.join(READOUTS)}")
        if self.unstick < 0:
            raise ValueError(f"unstick must be >= 0 control periods, got {self.unstick!r}")
        if self.arrive_radius is not None and not self.arrive_radius > 0:
            raise ValueError(f"arrive_radius must be > 0 m or None, got {self.arrive_radius!r}")
        if self.arrive_stalled is not None and not self.arrive_stalled > 0:
            raise ValueError(f"arrive_stalled must be > 0 m or None, got {self.arrive_stalled!r}")
        if self.close_in is not None and not self.close_in > 0:
            raise ValueError(f"close_in must be > 0 m or None, got {self.close_in!r}")
        if self.edge_margin is not None and not 0 < self.edge_margin < 0.5:
            raise ValueError(f"edge_margin must be a fraction of a bin in (0, 0.5) or None, got {self.edge_margin!r}")
        if self.reverse_beyond is not None and not (90 <= self.reverse_beyond < 180 and self.goal == "bearing"):
            raise ValueError(f"reverse_beyond must be an angle in [90, 180) degrees with goal 'bearing' or None, "
                             f"got {self.reverse_beyond!r} with goal {self.goal!r}")
        if self.reverse_within is not None and not (self.reverse_within > 0 and self.reverse_beyond is not None):
            raise ValueError(f"reverse_within must be > 0 m with reverse_beyond, or None, got {self.reverse_within!r}")
        if self.settle is not None and not self.settle > 0:
            raise ValueError(f"settle must be > 0 m or None, got {self.settle!r}")

    @classmethod
    def paper(cls) -> PlannerOptions:
        """The source paper's planner: goal = the target observation with the other components masked
        to the robot's current values (one node), one-hot read-out, greedy eq. 5 (lookahead 1, no
        revisit memory), no piece, arrived on entering the target's node."""
        return cls(goal="paper")


class CMLController:
    """Plans for every robot of one agent type at once.

    Args:
        model: the trained CML (n_states = discretiser.n_nodes, n_actions = coding.n_codes).
        coding: how env actions map onto the CML's codes (holds the discretiser).
        options: planner options.
        successors: which code may follow which in a lookahead sequence (from the training data).
        planner: the planner class, called as ``planner(model, lookahead=, revisit_memory=, successors=)``;
            None = ``cml.Planner`` (torch). ``cml.edge.EdgePlanner`` plans with numpy matrices
            (``cml.edge.EdgeCML``), so a controller on an edge board never imports torch.

    Raises:
        ValueError: the model's sizes do not match the discretiser and coding, or a piece does
            not fit the robots (detour: holonomic, plain coding, one goal state per robot).
    """

    def __init__(
        self,
        model: CognitiveMapLearner | Any,
        coding: ActionCoding,
        options: PlannerOptions = PlannerOptions(),
        successors: ArrayLike | None = None,
        planner: type | None = None,
    ) -> None:
        d = coding.discretiser
        if (model.n_states, model.n_actions) != (d.n_nodes, coding.n_codes):
            raise ValueError(
                f"the CML has {model.n_states} states × {model.n_actions} codes, but the {d.agent_type} "
                f"discretiser and '{coding.kind}' coding need {d.n_nodes} × {coding.n_codes}"
            )
        self.model = model
        self.coding = coding
        self.discretiser = d
        self.options = options
        self.latent = LatentGoal(model, d, options.goal, options.readout,
                                 None if options.reverse_beyond is None else np.radians(options.reverse_beyond),
                                 options.reverse_within)
        """The read-out s and the goal state s* (``options.goal``, ``options.readout``)."""
        if planner is None:
            from cml.planner import Planner as planner
        self.planner = planner(
            model, lookahead=options.lookahead, revisit_memory=options.revisit_memory, successors=successors
        )
        self.planner_successors = (
            np.ones((coding.n_codes, coding.n_codes), dtype=bool) if successors is None else np.asarray(successors, bool)
        )
        """Which code may follow which (kept to save with the checkpoint)."""
        self.stop_action = coding.n_motion
        self._arrive_by_cell = options.arrive_radius is None
        """The paper's arrival test; with ``arrive_radius`` the arrival piece rewrites ``period.arrived`` first."""
        self.pieces: tuple[Piece, ...] = self._build_pieces()
        """The departures from the paper's planner that ``options`` switch on, in :data:`PIECE_ORDER`."""
        self.reset()

    def _build_pieces(self) -> tuple[Piece, ...]:
        o, d = self.options, self.discretiser
        holonomic = d.agent_type == "holonomic" and self.coding.kind == "plain" and o.goal != "nearest"
        tank = d.agent_type == "tank" and self.coding.kind == "heading" and o.hold and d.n_headings == 4
        if o.detour and not (holonomic or tank):
            raise ValueError(f"detour needs holonomic robots, plain coding and one goal state per robot, or tanks "
                             f"with heading coding, hold and 4 heading bins; got {d.agent_type}, "
                             f"{self.coding.kind!r} coding, goal {o.goal!r}, hold {o.hold}, {d.n_headings} headings")
        if o.close_in is not None and d.agent_type == "holonomic":
            raise ValueError("close_in is a manoeuvre of robots with a heading: tanks and bicycles only, got holonomic")
        hold = Hold(d, o.align, o.edge_margin) if o.hold else None
        detour = None if not o.detour else (
            DetourPiece(self.model, min_distance=d.cell_size,
                        planner_scores=o.lookahead == 1 and o.readout == "interpolated")
            if d.agent_type == "holonomic" else
            TankDetour(hold, self.latent, self._ungated_scores, self.coding.codes,
                       lambda codes: self.model.W_v[:, codes].T, d.n_headings,
                       min_distance=d.cell_size, min_leg=d.cell_size / 2))
        built = {
            "arrive_radius": None if o.arrive_radius is None else ArriveWithin(o.arrive_radius),
            "arrive_stalled": None if o.arrive_stalled is None else ArriveStalled(o.arrive_stalled),
            "settle": None if o.settle is None else Settle(o.settle),
            "hold": hold,
            "approach": Approach(hold) if hold is not None and o.approach else None,
            "close_in": None if o.close_in is None else (
                CloseIn(o.close_in) if d.agent_type == "tank" else BicycleCloseIn(o.close_in)),
            "close_in_fenced": FencedCloseIn(detour, o.close_in)
            if o.close_in_fenced and o.close_in is not None and isinstance(detour, TankDetour) else None,
            "commit": Commit(hold, self.model, self.coding, self.latent) if hold is not None and o.commit else None,
            "unstick": Unstick(o.unstick, self.coding.n_motion, d.agent_type != "holonomic") if o.unstick else None,
            "detour": detour,
        }
        return tuple(built[name] for name in PIECE_ORDER if built[name] is not None)

    def reset(self) -> None:
        """Forget the planner's and every piece's per-robot memory (a new episode)."""
        self.planner.reset()
        for piece in self.pieces:
            piece.reset()
        self._kept_targets: tuple | None = None
        """(the targets' shape and bytes, which have one, their cells) of the last period: targets stay put for many
        periods, and these are functions of the targets alone (a dozen numpy calls a period fewer)."""

    def goal_states(self, states: NDArray[np.float64], targets: NDArray[np.float64]) -> Any:
        """s* of each robot (B, dim) for its target (x, y) (``LatentGoal.goal_states``)."""
        return self.latent.goal_states(states, targets)

    def latent_states(self, states: NDArray[np.float64]) -> Any:
        """s = W_q o of each robot (B, dim), o one-hot or interpolated as the options say."""
        return self.latent.latent_states(states)

    def goal_nodes(self, targets: ArrayLike) -> NDArray[np.int64]:
        """Every node of each target's cell, (B, n_headings * n_steer): the goal sets of the BFS reference."""
        return self.latent.goal_nodes(targets)

    def act(
        self,
        states: ArrayLike,
        targets: ArrayLike,
        action_mask: ArrayLike | None = None,
    ) -> NDArray[np.int64]:
        """One env action per robot: the paper's planner with this controller's pieces, in order.

        Args:
            states: observations (B × k, x and y first, then theta and steer where the type has them).
            targets: target (x, y) per robot, B × 2 (m); NaN rows mean "no target: stop".
            action_mask: the env's ``action_mask`` per robot (B × n_env_actions), or None.

        Returns:
            env actions, shape (B,).
        """
        s, t = np.asarray(states, dtype=np.float64), np.asarray(targets, dtype=np.float64)
        if s.ndim != 2 or t.ndim != 2:  # one robot's row (the controller's own batches pass as they are)
            s, t = np.atleast_2d(s), np.atleast_2d(t)
        key = (t.shape, t.tobytes())
        if self._kept_targets is not None and self._kept_targets[0] == key:  # the same targets as last period
            has_target, target_cells = self._kept_targets[1:]
            where = Located(self.discretiser, s, t, partial_targets=True, target_cells=target_cells)
        else:
            has_target = np.isfinite(t).all(axis=1)
            where = Located(self.discretiser, s, t, partial_targets=True)  # discretised once, for every piece
            self._kept_targets = (key, _read_only(has_target), _read_only(where.target_cells))
        if self._arrive_by_cell:  # the paper's arrival: in the target's cell (its node, for goal "paper"); a robot
            arrived = (where.cells == where.target_cells) & has_target  # without a target has target cell −1
        else:
            arrived = np.zeros(len(s), dtype=bool)
        period = Period(states=s, targets=t, nodes=where.nodes,
                        action_mask=None if action_mask is None else np.asarray(action_mask),
                        has_target=has_target, arrived=arrived,
                        actions=np.full(len(s), self.stop_action, dtype=np.int64),
                        coasting=np.zeros(len(s), dtype=bool), where=where)
        for piece in self.pieces:
            piece.start(period)
        rows = period.active.nonzero()[0]
        if len(rows):
            for piece in self.pieces:
                rows = piece.ask(period, rows)
            if len(rows):
                self._decide(period, rows)
        for piece in self.pieces:
            piece.finish(period, rows)
        return period.actions

    def _ungated_scores(self, decision: Decision, nodes: NDArray[np.int64]) -> NDArray[np.float64]:
        """The planner's scores of every code (K, n_codes) for ``decision`` at ``nodes`` (its rows'), no gate and
        no revisit memory (nothing remembered); kept on the decision, whose planner call reuses them."""
        if decision.scores is None:
            goals = decision.goals
            states = None if self.options.readout == "cell" else decision.latent
            node_t = self.model.node_indices(nodes)
            goal_states = goals if goals.ndim == 3 else self.model.goal_states(goals, len(node_t))
            decision.scores = self.planner._scores(node_t, goal_states, states)
        return as_numpy(decision.scores)

    def _decide(self, period: Period, rows: NDArray[np.int64]) -> None:
        """Eq. 5, gated, winner-take-all for ``rows``, under the mask the pieces narrowed."""
        s, t, nodes = period.states, period.targets, period.nodes[rows]
        where = period.where.take(rows)
        decision = Decision(rows, self.latent.goal_states(s[rows], t[rows], where),
                            lambda: self.latent.latent_states(s[rows], where))  # read only where a piece needs it
        mask = None if period.action_mask is None else period.action_mask[rows]
        for piece in self.pieces:
            mask = piece.restrict(period, decision, mask)
        code_mask, blocked = self.coding.code_mask_or_block(nodes, mask)  # every motion gated: the robot waits (stop)
        latent = None if self.options.readout == "cell" else decision.latent  # "cell": the planner embeds the nodes
        codes = self.planner.act(nodes, decision.goals, code_mask, agents=rows, states=latent, scores=decision.scores)
        period.actions[rows] = np.where(blocked, self.stop_action, self.coding.actions(codes))


def _read_only(a: NDArray) -> NDArray:
    """``a``, which the next periods are handed again, made read-only (no piece may write it)."""
    a.flags.writeable = False
    return a
