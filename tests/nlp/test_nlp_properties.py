"""Property tests: any text gives a Command or a ParseError, nothing else.

How fast it parses is measured in ``bench/bench_parser.py``, not asserted here.
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import nlp
from nlp.lexicon import LEXICON
from tasks.command import Command

_VOCABULARY = sorted(LEXICON) + ["agent", "3", "#", "-2", "2.5", "1e9", "of", "12", "999", "1000"]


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


@given(st.sampled_from(["form a circle around agent 1", "a square at the top left"]))
def test_parsing_is_deterministic(text: str) -> None:
    assert nlp.parse(text) == nlp.parse(text)
