"""Golden tests of the embedded parser: text → Command, and text → refusal with a clear message."""

from __future__ import annotations

import json

import pytest

import nlp
from tasks.command import Command

GOLDEN: list[tuple[str, tuple[str, str, str]]] = [
    # the schema's own examples (docs/architecture.md)
    ("form a circle around agent 1", ("circle", "around", "agent 1")),
    ("surround agent 4", ("circle", "around", "agent 4")),
    ("encircle robot #1", ("circle", "around", "agent 1")),
    ("put agent 1 in the middle of a triangle", ("triangle", "around", "agent 1")),
    ("form a square in the center", ("square", "at", "center")),
    ("form a line at the top left corner", ("line", "at", "top_left")),
    ("make a star on the left side", ("star", "at", "left")),
    ("form a hexagon north of agent 2", ("hexagon", "above", "agent 2")),
    ("a diamond west of bot one", ("diamond", "left_of", "agent 1")),
    ("form a pentagon underneath the first unit", ("pentagon", "below", "agent 1")),
    ("triangle around bot #2", ("triangle", "around", "agent 2")),
    ("form a circle", ("circle", "at", "center")),
    # typos, case, punctuation, filler
    ("form a cirlce around agnet 3", ("circle", "around", "agent 3")),
    ("FORM A SQAURE AROUND AGENT 5!!!", ("square", "around", "agent 5")),
    ("Please, could you kindly make a trinagle to the rigth of robot 2?",
     ("triangle", "right_of", "agent 2")),
    ("hexgon in the top lfet cornr", ("hexagon", "at", "top_left")),
    ("pentgon udner agent 2", ("pentagon", "below", "agent 2")),
    ("make a sircle around robot 4", ("circle", "around", "agent 4")),
    ("trianlge abov agnet 2", ("triangle", "above", "agent 2")),
    # paraphrases
    ("make a ring around bot 2", ("circle", "around", "agent 2")),
    ("box formation at the upper right", ("square", "at", "top_right")),
    ("everyone line up to the left of the third robot", ("line", "left_of", "agent 3")),
    ("gather round agent 3", ("circle", "around", "agent 3")),
    ("gather around agent 3", ("circle", "around", "agent 3")),
    ("line up in a square around agent 2", ("square", "around", "agent 2")),
    ("a hexagon on top of robot number seven", ("hexagon", "above", "agent 7")),
    ("form a triangle in the middle of the arena", ("triangle", "at", "center")),
    ("star shape on the left-hand side of the field", ("star", "at", "left")),
    ("diamond to the right of center", ("diamond", "right_of", "center")),
    ("circle around the top right corner", ("circle", "around", "top_right")),
    ("form a square to the left of the arena", ("square", "at", "left")),
    ("make a five-pointed star at the bottom", ("star", "at", "bottom")),
    ("five sided shape around bot twenty one", ("pentagon", "around", "agent 21")),
    ("a square with agent 6 in the centre", ("square", "around", "agent 6")),
    ("flank drone 8 with a line", ("line", "around", "agent 8")),
    ("line up right now", ("line", "at", "center")),
    ("arrange yourselves in a rhombus in the south-east", ("diamond", "at", "bottom_right")),
    ("form a column east of unit no. 4", ("line", "right_of", "agent 4")),
    # numbers as digits, words, ordinals
    ("square underneath agent zero", ("square", "below", "agent 0")),
    ("Please, could you form a nice ring around the 2nd drone?", ("circle", "around", "agent 2")),
    ("circle around agent sevn", ("circle", "around", "agent 7")),
    ("form a star around the thrid robot", ("star", "around", "agent 3")),
    ("circle agent 12", ("circle", "around", "agent 12")),
    ("hexagon around robot one hundred and five", ("hexagon", "around", "agent 105")),
    ("form a circle around agent3", ("circle", "around", "agent 3")),
    ("surround the tenth bot with a pentagon", ("pentagon", "around", "agent 10")),
    ("form a sqaure around the forth agent", ("square", "around", "agent 4")),
    # sizes, spacings and decorations are not slots: they must not disturb the slots
    ("form a circle of radius 3", ("circle", "at", "center")),
    ("create a pentagon around agent 5 with 2 m spacing", ("pentagon", "around", "agent 5")),
    ("make a triangle pointing up at the center", ("triangle", "at", "center")),
    ("square in the bottom-most left corner", ("square", "at", "bottom_left")),
    ("form a line in the left half of the arena", ("line", "at", "left")),
    # defaults: "line up" names a line unless another shape is named; "around" alone a circle
    ("line up around agent 6", ("line", "around", "agent 6")),
    ("orbit agent 3", ("circle", "around", "agent 3")),
    ("make a circle about agent 2", ("circle", "around", "agent 2")),
    ("make a line a bit to the right of robot 2", ("line", "right_of", "agent 2")),
]

