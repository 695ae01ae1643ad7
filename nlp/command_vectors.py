"""The command as one hypervector: role–filler bindings bundled with the weight of their evidence.

Each cue the parser finds in the text adds ``weight · bind(ROLE, filler)`` to one bundle, e.g.
"surround agent 4 with a square" adds SHAPE⊗square (explicit, weight 2), SHAPE⊗circle (implied
by "surround", weight 1), PREPOSITION⊗around and OBJECT⊗(AGENT⊗4). Reading a slot back is
unbinding its role and cleaning up against that slot's item memory: the strongest filler wins,
and two fillers of equal weight (e.g. "a circle or a square") come out as a tie, which the
parser refuses instead of guessing. An agent number K is a bundle of its decimal digits, each
bound to its place by permutation, so any K up to :data:`MAX_AGENT_NUMBER` decodes from 10 digit
atoms rather than from one stored vector per number.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.typing import NDArray

from nlp.hypervectors import ItemMemory, bind, permute, random_bipolar
from tasks.command import PLACES, PREPOSITIONS, SHAPES

DIM = 4096
"""Dimension of the command hypervectors."""

SEED = 4242
"""Seed of the role and filler atoms."""

DIGITS = 3
"""Decimal places of an agent number; numbers are zero-padded to this many."""

MAX_AGENT_NUMBER = 10**DIGITS - 1
"""The largest agent number the parser accepts (999); larger is refused as a typo."""

TIE_RATIO = 0.8
"""A runner-up at least this similar (relative to the winner) makes a slot ambiguous."""

ROLES = ("shape", "preposition", "object")


@dataclass(frozen=True)
class SlotReading:
    """One slot read back from a command vector: winner, its similarity, and the runner-up."""

    value: str
    similarity: float
    runner_up: str | None
    runner_up_similarity: float

    @property
    def ambiguous(self) -> bool:
        """True when the runner-up is about as strong as the winner (a tie of evidence)."""
        if self.runner_up is None:
            return False
        return self.runner_up_similarity >= TIE_RATIO * self.similarity


class CommandSpace:
    """Atoms and item memories of the three slots; built once (see :func:`command_space`)."""

    def __init__(self, dim: int = DIM, seed: int = SEED) -> None:
        rng = np.random.default_rng(seed)
        self.dim = dim
        self.roles = dict(zip(ROLES, random_bipolar(rng, len(ROLES), dim)))
        self.shapes = ItemMemory(list(SHAPES), random_bipolar(rng, len(SHAPES), dim))
        self.prepositions = ItemMemory(
            list(PREPOSITIONS), random_bipolar(rng, len(PREPOSITIONS), dim)
        )
        self.places = ItemMemory(list(PLACES), random_bipolar(rng, len(PLACES), dim))
        self.agent_tag = random_bipolar(rng, 1, dim)[0]
        self.digits = ItemMemory(list(range(10)), random_bipolar(rng, 10, dim))
        self._fillers = {
            "shape": dict(zip(SHAPES, self.shapes.vectors)),
            "preposition": dict(zip(PREPOSITIONS, self.prepositions.vectors)),
            "place": dict(zip(PLACES, self.places.vectors)),
        }
        # Everything a parse needs is precomputed, with the roles folded in, since
        # cos(bind(R, c), x) = cos(c, bind(R, x)) and a permutation keeps dot products: encoding
        # adds stored rows, and each slot is read with one matrix product of the command vector
        # (the object slot's places and the three places of the agent digits in one).
        role = {name: vector.astype(np.float32) for name, vector in self.roles.items()}
        self._role = role
        self._bound = {
            name: {value: role[name] * vector for value, vector in self._fillers[kind].items()}
            for name, kind in (("shape", "shape"), ("preposition", "preposition"),
                               ("object", "place"))
        }
        self._shape_rows = _Rows(list(SHAPES), role["shape"] * self.shapes.vectors)
        self._preposition_rows = _Rows(
            list(PREPOSITIONS), role["preposition"] * self.prepositions.vectors
        )
        unbind_digits = role["object"] * self.agent_tag
        self._object_rows = _Rows(
            list(PLACES) + [d for _ in range(DIGITS) for d in range(10)],
            np.vstack([role["object"] * self.places.vectors]
                      + [unbind_digits * permute(self.digits.vectors, i) for i in range(DIGITS)]),
        )
        self._agents: dict[int, NDArray[np.float32]] = {}  # agent K's object vector

    def number_vector(self, k: int) -> NDArray[np.float32]:
        """K as the bundle of its digits, digit i (from the right) permuted i places."""
        if not 0 <= k <= MAX_AGENT_NUMBER:
            raise ValueError(f"agent number must be in 0..{MAX_AGENT_NUMBER}, got {k}")
        digits = [(k // 10**i) % 10 for i in range(DIGITS)]
        total = sum(permute(self.digits.vectors[d], i) for i, d in enumerate(digits))
        # scaled to the norm of one atom, so an agent and a place of equal weight compare fairly
        return total / np.sqrt(DIGITS)

    def object_vector(self, obj: str | int) -> NDArray[np.float32]:
        """The filler of the object slot: a place's atom, or AGENT⊗digits for agent K."""
        if isinstance(obj, int):
            vector = self._agents.get(obj)
            if vector is None:
                vector = bind(self.agent_tag.astype(np.float32), self.number_vector(obj))
                if len(self._agents) < 4096:
                    self._agents[obj] = vector
            return vector
        return self._fillers["place"][obj]

    def filler(self, role: str, value: str | int) -> NDArray[np.float32]:
        """The atom (or composite) that fills ``role`` with ``value``."""
        if role == "object":
            return self.object_vector(value)
        return self._fillers[role][value]

    def _bound_filler(self, role: str, value: str | int) -> NDArray[np.float32]:
        if role == "object" and isinstance(value, int):
            return self._role["object"] * self.object_vector(value)
        return self._bound[role][value]

    def encode(self, evidence: list[tuple[str, str | int, float]]) -> NDArray[np.float32]:
        """Bundle ``(role, value, weight)`` cues into one command hypervector."""
        total = np.zeros(self.dim, dtype=np.float32)
        for role, value, weight in evidence:
            total += weight * self._bound_filler(role, value)
        return total

    def read_shape(self, command: NDArray) -> SlotReading:
        """Unbind the shape role and clean up against the shapes."""
        return self._shape_rows.read(command)

    def read_preposition(self, command: NDArray) -> SlotReading:
        """Unbind the preposition role and clean up against the prepositions."""
        return self._preposition_rows.read(command)

    def read_object(self, command: NDArray) -> SlotReading:
        """Unbind the object role; read it as a place or as AGENT⊗digits, whichever is stronger.

        Returns:
            The reading; an agent comes back as ``"agent K"``.
        """
        norm = float(np.linalg.norm(command))
        sims = self._object_rows.similarities(command, norm).tolist()
        n = len(PLACES)
        place = _reading(self._object_rows.labels[:n], sims[:n])
        digit_readings = [
            _reading(list(range(10)), sims[n + 10 * i:n + 10 * (i + 1)]) for i in range(DIGITS)
        ]
        k = sum(int(r.value) * 10**i for i, r in enumerate(digit_readings))
        agent = self._role["object"] * self.object_vector(k)
        agent_sim = float(agent @ command) / max(float(np.linalg.norm(agent)) * norm, 1e-12)
        digit_tie = next((r for r in digit_readings if r.ambiguous), None)
        if agent_sim > place.similarity:
            if digit_tie is not None:
                # two agent numbers of equal weight: report the tie on the agent slot
                other = k + (int(digit_tie.runner_up) - int(digit_tie.value)) * 10 ** (
                    digit_readings.index(digit_tie)
                )
                return SlotReading(f"agent {k}", agent_sim, f"agent {other}", agent_sim)
            runner = place.value if place.similarity > 0 else None
            return SlotReading(f"agent {k}", agent_sim, runner, place.similarity)
        return SlotReading(place.value, place.similarity, place.runner_up, max(
            place.runner_up_similarity, agent_sim))


