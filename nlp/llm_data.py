"""Training commands for the LLM backend's adapter, generated from the command schema.

The adapter must learn the schema, not the project's labelled sets, so its examples are drawn
here from the vocabulary of ``tasks/command.py``: for each slot value a few ways people say it
(synonyms, phrases, number words and ordinals), sentence templates that put them in different
orders, politeness, case and punctuation, keyboard typos, and the kinds of text the schema has
no command for (chatter, unknown shapes, an agent without its number, malformed numbers, two
shapes or objects, diagonals, "behind", negations, questions, a relation with no object).
The decisions where the schema is silent follow docs/nlp.md ("Decisions where the schema is
silent"). Nothing here is read from ``nlp/data``; the training command only passes the reported
sets' texts as ``exclude``, so that no template output that happens to equal one is trained on.
A seed makes a set reproducible.
"""

from __future__ import annotations

import random
from collections.abc import Iterable

from nlp.command_vectors import MAX_AGENT_NUMBER
from tasks.command import PLACES, PREPOSITIONS, SHAPES, Command

SHAPE_WORDS: dict[str, tuple[str, ...]] = {
    "circle": ("circle", "ring", "round formation", "circular formation", "circle formation",
               "loop", "round shape"),
    "square": ("square", "box", "box formation", "square formation", "four-sided square"),
    "triangle": ("triangle", "triangular formation", "three-sided shape", "triangle shape",
                 "shape with three sides", "polygon with three corners", "wedge"),
    "line": ("line", "row", "column", "single file", "straight line", "line formation", "queue"),
    "pentagon": ("pentagon", "five-sided shape", "5-sided polygon", "shape with five sides",
                 "polygon with 5 corners", "pentagonal formation"),
    "hexagon": ("hexagon", "hex", "six-sided shape", "6-sided figure", "shape with six sides",
                "hexagonal formation", "polygon with six vertices"),
    "diamond": ("diamond", "rhombus", "lozenge", "diamond shape", "diamond formation"),
    "star": ("star", "five-pointed star", "star shape", "star pattern", "star formation"),
}
"""Ways of naming each shape of ``tasks.command.SHAPES``."""

UNKNOWN_SHAPES: tuple[str, ...] = (
    "octagon", "heptagon", "rectangle", "oval", "ellipse", "dodecahedron", "cube", "sphere",
    "spiral", "cross", "arrow", "heart outline", "crescent", "trapezoid", "parallelogram", "zigzag",
    "kite", "nonagon", "decagon", "pyramid", "cone", "helix", "figure eight", "wave", "grid",
    "crown", "moon", "letter x", "spiral galaxy", "u shape", "v shape", "octagram",
)
"""Shapes the task controller cannot build: a command naming one is refused."""

AGENT_NOUNS: tuple[str, ...] = (
    "agent", "robot", "bot", "drone", "unit", "vehicle", "rover", "member", "machine",
    "agent", "robot", "agent",
)

_ONES = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten",
         "eleven", "twelve", "thirteen", "fourteen", "fifteen", "sixteen", "seventeen",
         "eighteen", "nineteen")
_TENS = ("", "", "twenty", "thirty", "forty", "fifty", "sixty", "seventy", "eighty", "ninety")
_ORD_ONES = {"one": "first", "two": "second", "three": "third", "five": "fifth",
             "eight": "eighth", "nine": "ninth", "twelve": "twelfth"}


def number_words(k: int, rng: random.Random | None = None) -> str:
    """English words for 0..999 ("one hundred and five")."""
    rng = rng or random.Random(k)
    if k < 20:
        return _ONES[k]
    if k < 100:
        tens, ones = divmod(k, 10)
        return _TENS[tens] + ((" " if rng.random() < 0.6 else "-") + _ONES[ones] if ones else "")
    hundreds, rest = divmod(k, 100)
    head = _ONES[hundreds] + " hundred"
    if not rest:
        return head
    return head + (" and " if rng.random() < 0.6 else " ") + number_words(rest, rng)


def ordinal_words(k: int, rng: random.Random | None = None) -> str:
    """English ordinal words for 1..999 ("twenty-first")."""
    words = number_words(k, rng)
    last = words.replace("-", " ").split()[-1]
    if last in _ORD_ONES:
        new = _ORD_ONES[last]
    elif last.endswith("y"):
        new = last[:-1] + "ieth"
    else:
        new = last + "th"
    return words[: len(words) - len(last)] + new


def ordinal_digits(k: int) -> str:
    """"1st", "22nd", "13th"."""
    if k % 100 in (11, 12, 13):
        return f"{k}th"
    return f"{k}" + {1: "st", 2: "nd", 3: "rd"}.get(k % 10, "th")


