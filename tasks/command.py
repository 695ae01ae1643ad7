"""The Command: what the user asked for, in the schema that every stage shares.

The vocabulary lives here, once, because the task controller defines what it can build;
the parser imports these tuples rather than keeping its own copy (docs/architecture.md).
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass

SHAPES: tuple[str, ...] = (
    "circle", "square", "triangle", "line", "pentagon", "hexagon", "diamond", "star",
)
"""Shapes the task controller can lay out."""

PREPOSITIONS: tuple[str, ...] = ("around", "at", "left_of", "right_of", "above", "below")
"""How the shape relates to its object (docs/architecture.md, "The command schema")."""

PLACES: tuple[str, ...] = (
    "center", "top_left", "top_right", "bottom_left", "bottom_right", "top", "bottom", "left", "right",
)
"""Named places in the arena; ``top`` is +y, ``right`` is +x."""

_AGENT_OBJECT = re.compile(r"agent (0|[1-9][0-9]*)")

KEYS: tuple[str, ...] = ("shape", "preposition", "object")


@dataclass(frozen=True)
class Command(Mapping):
    """A formation command ``{shape, preposition, object}`` with canonical values.

    It behaves as a read-only mapping with exactly the keys of :data:`KEYS`, so
    ``dict(command)`` and ``json.dumps(command.as_dict())`` give the schema's form.

    Raises:
        ValueError: a value outside the vocabulary; the message lists what is allowed.
    """

    shape: str
    preposition: str
    object: str

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise ValueError(f"unknown shape {self.shape!r}; allowed: {', '.join(SHAPES)}")
        if self.preposition not in PREPOSITIONS:
            raise ValueError(
                f"unknown preposition {self.preposition!r}; allowed: {', '.join(PREPOSITIONS)}"
            )
        if self.object not in PLACES and not _AGENT_OBJECT.fullmatch(self.object):
            raise ValueError(
                f"unknown object {self.object!r}; allowed: 'agent K' (K a whole number) "
                f"or a place: {', '.join(PLACES)}"
            )

    @property
    def agent(self) -> int | None:
        """The number K of the object agent (``agent K``), or None for a place."""
        match = _AGENT_OBJECT.fullmatch(self.object)
        return int(match.group(1)) if match else None

    def as_dict(self) -> dict[str, str]:
        """The schema's plain-dict form."""
        return {"shape": self.shape, "preposition": self.preposition, "object": self.object}

    @classmethod
    def from_dict(cls, data: Mapping[str, object]) -> Command:
        """Validate a mapping (e.g. an LLM's parsed JSON) into a Command.

        Raises:
            ValueError: missing or extra keys, non-string values, or values outside the vocabulary.
        """
        if not isinstance(data, Mapping):
            raise ValueError(f"a command must be a mapping with keys {KEYS}, got {type(data).__name__}")
        missing = [k for k in KEYS if k not in data]
        extra = [k for k in data if k not in KEYS]
        if missing or extra:
            raise ValueError(f"a command has exactly the keys {KEYS}; missing {missing}, extra {extra}")
        values = {k: data[k] for k in KEYS}
        bad = [k for k, v in values.items() if not isinstance(v, str)]
        if bad:
            raise ValueError(f"command values must be strings; not so for {bad}")
        return cls(**values)  # type: ignore[arg-type]

    def __getitem__(self, key: str) -> str:
        if key not in KEYS:
            raise KeyError(key)
        return getattr(self, key)

    def __iter__(self) -> Iterator[str]:
        return iter(KEYS)

    def __len__(self) -> int:
        return len(KEYS)