REFUSALS: list[tuple[str, str]] = [
    ("", "empty"),
    ("    ", "empty"),
    ("asdfgh qwerty", "no shape"),
    ("the cat sat on the mat", "no shape"),
    ("form a dodecahedron", "unknown shape 'dodecahedron'"),
    ("form a rectangle around agent 2", "did you mean 'square'"),
    ("form a sqr", "did you mean 'square'"),
    ("around agent", "missing agent number"),
    ("form a circle around the robot", "missing agent number"),
    ("form a circle around agent -2", "'-2' is not a whole number"),
    ("form a circle around agent 2.5", "'2.5' is not a whole number"),
    ("form a circle around agent 1e9", "'1e9' is not a whole number"),
    ("form a circle around agent 5000", "larger than 999"),
    ("form a circle around agent one million", "'million'"),
    ("form a circle around the last robot", "names no agent number"),
    ("surround 4", "did you mean 'agent 4'"),
    ("form a circle or a square", "two different shapes"),
    ("form a circle around agent 1 and agent 2", "two different objects"),
    ("what is a circle?", "question"),
    ("don't form a circle", "negates"),
    ("form a circle in the top corner", "which corner"),
    ("form a hexagon above", "of what"),
    ("form a star behind agent 3", "behind"),
    ("form a line between agent 1 and agent 2", "between"),
    ("form a square northwest of agent 2", "diagonal"),
    ("form a circle around agent three and a half", "not a whole agent number"),
    ("form a circle around agent 3/4", "unclear"),
    ("circle around agent minus 2", "'minus'"),
    ("good morning", "no shape"),
    ("form a satr around agent 8", "did you mean 'star'"),
    ("circle around bto 7", "did you mean 'agent 7'"),
    ("form a line to the left of", "of' what"),
    ("form a circle around me", "around' what"),
    ("form a circle around robot 1 and 2", "two agent numbers"),
]


@pytest.mark.parametrize(("text", "expected"), GOLDEN)
def test_golden_command(text: str, expected: tuple[str, str, str]) -> None:
    assert nlp.parse(text) == Command(*expected)


@pytest.mark.parametrize(("text", "message"), REFUSALS)
def test_golden_refusal(text: str, message: str) -> None:
    with pytest.raises(nlp.ParseError) as info:
        nlp.parse(text)
    assert message in str(info.value)


def test_parse_error_is_a_value_error() -> None:
    assert issubclass(nlp.ParseError, ValueError)


def test_command_serialises_to_the_schema_json() -> None:
    command = nlp.parse("form a circle around agent 1")
    assert json.loads(json.dumps(command.as_dict())) == {
        "shape": "circle", "preposition": "around", "object": "agent 1",
    }


def test_unknown_backend_is_refused_with_the_allowed_ones() -> None:
    with pytest.raises(ValueError, match="allowed: hdc, llm"):
        nlp.parse("form a circle", backend="gpt")


def test_non_text_input_is_a_parse_error() -> None:
    with pytest.raises(nlp.ParseError, match="must be text"):
        nlp.parse(42)  # type: ignore[arg-type]