def _agent_number(rng: random.Random) -> int:
    roll = rng.random()
    if roll < 0.6:
        return rng.randint(0, 12)
    if roll < 0.85:
        return rng.randint(13, 99)
    return rng.randint(100, MAX_AGENT_NUMBER)


def agent_phrase(rng: random.Random, k: int) -> str:
    """One way of referring to agent K."""
    noun = rng.choice(AGENT_NOUNS)
    the = rng.choice(("the ", "the ", ""))
    forms = [
        f"{noun} {k}", f"{noun} {k}", f"{noun} {k}", f"{noun} #{k}", f"{noun} number {k}",
        f"{noun} no. {k}", f"{noun}{k}", f"{noun} {number_words(k, rng)}",
        f"{noun} number {number_words(k, rng)}", f"{noun}-{k}",
    ]
    if k >= 1:
        forms += [f"the {ordinal_words(k, rng)} {noun}", f"the {ordinal_digits(k)} {noun}",
                  f"{the}{noun} {k}"]
    return rng.choice(forms)


PLACE_PHRASES: dict[str, tuple[str, ...]] = {
    "center": ("the center", "the centre", "the middle", "the middle of the arena", "center",
               "the center of the map", "the origin", "the middle of the field", "centre",
               "the central point", "mid arena"),
    "top_left": ("the top left", "the top left corner", "the upper left", "the upper-left corner",
                 "the north-west", "the northwest corner", "top-left", "the top left of the arena",
                 "the upper left-hand corner"),
    "top_right": ("the top right", "the top right corner", "the upper right", "the north-east",
                  "the northeast corner", "top-right", "the upper right-hand corner",
                  "the top right of the map"),
    "bottom_left": ("the bottom left", "the bottom left corner", "the lower left",
                    "the south-west", "the southwest corner", "bottom-left",
                    "the lower left-hand corner"),
    "bottom_right": ("the bottom right", "the bottom right corner", "the lower right",
                     "the south-east", "the southeast corner", "bottom-right",
                     "the lower right-hand corner"),
    "top": ("the top", "the top edge", "the upper side", "the north", "the top of the arena",
            "the upper half", "the north side", "the top side of the map"),
    "bottom": ("the bottom", "the bottom edge", "the lower side", "the south", "the lower half",
               "the bottom of the field", "the south side"),
    "left": ("the left", "the left side", "the left edge", "the west", "the left-hand side",
             "the west side of the arena", "the left half"),
    "right": ("the right", "the right side", "the right edge", "the east", "the right-hand side",
              "the east side of the map", "the right half"),
}
"""Ways of naming each place of ``tasks.command.PLACES``, as the object of "at"."""

_AT_WORDS = ("at", "in", "on", "at", "in", "over at", "toward", "near")

RELATION_WORDS: dict[str, tuple[str, ...]] = {
    "around": ("around", "round", "surrounding", "encircling", "circling", "centered on",
               "centred on", "about"),
    "left_of": ("left of", "to the left of", "west of", "on the left of", "left side of",
                "to the west of", "on the left-hand side of"),
    "right_of": ("right of", "to the right of", "east of", "on the right of", "right side of",
                 "to the east of", "on the right-hand side of"),
    "above": ("above", "north of", "over", "on top of", "up from", "to the north of",
              "just above", "higher than"),
    "below": ("below", "under", "beneath", "underneath", "south of", "down from",
              "to the south of", "just below", "lower than"),
}
"""Ways of saying each preposition but "at" before an object."""

_VERBS = ("form", "make", "create", "build", "arrange yourselves in", "arrange the swarm in",
          "get into", "assemble into", "move into", "set up", "organize into", "spread out in",
          "put together", "go into", "position yourselves in", "form up in", "please form",
          "everyone make", "robots, form", "swarm, make", "all robots form", "I want",
          "can you make", "could you form", "let's make", "draw", "shape up into")
_GUARD_VERBS = ("surround", "encircle", "flank", "ring", "guard", "protect", "enclose")
_ARTICLES = ("a ", "a ", "an ", "the ", "")
_OPENERS = ("", "", "", "", "please ", "hey, ", "ok ", "now ", "swarm: ", "team, ", "alright, ",
            "could you ", "I'd like you to ", "go ahead and ", "quickly ")
_CLOSERS = ("", "", "", "", " please", " now", " thanks", " asap", " right away", ", thx",
            " immediately", " if you can")
