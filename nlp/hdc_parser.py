"""The embedded parser ("hdc"): text → Command with hyperdimensional computing, numpy only.

Three stages, top to bottom:

1. **Words → concepts.** Each word is read through the character n-gram item memory of
   :mod:`nlp.word_memory` (typo-robust: "cirlce" → circle, "agnet" → agent); numbers are read
   exactly by :mod:`nlp.tokens`; stop-words drop out.
2. **Concepts → cues.** A few structural rules over the concept sequence find agent references
   ("robot #2", "the third unit"), place phrases ("top left corner", "the middle of the arena"),
   and relations ("north of", "on top of", "surround", "in the middle of a triangle").
3. **Cues → Command.** Every cue is bound to its role and bundled, with its weight, into one
   command hypervector (:mod:`nlp.command_vectors`); each slot is read back by unbinding and
   cleanup. A tie between two fillers of one slot is refused, never guessed.

Defaults where the schema is silent: no place → ``at center``; an agent and no relation →
``around`` it ("a square with agent 2 in the middle", "circle agent 3"); a relation of
"around" and no shape → circle ("gather round agent 3"); "line up" and no other shape → line;
"left of the arena" is the place ``left`` (the arena is not an object); a side of a place is
literal ("left of center" → left_of center).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from nlp.command_vectors import MAX_AGENT_NUMBER, command_space
from nlp.errors import ParseError
from nlp.lexicon import CORNER_OF, LEXICON, SIDE_TO_RELATION, SIDED_SHAPES, Kind
from nlp.tokens import MAX_TEXT_LENGTH, TokenType, tokenize
from nlp.word_memory import (
    CONTEXT_THRESHOLD,
    SHAPE_THRESHOLD,
    SHORT_SHAPE_THRESHOLD,
    SUGGEST_THRESHOLD,
    nearest_of_kinds,
    read_word,
)
from tasks.command import SHAPES, Command

EXPLICIT = 2.0
"""Weight of a cue the user said outright ("square", "left of")."""

IMPLIED = 1.0
"""Weight of a cue a verb implies ("line up" → line)."""

DEFAULT = 0.5
"""Weight of a default ("around" → circle, an agent alone → around, nothing → center)."""

_DETERMINERS = frozenset({"each", "every", "any", "all", "other", "both", "whole", "entire"})
"""Before a singular agent noun these make it the swarm ("each robot"), not one agent."""

_NOT_RIGHT = frozenset({
    "now", "away", "here", "there", "then", "immediately", "next", "in", "at", "on", "by",
    "into", "onto", "beside", "inside", "within", "where",
})
"""After "right" these make it an intensifier ("right now", "right above"), not a side."""


@dataclass
class _Item:
    """One concept in the sentence: a lexicon kind (or a pseudo-kind), a value, the words."""

    kind: Kind | str
    value: object
    text: str
    similarity: float = 1.0  # how closely the word matched its lexicon word (1: exactly)
    position: int = -1  # index of the (last) token it came from


@dataclass
class _Cues:
    """What stage 2 found, before it is bundled into the command vector."""

    shapes: list[tuple[str, float, str]] = field(default_factory=list)  # (shape, weight, word)
    relations: list[tuple[str, float, str]] = field(default_factory=list)  # (preposition, w, words)
    # (place or agent number K, weight, words)
    objects: list[tuple[str | int, float, str]] = field(default_factory=list)


def _quote(text: str) -> str:
    return repr(text if len(text) <= 80 else text[:77] + "...")


def _concepts(text: str) -> list[_Item]:
    """Stage 1: the sentence as concept items (unknown words kept as "unknown" items)."""
    tokens = tokenize(text)
    items: list[_Item] = []
    for i, token in enumerate(tokens):
        if token.type is TokenType.INTEGER:
            items.append(_Item("integer", token.value, token.text, position=i))
        elif token.type is TokenType.ORDINAL:
            items.append(_Item(Kind.ORDINAL, token.value, token.text, position=i))
        elif token.type is TokenType.MALFORMED_NUMBER:
            items.append(_Item("malformed", None, token.text, position=i))
        elif token.type is TokenType.HASH:
            items.append(_Item(Kind.NUMBER_MARK, None, token.text, position=i))
        else:
            reading = read_word(token.text)
            if reading.entry is None:
                items.append(_Item("unknown", None, token.text, position=i))
                continue
            kind = reading.entry.kind
            nxt = tokens[i + 1].text if i + 1 < len(tokens) else ""
            if kind is Kind.SIDE and reading.entry.word == "right" and (
                nxt in _NOT_RIGHT or (nxt and _is_relation_word(nxt))
            ):
                continue  # "right now", "right above agent 2"
            if kind is Kind.QUESTION and items:
                continue  # only a sentence-opening wh-word makes a question
            if kind not in (Kind.FILLER, Kind.NEAR_MISS):
                items.append(
                    _Item(kind, reading.entry.value, token.text, reading.similarity, i)
                )
    return items


def _is_relation_word(word: str) -> bool:
    entry = read_word(word).entry
    return entry is not None and entry.kind in (Kind.RELATION, Kind.AROUND)


_NUMBERISH = ("integer", Kind.CARDINAL, Kind.NUMBER_MARK, "malformed")
"""What can follow an agent noun: "agent 3", "robot three", "bot #3", "agent -1"."""
_SLOT_WORDS = (Kind.SIDE, Kind.CORNER, Kind.CORNER_WORD, Kind.CENTER, Kind.RELATION, Kind.AROUND)
_PLACE_CONTEXT = (*_SLOT_WORDS, Kind.PLACE_NOUN, Kind.AT)
_CONTEXT_ONLY = (Kind.PLACE_NOUN, Kind.AT)
_SHAPE_KINDS = frozenset({Kind.SHAPE, Kind.UNKNOWN_SHAPE})


def _context_kinds(prev: Kind | str | None, nxt: Kind | str | None) -> frozenset:
    """The kinds a word can be, given the concepts next to it (a slot's own vocabulary)."""
    if nxt in _NUMBERISH:
        return frozenset({Kind.AGENT})  # "agnet 3"
    if prev is Kind.AGENT:
        return frozenset({Kind.CARDINAL, Kind.ORDINAL})  # "agent sevn"
    if nxt is Kind.AGENT:
        return frozenset({Kind.ORDINAL, *_SLOT_WORDS})  # "the thrid robot", "abov agent 2"
    if nxt is Kind.OF or nxt in _PLACE_CONTEXT or prev in _PLACE_CONTEXT:
        return frozenset(_SLOT_WORDS)  # "rigth of", "top lfet corner", "on the rigth"
    if prev is Kind.ORDINAL:
        return frozenset({Kind.AGENT})  # "the second robto"
    return frozenset()


def _read_in_context(items: list[_Item]) -> tuple[list[_Item], list[str]]:
    """Read unknown words against the small vocabulary their place in the sentence allows.

    "agnet 3" → agent (only an agent noun precedes a number), "rigth of" → right, "top lfet
    corner" → left, "agent sevn" → seven, and with no shape word at all the unknown word most
    like a shape ("form a sircle"). A word read only fuzzily as something that does not fit
    before a number ("rboot 2" read as "root") is re-read as an agent noun.

    Returns:
        The items (context-only kinds removed) and the words that stayed unknown.
    """
    has_shape = any(it.kind in _SHAPE_KINDS for it in items)
    items = list(items)
    shape_candidate: tuple[float, int, str] | None = None
    # right to left, so that "abov agnet 2" first reads "agnet" (before a number), then "abov"
    for i in range(len(items) - 1, -1, -1):
        item = items[i]
        prev = items[i - 1].kind if i > 0 else None
        nxt = items[i + 1].kind if i + 1 < len(items) else None
        misfit = (
            item.kind != "unknown" and item.similarity < 1.0 and nxt in _NUMBERISH
            and item.kind not in (Kind.AGENT, Kind.NUMBER_MARK, Kind.CARDINAL, Kind.ORDINAL)
        )
        if item.kind != "unknown" and not misfit:
            continue
        kinds = _context_kinds(prev, nxt)
        if kinds and len(item.text) >= 3:
            word, sim = nearest_of_kinds(item.text, kinds)
            if word is not None and sim >= CONTEXT_THRESHOLD:
                entry = LEXICON[word]
                items[i] = _Item(entry.kind, entry.value, item.text, sim, item.position)
                continue
        if misfit:
            continue
        if not has_shape and len(item.text) >= 3:
            word, sim = nearest_of_kinds(item.text, _SHAPE_KINDS)
            needed = SHORT_SHAPE_THRESHOLD if len(item.text) == 3 else SHAPE_THRESHOLD
            if word is not None and sim >= needed and (
                shape_candidate is None or sim > shape_candidate[0]
            ):
                shape_candidate = (sim, i, word)
    if shape_candidate is not None:
        sim, index, word = shape_candidate
        entry = LEXICON[word]
        items[index] = _Item(entry.kind, entry.value, items[index].text, sim, items[index].position)
    unknown = [it.text for it in items if it.kind == "unknown"]
    kept = [
        it for i, it in enumerate(items)
        # an unknown word before a number stays, so the number is not read as the object of
        # the word before it ("a circle of radius 3" is not "of 3")
        if it.kind not in _CONTEXT_ONLY and (
            it.kind != "unknown" or (
                i + 1 < len(items) and items[i + 1].kind == "integer"
                and not (i > 0 and items[i - 1].kind in (Kind.AGENT, Kind.NUMBER_MARK))
            )
        )
    ]
    return kept, unknown


def _merge_numbers(items: list[_Item]) -> list[_Item]:
    """Join number words into one number: "twenty one" → 21, "one hundred and five" → 105."""
    out: list[_Item] = []
    i = 0
    while i < len(items):
        item = items[i]
        if item.kind not in (Kind.CARDINAL, Kind.ORDINAL, Kind.SCALE):
            out.append(item)
            i += 1
            continue
        value, words, ordinal = 0, [], False
        current = 0
        while i < len(items) and items[i].kind in (Kind.CARDINAL, Kind.ORDINAL, Kind.SCALE):
            part = items[i]
            if ordinal:
                break  # nothing follows an ordinal ("third one" is two items)
            if part.kind is Kind.SCALE:
                current = max(current, 1) * int(part.value)
                value += current
                current = 0
            else:
                v = int(part.value)
                joins = (current == 0) or (current % 10 == 0 and current >= 20 and v < 10)
                if not joins:
                    break  # "three four": two numbers
                current += v
            ordinal = part.kind is Kind.ORDINAL
            words.append(part.text)
            i += 1
        value += current
        out.append(_Item(Kind.ORDINAL if ordinal else "integer", value, " ".join(words),
                         position=items[i - 1].position))
    return out


def _number_problem(item: _Item) -> str | None:
    """Why a number item cannot be an agent number, or None if it can."""
    if item.kind == "malformed":
        return f"{item.text!r} is not a whole number of 0 or more"
    if item.kind in (Kind.TOO_BIG, Kind.FRACTION):
        return f"{item.text!r} does not give a whole agent number in 0..{MAX_AGENT_NUMBER}"
    if isinstance(item.value, int) and item.value > MAX_AGENT_NUMBER:
        return f"agent number {item.value} is larger than {MAX_AGENT_NUMBER}"
    return None


def _is_number(item: _Item) -> bool:
    return item.kind in ("integer", Kind.ORDINAL)


_LIST_WORDS = frozenset({"and", "or", "to", "through", "plus", "nor"})
"""Between two numbers these make a list or a range: "robot 1 and 2" names two agents."""


def _agent_references(items: list[_Item], text: str, words: list[str]) -> list[_Item]:
    """Replace agent phrases by ``ref`` items: "robot #2", "agent number three", "the 3rd bot"."""
    weird = (Kind.TOO_BIG, Kind.FRACTION, "malformed")
    out: list[_Item] = []
    i = 0
    while i < len(items):
        item = items[i]
        prev = out[-1] if out else None
        if item.kind is Kind.AGENT:
            if prev is not None and prev.text in _DETERMINERS:
                i += 1  # "each robot": the swarm, not one agent
                continue
            if prev is not None and prev.kind is Kind.ORDINAL:
                out.pop()
                problem = _number_problem(prev)
                if problem:
                    raise ParseError(f"{problem} (in {_quote(text)})")
                out.append(_Item("ref", prev.value, f"{prev.text} {item.text}",
                                 position=item.position))
                i += 1
                continue
            if prev is not None and prev.kind is Kind.LAST:
                raise ParseError(
                    f"'{prev.text} {item.text}' names no agent number; say e.g. 'agent 3' "
                    f"(in {_quote(text)})"
                )
            j = i + 1
            while j < len(items) and items[j].kind is Kind.NUMBER_MARK:
                j += 1
            if j < len(items) and items[j].kind in weird:
                problem = _number_problem(items[j])
                raise ParseError(f"{problem} (in {_quote(text)})")
            if j < len(items) and _is_number(items[j]):
                number = items[j]
                follows = j + 1 < len(items) and items[j + 1].position == number.position + 1
                if follows and items[j + 1].kind in weird + ("integer",):
                    raise ParseError(
                        f"the agent number after {item.text!r} is unclear: "
                        f"{number.text!r} then {items[j + 1].text!r} (in {_quote(text)})"
                    )
                problem = _number_problem(number)
                if problem:
                    raise ParseError(f"{problem} (in {_quote(text)})")
                after = items[j + 1] if j + 1 < len(items) else None
                if (after is not None and after.kind == "integer"
                        and after.position == number.position + 2
                        and words[number.position + 1] in _LIST_WORDS):
                    raise ParseError(
                        f"two agent numbers, {number.text} and {after.text}: name one agent "
                        f"(in {_quote(text)})"
                    )
                fraction = next((it for it in items[j + 1:j + 3] if it.kind is Kind.FRACTION
                                 and it.position <= number.position + 3), None)
                if fraction is not None:  # "agent three and a half", "agent 3 point 5"
                    raise ParseError(
                        f"'{number.text} ... {fraction.text}' is not a whole agent number "
                        f"(in {_quote(text)})"
                    )
                out.append(_Item("ref", number.value, f"{item.text} {number.text}",
                                 position=number.position))
                i = j + 1
                continue
            raise ParseError(
                f"missing agent number: {item.text!r} needs a number, e.g. '{item.text} 1' "
                f"(in {_quote(text)})"
            )
        if item.kind is Kind.NUMBER_MARK and i + 1 < len(items) and _is_number(items[i + 1]):
            number = items[i + 1]
            problem = _number_problem(number)
            if problem:
                raise ParseError(f"{problem} (in {_quote(text)})")
            out.append(_Item("ref", number.value, f"{item.text} {number.text}",
                             position=number.position))
            i += 2
            continue
        out.append(item)
        i += 1
    return out


_PLACE_KINDS = (Kind.SIDE, Kind.CORNER, Kind.CORNER_WORD, Kind.CENTER)


def _place_of_run(run: list[_Item], text: str) -> str:
    """The place a run of place words names: "upper right corner" → top_right."""
    words = " ".join(it.text for it in run)
    corners = {it.value for it in run if it.kind is Kind.CORNER}
    sides = {it.value for it in run if it.kind is Kind.SIDE}
    vertical = sides & {"top", "bottom"}
    horizontal = sides & {"left", "right"}
    if len(corners) > 1 or len(vertical) > 1 or len(horizontal) > 1:
        raise ParseError(f"{words!r} names two different places (in {_quote(text)})")
    if corners:
        if sides and CORNER_OF.get(frozenset(sides)) not in (None, *corners):
            raise ParseError(f"{words!r} names two different places (in {_quote(text)})")
        return corners.pop()
    if vertical and horizontal:
        return CORNER_OF[frozenset(vertical | horizontal)]
    if any(it.kind is Kind.CORNER_WORD for it in run):
        raise ParseError(
            f"which corner? {words!r} does not say; say e.g. 'top left corner' "
            f"(in {_quote(text)})"
        )
    if sides:
        return sides.pop()
    return "center"


def _group_places(items: list[_Item], text: str) -> list[_Item]:
    """Replace each run of place words by one ``place`` item (value: its place and the run)."""
    out: list[_Item] = []
    i = 0
    while i < len(items):
        if items[i].kind in _PLACE_KINDS:
            j = i
            while j < len(items) and items[j].kind in _PLACE_KINDS:
                j += 1
            run = items[i:j]
            has_side = any(it.kind in (Kind.SIDE, Kind.CORNER) for it in run)
            out.append(_Item("place", (_place_of_run(run, text), has_side, len(run)),
                             " ".join(it.text for it in run), position=run[-1].position))
            i = j
        else:
            out.append(items[i])
            i += 1
    return out


def _cues(items: list[_Item], text: str) -> _Cues:
    """Stage 2: shapes, relations and objects, with the weight of their evidence."""
    cues = _Cues()
    has_agent = any(it.kind == "ref" for it in items)

    def next_object(start: int) -> int | None:
        j = start
        while j < len(items) and items[j].kind is Kind.OF:
            j += 1
        if j < len(items) and items[j].kind in ("ref", "place"):
            return j
        return None

    for i, item in enumerate(items):
        kind = item.kind
        if kind is Kind.SHAPE:
            verb = (
                item.value == "line" and i + 1 < len(items) and items[i + 1].kind is Kind.UP
                and items[i + 1].position == item.position + 1
            )
            weight = IMPLIED if verb else EXPLICIT
            cues.shapes.append((str(item.value), weight, item.text))
        elif kind is Kind.UNKNOWN_SHAPE:
            raise ParseError(
                f"unknown shape {item.text!r}; did you mean {item.value!r}? "
                f"Allowed: {', '.join(SHAPES)}"
            )
        elif kind is Kind.AROUND:
            cues.relations.append(("around", EXPLICIT, item.text))
            cues.shapes.append(("circle", DEFAULT, item.text))
        elif kind is Kind.RELATION:
            target = next_object(i + 1)
            if target is None:
                raise ParseError(
                    f"{item.text!r} of what? Name an agent or a place, e.g. "
                    f"'{item.text} agent 2' (in {_quote(text)})"
                )
            cues.relations.append((str(item.value), EXPLICIT, item.text))
        elif kind == "place":
            place, has_side, _ = item.value
            of_next = i + 1 < len(items) and items[i + 1].kind is Kind.OF
            target = next_object(i + 1)
            if has_side and of_next and i + 2 >= len(items):
                raise ParseError(
                    f"'{item.text} of' what? Name an agent or a place, e.g. "
                    f"'{item.text} of agent 2' (in {_quote(text)})"
                )
            if has_side and target is not None and (of_next or items[target].kind == "ref"):
                if place not in SIDE_TO_RELATION:
                    raise ParseError(
                        f"diagonal relations like {item.text!r} are not supported; say left of, "
                        f"right of, above or below (in {_quote(text)})"
                    )
                cues.relations.append((SIDE_TO_RELATION[place], EXPLICIT, f"{item.text} of"))
                continue  # the object is read when the scan reaches it
            if not has_side:
                # the middle: of a shape or next to an agent, "agent K is in the middle"
                if has_agent and not (target is not None and items[target].kind == "place"):
                    cues.relations.append(("around", EXPLICIT, item.text))
                    continue
                if target is not None and items[target].kind == "place" and of_next:
                    continue  # "the middle of the top edge": the inner place decides
            cues.objects.append((place, EXPLICIT, item.text))
        elif kind is Kind.INSIDE:
            if has_agent:
                cues.relations.append(("around", EXPLICIT, item.text))
        elif kind == "ref":
            cues.objects.append((int(item.value), EXPLICIT, item.text))
        elif kind is Kind.SIDED:
            before = items[i - 1] if i > 0 else None
            if before is not None and before.kind == "integer" and item.text not in (
                "pointed", "points"
            ):
                shape = SIDED_SHAPES.get(int(before.value))
                if shape is None:
                    raise ParseError(
                        f"no shape has {before.value} {item.text}; allowed: {', '.join(SHAPES)}"
                    )
                cues.shapes.append((shape, EXPLICIT, f"{before.text} {item.text}"))
        elif kind in (Kind.NEGATION,):
            raise ParseError(
                f"{item.text!r} negates the command; there is nothing to carry out "
                f"(in {_quote(text)})"
            )
        elif kind is Kind.QUESTION:
            raise ParseError(f"this is a question, not a command: {_quote(text)}")
        elif kind is Kind.UNSUPPORTED:
            raise ParseError(f"{item.value} (in {_quote(text)})")
        elif kind == "integer" and not has_agent:
            before = items[i - 1] if i > 0 else None
            if before is not None and before.kind == "unknown":
                noun, sim = nearest_of_kinds(before.text, frozenset({Kind.AGENT}), any_length=True)
                if noun is not None and sim >= SUGGEST_THRESHOLD:
                    raise ParseError(
                        f"{before.text} {item.text!r}: did you mean 'agent {item.value}'? "
                        f"(in {_quote(text)})"
                    )
            if before is not None and (
                before.kind in (Kind.AROUND, Kind.RELATION, Kind.OF)
            ):
                raise ParseError(
                    f"{before.text} {item.text!r}: a number alone is not an object; "
                    f"did you mean 'agent {item.value}'? (in {_quote(text)})"
                )
        elif kind in ("malformed", Kind.TOO_BIG) and not has_agent:
            before = items[i - 1] if i > 0 else None
            if before is not None and before.kind in (Kind.AROUND, Kind.RELATION, Kind.OF):
                raise ParseError(f"{_number_problem(item)} (in {_quote(text)})")
    return cues


def _suggest_shape(unknown: list[str]) -> str:
    """ "did you mean 'circle'?" for the unknown word most like a shape word, if any is."""
    best_word, best_sim, best_of = None, SUGGEST_THRESHOLD, None
    for word in unknown:
        candidate, sim = nearest_of_kinds(word, frozenset({Kind.SHAPE}), any_length=True)
        if candidate is not None and sim >= best_sim:
            best_word, best_sim, best_of = candidate, sim, word
    if best_word is None:
        return ""
    return f"; did you mean {LEXICON[best_word].value!r} for {best_of!r}?"


def load() -> None:
    """Build the item memories now rather than on the first typo (both are cached)."""
    from nlp.word_memory import _memory

    _memory()
    command_space()


def parse_hdc(text: str) -> Command:
    """Parse one formation command with the embedded hyperdimensional parser.

    Args:
        text: what the user typed, e.g. "form a cirlce around agnet 3".

    Returns:
        The Command, e.g. ``Command("circle", "around", "agent 3")``.

    Raises:
        ParseError: the text is not such a command; the message says what is missing or wrong
            and, where it can, what was probably meant.
    """
    if not isinstance(text, str):
        raise ParseError(f"a command must be text (str), got {type(text).__name__}")
    if len(text) > MAX_TEXT_LENGTH:
        raise ParseError(f"a command is at most {MAX_TEXT_LENGTH} characters, got {len(text)}")
    if not text.strip():
        raise ParseError("empty command: say e.g. 'form a circle around agent 1'")
    items = _concepts(text)
    if items and items[0].kind is Kind.QUESTION:
        raise ParseError(f"this is a question, not a command: {_quote(text)}")
    items, unknown = _read_in_context(items)
    items = _merge_numbers(items)
    items = _agent_references(items, text, [t.text for t in tokenize(text)])
    items = _group_places(items, text)
    cues = _cues(items, text)

    suggestion = _suggest_shape(unknown)
    if not cues.shapes or (suggestion and max(w for _, w, _ in cues.shapes) <= DEFAULT):
        # no shape, or only a default one while an unknown word looks like a shape ("satr")
        raise ParseError(f"no shape in {_quote(text)}; allowed: {', '.join(SHAPES)}{suggestion}")
    if not cues.objects and cues.relations:
        relation = next((r for r in cues.relations if r[0] != "around"), cues.relations[0])
        raise ParseError(
            f"{relation[2]!r} what? The agent number or place is missing, e.g. "
            f"'{relation[2]} agent 1' (in {_quote(text)})"
        )
    if not cues.objects:
        cues.objects.append(("center", DEFAULT, "(no place: the center)"))
    if not cues.relations:
        agent_object = any(isinstance(o, int) for o, _, _ in cues.objects)
        cues.relations.append(("around" if agent_object else "at", DEFAULT, "(default)"))
    evidence: list[tuple[str, str | int, float]] = []
    for role, slot_cues in (("shape", cues.shapes), ("preposition", cues.relations),
                            ("object", cues.objects)):
        # only the strongest tier of evidence speaks: a default never outvotes a word said
        top = max(w for _, w, _ in slot_cues)
        evidence += [(role, value, w) for value, w, _ in slot_cues if w == top]

    space = command_space()
    vector = space.encode(evidence)
    slots = {
        "shape": space.read_shape(vector),
        "preposition": space.read_preposition(vector),
        "object": space.read_object(vector),
    }
    for name, reading in slots.items():
        if reading.ambiguous:
            raise ParseError(
                f"two different {name}s in {_quote(text)}: {reading.value!r} and "
                f"{reading.runner_up!r}; say only one"
            )
    return Command(slots["shape"].value, slots["preposition"].value, slots["object"].value)