def _reading(labels: list, sims: NDArray | list[float]) -> SlotReading:
    """The best and second-best label of one slot's similarities (the first of equals wins).

    In plain Python: a slot has at most a dozen labels, where numpy's per-call cost dominates.
    """
    values = sims.tolist() if isinstance(sims, np.ndarray) else sims
    first = max(range(len(values)), key=values.__getitem__)
    rest = [k for k in range(len(values)) if k != first]
    if not rest:
        return SlotReading(labels[first], values[first], None, 0.0)
    second = max(rest, key=values.__getitem__)
    return SlotReading(labels[first], values[first], labels[second], values[second])


class _Rows:
    """Stored rows (a slot's atoms with its role folded in) and their norms, for cosine reads."""

    def __init__(self, labels: list, rows: NDArray) -> None:
        self.labels = labels
        self.rows = np.ascontiguousarray(rows, dtype=np.float32)
        self.norms = np.maximum(np.linalg.norm(self.rows, axis=1), 1e-12)

    def similarities(self, command: NDArray, norm: float) -> NDArray:
        return (self.rows @ command) / (self.norms * max(norm, 1e-12))

    def read(self, command: NDArray) -> SlotReading:
        return _reading(self.labels, self.similarities(command, float(np.linalg.norm(command))))


@cache
def command_space() -> CommandSpace:
    """The shared command space, built on first use."""
    return CommandSpace()