_CHATTER = (
    "hello there", "hi", "how are you doing today", "what's the time", "tell me a story",
    "play a song", "open the door", "go home", "turn left", "turn right", "drive forward",
    "go backwards", "please stop", "halt", "wait", "thank you", 
    "what's the weather like", "good evening", "I like turtles", "the cat sat on the mat", "lorem ipsum dolor",
    "delete the folder", "rename the document", "back up the disk", "delete everything",
    "power off", "restart the computer", "run the tests", "print the logs", "save the map",
    "who made you", "what are you able to do", "help me please", "charge your batteries", "return to base",
    "follow me", "move to the top left", "drive to the corner", "move up", "go down",
    "fly to agent 3", "follow robot 6", "agent 7", "robot 4", "bottom right", "center",
    "surround", "circulate", "squash the bug", "ring the bell", "box the package", "line dance",
    "the starting line", "I am a star", "square the numbers", "circle back later",
    "make coffee", "order some food", "write an email",
    "dance", "sing a song", "explore the room", "scan the area", "look around",
    "wander around", "spin in place", "turn back", "come here", "go away", "land",
    "take off", "recharge", "sleep", "what is a circle?", "count the robots",
    "why is the sky blue", "where is robot 5 right now?", "which robot is closest",
    "what shapes can you make", "is agent 2 moving", "nice work", "good job",
    "asdf", "qwerty", "xyzzy", "hjkl uiop", "blah blah", "test", "ok", "yes", "no",
)
"""Text with no formation command in it (chatter, other robot orders, questions, noise)."""

_NEGATIONS = ("don't", "do not", "never", "stop trying to", "no need to", "please don't",
              "you shouldn't", "cancel the order to", "don't ever")
_WH = ("what is", "why would you", "how do you", "where should we", "who can", "when will you",
       "which robot will", "what happens if you", "how long does it take to")
_DIAGONALS = ("northwest of", "north-west of", "northeast of", "north-east of", "southwest of",
              "south-west of", "southeast of", "south-east of", "diagonally above",
              "up and to the left of")
_HEADING = ("behind", "in front of", "ahead of", "at the back of", "facing", "in the wake of")
_CORNERLESS = ("the top corner", "the corner", "a corner", "the bottom corner", "some corner",
               "one of the corners", "the left corner", "the side")
_NO_NUMBER = ("the robot", "the agent", "a robot", "the last robot", "the next drone",
              "the other bot", "some unit", "the leader", "my robot", "the closest robot",
              "the robots", "that drone", "robot number", "the previous agent", "the biggest bot")

_KEYBOARD = "qwertyuiop asdfghjkl zxcvbnm"


def _neighbours(ch: str) -> str:
    rows = _KEYBOARD.split()
    for row in rows:
        i = row.find(ch)
        if i >= 0:
            return row[max(i - 1, 0): i] + row[i + 1: i + 2]
    return ""


def typo(rng: random.Random, word: str) -> str:
    """One keyboard typo in a word of three letters or more (digits are left alone)."""
    if len(word) < 3 or not word.isalpha():
        return word
    i = rng.randrange(1, len(word)) if len(word) > 3 else rng.randrange(len(word))
    kind = rng.random()
    if kind < 0.3 and i < len(word) - 1:  # transposition
        return word[:i] + word[i + 1] + word[i] + word[i + 2:]
    if kind < 0.5:  # deletion
        return word[:i] + word[i + 1:]
    if kind < 0.65:  # doubling
        return word[:i] + word[i] + word[i:]
    near = _neighbours(word[i].lower())
    if kind < 0.85 and near:  # a neighbouring key instead
        return word[:i] + rng.choice(near) + word[i + 1:]
    if near:  # a neighbouring key inserted
        return word[:i] + rng.choice(near) + word[i:]
    return word


def add_typos(rng: random.Random, text: str, rate: float) -> str:
    words = text.split(" ")
    return " ".join(typo(rng, w) if rng.random() < rate else w for w in words)


def _surface(rng: random.Random, text: str) -> str:
    """Case, punctuation and typo noise on a clean sentence."""
    roll = rng.random()
    if roll < 0.4:  # a third of dev's commands have typos; typos must not read as noise
        text = add_typos(rng, text, rng.choice((0.1, 0.2, 0.3)))
    roll = rng.random()
    if roll < 0.08:
        text = text.upper()
    elif roll < 0.2:
        text = text[:1].upper() + text[1:]
    elif roll < 0.24:
        text = text.title()
    roll = rng.random()
    if roll < 0.25:
        text += rng.choice(("!", ".", "!!", "!!!", "?", "...", " :)", ";"))
    return text


