"""Text → tokens: lower-case words, whole numbers, ordinals like "3rd", and malformed numbers.

Numbers are recognised here, before any similarity lookup, because a digit typo is a different
number: "agent 3" and "agent 8" must never be "similar". Malformed numbers ("-2", "2.5",
"1e9", "3a") are kept as one token so that the parser can refuse them by name. Each token
also carries the index of its clause (punctuation , ; : . ! ? separates clauses), because a
word's role often ends at a comma: "Right, to the left of agent 8" is no place "right left".
"""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass
from enum import Enum

MAX_TEXT_LENGTH = 1000
"""Longer input is refused: no formation command needs it, and it bounds the parser's time."""


class TokenType(Enum):
    """What a token looks like on the surface."""

    WORD = "word"
    INTEGER = "integer"  # value: int
    ORDINAL = "ordinal"  # "3rd": value int
    MALFORMED_NUMBER = "malformed_number"  # "-2", "2.5", "1e9": not a whole number >= 0
    HASH = "hash"  # "#", as in "robot #2"


@dataclass(frozen=True)
class Token:
    """One token: its text as written (lower-cased), its type and its integer value if any."""

    text: str
    type: TokenType
    value: int | None = None
    clause: int = 0  # how many clause breaks (, ; : . ! ?) come before it


_TOKEN = re.compile(
    r"(?P<malformed>(?<![a-z0-9])-\d+(?:[.,]\d+)*|\d+(?:\.\d+)+|\d+(?:,\d+)*,\d{1,2}(?!\d)"
    r"|\d+[a-z][a-z0-9]*)"
    r"|(?P<integer>\d{1,3}(?:,\d{3})+(?!\d)|\d+)"
    r"|(?P<word>[a-z]+)"
    r"|(?P<hash>\#)"
)
_ORDINAL_SUFFIX = re.compile(r"(\d+)(st|nd|rd|th)")
_APOSTROPHE_S = re.compile(r"['’]s\b")
_APOSTROPHES = re.compile(r"['’`]")
_CLAUSE_BREAK = re.compile(r"[,;:!?]|\.(?!\s*\d)|--|(?<=\s)-(?=\s)")
"""Clause breaks; a full stop before a number is an abbreviation ("unit no. 4"), not one; a
hyphen between spaces is a dash ("robot 7 looks lonely - surround it")."""


def normalize(text: str) -> str:
    """Lower-case, strip accents, unify dashes, drop possessive "'s" and other apostrophes."""
    if not text.isascii():  # accents and other dashes; plain ASCII has none
        text = unicodedata.normalize("NFKD", text)
        text = "".join(ch for ch in text if not unicodedata.combining(ch))
    text = text.lower().replace("\u2212", "-").replace("\u2013", "-").replace("\u2014", "-")
    text = _APOSTROPHE_S.sub("", text)
    return _APOSTROPHES.sub("", text)


def tokenize(text: str) -> list[Token]:
    """Split normalised text into tokens; punctuation other than '#' separates and is dropped."""
    tokens: list[Token] = []
    normal = normalize(text)
    breaks = [found.start() for found in _CLAUSE_BREAK.finditer(normal)]
    clause, end, b = 0, 0, 0
    for match in _TOKEN.finditer(normal):
        # breaks between the last token and this one make one new clause, as before
        while b < len(breaks) and breaks[b] < end:
            b += 1
        if tokens and b < len(breaks) and breaks[b] < match.start():
            clause += 1
        end = match.end()
        kind = match.lastgroup
        raw = match.group()
        if kind == "malformed":
            ordinal = _ORDINAL_SUFFIX.fullmatch(raw)
            if ordinal:
                tokens.append(Token(raw, TokenType.ORDINAL, int(ordinal.group(1)), clause))
            else:
                tokens.append(Token(raw, TokenType.MALFORMED_NUMBER, clause=clause))
        elif kind == "integer":
            tokens.append(Token(raw, TokenType.INTEGER, int(raw.replace(",", "")), clause))
        elif kind == "word":
            tokens.append(Token(raw, TokenType.WORD, clause=clause))
        else:
            tokens.append(Token(raw, TokenType.HASH, clause=clause))
    return tokens
