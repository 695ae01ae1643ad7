"""Several commands in one episode: "form a line at the top, then a circle around agent 3".

The text is split into commands at the words that order them ("then", "and then", "after that",
"afterwards", "finally"), at semicolons and at sentence ends; each part is parsed by ``nlp.parse``
on its own. A part without a shape of its own borrows the previous one's ("form a circle around
agent 1, then around agent 4"). The swarm holds each formation until it is reached or
``RunConfig.steps`` periods have passed, then starts the next from where the robots are
(``pipeline.run_commands``).

``nlswarm parse`` and ``nlswarm run`` read a text through the same :func:`parse_sequence`, so what
one accepts the other runs. The pipeline is imported only to run, so parsing loads no simulator.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from typing import TYPE_CHECKING

import nlp
from tasks import Command

if TYPE_CHECKING:
    from nlswarm_mj.app.pipeline import EpisodeResult, FrameSink, RunConfig

_SEPARATOR = re.compile(
    r"\s*(?:[;.!?,]\s*)?\b(?:and\s+)?(?:then|after\s+that|afterwards|finally)\b[,:]?\s*"
    r"|\s*;+\s*"
    r"|\s*[.!?]+(?:\s+|$)",
    re.IGNORECASE,
)
"""Where one command ends and the next begins."""


def split_commands(text: str) -> list[str]:
    """The parts of ``text`` that are one command each, in order (empty parts dropped).

    >>> split_commands("form a line at the top, then a circle around agent 3")
    ['form a line at the top', 'a circle around agent 3']
    """
    return [part.strip(" ,") for part in _SEPARATOR.split(text) if part.strip(" ,.")]


def parse_sequence(text: str, backend: str = "hdc") -> list[Command]:
    """Each command of ``text``, parsed.

    Raises:
        nlp.ParseError: no command in the text, or a part that is not one (the message names
            the part and why).
    """
    parts = split_commands(text)
    if not parts:
        raise nlp.ParseError(f"no command in {text!r}; e.g. 'form a circle around agent 1'")
    commands: list[Command] = []
    for k, part in enumerate(parts, 1):
        try:
            commands.append(nlp.parse(part, backend=backend))
        except nlp.ParseError as error:
            borrowed = _with_previous_shape(part, commands, backend)
            if borrowed is None:
                where = f"command {k} of {len(parts)} ({part!r}): " if len(parts) > 1 else ""
                raise nlp.ParseError(f"{where}{error}") from error
            commands.append(borrowed)
    return commands


def _with_previous_shape(part: str, commands: list[Command], backend: str) -> Command | None:
    """``part`` read with the previous command's shape, or None if that does not parse either
    or ``part`` adds nothing to the bare shape (so "then jump" is refused, not read as "at the
    centre")."""
    if not commands:
        return None
    shape = commands[-1].shape
    try:
        borrowed = nlp.parse(f"form a {shape} {part}", backend=backend)
    except nlp.ParseError:
        return None
    return None if borrowed == nlp.parse(f"form a {shape}", backend=backend) else borrowed


def run_sequence(
    text: str,
    config: RunConfig | None = None,
    checkpoints: Sequence[str | os.PathLike[str]] = (),
    train_missing: bool = False,
    frame_sink: FrameSink | None = None,
) -> EpisodeResult:
    """Parse every command of ``text`` and hold each in turn in one episode (``config``: the
    default ``RunConfig()`` when None).

    Raises:
        nlp.ParseError: as :func:`parse_sequence`.
        ValueError, FileNotFoundError: as ``pipeline.run_commands``.
    """
    from nlswarm_mj.app.pipeline import RunConfig, run_commands

    config = RunConfig() if config is None else config
    commands = parse_sequence(text, config.parser)
    return run_commands(text, commands, config, checkpoints, train_missing=train_missing,
                        frame_sink=frame_sink)  # fmt: skip