def _shape_np(rng: random.Random, shape: str) -> str:
    word = rng.choice(SHAPE_WORDS[shape])
    article = rng.choice(_ARTICLES)
    if article == "a " and word[0] in "aeiou":
        article = "an "
    if article == "an " and word[0] not in "aeiou":
        article = "a "
    adjective = rng.choice(("", "", "", "", "nice ", "big ", "small ", "tight ", "perfect ",
                            "regular ", "wide "))
    return f"{article}{adjective}{word}" if article else f"{adjective}{word}"


def _command_text(rng: random.Random, command: Command, agent: str | None) -> str:
    """A sentence that says ``command``; ``agent`` is its phrase for an agent object."""
    shape, prep, obj = command.shape, command.preposition, command.object
    np_ = _shape_np(rng, shape)
    verb = rng.choice(_VERBS)
    if agent is None:
        place = rng.choice(PLACE_PHRASES[obj])
        if prep == "at":
            if obj == "center" and rng.random() < 0.3:
                target = rng.choice(("", "", " in the middle", " at the center", " centrally"))
            else:
                target = f" {rng.choice(_AT_WORDS)} {place}"
            if place.startswith("the ") and rng.random() < 0.15:
                target = target.replace(" the ", " ", 1)
        else:  # "left of the arena" is the place itself; a relation takes a plain place
            place = rng.choice([p for p in PLACE_PHRASES[obj] if " of the " not in p])
            target = f" {rng.choice(RELATION_WORDS[prep])} {place}"
    elif prep == "around" and rng.random() < 0.35:
        templates = (
            f"put {agent} in the middle of {np_}", f"surround {agent} with {np_}",
            f"{agent} should be surrounded by {np_}", f"{np_} with {agent} in the centre",
            f"{np_} with {agent} in the middle", f"encircle {agent} with {np_}",
            f"{np_} centered on {agent}", f"{verb} {np_}, {agent} in the middle",
            f"{np_} around {agent}", f"{agent} in the center of {np_}",
            f"{verb} {np_} at {agent}", f"{verb} {np_} with {agent} at its center",
            f"{rng.choice(_GUARD_VERBS)} {agent} with {np_}", f"escort {agent} in {np_}",
            f"{agent} {rng.choice(_GUARD_VERBS)} with {np_}",
        )
        text = rng.choice(templates)
        return rng.choice(_OPENERS) + text + rng.choice(_CLOSERS)
    else:
        target = f" {rng.choice(RELATION_WORDS[prep])} {agent}"
    roll = rng.random()
    if roll < 0.55:
        text = f"{verb} {np_}{target}"
    elif roll < 0.8:
        text = f"{np_}{target}"
    elif target:
        text = f"{target.strip()}, {verb} {np_}" if rng.random() < 0.5 else f"{target.strip()} {np_}"
    else:
        text = f"{verb} {np_}"
    return rng.choice(_OPENERS) + text + rng.choice(_CLOSERS)


def _special_command(rng: random.Random) -> tuple[str, Command]:
    """Verbs that imply a shape: "surround agent 4", "line up ...", "gather around ..."."""
    k = _agent_number(rng)
    agent = agent_phrase(rng, k)
    roll = rng.random()
    if roll < 0.35:
        verb = rng.choice(("surround", "encircle", "circle", "gather around", "gather round",
                           "orbit", "ring", "circle around", "everyone surround", "guard"))
        return f"{verb} {agent}", Command("circle", "around", f"agent {k}")
    if roll < 0.7:
        prep = rng.choice(PREPOSITIONS)
        if prep == "at":
            obj = rng.choice(PLACES)
            place = rng.choice(PLACE_PHRASES[obj])
            tail = "" if obj == "center" and rng.random() < 0.3 else f" {rng.choice(_AT_WORDS)} {place}"
            verb = rng.choice(("line up", "get in line", "form a line", "queue up", "fall in line"))
            return f"{verb}{tail}", Command("line", "at", obj)
        verb = rng.choice(("line up", "get in line", "queue up", "everyone line up"))
        if rng.random() < 0.5:
            return f"{verb} {rng.choice(RELATION_WORDS[prep])} {agent}", Command(
                "line", prep, f"agent {k}")
        obj = rng.choice(PLACES)
        return f"{verb} {rng.choice(RELATION_WORDS[prep])} {rng.choice(PLACE_PHRASES[obj])}", \
            Command("line", prep, obj)
    shape = rng.choice(SHAPES)
    verb = rng.choice(("line up in", "get in line as", "line up to make"))
    if rng.random() < 0.5:
        return f"{verb} {_shape_np(rng, shape)} around {agent}", Command(shape, "around",
                                                                       f"agent {k}")
    return f"{verb} {_shape_np(rng, shape)}", Command(shape, "at", "center")


