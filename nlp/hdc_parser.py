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

A shape word alone is no command: the sentence must also ask for a formation (a verb, a place
or an agent, or nothing unknown around it), so "erase all the files" and "define pentagon" are
refused rather than completed (:func:`_formation_evidence`; docs/nlp.md, steps 3 to 6).
Words a dictation or a terse operator writes for a slot word ("agent for", "write of", "sir
cull", "ctr") are read only where that slot can stand, and punctuation splits the sentence into
clauses, so a reason ("because agent 4 can't move, ...") or an aside ("back to square one:")
is not the command. A correction ("no wait", "actually", "scratch that") lets the later choice
win in each slot said again, numbers before a unit or "robots" measure or count, and a shape
printed, drawn on something else or merely liked or hated is refused (docs/nlp.md, step 7):
moving the robots on a misreading is the worst failure. A clause that states beside one that
asks is background, "not"/"instead of" before an alternative rejects only it, and a verb that
drives one robot somewhere is another kind of command, refused (docs/nlp.md, step 8).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

from nlp.command_vectors import MAX_AGENT_NUMBER, command_space
from nlp.errors import ParseError
from nlp.lexicon import (
    ABILITY_WORDS,
    ASIDE_SUBJECTS,
    CANCEL_PHRASES,
    CONDITION_OPENERS,
    COMPASS_ABBREVIATIONS,
    CORNER_OF,
    CORRECTION_CLAUSES,
    CORRECTION_PHRASES,
    CORRECTION_WORDS,
    DEPICTION_VERBS,
    FORMATION_NOUNS,
    FORMATION_VERBS,
    INDEFINITES,
    LEXICON,
    MEDIA_NOUNS,
    NUMBER_HOMOPHONES,
    ONE_ROBOT_VERBS,
    OPINION_VERBS,
    PARTICLES,
    POSSESSIVES,
    PRONOUNS,
    QUANTITY_UNITS,
    REFLEXIVES,
    REGULAR_SHAPES,
    REQUEST_WORDS,
    RIGHT_HOMOPHONES,
    SIDE_TO_RELATION,
    SIDED_SHAPES,
    SIGN_OFFS,
    STATEMENT_WORDS,
    SUBJECTS,
    SUBORDINATORS,
    WEAK_SHAPE_WORDS,
    Entry,
    Kind,
)
from nlp.tokens import MAX_TEXT_LENGTH, Token, TokenType, tokenize
from nlp.word_memory import (
    CONTEXT_THRESHOLD,
    SHAPE_THRESHOLD,
    SHORT_SHAPE_THRESHOLD,
    SUGGEST_THRESHOLD,
    VERIFY_BELOW,
    abbreviation_of,
    keystrokes,
    nearest_of_kinds,
    one_keystroke,
    read_word,
    sound_key,
)
from tasks.command import SHAPES, Command

EXPLICIT = 2.0
"""Weight of a cue the user said outright ("square", "left of")."""

IMPLIED = 1.0
"""Weight of a cue a verb implies ("line up" → line)."""

DEFAULT = 0.5
"""Weight of a default ("around" → circle, an agent alone → around, nothing → center)."""

BARE = 1.75
"""Weight of a shape or place said outright but not introduced by an article, a preposition or
a verb ("bottom line: a triangle", "Top priority: circle at the bottom"): it loses to one that
is introduced, so a word used as an idiom does not make the command ambiguous."""

_INTRODUCERS = frozenset({
    "a", "an", "the", "one", "some", "this", "that", "in", "into", "as", "at", "on", "to", "of",
    "from", "toward", "towards", "near", "by", "onto", "around", "round", "about", "over",
    "under", "above", "below", "beneath", "underneath", "single", "with",
})
"""Words after which a shape or a place is the object of the sentence, not an idiom."""

_COORDINATORS = frozenset({"or", "and", "nor", "versus", "vs", "either"})
"""A shape after these has the weight of the one before it: "a circle or square" is a tie."""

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

    # (shape, weight, word, grade): grade "firm", "fuzzy" (a typo read) or "weak" (an everyday
    # noun like "file" outside a formation frame); see _formation_evidence
    shapes: list[tuple[str, float, str, str]] = field(default_factory=list)
    relations: list[tuple[str, float, str]] = field(default_factory=list)  # (preposition, w, words)
    # (place or agent number K, weight, words)
    objects: list[tuple[str | int, float, str]] = field(default_factory=list)
    shape_nouns: list[str] = field(default_factory=list)  # "polygon", "shape": no shape yet
    negated: list[str] = field(default_factory=list)  # "no circle", "not a line"
    placed_exactly: bool = False  # a relation or object read from words typed exactly
    shape_clauses: list[int] = field(default_factory=list)  # the clause of each shape cue
    object_clauses: list[int] = field(default_factory=list)  # the clause of each object cue
    coordinated: bool = False  # a shape after "or"/"and": "a circle, or a square at the top"
    # the token position each shape, relation and object cue came from (for corrections)
    shape_at: list[int] = field(default_factory=list)
    relation_at: list[int] = field(default_factory=list)
    object_at: list[int] = field(default_factory=list)
    measured: list[str] = field(default_factory=list)  # "around 7 m": a relation then a size


def _quote(text: str) -> str:
    return repr(text if len(text) <= 80 else text[:77] + "...")


HEARD = 0.9
"""Similarity of a word read by its sound or as an abbreviation ("agent for", "ctr"): a reading,
not a spelling, so it is graded like a typo (:func:`_formation_evidence`)."""

_SOUND_SHAPES: dict[str, str] = {
    sound_key(shape): shape for shape in SHAPES if len(sound_key(shape)) >= 4
}
"""Shape names by sound key ("srkl": circle); keys of under four sounds ("str", "ln") would
match too many pairs of short words."""


def _join_heard(tokens: list[Token]) -> tuple[list[Token], set[int]]:
    """Join neighbours that a dictation split out of one shape word: "sir cull", "try angle".

    Two or three words of one clause, one of them not a word the parser knows, whose sound key
    is a shape name's and whose spelling is at most three keystrokes from it ("pent a gone",
    "hex a gone"), none of them most of the word already ("hexagon e of agent 3" is no split).
    Returns the tokens and the indices of the joined ones.
    """
    out: list[Token] = []
    heard: set[int] = set()
    if all(t.text in LEXICON or t.type is not TokenType.WORD for t in tokens):
        return tokens, heard  # the common case: nothing to join
    i = 0
    while i < len(tokens):
        for n in (3, 2):
            window = tokens[i:i + n]
            if len(window) < n or any(
                t.type is not TokenType.WORD or t.clause != window[0].clause for t in window
            ) or all(t.text in LEXICON for t in window):
                continue
            joined = "".join(t.text for t in window)
            if not 5 <= len(joined) <= 11:  # shape names of four sounds or more: 6 to 8 letters
                continue
            shape = _SOUND_SHAPES.get(sound_key(joined))
            if shape is not None and keystrokes(joined, shape) <= 3 and all(
                len(t.text) <= len(shape) - 2 for t in window  # "hexagon e" is no split
            ):
                heard.add(len(out))
                out.append(Token(shape, TokenType.WORD, clause=window[0].clause))
                i += n
                break
        else:
            out.append(tokens[i])
            i += 1
    return out, heard


_NOT_A_NUMBER_NEXT = frozenset({
    "the", "a", "an", "my", "our", "your", "its", "his", "her", "their", "me", "us", "him",
    "them", "it", "this", "that", "these", "those",
})
"""After "agent to" these make "to" the preposition ("send agent to the top"), not two."""


def _entry(word: str) -> Entry | None:
    return read_word(word).entry


def _number_expected(tokens: list[Token], i: int) -> bool:
    """True where only a number can stand: after an agent noun, or before "sided"/"sides"."""
    nxt = tokens[i + 1] if i + 1 < len(tokens) else None
    if nxt is not None and nxt.type is TokenType.WORD:
        entry = _entry(nxt.text)
        if entry is not None and (entry.kind is Kind.SIDED or entry.word == "corners") and (
            entry.word != "gon"
        ):
            return True  # "for sided", "a shape with for sides", "for corners"
    j = i - 1
    while j >= 0 and (tokens[j].type is TokenType.HASH or tokens[j].text in ("number", "no")):
        j -= 1
    if j < 0 or tokens[j].type is not TokenType.WORD:
        return False
    noun = _entry(tokens[j].text)
    if noun is None or noun.kind is not Kind.AGENT:
        return False
    if nxt is None or nxt.clause != tokens[i].clause:
        return True  # "below agent to", "circle left of agent won, please"
    if nxt.type is not TokenType.WORD or nxt.text in _NOT_A_NUMBER_NEXT:
        return False
    entry = _entry(nxt.text)
    return not (_is_formation_verb(nxt.text) or (entry is not None and entry.kind in (
        Kind.SIDE, Kind.CORNER, Kind.CENTER, Kind.CORNER_WORD, Kind.AGENT, Kind.COLLECTIVE,
        Kind.ARENA, Kind.PLACE_NOUN, Kind.CARDINAL, Kind.ORDINAL,
    )))


_SIDE_SLOT_NEXT = frozenset({"of", "off", "side", "hand", "handside", "sided"})
"""After a word these make it a side ("write of agent 6", "on the rite side of agent 2")."""

_COMPASS_NEXT = (Kind.CORNER_WORD, Kind.PLACE_NOUN, Kind.OF)


def _concepts(tokens: list[Token], heard: set[int] = frozenset()) -> list[_Item]:
    """Stage 1: the sentence as concept items (unknown words kept as "unknown" items).

    Words a dictation or a terse operator writes for a slot word are read only in that slot:
    a number homophone where a number must stand ("agent for", "for sided"), "write"/"rite"
    before "of" or "side", "off" after a side ("the right side off agent 7"), compass letters
    before "corner" or "of" ("the NW corner"). Elsewhere they stay what they are.
    """
    items: list[_Item] = []
    for i, token in enumerate(tokens):
        text = token.text
        nxt = tokens[i + 1].text if i + 1 < len(tokens) else ""
        if token.type is TokenType.WORD:
            if text in NUMBER_HOMOPHONES and _number_expected(tokens, i):
                items.append(_Item(Kind.CARDINAL, NUMBER_HOMOPHONES[text], text, HEARD, i))
                continue
            if text in RIGHT_HOMOPHONES and nxt in _SIDE_SLOT_NEXT:
                items.append(_Item(Kind.SIDE, "right", text, HEARD, i))
                continue
            if text == "off" and items and items[-1].position == i - 1 and nxt and (
                items[-1].kind in (Kind.SIDE, Kind.PLACE_NOUN, Kind.CORNER_WORD)
            ):
                items.append(_Item(Kind.OF, None, text, HEARD, i))
                continue
            compass = COMPASS_ABBREVIATIONS.get(text)
            following = _entry(nxt) if compass is not None and nxt.isalpha() else None
            if compass is not None and following is not None and following.kind in _COMPASS_NEXT:
                kind, value = compass
                items.append(_Item(kind, value, text, HEARD, i))
                continue
            if text == "than" and items and items[-1].position == i - 1 and (
                items[-1].kind in (Kind.SIDE, Kind.RELATION)
            ):  # "higher up than agent 5", "further left than agent 4": a relation's "of"
                items.append(_Item(Kind.OF, None, text, 1.0, i))
                continue
            if (text == "right" and token.clause == 0 and i == 0 and nxt
                    and tokens[1].clause != 0):
                continue  # "Right, to the left of agent 8, ...": an interjection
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
            similarity = min(reading.similarity, HEARD) if i in heard else reading.similarity
            span = i >= 2 and tokens[i - 1].text in _SPAN_WORDS and tokens[i - 2].text == "left"
            if kind is Kind.SIDE and reading.entry.word == "right" and not span and (
                nxt in _NOT_RIGHT or (nxt and _is_relation_word(nxt))
            ):
                continue  # "right now", "right above agent 2"
            if kind is Kind.QUESTION and (items or nxt in ("i", "we")):
                continue  # only an opening wh-word makes a question; "what I want is" is none
            if kind in (Kind.RELATION, Kind.AROUND) and text != "round" and i > 1 and (
                tokens[i - 1].text in _ARTICLES
                and (LEXICON.get(tokens[i - 2].text) or _NO_ENTRY).kind is Kind.AT
            ):
                continue  # "to the ringing bell", "in the surrounding area": an adjective
            if kind is Kind.RELATION and nxt in _ADVERB_BEFORE:
                continue  # "over at the bottom right corner", "over on the right side"
            if kind is Kind.UP and nxt in ("of", "from", "than"):  # "a hexagon up of agent 2"
                items.append(_Item(Kind.RELATION, "above", token.text, similarity, i))
                continue
            if kind not in (Kind.FILLER, Kind.NEAR_MISS):
                items.append(_Item(kind, reading.entry.value, token.text, similarity, i))
    return items


_YES_NO = frozenset({"is", "are", "was", "were", "does", "did", "am", "isnt", "arent"})
"""A sentence opening with these asks a yes/no question ("is a square a kind of rectangle?");
"can"/"could"/"would" open polite requests and stay commands."""

_ADVERB_BEFORE = frozenset({"at", "on", "in", "there", "here", "by", "near", "to", "into"})
"""After a relation word these make it an adverb of place ("over at", "over there")."""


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
    if nxt is Kind.SIDED:
        return frozenset({Kind.CARDINAL})  # "fiev-sided"
    if prev in ("integer", Kind.CARDINAL):
        return frozenset({Kind.SIDED})  # "five-sidd"
    if prev in (Kind.RELATION, Kind.AROUND) and nxt in (None, "unknown"):
        return frozenset({Kind.ORDINAL, *_SLOT_WORDS})  # "below the sceond bto"
    if nxt is Kind.OF or nxt in _PLACE_CONTEXT or prev in _PLACE_CONTEXT:
        return frozenset(_SLOT_WORDS)  # "rigth of", "top lfet corner", "on the rigth"
    if prev is Kind.ORDINAL:
        return frozenset({Kind.AGENT})  # "the second robto"
    return frozenset()


_ABBREVIATED = frozenset({Kind.SHAPE, Kind.CENTER})
"""What an abbreviation outside any slot's context may stand for ("pls ctr circle", "form a
sqr"): a side there ("sth": south or something?) is too often another word."""


def _read_as(text: str, kinds: frozenset, threshold: float) -> tuple[str | None, float]:
    """The word of ``kinds`` that ``text`` is a typo of, or None (short words: one keystroke)."""
    word, sim = nearest_of_kinds(text, kinds)
    if word is None or (len(text) >= VERIFY_BELOW and sim < threshold):
        return None, 0.0
    return word, sim


def _noun_slot(kinds: frozenset, words: list[str], position: int) -> frozenset:
    """After a preposition and an article a word is a noun or an adjective: a place, never a
    relation ("to the charging dock" is no "to the ringing"; "a bove agent 6" is "above")."""
    if position > 1 and words[position - 1] in _ARTICLES and (
        (LEXICON.get(words[position - 2]) or _NO_ENTRY).kind is Kind.AT
    ):
        return kinds - {Kind.RELATION, Kind.AROUND}
    return kinds


def _read_in_context(items: list[_Item], words: list[str]) -> tuple[list[_Item], list[str]]:
    """Read unknown words against the small vocabulary their place in the sentence allows.

    "agnet 3" → agent (only an agent noun precedes a number), "rigth of" → right, "top lfet
    corner" → left, "agent sevn" → seven, and with no shape word at all the unknown word most
    like a shape ("form a sircle"). A word read only fuzzily as something that does not fit its
    place ("rboot 2" read as "root", "the fourht robot" read as "four") is re-read there. Two
    passes, so that one typo read gives the next its context ("the sceond bto").

    Returns:
        The items (context-only kinds removed) and the words that stayed unknown.
    """
    has_shape = any(it.kind in _SHAPE_KINDS for it in items)
    items = list(items)
    shape_candidate: tuple[float, int, str] | None = None
    for _ in range(2):
        # right to left, so that "abov agnet 2" first reads "agnet" (before a number), then "abov"
        for i in range(len(items) - 1, -1, -1):
            item = items[i]
            prev = items[i - 1].kind if i > 0 else None
            nxt = items[i + 1].kind if i + 1 < len(items) else None
            kinds = _noun_slot(_context_kinds(prev, nxt), words, item.position)
            strict = nxt in _NUMBERISH or Kind.AGENT in (prev, nxt) or prev is Kind.ORDINAL
            misfit = (
                strict and item.kind != "unknown" and item.similarity < 1.0
                and item.kind not in kinds and item.kind not in (Kind.AGENT, Kind.NUMBER_MARK)
            )
            if item.kind != "unknown" and not misfit:
                continue
            if kinds and len(item.text) >= 3:
                word, sim = _read_as(item.text, kinds, CONTEXT_THRESHOLD)
                if word is not None:
                    entry = LEXICON[word]
                    items[i] = _Item(entry.kind, entry.value, item.text, sim, item.position)
                    continue
    for i in range(len(items) - 1, -1, -1):
        # "ctr", "top rt corner", "agt 9": the slot's vocabulary, else a shape or the centre;
        # right to left, so that "abv agt 5" first reads "agt" (before a number), then "abv"
        item = items[i]
        if item.kind != "unknown":
            continue
        prev = items[i - 1].kind if i > 0 else None
        nxt = items[i + 1].kind if i + 1 < len(items) else None
        kinds = _noun_slot(_context_kinds(prev, nxt), words, item.position)
        word = abbreviation_of(item.text, kinds, 2) if kinds else None
        if word is None and nxt not in _NUMBERISH:
            word = abbreviation_of(item.text, _ABBREVIATED, 3)
        if word is not None:
            entry = LEXICON[word]
            items[i] = _Item(entry.kind, entry.value, item.text, HEARD, item.position)
    has_shape = any(it.kind in _SHAPE_KINDS for it in items)
    for i, item in enumerate(items):
        if item.kind != "unknown" or has_shape or len(item.text) < 3:
            continue
        needed = SHORT_SHAPE_THRESHOLD if len(item.text) == 3 else SHAPE_THRESHOLD
        word, sim = _read_as(item.text, _SHAPE_KINDS, needed)
        # a shape nobody named is only read from a near-spelling ("status" is no "stars")
        close = word is not None and keystrokes(item.text, word) <= (1 if len(word) <= 6 else 2)
        if close and (shape_candidate is None or sim > shape_candidate[0]):
            shape_candidate = (sim, i, word)
    if shape_candidate is not None:
        sim, index, word = shape_candidate
        entry = LEXICON[word]
        items[index] = _Item(entry.kind, entry.value, items[index].text, sim, items[index].position)
    unknown = [it.text for it in items if it.kind == "unknown"]
    kept = [
        it for i, it in enumerate(items)
        # an unknown word before a number stays, so the number is not read as the object of
        # the word before it ("a circle of radius 3" is not "of 3"); one before "of" stays, so
        # "rite of agent 8" is an unread relation, not "around agent 8"
        if it.kind not in _CONTEXT_ONLY and (
            it.kind != "unknown" or (
                i + 1 < len(items) and items[i + 1].kind == "integer"
                and not (i > 0 and items[i - 1].kind in (Kind.AGENT, Kind.NUMBER_MARK))
            ) or (i + 1 < len(items) and items[i + 1].kind is Kind.OF)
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


def _is_unit_after(words: list[str], position: int) -> bool:
    """True if a size, distance or time unit follows the number at ``position`` ("3 m")."""
    return position + 1 < len(words) and words[position + 1] in QUANTITY_UNITS


_COUNTED = frozenset(w for w, e in LEXICON.items() if e.kind is Kind.COLLECTIVE and w.endswith("s")
                     and w not in ("yourselves", "others", "guys", "folks"))
"""Plural agent nouns: after a number they count robots ("a line of 9 robots")."""


def _quantities(items: list[_Item], words: list[str]) -> list[_Item]:
    """Numbers that measure or count are no agent numbers: "a 3 m wide circle", "in 2
    minutes", "a line of 9 robots", "use all 10 bots". They become ``quantity`` items (which
    no slot reads) and their unit is dropped, so "agent 9 in 2 minutes" is agent 9."""
    out: list[_Item] = []
    units: set[int] = set()
    for item in items:
        if item.kind in ("integer", "malformed") and item.position + 1 < len(words) and (
            _is_unit_after(words, item.position) or words[item.position + 1] in _COUNTED
        ) and not (out and out[-1].kind in (Kind.AGENT, Kind.NUMBER_MARK)):
            out.append(_Item("quantity", item.value, item.text, position=item.position))
            if words[item.position + 1] in QUANTITY_UNITS:
                units.add(item.position + 1)
            continue
        if item.position in units:
            continue
        out.append(item)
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
            if (i + 1 < len(items) and items[i + 1].kind is Kind.AGENT
                    and items[i + 1].position == item.position + 1):
                i += 1  # "our star player agent 8": a title before the agent it names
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


def _group_places(items: list[_Item], text: str, clauses: list[int],
                  words: list[str]) -> list[_Item]:
    """Replace each run of place words by one ``place`` item (value: its place and the run).

    A run ends at a clause break: "right, to the left of agent 8" is two phrases. Two opposite
    sides joined by "to" ("a line, left to right, across the bottom", "from top to bottom") say
    which way the formation runs, not where it goes: they are dropped.
    """
    items = _drop_spans(items, words)
    out: list[_Item] = []
    i = 0
    while i < len(items):
        if items[i].kind in _PLACE_KINDS:
            j = i
            while j < len(items) and items[j].kind in _PLACE_KINDS and (
                clauses[items[j].position] == clauses[items[i].position]
            ):
                j += 1
            run = items[i:j]
            has_side = any(it.kind in (Kind.SIDE, Kind.CORNER) for it in run)
            out.append(_Item("place", (_place_of_run(run, text), has_side, run[0].position),
                             " ".join(it.text for it in run),
                             min(it.similarity for it in run), run[-1].position))
            i = j
        else:
            out.append(items[i])
            i += 1
    return out


_OPPOSITE = ({"left", "right"}, {"top", "bottom"})
_SPAN_WORDS = frozenset({"to", "through", "till", "until"})


def _drop_spans(items: list[_Item], words: list[str]) -> list[_Item]:
    """Remove "left to right", "top to bottom": a direction of the formation, not a place."""
    out: list[_Item] = []
    skip = -1
    for k, item in enumerate(items):
        if k <= skip:
            continue
        after = items[k + 1] if k + 1 < len(items) else None
        if (after is not None and item.kind is Kind.SIDE and after.kind is Kind.SIDE
                and {item.value, after.value} in _OPPOSITE
                and after.position == item.position + 2
                and words[item.position + 1] in _SPAN_WORDS):
            skip = k + 1
            continue
        out.append(item)
    return out


_JOINING_WORDS = frozenset({
    "and", "or", "but", "so", "then", "that", "which", "who", "where", "if", "unless", "whether",
    "than", "like",
}) | SUBORDINATORS | CONDITION_OPENERS | REQUEST_WORDS
"""Words after which "we"/"i"/"they" continue the clause ("so we can see", "can we ...")."""

_CHOOSING_IN_ASIDE = frozenset({
    Kind.SHAPE, Kind.UNKNOWN_SHAPE, Kind.SHAPE_NOUN, Kind.SIDED, Kind.RELATION, Kind.AROUND,
    Kind.UNSUPPORTED, Kind.NEGATION, "described", "ref",
})
"""Items that keep a clause in the command: a shape, a relation, an agent, and a negation, which
still refuses ("form a circle, i dont think so")."""


def _first_shape(items: list[_Item]) -> int | None:
    """The position of the first shape named or described, or None."""
    return min((it.position for it in items if it.kind in (Kind.SHAPE, "described")), default=None)


def _run_on_clauses(words: list[str], clauses: list[int], items: list[_Item]) -> list[int]:
    """Clause indices with an unpunctuated run-on split: "form a diamond below agent 0 we need
    eyes on the south gate" is two clauses, the second opened by "we" (:data:`ASIDE_SUBJECTS`),
    once a shape came before it and no joining word directly precedes it."""
    first_shape = _first_shape(items)
    if first_shape is None:
        return clauses
    out, shift = [], 0
    for q, word in enumerate(words):
        if (first_shape < q < len(words) - 1 and word in ASIDE_SUBJECTS
                and clauses[q - 1] == clauses[q] and words[q - 1] not in _JOINING_WORDS):
            shift += 1
        out.append(clauses[q] + shift)
    return out


def _asides(words: list[str], clauses: list[int], items: list[_Item]) -> set[int]:
    """Positions the command does not include: the speaker's asides and a radio sign-off.

    An aside is a clause after the one naming the shape, opened by "we", "i" or "they", that
    chooses nothing and negates nothing (:data:`_CHOOSING_IN_ASIDE`) and names a place only as
    the adjective of another noun: in "..., we need eyes on the south gate" the "south" is not
    the command's ("we need it at the top", "we like the top left" still name one). A sign-off
    (:data:`SIGN_OFFS`) ends the text: "over and out" anywhere, "over" or "out" as a clause of
    its own."""
    first_shape = _first_shape(items)
    if first_shape is None:
        return set()
    dropped: set[int] = set()
    for q, word in enumerate(words):
        clause = clauses[q]
        if word not in ASIDE_SUBJECTS or clause <= clauses[first_shape] or (
                q > 0 and clauses[q - 1] == clause):
            continue
        span = [k for k in range(q, len(words)) if clauses[k] == clause]
        own = [it for it in items if clauses[it.position] == clause]
        named = any(it.kind == "place" and not _modifies_noun(words, clauses, it) for it in own)
        if named or any(it.kind in _CHOOSING_IN_ASIDE for it in own):
            continue
        dropped.update(span)
    for phrase in SIGN_OFFS:  # ending the text; one word of it only as a clause of its own
        start = len(words) - len(phrase)
        if start >= 0 and tuple(words[start:]) == phrase and (
                len(phrase) > 1 or (start > 0 and clauses[start - 1] != clauses[start])):
            dropped.update(range(start, len(words)))
    return dropped


def _modifies_noun(words: list[str], clauses: list[int], place: _Item) -> bool:
    """True if the place's words describe the word after them, one the parser does not know
    ("the south gate", "the left wheel"): an adjective there, not a place of the arena."""
    after = place.position + 1  # a place item's position is its run's last token
    return (after < len(words) and clauses[after] == clauses[place.position]
            and _entry(words[after]) is None)


def _bare_agent_numbers(items: list[_Item], words: list[str]) -> list[_Item]:
    """ "square around 7", "left of 3": right after a relation a number alone is an agent.

    Only when the sentence names a shape (so the relation is one: "around 3" alone may mean
    "about three") and no agent otherwise, the number follows the relation word directly, and
    no unknown word (a unit: "around 7 m") or noun ("around 7 robots") follows.
    """
    if any(it.kind == "ref" for it in items) or not any(
        it.kind in (Kind.SHAPE, Kind.SIDED) for it in items
    ):
        return items
    out = list(items)
    for i in range(1, len(out)):
        item, before = out[i], out[i - 1]
        relation = before.kind in (Kind.AROUND, Kind.RELATION) or (
            before.kind is Kind.OF and i >= 2 and out[i - 2].kind is Kind.SIDE
        )
        if item.kind != "integer" or not relation or before.position != item.position - 1:
            continue
        after = LEXICON.get(words[item.position + 1]) if item.position + 1 < len(words) else None
        if item.position + 1 < len(words) and (
            after is None or after.kind in (Kind.COLLECTIVE, Kind.AGENT)
        ):
            continue
        if _number_problem(item) is None:
            out[i] = _Item("ref", item.value, f"{before.text} {item.text}", position=item.position)
    return out


def _describe_shapes(items: list[_Item]) -> list[_Item]:
    """Replace a count and its noun by one ``described`` item (value: the count, pointed?).

    Composed from any count and any of the nouns sides, edges, corners, vertices, angles,
    points, a few words apart: "a polygon with 5 vertices", "four equal sides", "six-vertex".
    """
    out: list[_Item] = []
    for item in items:
        if (item.kind in (Kind.SIDED, Kind.CORNER_WORD) and out and out[-1].kind == "integer"
                and item.position - out[-1].position <= 3):
            count = out.pop()
            out.append(_Item("described", (int(count.value), item.text.startswith("point")),
                             f"{count.text} {item.text}", position=item.position))
        else:
            out.append(item)
    return out


def _canonical(slot: str, value: str | int) -> str:
    """A slot's value as the Command spells it (an agent cue holds its number)."""
    return f"agent {value}" if slot == "object" and isinstance(value, int) else str(value)


def _coordinated_with_agent(items: list, i: int, words: list[str]) -> bool:
    """True if place item ``i`` is joined to an agent by "and"/"or": "around agent 3 and the
    center", "the middle or robot 2" name two objects, where "agent 3 in the center" names one."""
    start, end = items[i].value[2], items[i].position + 1  # a place run's first and last token
    before = start - 1 - (start > 0 and words[start - 1] in ("the", "a"))
    if i > 0 and items[i - 1].kind == "ref" and before >= 0 and words[before] in _COORDINATORS:
        return True
    return (i + 1 < len(items) and items[i + 1].kind == "ref" and end < len(words)
            and words[end] in _COORDINATORS)


_PHRASAL_OBJECTS = frozenset({"the", "them", "us", "yourselves", "yourself", "themselves", "it"})
"""What may stand between a verb and its particle: "line the bots up", "round them up"."""


def _phrasal(words: list[str], position: int) -> bool:
    """True if the word at ``position`` is a verb: "line up", "circle back", "line themselves
    into a triangle", "line the bots into a square" (a noun takes no object of its own)."""
    for q in range(position + 1, min(position + 4, len(words))):
        word = words[q]
        if word in PARTICLES:
            return not (word == "up" and q + 1 < len(words) and words[q + 1] in ("of", "from"))
        if word in REFLEXIVES or (word == "into" and q > position + 1):
            return True
        entry = LEXICON.get(word)
        if word not in _PHRASAL_OBJECTS and (entry is None or entry.kind is not Kind.COLLECTIVE):
            return False
    return False


@lru_cache(maxsize=4096)
def _is_formation_verb(word: str) -> bool:
    """ "form", "make", "arrange" ... as typed, typos included ("fomr", "mkae").

    A four-letter word is a typo of a verb only by two letters swapped: one letter changed,
    dropped or added there mostly spells another word ("live", "sand", "fell": like, stand,
    fall). A known verb of another kind is no typo either ("charge the files" is not "change").
    """
    return word in FORMATION_VERBS or (word not in LEXICON and word not in ONE_ROBOT_VERBS and len(word) >= 4 and any(
        len(verb) >= 4 and one_keystroke(word, verb) and (
            len(word) > 4 or sorted(word) == sorted(verb))
        for verb in FORMATION_VERBS
    ))


def _introduced(words: list[str], start: int) -> bool:
    """True if an article, a preposition or a verb comes just before the word at ``start``."""
    for j in (start - 1, start - 2):
        if j < 0:
            return False
        word = words[j]
        entry = LEXICON.get(word)
        if word in _INTRODUCERS or word.isdigit() or (
            word in FORMATION_VERBS and entry is not None and entry.kind is Kind.FILLER
        ):
            return True
    return False


_PARTICIPLES = frozenset({"centered", "centred", "centering", "centring"})
""""centred 2 m east of unit 3": a centre that a relation after it places; alone ("centred on
agent 4") it implies `around`."""

_ARTICLES = frozenset({"a", "an", "the"})

_OWNERS = frozenset({"the", "our", "my", "your", "their", "his", "its"})
"""Before a shape word and an agent noun ("our star player", "the line robots") these make the
shape word a modifier of the robot: it names no shape."""


def _opens_reason(words: list[str], clauses: list[int], position: int) -> bool:
    """True if the word's clause opens with "because", "since", ... (a reason, not the command)
    or is a condition before another clause ("once robot 4 has stopped, ...")."""
    clause = clauses[position]
    first = next(q for q in range(len(words)) if clauses[q] == clause)
    return words[first] in SUBORDINATORS or _opens_condition(words, clauses, first)


_AUXILIARIES = frozenset({"is", "are", "was", "were", "will", "would", "can", "could", "do",
                          "does", "did", "should", "shall", "must", "may", "might", "am"})
"""After "when" these make a question ("when will agent 3 move?"), not a condition."""


def _opens_condition(words: list[str], clauses: list[int], q: int) -> bool:
    """True if the word at ``q`` opens a clause of condition ("once", "when", "after", "until",
    ...: :data:`CONDITION_OPENERS`) followed by another clause: "once robot 4 has stopped
    moving, make a square", "when agent 2 arrives, surround it". Not "when" before an
    auxiliary ("when will ...": a question), nor a clause that is the whole sentence."""
    if words[q] not in CONDITION_OPENERS or (q > 0 and clauses[q - 1] == clauses[q]):
        return False
    if q + 1 < len(words) and words[q + 1] in _AUXILIARIES:
        return False
    return clauses[-1] > clauses[q]


def _condition_clauses(words: list[str], clauses: list[int]) -> set[int]:
    """The clauses of reason or condition before another clause ("because agent 4 can't move,
    ...", "once robot 4 has stopped moving, ..."): what they name is background."""
    return {clauses[q] for q in range(len(words))
            if (q == 0 or clauses[q - 1] != clauses[q]) and clauses[-1] > clauses[q]
            and (words[q] in SUBORDINATORS or _opens_condition(words, clauses, q))}


_CANCEL_FIRST = frozenset(phrase[0] for phrase in CANCEL_PHRASES)


def _cancelled(words: list[str], clauses: list[int], items: list) -> int | None:
    """Where the last clause that calls the command off starts, or None.

    A cancellation (:data:`CANCEL_PHRASES`: "forget it", "never mind", "scratch that",
    "cancel") that ends a clause of its own, with nothing chosen in that clause ("form a
    circle... actually, forget it", "a square, oh never mind"). "never mind the square" names
    what it cancels and is a negation, not such a clause."""
    found = None
    for q in range(len(words)):
        if words[q] not in _CANCEL_FIRST:
            continue
        for phrase in CANCEL_PHRASES:
            end = q + len(phrase)
            if tuple(words[q:end]) != phrase or clauses[end - 1] != clauses[q]:
                continue
            if end < len(words) and clauses[end] == clauses[q]:
                continue  # the clause goes on: "never mind the square"
            if any(it.kind in _CHOICES and clauses[it.position] == clauses[q] for it in items):
                continue
            found = q
    return found


_TURNED = frozenset({"tilted", "tilt", "tilting", "rotated", "rotate", "rotating", "turned",
                     "angled", "twisted", "spun"})
"""Participles that turn a shape ("a square tilted 45 degrees")."""

_TURNED_45 = {"square": "diamond", "diamond": "square"}
"""The diamond is the square turned by 45° (tasks/shapes.py): each turned by 45° is the other."""


def _turn_by_45(cues: _Cues, words: list[str], clauses: list[int]) -> None:
    """A square turned by 45 degrees is a diamond, and a diamond so turned a square: a turning
    word (:data:`_TURNED`) at most three words after the shape, in its clause, then 45 at most
    two words on ("form a square tilted 45 degrees", "a square rotated by 45°"). Other angles
    and other shapes keep their shape (a turned triangle is still a triangle)."""
    for k, (shape, weight, word, grade) in enumerate(cues.shapes):
        p = cues.shape_at[k]
        if shape not in _TURNED_45:
            continue
        turn = next((q for q in range(p + 1, min(p + 4, len(words)))
                     if words[q] in _TURNED and clauses[q] == clauses[p]), None)
        if turn is not None and "45" in words[turn + 1:turn + 3]:
            cues.shapes[k] = (_TURNED_45[shape], weight, word, grade)


def _go_ahead(words: list[str], item: _Item) -> bool:
    """True for the "ahead" of "go ahead (and ...)": leave to proceed, no heading-relative
    place ("Go ahead and shape up into a diamond"); "ahead of agent 3" is still one."""
    q = item.position
    return (item.kind is Kind.UNSUPPORTED and words[q] == "ahead" and q > 0
            and words[q - 1] in ("go", "goes", "going", "went")
            and (q + 1 >= len(words) or words[q + 1] != "of"))


def _agent_follows(words: list[str], start: int, end: int) -> bool:
    """True if only an agent phrase's own words stand between ``start`` and ``end``."""
    for q in range(start, end):
        entry = _entry(words[q])
        if words[q] not in ("the", "#") and not words[q].isdigit() and (
            entry is None or entry.kind not in (Kind.AGENT, Kind.NUMBER_MARK, Kind.ORDINAL,
                                                Kind.CARDINAL)
        ):
            return False
    return True


def _cues(items: list[_Item], text: str, words: list[str], clauses: list[int],
          unknown: frozenset[str] = frozenset()) -> _Cues:
    """Stage 2: shapes, relations and objects, with the weight of their evidence.

    Each word is weighed by how it is used, so that a person's reading wins over a tie: a
    shape word as a verb ("line up", "circle agent 3", "round everybody up") only implies
    its shape; "no circle" names none; a place at the start without a preposition ("Top
    priority: ...") is BARE; a relation with no object ("Above all, ...") counts only if
    nothing else says the relation; a relation before "it" has the agent named elsewhere
    ("can you see robot two? ... a star right above it"); "around" before "and" or a comma is
    an adverb ("turn around and make a square"); "round" after "something" is circular; a
    shape word before a word the parser does not know may qualify that thing ("a square
    house"), so it needs a formation verb; a negation in a clause of reason ("because agent 4
    can't move, ...") does not negate the command.
    """
    cues = _Cues()
    has_agent = any(it.kind == "ref" for it in items)
    unknown_shapes: list[_Item] = []
    no_object: list[str] = []  # relations without an object, refused if nothing else says one
    unread: list[str] = []  # "rite of agent 8": a word before "of" that names no relation
    named = {str(it.value) for it in items if it.kind is Kind.SHAPE}

    def next_object(start: int) -> int | None:
        j = start
        while j < len(items) and items[j].kind is Kind.OF:
            j += 1
        if j < len(items) and items[j].kind in ("ref", "place"):
            return j
        return None

    def push_shape(shape: str, weight: float, word: str, grade: str, position: int) -> None:
        cues.shapes.append((shape, weight, word, grade))
        cues.shape_clauses.append(clauses[position])

    def push_object(value: str | int, weight: float, word: str, position: int) -> None:
        cues.objects.append((value, weight, word))
        cues.object_clauses.append(clauses[min(position, len(clauses) - 1)])

    def add_shape(shape: str, item: _Item, weight: float | None = None) -> None:
        p = item.position
        coordinated = p > 0 and (words[p - 1] in _COORDINATORS or (
            p > 1 and words[p - 2] in _COORDINATORS and words[p - 1] in _ARTICLES))
        cues.coordinated |= coordinated
        if weight is None:
            weight = EXPLICIT if _introduced(words, p) else BARE
            if p > 0 and words[p - 1] in _COORDINATORS and cues.shapes:
                weight = cues.shapes[-1][1]  # "a circle or square": as strong as the first
        grade = "fuzzy" if item.similarity < 1.0 else "firm"
        if item.text in WEAK_SHAPE_WORDS and not (
            any(_is_formation_verb(w) or w in ("in", "into", "as", "single")
                for w in words[max(p - 3, 0):p])
            or (p + 1 < len(words) and words[p + 1] in FORMATION_NOUNS)
        ):
            grade = "weak"
        qualified = p + 1 < len(words) and words[p + 1] in unknown and (
            clauses[p + 1] == clauses[p] and len(words[p + 1]) >= 3)
        if qualified and grade != "weak":
            grade = "modifier"  # "i live in a square house": a square what?
        push_shape(shape, weight, item.text, grade, p)

    def handle(i: int, item: _Item) -> None:  # noqa: C901 (one branch per kind)
        kind = item.kind
        p = item.position
        before_word = words[p - 1] if 0 < p <= len(words) else ""
        if kind is Kind.SHAPE:
            if before_word in ("no", "not") or (
                p > 1 and words[p - 2] in ("no", "not") and before_word in ("a", "an", "the")
            ):
                cues.negated.append(f"{words[p - 1 if before_word in ('no', 'not') else p - 2]} "
                                    f"{item.text}")
                return
            if before_word in _OWNERS and p + 1 < len(words) and (
                (_entry(words[p + 1]) or _NO_ENTRY).kind in (Kind.AGENT, Kind.COLLECTIVE)
            ):
                return  # "our star player", "the line robots": it says which robot, no shape
            opens = all(it.kind is Kind.COLLECTIVE for it in items[:i])
            if (opens and i + 1 < len(items) and items[i + 1].kind == "ref"
                    and before_word not in ("a", "an", "the") and p + 1 < len(words)
                    and _agent_follows(words, p + 1, items[i + 1].position)):
                # "circle agent 3", "ring agent 6 with a pentagon": the verb 'surround'
                cues.relations.append(("around", EXPLICIT, item.text))
                add_shape(str(item.value), item, IMPLIED)
            elif _phrasal(words, p) or (item.value == "line" and before_word == "in") or (
                item.similarity >= 1.0 and (before_word in _COUNTED
                                             or before_word in ("they", "we", "everyone"))
            ):
                # "line up", "fall in line", "have the bots circle around agent 5 in a star"
                add_shape(str(item.value), item, IMPLIED)
            else:
                add_shape(str(item.value), item)
        elif kind is Kind.UNKNOWN_SHAPE:
            if item.text in REGULAR_SHAPES and before_word == "regular":
                add_shape(REGULAR_SHAPES[item.text], item)  # "a regular quadrilateral"
            elif i + 1 < len(items) and items[i + 1].kind is Kind.OF and item.similarity < 1.0:
                unread.append(item.text)
            else:
                unknown_shapes.append(item)
        elif kind is Kind.SHAPE_NOUN:
            cues.shape_nouns.append(item.text)
        elif kind == "unknown":
            if i + 1 < len(items) and items[i + 1].kind is Kind.OF and next_object(i + 1):
                unread.append(item.text)
        elif kind is Kind.AROUND:
            following = words[p + 1:p + 3]
            adverb = item.text in ("around", "round", "about") and p + 1 < len(words) and (
                words[p + 1] in _COORDINATORS | {"then", "but", "into"}
                or clauses[p + 1] != clauses[p]
                or (words[p + 1] == "to" and p + 2 < len(words) and _is_formation_verb(words[p + 2]))
            )  # "circle around to form a square", "swing around into a triangle": motion, no relation
            if item.text == "round" and (
                any(w in FORMATION_NOUNS for w in following)
                or (i + 1 < len(items) and items[i + 1].kind is Kind.SHAPE
                    and items[i + 1].position == p + 1)
                or before_word in INDEFINITES
            ):
                push_shape("circle", EXPLICIT, item.text, "firm", p)  # "a round shape"
            elif adverb:
                return  # "turn around and make a square": no relation, no circle
            elif not _phrasal(words, p):  # "round up the robots" gathers; it is no relation
                cues.relations.append(("around", EXPLICIT, item.text))
                push_shape("circle", DEFAULT, item.text, "firm", p)
        elif kind is Kind.RELATION:
            if next_object(i + 1) is None and has_agent and p + 1 < len(words) and (
                words[p + 1] in PRONOUNS
            ):
                cues.relations.append((str(item.value), EXPLICIT, item.text))  # "above it"
                return
            shared = (p + 1 < len(words) and words[p + 1] in _COORDINATORS and i + 1 < len(items)
                      and items[i + 1].kind is Kind.RELATION and next_object(i + 2) is not None)
            if shared:  # "above or below agent 2": two relations to one object
                cues.relations.append((str(item.value), EXPLICIT, item.text))
                return
            if next_object(i + 1) is None:
                no_object.append(
                    f"{item.text!r} of what? Name an agent or a place, e.g. "
                    f"'{item.text} agent 2' (in {_quote(text)})"
                )
                return
            cues.relations.append((str(item.value), EXPLICIT, item.text))
        elif kind == "place":
            place, has_side, start = item.value
            of_next = i + 1 < len(items) and items[i + 1].kind is Kind.OF
            target = next_object(i + 1)
            of_at = items[i + 1].position if of_next else -1
            if (has_side and of_next and target is None and has_agent
                    and place in SIDE_TO_RELATION and of_at + 1 < len(words)
                    and words[of_at + 1] in PRONOUNS):
                cues.relations.append((SIDE_TO_RELATION[place], EXPLICIT, f"{item.text} of"))
                return  # "to the left of it": the agent named elsewhere
            if has_side and of_next and i + 2 >= len(items):
                raise ParseError(
                    f"'{item.text} of' what? Name an agent or a place, e.g. "
                    f"'{item.text} of agent 2' (in {_quote(text)})"
                )
            possessive = place in SIDE_TO_RELATION and target is None and (
                (i > 0 and items[i - 1].kind == "ref" and items[i - 1].position == start - 1)
                or (start > 0 and words[start - 1] in POSSESSIVES and has_agent)
            )
            if possessive:  # "on agent 4's right", "beside agent 7, on its left"
                cues.relations.append((SIDE_TO_RELATION[place], EXPLICIT, item.text))
                return
            if _coordinated_with_agent(items, i, words):
                push_object(place, EXPLICIT, item.text, start)  # "agent 3 and the center": two
                return
            if has_side and target is not None and (of_next or items[target].kind == "ref"):
                if place not in SIDE_TO_RELATION:
                    raise ParseError(
                        f"diagonal relations like {item.text!r} are not supported; say left of, "
                        f"right of, above or below (in {_quote(text)})"
                    )
                cues.relations.append((SIDE_TO_RELATION[place], EXPLICIT, f"{item.text} of"))
                return  # the object is read when the scan reaches it
            if not has_side:
                # the middle: of a shape or next to an agent, "agent K is in the middle"
                if has_agent and not (target is not None and items[target].kind == "place"):
                    centred = any(w in _PARTICIPLES for w in item.text.split())
                    cues.relations.append(("around", IMPLIED if centred else EXPLICIT, item.text))
                    return
                if target is not None and items[target].kind == "place" and of_next:
                    return  # "the middle of the top edge": the inner place decides
            weight = EXPLICIT if _introduced(words, start) else BARE
            push_object(place, weight, item.text, start)
        elif kind is Kind.INSIDE:
            if has_agent:
                cues.relations.append(("around", EXPLICIT, item.text))
        elif kind == "ref":
            push_object(int(item.value), EXPLICIT, item.text, p)
        elif kind == "described":
            count, pointed = item.value
            if pointed and "star" in named:
                return  # "a five-pointed star": the star is named
            shape = "star" if pointed and item.text.endswith("pointed") else SIDED_SHAPES.get(count)
            if shape is None:
                raise ParseError(
                    f"no shape has {item.text}; allowed: {', '.join(SHAPES)} "
                    f"(3 to 6 sides) (in {_quote(text)})"
                )
            push_shape(shape, EXPLICIT, item.text, "firm", p)
        elif kind in (Kind.NEGATION,):
            if _opens_reason(words, clauses, p):
                return  # "because agent 4 can't move, ...": the reason, not the command
            if item.text == "not" and any(
                it.kind is Kind.SHAPE and 0 < it.position - p <= 2 for it in items[i + 1:i + 2]
            ):
                return  # "not a circle": the shape is negated, not the command
            raise ParseError(
                f"{item.text!r} negates the command; there is nothing to carry out "
                f"(in {_quote(text)})"
            )
        elif kind is Kind.QUESTION and not _opens_condition(words, clauses, p):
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
        elif kind == "quantity" and not has_agent and i > 0 and (
            items[i - 1].kind in (Kind.AROUND, Kind.RELATION)
        ):
            unit = words[p + 1] if p + 1 < len(words) else ""
            cues.measured.append(
                f"'{items[i - 1].text} {item.text} {unit}' is a size or a distance, not an "
                f"object; did you mean 'agent {item.value}'? "
                f"(in {_quote(text)})"
            )
        elif kind in ("malformed", Kind.TOO_BIG) and not has_agent:
            before = items[i - 1] if i > 0 else None
            if before is not None and before.kind in (Kind.AROUND, Kind.RELATION, Kind.OF):
                raise ParseError(f"{_number_problem(item)} (in {_quote(text)})")
    retracted = _retraction(words, clauses, items)
    for i, item in enumerate(items):
        said = len(cues.relations) + len(cues.objects)
        counts = (len(cues.shapes), len(cues.relations), len(cues.objects))
        if item.kind is Kind.NEGATION and retracted is not None and item.position <= retracted:
            continue  # "don't do a circle, do a star ...": the choice after it replaces it
        handle(i, item)
        cues.shape_at += [item.position] * (len(cues.shapes) - counts[0])
        cues.relation_at += [item.position] * (len(cues.relations) - counts[1])
        cues.object_at += [item.position] * (len(cues.objects) - counts[2])
        if len(cues.relations) + len(cues.objects) > said and item.similarity >= 1.0:
            cues.placed_exactly = True
    if retracted is not None:
        _apply_correction(cues, retracted)
    if unknown_shapes and not any(w > DEFAULT for _, w, _, _ in cues.shapes):
        # an unbuildable shape is refused, unless it only qualifies one named ("kite-like diamond")
        item = unknown_shapes[0]
        raise ParseError(
            f"unknown shape {item.text!r}; did you mean {item.value!r}? "
            f"Allowed: {', '.join(SHAPES)}"
        )
    if no_object and not cues.relations:
        raise ParseError(no_object[0])
    if unread and not any(r != "around" for r, _, _ in cues.relations):
        word = unread[0]
        guess, sim = nearest_of_kinds(word, frozenset({Kind.SIDE}), any_length=True)
        hint = f"; did you mean '{guess} of'?" if guess and sim >= SUGGEST_THRESHOLD else ""
        raise ParseError(
            f"'{word} of' names no relation: say left of, right of, above or below{hint} "
            f"(in {_quote(text)})"
        )
    return cues


_CHOICES = {Kind.SHAPE: "shape", "place": "object", "ref": "object", Kind.RELATION: "relation",
            Kind.AROUND: "relation"}
"""The slot each kind of item chooses: a negated choice is replaced by a later one of its slot."""


_CONTRAST_PAIRS = frozenset({("instead", "of"), ("rather", "than")})
"""Two-word markers of a rejected alternative ("a circle instead of a square")."""


def _contrasted(words: list[str], clauses: list[int], items: list[_Item]) -> set[int]:
    """The positions of rejected alternatives: "a line at the top right corner, not the bottom
    left", "around agent 3 and not agent 4", "a circle instead of a square at the top".

    After "not" (with a choice of the same slot before it), "instead of" or "rather than" (with
    one of the same slot anywhere else), the next item of the clause, a shape, a place or an
    agent — a side with its "of" and object, a relation with its object — is the alternative the
    command is not; the marker and the alternative say nothing. Not when a formation verb
    stands between them ("do not move agent 5"): that negates an action.
    """
    dropped: set[int] = set()
    negations = {it.position for it in items if it.kind is Kind.NEGATION and it.text == "not"}
    for p in range(len(words)):
        pair = p > 0 and (words[p - 1], words[p]) in _CONTRAST_PAIRS
        if not (pair or p in negations):
            continue
        k = next((j for j, it in enumerate(items) if it.position > p), len(items))
        after = [it for it in items[k:] if clauses[it.position] == clauses[p]]
        if not after or after[0].kind not in _CHOICES or after[0].position > p + 3:
            continue
        span = after[:1]
        if after[0].kind == "place" and len(after) >= 2 and after[1].kind is Kind.OF:
            # "not to the left of agent 4", "rather than right of it"
            span = after[:3] if len(after) >= 3 and after[2].kind in ("ref", "place") else after[:2]
        elif after[0].kind in (Kind.RELATION, Kind.AROUND) and len(after) >= 2 and (
            after[1].kind in ("ref", "place")
        ):
            span = after[:2]  # "not around agent 4"
        inside = {it.position for it in span}
        slots = {_CHOICES[it.kind] for it in span if it.kind in _CHOICES}
        others = [it for it in items if it.position < p or (pair and it.position not in inside)]
        chosen = {_CHOICES[it.kind] for it in others if it.kind in _CHOICES}
        if slots <= chosen and not any(
            _is_formation_verb(w) for w in words[p + 1:span[-1].position + 1]
        ):
            dropped |= inside | {p}
    return dropped


_DROP_VERBS = frozenset({"forget", "ignore", "disregard", "scrap", "ditch"})
"""Verbs that drop a choice: "forget the square, make a circle" is a circle (a later clause
chooses the same slot again), as after a negation."""


def _dropped_choice(words: list[str], clauses: list[int], items: list[_Item], text: str) -> None:
    """Refuse a choice a drop verb takes back with nothing chosen instead: "forget the square
    around agent 3", "ignore the circle at the top" (the shape is its object, at most two words
    on); "forget the square, make a circle" chooses again and is a circle."""
    for q, word in enumerate(words):
        if word not in _DROP_VERBS:
            continue
        own = [it for it in items if it.position > q and clauses[it.position] == clauses[q]]
        if not own or own[0].kind not in _CHOICES or own[0].position > q + 3:
            continue
        negated = {_CHOICES[it.kind] for it in own if it.kind in _CHOICES}
        later = {_CHOICES[it.kind] for it in items
                 if it.kind in _CHOICES and clauses[it.position] > clauses[q]}
        if not negated <= later:
            raise ParseError(
                f"{word!r} takes back {own[0].text!r} in {_quote(text)}, and nothing is asked "
                f"for instead"
            )


def _retraction(words: list[str], clauses: list[int], items: list[_Item]) -> int | None:
    """Where the last correction starts: what is said after it replaces what came before.

    A correction word ("actually", "sorry", "correction"), a phrase ("no wait", "I meant",
    "scratch that", "make that", "on second thought"), a clause of only "no"/"wait", or a
    negated choice followed by another clause that chooses ("don't do a circle, do a star").
    """
    marker = None
    for q, word in enumerate(words):
        first = q == 0 or clauses[q - 1] != clauses[q]
        if word in CORRECTION_WORDS and (word != "rather" or (q > 0 and words[q - 1] == "or")):
            marker = q
        elif q + 1 < len(words) and (word, words[q + 1]) in CORRECTION_PHRASES:
            marker = q
        elif first and word in CORRECTION_CLAUSES:
            end = q
            while end + 1 < len(words) and clauses[end + 1] == clauses[q]:
                end += 1
            if all(w in CORRECTION_CLAUSES for w in words[q:end + 1]) and end + 1 < len(words):
                marker = q
    cancel = _cancelled(words, clauses, items)
    if cancel is not None and (marker is None or cancel > marker):
        marker = cancel  # "a square, never mind, a pentagon": what comes after replaces it
    dropping = [it.position for it in items if it.kind is Kind.NEGATION]
    dropping += [q for q, w in enumerate(words) if w in _DROP_VERBS]
    for at in sorted(dropping):
        if marker is not None and at < marker:
            continue
        clause = clauses[at]
        negated = {_CHOICES[it.kind] for it in items if it.kind in _CHOICES
                   and it.position > at and clauses[it.position] == clause}
        later = {_CHOICES[it.kind] for it in items
                 if it.kind in _CHOICES and clauses[it.position] > clause}
        if negated and negated <= later:
            marker = next(q for q in range(len(words)) if clauses[q] > clause)
    return marker


def _apply_correction(cues: _Cues, marker: int) -> None:
    """Keep, in each slot that is said again after ``marker``, only what is said after it.

    A default after the correction ("no, around agent 8" implies a circle) replaces nothing:
    "star around agent 6, no, around agent 8" is still a star.
    """
    def keep(cue_list: list, at: list[int], *parallel: list) -> None:
        if not any(q > marker and cue[1] > DEFAULT for cue, q in zip(cue_list, at)):
            return
        chosen = [k for k, q in enumerate(at) if q > marker]
        for values in (cue_list, at, *parallel):
            values[:] = [values[k] for k in chosen]

    keep(cues.shapes, cues.shape_at, cues.shape_clauses)
    keep(cues.relations, cues.relation_at)
    keep(cues.objects, cues.object_at, cues.object_clauses)


_RELATIVE_OPENERS = frozenset({"that", "which", "who", "where", "wherever", "whereever"})
"""A linking verb in a clause these open describes a thing of the command ("a shape that has
five sides", "just above where agent 9 is"); it states nothing of its own."""


def _states(words: list[str], clauses: list[int], q: int) -> bool:
    """True if the word at ``q`` is a linking, possessive or past-tense verb that makes a
    statement: not in a relative clause ("that is", "where agent 9 is": an opener at most four
    words before it, in its clause) nor in a clause of reason ("since agent 2 is our leader").
    "shaped like", "looking like" compare as "looks like" does ("a tower shaped like a star")."""
    compares = words[q] == "like" and q > 0 and words[q - 1] in ("shaped", "looking")
    if (words[q] not in STATEMENT_WORDS and not compares) or _opens_reason(words, clauses, q):
        return False
    if q > 0 and words[q - 1] in ("that", "which", "who"):
        return False
    return not any(
        words[k] in _RELATIVE_OPENERS - {"that", "which", "who"} and clauses[k] == clauses[q]
        for k in range(max(q - 4, 0), q)
    )


def _statement_clauses(words: list[str], clauses: list[int]) -> set[int]:
    """The clauses that state rather than ask: a statement verb (:func:`_states`), and no
    formation verb nor request word in the same clause ("agent 2 is at the center", "the
    diamond is done", "circling around is boring")."""
    stated = {clauses[q] for q in range(len(words)) if _states(words, clauses, q)}
    for clause in list(stated):
        own = [w for q, w in enumerate(words) if clauses[q] == clause]
        if any(w in REQUEST_WORDS for w in own) or _has_verb(own, set()):
            stated.discard(clause)
    return stated


def _set_background_aside(cues: _Cues, words: list[str], clauses: list[int]) -> frozenset[int]:
    """Drop what clauses of background say, when another clause of the sentence asks.

    "agent 2 is at the center; build a circle to the left of it", "the diamond is done; now
    switch to a circle around agent 7", "circling around is boring, just make a star above agent
    9": a clause that states (:func:`_statement_clauses`) beside one that names a shape and
    states nothing is background. Its shapes, relations and places are not the command's; an
    agent it names stays the object only for a pronoun of the asking clauses ("it", "its")
    that names no agent of its own. Returns the background clauses (none if no clause asks).
    """
    stated = _statement_clauses(words, clauses) | _condition_clauses(words, clauses)
    if not stated or not any(c not in stated for c in cues.shape_clauses):
        return frozenset()
    asking = [q for q in range(len(words)) if clauses[q] not in stated]
    refer_back = any(words[q] in PRONOUNS or words[q] in POSSESSIVES for q in asking) and not any(
        isinstance(o, int) and c not in stated for (o, _, _), c in zip(cues.objects,
                                                                        cues.object_clauses)
    )
    shapes = [k for k, c in enumerate(cues.shape_clauses) if c not in stated]
    for values in (cues.shapes, cues.shape_clauses, cues.shape_at):
        values[:] = [values[k] for k in shapes]
    relations = [k for k, q in enumerate(cues.relation_at) if clauses[q] not in stated]
    for values in (cues.relations, cues.relation_at):
        values[:] = [values[k] for k in relations]
    objects = [k for k, (o, _, _) in enumerate(cues.objects) if cues.object_clauses[k] not in stated
               or (isinstance(o, int) and refer_back)]
    for values in (cues.objects, cues.object_clauses, cues.object_at):
        values[:] = [values[k] for k in objects]
    if not cues.objects:
        # "until agent 8 returns, make a hexagon at the centre": the centre that read as
        # "around agent 8" is the arena's again once agent 8 is background
        for k, (value, weight, word) in enumerate(cues.relations):
            if value == "around" and (_entry(word) or _NO_ENTRY).kind is Kind.CENTER:
                cues.objects.append(("center", weight, word))
                cues.object_clauses.append(clauses[cues.relation_at[k]])
                cues.object_at.append(cues.relation_at[k])
                del cues.relations[k], cues.relation_at[k]
                break
    return frozenset(stated)


def _one_robot_moved(items: list[_Item], words: list[str], text: str) -> None:
    """Refuse a command that drives one robot: "drive robot 5 to the charging dock", "send
    agent 3 around the warehouse", "steer bot 2 in a circle". A verb of moving a vehicle
    (:data:`ONE_ROBOT_VERBS`) with one agent as its object orders that robot somewhere; it is
    another kind of command than a formation of the swarm ("put agent 1 in the middle of a
    triangle" places the formation, and stays one)."""
    for item in items:
        if item.kind != "ref":
            continue
        q = next((k for k in range(item.position - 1, max(item.position - 5, -1), -1)
                  if words[k] in ONE_ROBOT_VERBS), None)
        if q is not None and _agent_follows(words, q + 1, item.position + 1):
            raise ParseError(
                f"'{words[q]} {item.text}' moves one robot, which is another kind of command "
                f"than a formation (in {_quote(text)}); say e.g. 'form a circle around "
                f"{item.text}'"
            )


def _has_verb(words: list[str], skip: set[str]) -> bool:
    """True if a formation verb is typed, other than the words in ``skip``; "like" after a
    linking verb ("the robots look like a diamond") is a comparison, not the verb, and a verb's
    word after an article or a possessive is a noun ("a building", "the drawing", "our set")."""
    return any(
        _is_formation_verb(w) and w not in skip and w not in STATEMENT_WORDS
        and not (w == "like" and q > 0 and words[q - 1] in _LINKING)
        and not _noun_use(words, q)
        for q, w in enumerate(words)
    )


_NOUN_AFTER = frozenset({"a", "an", "the", "my", "our", "your", "their", "its"})
"""After these a word is a noun: "the Pentagon is a building in Virginia" has no verb "build"."""

_GERUND_AFTER = frozenset({"at", "about", "of", "for", "by", "from", "with", "without", "in",
                           "on"})
"""After these prepositions a verb's -ing form is a noun ("the best at building hexagons")."""


def _noun_use(words: list[str], q: int) -> bool:
    """True if a verb's word at ``q`` is used as a noun: after an article or a possessive ("a
    building", "our set"), or as an -ing form after a preposition ("good at making stars")."""
    before = words[q - 1] if q > 0 else ""
    return before in _NOUN_AFTER or (before in _GERUND_AFTER and words[q].endswith("ing"))


_LINKING = frozenset({"look", "looks", "looked", "seem", "seems", "seemed", "sound", "sounds",
                      "feel", "feels", "is", "are", "was", "were", "shaped", "looking",
                      "seeming"})
"""Verbs before a "like" of comparison."""


def _depicted(words: list[str], shape_words: set[str], text: str) -> None:
    """Refuse a shape put on another medium or talked about, not asked of the robots.

    "print the word circle", "draw a circle on the whiteboard", "can you draw me a picture of
    a star" (a depiction verb or a thing drawn on or of), "I hate pentagons" (a subject and an
    opinion verb, at most a word apart — "we really love hexagons" — and not after a modal as
    in "I'd like" or "I would like", with no formation verb besides).
    """
    for q, word in enumerate(words):
        nxt = words[q + 1] if q + 1 < len(words) else ""
        if word in DEPICTION_VERBS and not (word == "write" and nxt in _SIDE_SLOT_NEXT):
            raise ParseError(
                f"{word!r} puts a shape on something else, not the arena, in {_quote(text)}; "
                f"to move the robots say e.g. 'form a circle'"
            )
        if word in MEDIA_NOUNS:
            raise ParseError(
                f"{word!r}: the shape in {_quote(text)} is drawn, printed or named on something "
                f"else, not formed by the robots; say e.g. 'form a circle'"
            )
        if word in OPINION_VERBS and SUBJECTS & set(words[max(q - 2, 0):q]) and not _has_verb(
            words, shape_words | {word}
        ):
            raise ParseError(
                f"{_quote(text)} states an opinion ({word!r}), not a command; say "
                f"e.g. 'form a circle around agent 1'"
            )


def _formation_evidence(cues: _Cues, unknown: list[str], words: list[str], clauses: list[int],
                        text: str, background: frozenset[int] = frozenset()) -> None:
    """Refuse a sentence that names a shape but asks for no formation.

    A shape word alone is not intent: "erase all the files", "define pentagon", "that triangle
    looked crooked". A shape counts when the sentence also has a formation verb, a place or an
    agent to put it at, or nothing the parser does not know ("a circle, please"). A typo read
    as a shape needs a verb, a placement said outright, or a request in known words ("a
    diamnd please"; "fine, thanks" is no line); an everyday noun ("file", "box") outside a
    formation frame a placement said outright in known words ("send the file to agent 2" is
    none; "slower file" — "lower" read from a typo — is none either). A shape that qualifies a
    word the parser does not know ("a square house") needs a formation verb typed as such
    ("i live in a square house": "live" is one keystroke from "like"). A shape named
    with a formation noun in a request ("just a plain star formation please, nothing fancy")
    asks for it. A sentence with a linking, possessive or past-tense verb ("was", "has",
    "looked") and no formation verb describes, it does not ask ("a square has four equal
    sides"), unless the verb only describes the shape ("a shape that has five sides") or a
    reason ("since agent 2 is our leader, ...") or a clause of background beside a clause that
    asks (:func:`_set_background_aside`: its statement words are in ``background``).
    """
    shape_words = {word for _, _, word, _ in cues.shapes}
    verb = _has_verb(words, shape_words)
    # a verb's word used as a noun names a thing that is no formation ("a building shaped
    # like a pentagon"), like a word the parser does not know
    unknown = unknown + [w for q, w in enumerate(words) if _is_formation_verb(w)
                         and _noun_use(words, q)]
    if not verb and not any(w in REQUEST_WORDS for w in words):
        statement = next((w for q, w in enumerate(words) if _states(words, clauses, q)
                          and clauses[q] not in background), None)
        if statement is not None:
            raise ParseError(
                f"{_quote(text)} reads as a statement ({statement!r}), not a command; say e.g. "
                f"'form a circle around agent 1'"
            )
    placed = any(w > DEFAULT for _, w, _ in cues.relations + cues.objects)
    placed_firmly = cues.placed_exactly or any(
        w >= EXPLICIT for _, w, _ in cues.relations + cues.objects
    )
    asked = any(w in REQUEST_WORDS for w in words)
    framed = any(
        w in FORMATION_NOUNS and q > 0 and (_entry(words[q - 1]) or _NO_ENTRY).kind is Kind.SHAPE
        for q, w in enumerate(words)
    )
    enough = {
        "firm": placed or verb or not unknown or (asked and framed),
        "fuzzy": placed_firmly or verb or (asked and not unknown),
        "weak": placed_firmly and not unknown,
        "modifier": any(w in FORMATION_VERBS for w in words if w not in shape_words),
    }
    top = max(w for _, w, _, _ in cues.shapes)
    if any(weight == top and enough[grade] for _, weight, _, grade in cues.shapes):
        _depicted(words, shape_words, text)
        return
    shape, _, word, _ = next(c for c in cues.shapes if c[1] == top)
    raise ParseError(
        f"no formation asked for in {_quote(text)}: {word!r} is named, but no verb (form, "
        f"make, ...) or place says to form it; say e.g. 'form a {shape}'"
    )


_NO_ENTRY = Entry("", Kind.FILLER)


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


def _polite_question(words: list[str]) -> bool:
    """ "is it possible to make ...", "are you able to form ...": a request, not a question."""
    return any(
        words[k] in ABILITY_WORDS and words[k + 1] == "to" and _is_formation_verb(words[k + 2])
        for k in range(1, min(4, len(words) - 2))
    )


def _prefer_the_object_clause(cues: _Cues) -> None:
    """Of shapes said equally strongly in different clauses, the one beside the object wins.

    "back to square one: form a pentagon left of agent 1", "down the line we'll need more, but
    for now a star below agent 5": the clause that places the formation names its shape; a
    shape in another clause is an idiom or an aside. Shapes joined by "or"/"and" stay a tie
    ("a circle, or a square at the top" is two shapes), as do two shapes in the object's clause.
    """
    if not cues.shapes or not cues.objects or cues.coordinated:
        return
    top = max(w for _, w, _, _ in cues.shapes)
    leaders = [k for k, c in enumerate(cues.shapes) if c[1] == top]
    if len({cues.shapes[k][0] for k in leaders}) < 2:
        return
    strongest = max(w for _, w, _ in cues.objects)
    where = {cues.object_clauses[k] for k, o in enumerate(cues.objects) if o[1] == strongest}
    if len(where) != 1:
        return
    clause = where.pop()
    beside = {cues.shapes[k][0] for k in leaders if cues.shape_clauses[k] == clause}
    if len(beside) != 1:
        return
    for k in leaders:
        if cues.shape_clauses[k] != clause:
            shape, _, word, grade = cues.shapes[k]
            cues.shapes[k] = (shape, IMPLIED, word, grade)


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
    tokens, heard = _join_heard(tokenize(text))
    words = [t.text for t in tokens]
    clauses = [t.clause for t in tokens]
    items = [it for it in _concepts(tokens, heard) if not _go_ahead(words, it)]
    opening = words[0] if words else ""
    if (items and items[0].kind is Kind.QUESTION and not _opens_condition(
        words, clauses, items[0].position
    )) or (
        opening in _YES_NO and not _polite_question(words)
    ):
        raise ParseError(f"this is a question, not a command: {_quote(text)}")
    items, unknown = _read_in_context(items, words)
    items = _merge_numbers(items)
    items = _quantities(items, words)
    unknown = [w for w in unknown if w not in QUANTITY_UNITS and w not in _TURNED]
    items = _agent_references(items, text, words)
    items = _bare_agent_numbers(items, words)
    items = _describe_shapes(items)
    clauses = _run_on_clauses(words, clauses, items)
    items = _group_places(items, text, clauses, words)
    aside = _asides(words, clauses, items)
    if aside:
        items = [it for it in items if it.position not in aside]
    _one_robot_moved(items, words, text)
    _dropped_choice(words, clauses, items, text)
    cancel = _cancelled(words, clauses, items)
    if cancel is not None and not any(
        it.kind in _CHOICES and it.position > cancel for it in items
    ):
        raise ParseError(
            f"{words[cancel]!r}: the command is called off in {_quote(text)}; there is nothing "
            f"to carry out"
        )
    contrasted = _contrasted(words, clauses, items)
    if contrasted:
        items = [it for it in items if it.position not in contrasted]
    cues = _cues(items, text, words, clauses, frozenset(unknown))

    strongest = max((w for _, w, _, _ in cues.shapes), default=0.0)
    if strongest <= DEFAULT and cues.shape_nouns:
        raise ParseError(
            f"which shape? {cues.shape_nouns[0]!r} names none in {_quote(text)}; say e.g. "
            f"'a circle' or 'a {cues.shape_nouns[0]} with five sides'"
        )
    if not cues.shapes and cues.negated:
        raise ParseError(f"{cues.negated[0]!r} leaves no shape to form in {_quote(text)}")
    suggestion = _suggest_shape(unknown)
    if not cues.shapes or (suggestion and strongest <= DEFAULT):
        # no shape, or only a default one while an unknown word looks like a shape ("satr")
        raise ParseError(f"no shape in {_quote(text)}; allowed: {', '.join(SHAPES)}{suggestion}")
    _turn_by_45(cues, words, clauses)
    background = _set_background_aside(cues, words, clauses)
    _prefer_the_object_clause(cues)
    _formation_evidence(cues, unknown, words, clauses, text, background)
    if not cues.objects and cues.relations and cues.measured:
        raise ParseError(cues.measured[0])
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
    shapes = [(value, w, word) for value, w, word, _ in cues.shapes]
    for role, slot_cues in (("shape", shapes), ("preposition", cues.relations),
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
            said = list(dict.fromkeys(_canonical(name, v) for r, v, _ in evidence if r == name))
            first, second = said[:2] if len(said) >= 2 else (reading.value, reading.runner_up)
            raise ParseError(
                f"two different {name}s in {_quote(text)}: {first!r} and {second!r}; say only one"
            )
    return Command(slots["shape"].value, slots["preposition"].value, slots["object"].value)
