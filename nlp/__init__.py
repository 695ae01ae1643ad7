"""nlp: text → Command, the first stage of the pipeline.

``parse(text, backend="hdc")`` returns a :class:`tasks.command.Command`; text that is not a
formation command raises :class:`ParseError` (a ``ValueError``) saying what is missing and,
where it can, what was probably meant. Backends:

* ``"hdc"`` (default): the embedded hyperdimensional-computing parser of
  :mod:`nlp.hdc_parser`, numpy only, no model download.
* ``"llm"``: a local causal language model through transformers (:mod:`nlp.llm_parser`),
  with decoding constrained to the schema's values.

Both return ``json.dumps(parse(text).as_dict())``-ready Commands.
"""

from __future__ import annotations

from nlp.errors import ParseError
from nlp.hdc_parser import parse_hdc
from tasks.command import Command

BACKENDS: tuple[str, ...] = ("hdc", "llm")
"""The parser backends ``parse`` accepts."""
DEFAULT_BACKEND: str = "hdc"
"""The embedded parser: no download, a millisecond a command."""


def parse(text: str, backend: str = DEFAULT_BACKEND) -> Command:
    """Parse one formation command.

    Args:
        text: what the user typed, e.g. "form a circle around agent 1".
        backend: one of :data:`BACKENDS`.

    Returns:
        The Command, e.g. ``Command("circle", "around", "agent 1")``.

    Raises:
        ParseError: the text is not a formation command (the message says why).
        ValueError: an unknown backend.
    """
    if backend == "hdc":
        return parse_hdc(text)
    if backend == "llm":
        from nlp.llm_parser import parse_llm

        return parse_llm(text)
    raise ValueError(f"unknown parser backend {backend!r}; allowed: {', '.join(BACKENDS)}")


__all__ = ["BACKENDS", "Command", "ParseError", "parse"]