def random_command(rng: random.Random) -> tuple[str, Command]:
    """One generated command and its text."""
    if rng.random() < 0.1:
        text, command = _special_command(rng)
        return _surface(rng, text), command
    shape = rng.choice(SHAPES)
    if rng.random() < 0.5:
        k = _agent_number(rng)
        prep = rng.choice(("around", "around", "left_of", "right_of", "above", "below"))
        command = Command(shape, prep, f"agent {k}")
        text = _command_text(rng, command, agent_phrase(rng, k))
    else:
        obj = rng.choice(PLACES)
        prep = "at" if rng.random() < 0.8 else rng.choice(
            ("around", "left_of", "right_of", "above", "below"))
        command = Command(shape, prep, obj)
        text = _command_text(rng, command, None)
    return _surface(rng, text), command


def _bad_number(rng: random.Random) -> str:
    k = rng.randint(1, 99)
    return rng.choice((
        f"-{k}", f"{k}.5", f"{k}.{rng.randint(1, 9)}", f"1e{rng.randint(3, 12)}",
        f"{rng.randint(MAX_AGENT_NUMBER + 1, 99999)}", "one million", "twelve thousand",
        f"{k}/{k + 1}", "three and a half", "minus two", "a billion", f"{k},5",
        f"{rng.randint(1, 9)} thousand", "infinity", "pi", "-1",
    ))


def random_refusal(rng: random.Random) -> str:
    """One generated text that is not a formation command."""
    k = _agent_number(rng)
    agent = agent_phrase(rng, k)
    shape = rng.choice(SHAPES)
    np_ = _shape_np(rng, shape)
    verb = rng.choice(_VERBS[:12])
    place = rng.choice(PLACE_PHRASES[rng.choice(PLACES)])
    roll = rng.random()
    if roll < 0.22:
        text = rng.choice(_CHATTER)
    elif roll < 0.34:
        bad = rng.choice(UNKNOWN_SHAPES)
        article = "an" if bad[0] in "aeiou" else "a"
        text = rng.choice((f"{verb} {article} {bad}", f"{verb} {article} {bad} around {agent}",
                           f"{article} {bad} at {place}", f"{bad} formation {rng.choice(RELATION_WORDS['left_of'])} {agent}",
                           f"{verb} {article} {bad} shape"))
    elif roll < 0.44:
        text = rng.choice((f"{verb} {np_} around {rng.choice(_NO_NUMBER)}",
                           f"{np_} {rng.choice(RELATION_WORDS[rng.choice(PREPOSITIONS[2:])])} {rng.choice(_NO_NUMBER)}",
                           f"surround {rng.choice(_NO_NUMBER)}"))
    elif roll < 0.54:
        noun = rng.choice(AGENT_NOUNS)
        text = rng.choice((f"{verb} {np_} around {noun} {_bad_number(rng)}",
                           f"{np_} {rng.choice(RELATION_WORDS['above'])} {noun} {_bad_number(rng)}"))
    elif roll < 0.61:
        other = rng.choice([s for s in SHAPES if s != shape])
        text = rng.choice((f"{verb} {np_} or {_shape_np(rng, other)}",
                           f"{verb} {np_} and {_shape_np(rng, other)}",
                           f"{shape} {other} {rng.choice([s for s in SHAPES if s not in (shape, other)])}",
                           f"{np_} or {_shape_np(rng, other)} around {agent}"))
    elif roll < 0.68:
        k2 = _agent_number(rng)
        text = rng.choice((f"{verb} {np_} around {agent} and {agent_phrase(rng, k2)}",
                           f"{verb} {np_} between {agent} and {agent_phrase(rng, k2)}",
                           f"{np_} between {place} and {agent}",
                           f"{verb} {np_} around {agent} or {agent_phrase(rng, k2)}"))
    elif roll < 0.74:
        text = f"{verb} {np_} {rng.choice(_DIAGONALS)} {agent}"
    elif roll < 0.79:
        text = f"{verb} {np_} {rng.choice(_HEADING)} {agent}"
    elif roll < 0.86:
        text = f"{rng.choice(_NEGATIONS)} {verb} {np_} {rng.choice(RELATION_WORDS['around'][:2])} {agent}"
        if rng.random() < 0.4:
            text = f"{rng.choice(_NEGATIONS)} {rng.choice(('form', 'make', 'build'))} {np_}"
    elif roll < 0.91:
        text = f"{rng.choice(_WH)} {rng.choice(('form', 'make', 'build'))} {np_}" + rng.choice(
            ("?", "", f" around {agent}?", f" at {place}?"))
    elif roll < 0.95:
        relation = rng.choice(("above", "below", "left of", "right of", "to the left of",
                               "north of", "under", "next to", "near"))
        text = f"{verb} {np_} {relation}"
    elif roll < 0.98:
        text = f"{verb} {np_} in {rng.choice(_CORNERLESS)}"
    else:
        text = " ".join("".join(rng.choice("abcdefghijklmnopqrstuvwxyz")
                                for _ in range(rng.randint(2, 8))) for _ in range(rng.randint(1, 4)))
    return _surface(rng, text)


