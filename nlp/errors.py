"""The one error the parser raises for text that is not a formation command."""

from __future__ import annotations


class ParseError(ValueError):
    """The text is not a command of the schema (docs/architecture.md, "The command schema").

    The message says what was missing or wrong and, where the parser can tell, what was
    probably meant ("did you mean 'circle'?"); the CLI prints it as one line.
    """
