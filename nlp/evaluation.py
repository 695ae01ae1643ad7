"""Scoring a parser on a labelled set: per-slot and exact-match accuracy, refusals, latency.

The sets live in ``nlp/data/`` as JSONL, one example a line: ``{"text": ..., "expected":
{"shape", "preposition", "object"}}`` for a command, ``{"text": ..., "refuse": true}`` for text
that must raise ParseError (``"expected": null`` says the same), each with a ``group``
("plain", "typos", "refusal", ...). ``dev.jsonl`` is the set the parser was tuned on;
``eval.jsonl`` the one it is reported on; ``holdout.jsonl`` was written after it;
``blind_r1.jsonl`` … ``blind_r8.jsonl`` by people who never saw the lexicon (docs/nlp.md says
how the sets were kept apart).
"""

from __future__ import annotations

import json
import time
from collections import defaultdict
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from nlp.errors import ParseError
from tasks.command import KEYS, Command

SETS: tuple[str, ...] = ("dev", "eval", "holdout", "blind_r1", "blind_r2", "blind_r3", "blind_r4", "blind_r5", "blind_r6", "blind_r7", "blind_r8")
"""The labelled sets shipped in ``nlp/data``."""


@dataclass(frozen=True)
class Example:
    """One labelled text: the expected command, or None when it must be refused."""

    text: str
    expected: Command | None
    group: str


def load_examples(name_or_path: str | Path) -> list[Example]:
    """Load a labelled set by name (one of ``SETS``) or from a JSONL path.

    Raises:
        ValueError: an unknown set or missing file, or a line that is not a valid example (the message
            gives its number).
    """
    if str(name_or_path) in SETS:
        lines = (resources.files("nlp") / "data" / f"{name_or_path}.jsonl").read_text("utf-8")
    elif Path(name_or_path).is_file():
        lines = Path(name_or_path).read_text("utf-8")
    else:
        raise ValueError(f"no labelled set {str(name_or_path)!r}: give one of {', '.join(SETS)} or a JSONL file")
    examples = []
    for number, line in enumerate(lines.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
            refuse = row.get("refuse") or row["expected"] is None
            expected = None if refuse else Command.from_dict(row["expected"])
            examples.append(Example(row["text"], expected, row.get("group", "")))
        except (KeyError, ValueError, TypeError) as error:
            raise ValueError(f"{name_or_path}: line {number} is not an example: {error}") from None
    return examples


def evaluate(parse: Callable[[str], Command], examples: Iterable[Example]) -> dict:
    """Run ``parse`` on every example and score it.

    Returns:
        A dict with ``n_commands``, ``n_refusals``, ``exact_match``, ``slot_accuracy`` (per
        key), ``refusal_accuracy`` (refusals correctly refused), ``false_refusals`` (commands
        refused), ``latency_ms`` (median, p95, over all examples), ``by_group`` (exact match or
        refusal accuracy per group) and ``errors`` (the examples it got wrong).
    """
    latencies: list[float] = []
    exact = 0
    slot_hits = dict.fromkeys(KEYS, 0)
    n_commands = n_refusals = refused_ok = false_refusals = 0
    group_hits: dict[str, list[int]] = defaultdict(lambda: [0, 0])
    errors: list[dict] = []
    for example in examples:
        start = time.perf_counter()
        try:
            got: Command | ParseError = parse(example.text)
        except ParseError as error:
            got = error
        latencies.append((time.perf_counter() - start) * 1000.0)
        hit = False
        if example.expected is None:
            n_refusals += 1
            hit = isinstance(got, ParseError)
            refused_ok += hit
        else:
            n_commands += 1
            if isinstance(got, ParseError):
                false_refusals += 1
            else:
                for key in KEYS:
                    slot_hits[key] += got[key] == example.expected[key]
                hit = got == example.expected
                exact += hit
        group_hits[example.group][0] += hit
        group_hits[example.group][1] += 1
        if not hit:
            errors.append({
                "text": example.text,
                "expected": example.expected.as_dict() if example.expected else "refuse",
                "got": str(got) if isinstance(got, ParseError) else got.as_dict(),
            })
    lat = np.asarray(latencies) if latencies else np.zeros(1)
    return {
        "n_commands": n_commands,
        "n_refusals": n_refusals,
        "exact_match": exact / max(n_commands, 1),
        "slot_accuracy": {k: v / max(n_commands, 1) for k, v in slot_hits.items()},
        "refusal_accuracy": refused_ok / max(n_refusals, 1),
        "false_refusals": false_refusals,
        "latency_ms": {"median": float(np.median(lat)), "p95": float(np.percentile(lat, 95))},
        "by_group": {g: hits / total for g, (hits, total) in sorted(group_hits.items())},
        "errors": errors,
    }