def _distinct(n: int, exclude: Iterable[str], draw) -> list[tuple[str, Command | None]]:
    """``n`` pairs from ``draw(count so far)`` whose texts are new and not in ``exclude``."""
    seen: set[str] = {text.lower() for text in exclude}
    out: list[tuple[str, Command | None]] = []
    while len(out) < n:
        text, command = draw(len(out))
        key = text.lower()
        if key in seen or not text.strip():
            continue
        seen.add(key)
        out.append((text, command))
    return out


def generate(n: int, seed: int = 0, refusal_share: float = 0.25,
             exclude: Iterable[str] = ()) -> list[tuple[str, Command | None]]:
    """``n`` distinct (text, Command or None) pairs; None means the text must be refused.

    ``exclude``: texts never to yield (compared lower-cased), e.g. those of the reported sets,
    which a template can happen to write word for word ("form a line").
    """
    rng = random.Random(seed)
    return _distinct(n, exclude, lambda _: (random_refusal(rng), None)
                     if rng.random() < refusal_share else random_command(rng))

_CANCELLERS = ("never mind", "cancel that", "scratch that", "forget it", "actually, don't",
               "no wait, cancel", "abort", "belay that order", "ignore that")
_FILE_ORDERS = ("save the {s} to a file", "export the {s} as a csv", "delete {s}.json",
                "open the file {s}.txt", "load the {s} config file", "write the {s} to disk",
                "rename {s}.png", "print the {s} log")
_MEDIUMS = ("on the whiteboard", "on paper", "in my notebook", "on the screen", "in the sand",
            "with a pencil")
_LONE_TRIPS = ("drive {a} to {p}", "move {a} to {p}", "send {a} to {p}", "{a}, go to {p}",
               "fly {a} over to {p}", "park {a} at {p}", "take {a} to the charging dock")
_STATEMENTS = ("I hate {s}s", "{s}s are boring", "the {s} looks nice", "that was a good {s}",
               "a {s} has corners", "my favourite shape is the {s}", "we formed a {s} yesterday")


def refusal_of_the_conventions(rng: random.Random) -> str:
    """A non-command of a kind the refusal conventions name (docs/nlp.md, "Decisions where the
    schema is silent") that :func:`random_refusal` does not write: cancelled commands, file
    orders, one robot driven somewhere, the last/next robot, statements about a shape, drawing on
    another medium, more wh-questions and "stop" negations; otherwise :func:`random_refusal`."""
    k = _agent_number(rng)
    agent = agent_phrase(rng, k)
    shape = rng.choice(SHAPES)
    np_ = _shape_np(rng, shape)
    place = rng.choice(PLACE_PHRASES[rng.choice(PLACES)])
    roll = rng.random()
    if roll < 0.12:
        said = random_command(rng)[0] if rng.random() < 0.4 else \
            f"{rng.choice(_VERBS[:12])} {np_} around {agent}"
        text = rng.choice((f"{said}... {rng.choice(_CANCELLERS)}",
                           f"{rng.choice(_CANCELLERS)}, no {shape}",
                           f"{rng.choice(('cancel', 'abort', 'forget', 'undo'))} the {shape}",
                           f"{said}, no wait, never mind"))
    elif roll < 0.2:
        text = rng.choice(_FILE_ORDERS).format(s=shape)
    elif roll < 0.3:
        text = rng.choice(_LONE_TRIPS).format(a=agent, p=place)
    elif roll < 0.38:
        who = rng.choice(("the last robot", "the next robot", "the last agent", "the next one",
                          "the next agent", "the last drone", "the previous robot"))
        text = rng.choice((f"{rng.choice(_VERBS[:12])} {np_} around {who}",
                           f"{np_} {rng.choice(RELATION_WORDS['left_of'])} {who}",
                           f"surround {who}"))
    elif roll < 0.45:
        text = rng.choice(_STATEMENTS).format(s=shape)
    elif roll < 0.5:
        text = f"{rng.choice(('draw', 'print', 'sketch', 'paint'))} {np_} {rng.choice(_MEDIUMS)}"
    elif roll < 0.57:
        text = rng.choice((f"what does {np_} look like", f"how many robots are in {np_}?",
                           f"which shape is {agent} in?", f"where is the {shape}?",
                           f"why did you make {np_}?", f"who formed the {shape}?"))
    elif roll < 0.62:
        text = rng.choice((f"stop forming {np_}", f"stop the {shape}", "stop the formation",
                           f"stop making {np_} around {agent}"))
    else:
        return random_refusal(rng)
    return _surface(rng, text)


