"""Property tests: any text gives a Command or a ParseError, nothing else.

How fast it parses is measured in ``bench/bench_parser.py``, not asserted here.
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import nlp
from nlp.lexicon import DEPICTION_VERBS, LEXICON, MEDIA_NOUNS, Kind
from tasks.command import Command

_VOCABULARY = sorted(LEXICON) + ["agent", "3", "#", "-2", "2.5", "1e9", "of", "12", "999", "1000"]

_FORMATION_KINDS = (Kind.SHAPE, Kind.UNKNOWN_SHAPE, Kind.SHAPE_NOUN, Kind.AROUND, Kind.SIDED,
                    Kind.CORNER_WORD)
"""Kinds whose words name or describe a shape ("circle", "sides", "surround" → circle)."""

_EVERYDAY = (
    "erase", "list", "copy", "delete", "open", "save", "print", "folder", "document", "email",
    "send", "read", "write", "today", "meal", "weather", "music", "song", "dinner", "cook",
    "forward", "backward", "faster", "slower", "battery", "charge", "report", "status",
    "camera", "photo", "picture", "restart", "shutdown", "update", "install", "password",
    "login", "account", "window", "door", "kitchen", "coffee", "tea", "hello", "why", "crash",
    # a dictation's homophones and terse abbreviations: slot words only where a slot is
    "won", "ate", "too", "fore", "rite", "wright", "ctr", "rt", "agt", "btm", "nw", "se", "e",
)
"""Everyday words of other tasks (files, devices, talk, dictation, chat): none is a formation
word."""

_NON_FORMATION = sorted(
    {w for w, e in LEXICON.items() if e.kind not in _FORMATION_KINDS} | set(_EVERYDAY)
) + ["agent", "3", "#", "12", "0", "999"]


@pytest.fixture(autouse=True, scope="module")
def _built_item_memories() -> None:
    """Build the lazily cached item memories once, so no example pays for it."""
    nlp.parse("form a circle around agent 1")


def _parse_outcome(text: str) -> Command | nlp.ParseError:
    try:
        return nlp.parse(text)
    except nlp.ParseError as error:
        return error


@settings(max_examples=300)
@given(st.text(max_size=200))
def test_random_text_gives_a_command_or_a_parse_error(text: str) -> None:
    outcome = _parse_outcome(text)
    assert isinstance(outcome, (Command, nlp.ParseError))
    if isinstance(outcome, nlp.ParseError):
        assert str(outcome)


@settings(max_examples=400)
@given(st.lists(st.sampled_from(_VOCABULARY), max_size=12).map(" ".join))
def test_sequences_of_vocabulary_words_give_a_command_or_a_parse_error(text: str) -> None:
    outcome = _parse_outcome(text)
    assert isinstance(outcome, (Command, nlp.ParseError))
    if isinstance(outcome, Command):
        # a Command's values are always the schema's own (Command validates them)
        assert Command.from_dict(outcome.as_dict()) == outcome


@settings(max_examples=200)
@given(st.text(alphabet="abcdefghijklmnopqrstuvwxyz #-.,0123456789", max_size=80))
def test_letter_and_digit_soup_gives_a_command_or_a_parse_error(text: str) -> None:
    assert isinstance(_parse_outcome(text), (Command, nlp.ParseError))


@settings(max_examples=100)
@given(st.text(min_size=1001, max_size=1500))
def test_overlong_text_is_refused(text: str) -> None:
    assert isinstance(_parse_outcome(text), nlp.ParseError)


@settings(max_examples=400)
@given(st.lists(st.sampled_from(_NON_FORMATION), min_size=1, max_size=10).map(" ".join))
def test_no_sentence_without_a_formation_word_gives_a_command(text: str) -> None:
    # verbs, places, agents, numbers, fillers and other tasks' words, but no shape named or
    # described: a fuzzy match must never complete it into a formation
    assert isinstance(_parse_outcome(text), nlp.ParseError)


@settings(max_examples=200)
@given(st.lists(st.sampled_from(_EVERYDAY + ("all", "the", "every", "file", "files", "agent",
                                             "3", "please", "now")),
                min_size=1, max_size=8).map(" ".join))
def test_everyday_requests_give_a_command_or_a_parse_error(text: str) -> None:
    # "erase all the files", "copy every file": an everyday noun is no formation intent
    assert isinstance(_parse_outcome(text), nlp.ParseError)


_COMMANDS = ("form a circle around agent 1", "a square at the top left", "make a star",
             "draw a hexagon below robot 3", "line up at the bottom")


@settings(max_examples=200)
@given(st.sampled_from(_COMMANDS), st.sampled_from(sorted(MEDIA_NOUNS)),
       st.sampled_from(("on the", "of the", "in a", "with the", "like the")))
def test_a_shape_on_another_medium_is_never_a_command(command: str, medium: str,
                                                     link: str) -> None:
    # "draw a circle on the whiteboard", "a picture of a star": the robots are not asked
    assert isinstance(_parse_outcome(f"{command} {link} {medium}"), nlp.ParseError)


@settings(max_examples=100)
@given(st.sampled_from(sorted(DEPICTION_VERBS)), st.sampled_from(_COMMANDS))
def test_a_depicted_shape_is_never_a_command(verb: str, command: str) -> None:
    # "print the word circle", "paint a star at the top": a shape put on something else
    assert isinstance(_parse_outcome(f"{verb} {command.split(' ', 1)[1]}"), nlp.ParseError)


@given(st.sampled_from(["form a circle around agent 1", "a square at the top left"]))
def test_parsing_is_deterministic(text: str) -> None:
    assert nlp.parse(text) == nlp.parse(text)