def generate_balanced(n: int, seed: int = 0,
                      exclude: Iterable[str] = ()) -> list[tuple[str, Command | None]]:
    """``n`` distinct (text, Command or None) pairs, half of them to refuse, for training the
    refusal decision on its own (:mod:`nlp.llm_refusal_head`): commands as :func:`generate`
    writes them, non-commands from :func:`refusal_of_the_conventions`, alternating."""
    rng = random.Random(seed)
    return _distinct(n, exclude, lambda count: (refusal_of_the_conventions(rng), None)
                     if count % 2 else random_command(rng))


_SHORT_PLACES: dict[str, tuple[str, ...]] = {
    "top_left": ("top left", "upper left", "nw corner", "top-left", "northwest"),
    "top_right": ("top right", "upper right", "ne corner", "top-right", "northeast"),
    "bottom_left": ("bottom left", "lower left", "sw corner", "bottom-left", "southwest"),
    "bottom_right": ("bottom right", "lower right", "se corner", "bottom-right", "southeast"),
    "top": ("the top", "top", "north", "the top edge"),
    "bottom": ("the bottom", "bottom", "south", "the bottom edge"),
    "left": ("the left", "left side", "west", "the left edge"),
    "right": ("the right", "right side", "east", "the right edge"),
    "center": ("the center", "center", "the middle", "centre", "middle"),
}
"""Places as a hurried user types them ("line at the top", "star top left")."""

_SHORT_VERBS = ("form", "make", "form", "make", "do", "build", "create", "get in", "", "")


def short_command(rng: random.Random) -> tuple[str, Command]:
    """A command as short and bare as most refusals are: "form a circle", "square around 7",
    "line at the top", "hex left of bot 2" — so that a short text is no sign of a refusal.
    The decisions are docs/nlp.md's: no place is ``at center``; a number right after a
    relation in a sentence with a shape is an agent."""
    shape = rng.choice(SHAPES)
    word = rng.choice(SHAPE_WORDS[shape][:3])
    verb = rng.choice(_SHORT_VERBS)
    article = rng.choice(("a ", "a ", "", "the "))
    if article == "a " and word[0] in "aeiou":
        article = "an "
    np_ = f"{verb} {article}{word}".strip()
    roll = rng.random()
    if roll < 0.3:
        return np_, Command(shape, "at", "center")
    if roll < 0.55:
        k = _agent_number(rng)
        prep = rng.choice(("around", "around", "left_of", "right_of", "above", "below"))
        relation = rng.choice(RELATION_WORDS[prep][:3])
        who = str(k) if rng.random() < 0.4 else f"{rng.choice(AGENT_NOUNS[:4])} {k}"
        return f"{np_} {relation} {who}", Command(shape, prep, f"agent {k}")
    if roll < 0.85:
        obj = rng.choice(PLACES)
        at = rng.choice(("at ", "in ", "on ", "", "at "))
        return f"{np_} {at}{rng.choice(_SHORT_PLACES[obj])}", Command(shape, "at", obj)
    k = _agent_number(rng)
    return f"{word} {rng.choice(AGENT_NOUNS[:4])} {k}", Command(shape, "around", f"agent {k}")


_SPOKEN_NOUNS = ("agent", "robot", "bot", "drone", "unit", "agent", "robot")


def _spoken_number(rng: random.Random) -> int:
    roll = rng.random()
    if roll < 0.7:
        return rng.randint(0, 20)
    return rng.randint(21, 99) if roll < 0.9 else rng.randint(100, MAX_AGENT_NUMBER)


def spoken_agent(rng: random.Random, k: int) -> str:
    """Agent K as people say it rather than type it: "agent one", "robot number seven", "the
    second robot", "the 3rd drone", "bot 3" (:func:`agent_phrase` writes words for a share only;
    the words are where the heads' agent digits failed)."""
    noun = rng.choice(_SPOKEN_NOUNS)
    forms = [f"{noun} {number_words(k, rng)}", f"{noun} {number_words(k, rng)}",
             f"{noun} number {number_words(k, rng)}", f"the {noun} {number_words(k, rng)}",
             f"{noun} {k}"]
    if k >= 1:
        forms += [f"the {ordinal_words(k, rng)} {noun}", f"the {ordinal_words(k, rng)} {noun}",
                  f"the {ordinal_digits(k)} {noun}"]
    return rng.choice(forms)


def spoken_agent_command(rng: random.Random) -> tuple[str, Command]:
    """A command about an agent said in words, every relation equally often."""
    k = _spoken_number(rng)
    prep = rng.choice([p for p in PREPOSITIONS if p != "at"])
    command = Command(rng.choice(SHAPES), prep, f"agent {k}")
    return _command_text(rng, command, spoken_agent(rng, k)), command


_AROUND_VERBS = ("surround", "encircle", "gather around", "gather round", "circle around",
                 "form around", "form up around", "get around", "everyone around",
                 "all robots surround", "orbit", "close in around", "make a formation around",
                 "form a formation around", "arrange yourselves around", "spread out around",
                 "around", "position yourselves around", "group around", "circle", "ring")


def implied_circle(rng: random.Random) -> tuple[str, Command]:
    """An ``around``-word with no shape: a circle (docs/nlp.md: "surround agent 4", "gather
    around the center", "form a formation around agent 2"); a place is literal ("surround the
    top left corner" is ``around top_left``)."""
    verb = rng.choice(_AROUND_VERBS)
    opener = rng.choice(("", "", "", "", "", "please ", "team, ", "ok "))
    closer = rng.choice(("", "", "", "", "", " please", " thanks", " right away"))  # "the right now"
    if rng.random() < 0.7:
        k = _agent_number(rng)
        who = spoken_agent(rng, k) if rng.random() < 0.4 else agent_phrase(rng, k)
        return f"{opener}{verb} {who}{closer}", Command("circle", "around", f"agent {k}")
    if verb in ("circle", "ring"):  # "ring the top left" may be a ring at it
        verb = "gather around"
    obj = rng.choice(PLACES)
    place = rng.choice([p for p in PLACE_PHRASES[obj] if " of the " not in p])
    return f"{opener}{verb} {place}{closer}", Command("circle", "around", obj)


MIRROR = {"left_of": "right_of", "right_of": "left_of", "above": "below", "below": "above"}
"""Each directed relation and its opposite."""


def mirrored_commands(rng: random.Random) -> list[tuple[str, Command]]:
    """A relation command and its mirror ("... above robot 4" and "... below robot 4"), drawn
    from the same random state so that mostly only the relation's words differ: the two
    directions of every relation equally often, side by side (the heads flipped them)."""
    shape, prep = rng.choice(SHAPES), rng.choice(tuple(MIRROR))
    k = _agent_number(rng)
    obj = f"agent {k}" if rng.random() < 0.75 else rng.choice(PLACES)
    spoken = rng.random() < 0.3
    state = rng.getstate()
    out = []
    for relation in (prep, MIRROR[prep]):
        rng.setstate(state)
        command = Command(shape, relation, obj)
        agent = None if command.agent is None else \
            spoken_agent(rng, k) if spoken else agent_phrase(rng, k)
        out.append((_surface(rng, _command_text(rng, command, agent)), command))
    return out


def generate_for_heads(n: int, seed: int = 0,
                       exclude: Iterable[str] = ()) -> list[tuple[str, Command | None]]:
    """``n`` distinct (text, Command or None) pairs for the slot heads (:mod:`nlp.llm_slot_heads`):
    half of them to refuse (:func:`refusal_of_the_conventions`), half commands: two fifths short
    and bare (:func:`short_command`, typo'd as often as the rest), so that neither the length
    nor the typos of a text say whether it is a command; agents said in words
    (:func:`spoken_agent_command`), the implied circle (:func:`implied_circle`), relations with
    their mirrors (:func:`mirrored_commands`), and the rest from :func:`random_command`."""
    rng = random.Random(seed)
    pending: list[tuple[str, Command]] = []

    def draw(count: int) -> tuple[str, Command | None]:
        if count % 2:
            return refusal_of_the_conventions(rng), None
        if pending:
            return pending.pop()
        roll = rng.random()
        if roll < 0.4:
            text, command = short_command(rng)
        elif roll < 0.52:
            text, command = spoken_agent_command(rng)
        elif roll < 0.64:
            text, command = implied_circle(rng)
        elif roll < 0.76:
            first, second = mirrored_commands(rng)
            pending.append(second)
            return first
        else:
            return random_command(rng)
        return _surface(rng, text), command

    return _distinct(n, exclude, draw)
