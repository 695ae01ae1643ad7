"""The parser's word lists: every surface word it knows, with its kind and canonical value.

The canonical values come from ``tasks.command`` (SHAPES, PREPOSITIONS, PLACES); these tables
only map English words onto them, so adding a shape is one edit in ``tasks/`` plus its words
here (docs/architecture.md). Each kind is its own small vocabulary, and the stop-words are part of the
table on purpose: a word that is *exactly* a stop-word ("for", "from", "round") is never
fuzzily read as a nearby concept ("four", "form", "around" → circle).

Decisions where the schema is silent (documented in ``nlp/__init__.py`` too):

* ``around``-words ("around", "surround", "encircle", "orbit", "flank", ...) imply a circle
  when no shape is named ("gather around agent 3" → circle around agent 3).
* "line up" implies a line when no other shape is named ("line up in a square" → square).
* Shapes the controller cannot build ("rectangle", "oval", "octagon", ...) are refused with a
  suggestion of the nearest shape it can build, never silently swapped.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from tasks.command import PLACES, PREPOSITIONS, SHAPES


class Kind(Enum):
    """What role a word can play in a command."""

    SHAPE = "shape"  # value: a canonical shape
    UNKNOWN_SHAPE = "unknown_shape"  # value: the nearest buildable shape, for "did you mean"
    SHAPE_NOUN = "shape_noun"  # "polygon", "shape", "figure": a shape still to be described
    AROUND = "around"  # relation word meaning 'around' (implies a circle if no shape is named)
    RELATION = "relation"  # value: above / below (words that need no "of")
    SIDE = "side"  # value: left / right / top / bottom (a place, or a relation before "of")
    CORNER = "corner"  # value: a corner place named by one word ("northwest")
    CORNER_WORD = "corner_word"  # "corner": needs a vertical and a horizontal side
    CENTER = "center"  # the middle: a place, or "agent K in the middle of a <shape>"
    INSIDE = "inside"  # "inside", "within": like CENTER but never the object of a relation
    OF = "of"  # joins a side to its object ("left of", "north of", "top of")
    AGENT = "agent"  # a singular agent noun: wants a number
    COLLECTIVE = "collective"  # the swarm itself ("robots", "everyone", "each", "all")
    NUMBER_MARK = "number_mark"  # "number", "no", "#": introduces an agent number
    CARDINAL = "cardinal"  # value: int
    ORDINAL = "ordinal"  # value: int
    SCALE = "scale"  # value: int multiplier ("hundred")
    TOO_BIG = "too_big"  # "thousand", "million", "infinity": numbers no swarm has
    FRACTION = "fraction"  # "half", "point", "minus": not a whole non-negative number
    LAST = "last"  # "the last robot": the number depends on the swarm size
    SIDED = "sided"  # "five-sided", "five-pointed": consumes the number before it
    UP = "up"  # "line up"
    NEGATION = "negation"  # "don't", "stop", "cancel": not a command to carry out
    QUESTION = "question"  # wh-words opening a question
    UNSUPPORTED = "unsupported"  # value: why ("between", "behind", "in front of")
    PLACE_NOUN = "place_noun"  # "side", "edge", "half": part of a place phrase, no value
    ARENA = "arena"  # the arena itself: "left of the arena" is a place, not a relation
    AT = "at"  # "at", "on", "in", "to": no slot, but what follows is likely a place
    NEAR_MISS = "near_miss"  # an English word spelled like a concept word ("squash"): a filler
    FILLER = "filler"  # stop-words and politeness: carry no slot


@dataclass(frozen=True)
class Entry:
    """One surface word: its kind and, where it has one, its canonical value."""

    word: str
    kind: Kind
    value: str | int | None = None


_SHAPE_WORDS: dict[str, tuple[str, ...]] = {
    "circle": ("circle", "circles", "circular", "ring", "rings", "loop", "circlet"),
    "square": ("square", "squares", "box", "boxes", "quadrate"),
    "triangle": ("triangle", "triangles", "triangular", "trigon"),
    "line": ("line", "lines", "row", "rows", "column", "columns", "queue", "file", "linear",
             "lineup"),
    "pentagon": ("pentagon", "pentagons", "pentagonal"),
    "hexagon": ("hexagon", "hexagons", "hexagonal", "hex"),
    "diamond": ("diamond", "diamonds", "rhombus", "rhomb", "rhombic", "lozenge"),
    "star": ("star", "stars", "starry", "pentagram", "pentagrams"),  # the star is a pentagram
}

_UNKNOWN_SHAPES: dict[str, str] = {
    "rectangle": "square", "rectangular": "square", "oblong": "square", "cube": "square",
    "trapezoid": "square", "trapezium": "square", "quadrilateral": "square",
    "quadrangle": "square", "tetragon": "square",
    "oval": "circle", "ellipse": "circle", "elliptical": "circle", "sphere": "circle",
    "semicircle": "circle", "arc": "circle", "crescent": "circle", "donut": "circle",
    "spiral": "circle", "cylinder": "circle", "globe": "circle",
    "octagon": "hexagon", "heptagon": "hexagon", "septagon": "hexagon", "nonagon": "hexagon",
    "decagon": "hexagon", "dodecagon": "hexagon", "dodecahedron": "hexagon",
    "octahedron": "diamond", "parallelogram": "diamond",
    "kite": "diamond", "rhomboid": "diamond", "pyramid": "triangle", "cone": "triangle",
    "tetrahedron": "triangle", "wedge": "triangle", "hexagram": "star",
    "asterisk": "star", "heart": "circle", "cross": "star", "arrow": "triangle",
    "zigzag": "line", "wave": "line", "curve": "line", "helix": "circle",
    "cuboid": "square", "prism": "triangle", "blob": "circle", "smiley": "circle",
}

REGULAR_SHAPES: dict[str, str] = {
    "quadrilateral": "square", "quadrangle": "square", "tetragon": "square",
}
"""Polygons the controller cannot build in general but can when "regular" (equal sides and
angles): "a regular quadrilateral" is a square; a quadrilateral alone is refused."""

_SHAPE_NOUNS = ("polygon", "polygons", "shape", "shapes", "figure", "figures")
"""Nouns that ask for a shape without naming it: "a polygon with five sides", "a round shape"."""

FORMATION_NOUNS = frozenset({
    *_SHAPE_NOUNS, "formation", "formations", "pattern", "configuration", "layout",
    "arrangement", "outline",
})
"""Nouns of a formation: after "round" they make it the adjective circular ("a round shape")."""

FORMATION_VERBS = frozenset({
    "form", "forming", "make", "making", "create", "creating", "build", "building", "arrange",
    "arranging", "assemble", "assembling", "gather", "gathering", "group", "organize",
    "organise", "put", "putting", "place", "placing", "position", "positioning", "set",
    "setup", "lay", "get", "getting", "go", "going", "move", "moving", "come", "take", "stand",
    "stay", "spread", "align", "aligning", "deploy", "deploying", "want", "wanna", "need",
    "like", "try", "draw", "trace", "assume", "adopt", "become", "turn", "fall",
    "keep", "hold", "start", "begin", "navigate", "travel", "proceed", "relocate",
    "reposition", "rearrange", "regroup", "surround", "encircle", "orbit", "flank", "enclose",
    # verbs of changing from one formation to another ("now switch to a circle")
    "switch", "switching", "change", "changing", "transform", "transforming", "morph",
    "morphing", "shift", "shifting", "convert", "reshape", "reform", "transition",
})
"""Verbs of forming: a shape named in a sentence that has none of these, no placement and a
word the parser does not know ("define pentagon", "please delete the circle") is no formation
command."""

REQUEST_WORDS = frozenset({
    "please", "pls", "plz", "kindly", "lets", "let", "can", "could", "would", "will", "should",
    "must", "shall", "do",
})
"""Words of a request: they make a sentence with "is" or "was" no statement ("the robots should
be in a circle"), but ask for no formation on their own ("please delete the circle")."""

STATEMENT_WORDS = frozenset({
    "was", "were", "is", "are", "isnt", "arent", "looked", "looks", "seemed", "seems",
    "appeared", "appears", "had", "has", "hasnt", "look", "seem", "resemble", "resembles",
    # pasts of formation verbs, which a typo reading would take for the verb ("drew": draw)
    "drew", "fell", "held", "came", "went", "took", "made", "formed", "built", "stood",
})
"""Linking, possessive and past-tense verbs: a sentence with one of these and no formation verb
describes ("the star of the show was agent 6", "a square has four equal sides"); it asks for
nothing. After "that"/"which" they describe the shape asked for ("a shape that has 5 sides")."""

SUBORDINATORS = frozenset({
    "because", "since", "as", "although", "though", "while", "whereas", "given", "cause",
    "cuz", "coz", "bc",
})
"""Opening a clause, these give a reason or background ("because agent 4 can't move, ..."):
a negation or a statement in that clause is about the reason, not the command."""

ABILITY_WORDS = frozenset({"possible", "able", "ok", "okay", "way", "chance"})
""""is it possible to make ...", "are you able to form ...": a yes/no question that is a polite
request, like "can you make ..."."""

DEPICTION_VERBS = frozenset({
    "print", "prints", "printing", "write", "writes", "writing", "spell", "spelling", "paint", "painting", "sketch", "doodle", "colour", "color", "engrave", "carve",
    "scribble", "tattoo", "stamp", "embroider", "knit", "bake",
})
"""Verbs that put a shape on something other than the arena ("print the word circle", "paint
a star"): the robots are not asked to move."""

MEDIA_NOUNS = frozenset({
    "whiteboard", "blackboard", "chalkboard", "paper", "notebook", "napkin", "page", "sheet",
    "poster", "picture", "pictures", "drawing", "image", "photo", "painting", "word", "words",
    "letter", "letters", "logo", "emoji", "icon", "symbol", "sticker", "diagram", "slide",
    "cake", "shirt", "tshirt", "card", "envelope", "sand", "snow", "chalk", "crayon", "pencil",
    "pen", "marker", "ink", "font", "text",
})
"""Things a shape is drawn on, with or of ("draw a circle on the whiteboard", "a picture of a
star", "the word circle"): a shape there is a depiction or a mention, not a formation."""

ONE_ROBOT_VERBS = frozenset({
    "drive", "drives", "driving", "steer", "steers", "steering", "send", "sends", "sending",
    "navigate", "navigating", "fly", "flying", "park", "parking", "dock", "docking", "walk",
    "ride", "roll", "bring", "bringing", "take", "taking", "return", "returning", "spin",
    "spinning", "guide", "guiding", "tow", "push", "pull", "teleport", "reboot", "restart",
    "charge", "recharge",
    # turning one robot in place ("turn robot 6 around", "rotate agent 2 by 90 degrees")
    "turn", "turns", "turning", "rotate", "rotates", "rotating", "spins", "flip", "flips",
})
"""Verbs that order one vehicle about: with one agent as their object ("drive robot 5 to the
charging dock", "send agent 3 home", "spin agent 0 in place") the command is that robot's
errand, not a formation of the swarm. ("put", "place", "position" place a formation's agent
and are none: "put agent 1 in the middle of a triangle".)"""

OPINION_VERBS = frozenset({
    "hate", "hates", "love", "loves", "like", "likes", "dislike", "dislikes", "adore", "adores",
    "enjoy", "enjoys", "detest", "loathe", "fear",
})
"""After a subject ("I hate pentagons", "we love circles") these state an opinion; after a
modal ("I'd like", "I would love") they ask."""

SUBJECTS = frozenset({"i", "we", "you", "they", "he", "she", "everyone", "everybody", "nobody"})
"""Subjects whose opinion verb states a view (:data:`OPINION_VERBS`)."""

CORRECTION_WORDS = frozenset({"actually", "correction", "sorry", "oops", "whoops", "rather"})
"""Words that retract what came before: the last choice said after them wins."""

CORRECTION_PHRASES = frozenset({
    ("no", "wait"), ("i", "mean"), ("i", "meant"), ("scratch", "that"), ("make", "that"),
    ("second", "thought"), ("second", "thoughts"), ("change", "that"), ("strike", "that"),
})
"""Two-word retractions ("a square, no wait, a pentagon", "make that a hexagon")."""

CANCEL_PHRASES = frozenset({
    ("forget", "it"), ("forget", "that"), ("forget", "this"), ("forget", "everything"),
    ("scratch", "that"), ("disregard", "that"), ("ignore", "that"), ("belay", "that"),
    ("never", "mind"), ("cancel", "that"), ("cancel", "it"), ("nevermind",), ("cancel",),
    ("abort",), ("forget", "about", "it"),
})
"""Phrases that call off what was said: ending a clause of their own, they cancel the command
unless a later clause chooses again ("form a circle... actually, forget it" is refused; "a
square, never mind, a pentagon" is a pentagon)."""

CONDITION_OPENERS = frozenset({"once", "when", "whenever", "after", "before", "until", "till"})
"""Opening a clause before the command's, these say when to do it ("once robot 4 has stopped
moving, make a square around robot 9"): that clause is background, like a reason."""

ASIDE_SUBJECTS = frozenset({"we", "i", "they"})
"""A clause these open after the command, choosing nothing, is the speaker's aside ("form a
diamond below agent 0, we need eyes on the south gate"): its places are not the command's.
Without punctuation they still open a clause when the command's shape came before them and no
joining word ("and", "that", "can") precedes."""

SIGN_OFFS = frozenset({("over", "and", "out"), ("over",), ("out",)})
"""A radio sign-off ending the text ("over" or "out" alone only as a clause of its own):
"hexagon at the left. over and out" ends the message; "over" there asks for no relation."""

CORRECTION_CLAUSES = frozenset({"no", "wait", "nope", "nah", "sorry", "correction", "oops"})
"""A clause of only these words retracts ("hexagon below rover 4, wait, rover 9")."""

QUANTITY_UNITS = frozenset({
    "m", "metre", "metres", "meter", "meters", "cm", "mm", "km", "ft", "feet", "foot", "inch",
    "inches", "yard", "yards", "s", "sec", "secs", "second", "seconds", "min", "mins", "minute",
    "minutes", "hour", "hours", "step", "steps", "degree", "degrees", "wide", "long", "tall",
    "apart", "across",
})
"""After a number these make it a size, a distance or a time ("a 3 m wide circle", "in 2
minutes"), never an agent number."""

NUMBER_HOMOPHONES: dict[str, int] = {"won": 1, "to": 2, "too": 2, "for": 4, "fore": 4, "ate": 8}
"""Words a dictation hears for a number word ("agent for", "below agent to", "for sided"):
read as the number only where a number must stand (after an agent noun, before "sided")."""

RIGHT_HOMOPHONES = frozenset({"write", "rite", "wright"})
"""Dictation's spellings of "right": the side only where a side must stand ("write of agent 6",
"the rite side of"), so "write a file" stays a verb."""

PRONOUNS = frozenset({"it", "him", "her", "them"})
""""make a star right above it": the object is the one agent the sentence names."""

INDEFINITES = frozenset({"something", "anything", "everything", "nothing"})
""""something round": "round" is the adjective circular, not the relation."""

WEAK_SHAPE_WORDS = frozenset({
    "file", "files", "row", "rows", "column", "columns", "queue", "box", "boxes", "loop", "ring",
    "rings", "hex", "lineup",
})
"""Shape words that are everyday nouns first ("erase all the files", "a box of parts"): they
name a shape only in a formation frame — after a formation verb or "in"/"into"/"as", before a
formation noun ("box formation"), or with a place or an agent to put it at."""

PARTICLES = frozenset({"up", "off", "back", "out"})
"""After a shape word these make it a phrasal verb ("line up", "circle back", "square off"):
the verb implies its shape at most, and a shape named in the object decides."""

REFLEXIVES = frozenset({"themselves", "yourselves", "yourself", "ourselves", "itself"})
"""After a shape word these make it a verb too ("line themselves into a triangle")."""

POSSESSIVES = frozenset({"its", "his", "her", "their"})
""""on its left": the side of the agent the sentence names."""

_AROUND_WORDS = (
    "around", "round", "surround", "surrounds", "surrounding", "surrounded", "encircle",
    "encircles", "encircling", "encircled", "enclose", "encloses", "enclosing", "circling",
    "orbit", "orbits", "orbiting", "flank", "flanks", "flanking", "guard", "guarding",
    "protect", "protecting", "escort", "escorting", "envelop", "enveloping", "encompass",
    "encompassing", "ringing", "circumscribe", "about",
)

_RELATION_WORDS: dict[str, str] = {
    "above": "above", "over": "above", "atop": "above", "overhead": "above",
    "below": "below", "under": "below", "underneath": "below", "beneath": "below",
    "beneth": "below",
    # comparatives, with "than" for "of" ("higher up than agent 5"; "lower" is the side bottom)
    "higher": "above",
}

_SIDE_WORDS: dict[str, tuple[str, ...]] = {
    "left": ("left", "leftmost", "lefthand", "west", "western", "westward", "westwards",
             "westerly"),
    "right": ("right", "rightmost", "righthand", "east", "eastern", "eastward", "eastwards",
              "easterly"),
    "top": ("top", "topmost", "upper", "uppermost", "north", "northern", "northward",
            "northwards", "northerly"),
    "bottom": ("bottom", "bottommost", "lower", "lowermost", "down", "south", "southern",
               "southward", "southwards", "southerly"),
}

_CORNER_WORDS: dict[str, tuple[str, ...]] = {
    "top_left": ("northwest", "northwestern", "topleft", "upperleft"),
    "top_right": ("northeast", "northeastern", "topright", "upperright"),
    "bottom_left": ("southwest", "southwestern", "bottomleft", "lowerleft"),
    "bottom_right": ("southeast", "southeastern", "bottomright", "lowerright"),
}

_CENTER_WORDS = (
    "center", "centre", "middle", "central", "centrally", "centered", "centred", "centering",
    "centring", "midpoint", "origin", "midst", "centerpoint", "centrepoint", "mid",
)
_INSIDE_WORDS = ("inside", "within", "amid", "amidst", "interior", "enclosed")

_AGENT_NOUNS = (
    "agent", "robot", "bot", "unit", "drone", "rover", "member", "vehicle", "droid", "machine",
    "node", "roboter", "automaton", "car", "buggy", "tank", "bicycle", "bike", "player",
)
_COLLECTIVE_WORDS = (
    "agents", "robots", "bots", "units", "drones", "rovers", "members", "vehicles", "droids",
    "machines", "nodes", "cars", "tanks", "bikes", "players",
    "swarm", "swarms", "team", "group", "fleet", "squad", "squadron", "everyone", "everybody",
    "all", "each", "every", "any", "other", "others", "rest", "remaining", "both", "whole",
    "entire", "yall", "guys", "folks", "crew", "you", "yourselves",
)
_NUMBER_MARKS = ("number", "no", "nr", "num", "id", "#", "numbered", "labelled", "labeled",
                 "called", "named", "tagged", "designated")

_CARDINALS: dict[str, int] = {
    "zero": 0, "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7,
    "eight": 8, "nine": 9, "ten": 10, "eleven": 11, "twelve": 12, "thirteen": 13,
    "fourteen": 14, "fifteen": 15, "sixteen": 16, "seventeen": 17, "eighteen": 18,
    "nineteen": 19, "twenty": 20, "thirty": 30, "forty": 40, "fourty": 40, "fifty": 50,
    "sixty": 60, "seventy": 70, "eighty": 80, "ninety": 90,
}
_ORDINALS: dict[str, int] = {
    "zeroth": 0, "first": 1, "second": 2, "third": 3, "fourth": 4, "fifth": 5, "sixth": 6,
    "seventh": 7, "eighth": 8, "ninth": 9, "tenth": 10, "eleventh": 11, "twelfth": 12,
    "thirteenth": 13, "fourteenth": 14, "fifteenth": 15, "sixteenth": 16, "seventeenth": 17,
    "eighteenth": 18, "nineteenth": 19, "twentieth": 20, "thirtieth": 30, "fortieth": 40,
    "fiftieth": 50, "sixtieth": 60, "seventieth": 70, "eightieth": 80, "ninetieth": 90,
    "forth": 4,  # the common misspelling of "fourth"
}
_SCALES: dict[str, int] = {"hundred": 100, "hundredth": 100}
_TOO_BIG = ("thousand", "thousandth", "million", "millionth", "billion", "trillion",
            "zillion", "gazillion", "bazillion", "googol", "infinity", "infinite", "infinitely")
_FRACTIONS = ("minus", "negative", "decimal", "fraction", "fractional", "percent", "nan", "half",
              "halves", "quarter", "quarters", "point")
_PLACE_NOUNS = (
    "side", "edge", "edges", "border", "boundary", "wall", "end", "part", "portion", "region",
    "zone", "quadrant", "section", "sector", "margin", "hand", "spot", "location", "position",
    "place", "rim", "verge", "perimeter",
)
_ARENA_WORDS = (
    "arena", "field", "map", "world", "board", "grid", "floor", "room", "environment", "space",
    "stage", "workspace", "screen", "playground", "ground", "terrain", "scene", "pitch",
    "court", "canvas", "area", "frame", "window", "view", "plane", "table", "simulation",
)
_AT_WORDS = ("at", "on", "in", "to", "into", "onto", "toward", "towards", "near", "by", "unto")
# English words close in spelling to concept words, listed so that they are read as
# themselves (fillers) and not as the concept ("squash" is not a square). They are matched
# exactly only, so that they never attract a typo of the concept ("squate" is a square).
_NEAR_MISSES = (
    "squash", "squeeze", "squid", "squirrel", "squeak", "circus", "circulate",
    "circulation", "circuit", "trial", "tribe", "tricky", "starve", "startle", "stare",
    "stairs", "stark", "liner", "lion", "linen", "agenda", "agency", "robin", "robust",
    "bottle", "lefty", "rights", "topic", "unite", "united", "unity", "cycle", "recycle",
    "equilateral", "isosceles", "scalene", "regular", "perfectly", "cornerstone", "often",
    "sevens", "roundabout", "surroundings", "abovementioned", "starting", "started",
    "mother", "brother", "flower", "power", "tower", "forest", "spring", "sound",
    # words of the depiction, opinion, correction and quantity rules (hdc_parser), read as
    # themselves: "print" is no "point", "hate" no "have", "wait" no "want", "minutes" no "minus"
    "print", "prints", "printing", "spell", "spelling", "paint", "painting", "sketch", "doodle",
    "colour", "color", "engrave", "carve", "scribble", "tattoo", "stamp", "whiteboard",
    "blackboard", "chalkboard", "paper", "notebook", "napkin", "page", "sheet", "poster",
    "picture", "pictures", "drawing", "image", "photo", "word", "words", "letter", "letters",
    "logo", "emoji", "icon", "symbol", "sticker", "diagram", "slide", "hate", "hates", "loves",
    "likes", "dislike", "adore", "enjoy", "detest", "loathe", "wait", "actually",
    "correction", "sorry", "oops", "scratch", "minute", "minutes", "second", "seconds",
    "metre", "metres", "meter", "meters", "feet", "inches", "degrees", "apart", "look",
    # markers of a rejected alternative ("rather than": no "gather"; "instead of")
    "rather", "instead",
    # English words one keystroke from "west"/"east": "the best at ..." names no side
    "best", "test", "nest", "least",
)
_LAST = ("last", "final", "penultimate", "next", "previous", "nearest", "closest",
         "farthest", "furthest", "random", "some", "another")
_SIDED = ("sided", "sides", "edged", "edges", "cornered", "corners", "pointed", "points",
          "angled", "angles", "vertices", "vertex", "gon")
_NEGATIONS = ("not", "dont", "doesnt", "never", "cancel", "stop", "abort", "cease", "halt",
              "quit", "undo", "nevermind", "shouldnt", "wont", "cant", "cannot", "without",
              "neither", "nor")
_QUESTIONS = ("what", "why", "who", "whom", "whose", "when", "where", "which", "how",
              "whats", "wheres", "whos", "hows")
_UNSUPPORTED: dict[str, str] = {
    "between": "a shape between two objects is not supported",
    "behind": "'behind' depends on which way an agent faces; say left of/right of/above/below",
    "front": "'in front of' depends on which way an agent faces; say left of/right of/"
             "above/below",
    "ahead": "'ahead of' depends on which way an agent faces; say left of/right of/above/below",
    "diagonal": "diagonal relations are not supported; say left of/right of/above/below",
    "diagonally": "diagonal relations are not supported; say left of/right of/above/below",
}

_FILLERS = (
    # articles, pronouns, auxiliaries
    "a", "an", "the", "this", "that", "these", "those", "it", "its", "them", "they", "their",
    "there", "here", "we", "us", "our", "i", "me", "my", "mine", "your", "yours", "he", "she",
    "his", "her", "him", "do", "does", "did", "doing", "done", "be", "is", "are", "am", "was",
    "were", "been", "being", "have", "has", "had", "having", "can", "could", "would", "will",
    "shall", "should", "may", "might", "must", "let", "lets", "ok", "okay", "alright",
    # prepositions and conjunctions that carry no slot
    "to", "for", "with", "by", "on", "in", "at", "into", "onto", "as", "and", "or", "but",
    "then", "also", "so", "now", "just", "too", "than", "via", "toward", "towards", "upon",
    "out", "off", "away", "near", "nearby", "next", "beside", "besides", "alongside",
    "along", "close", "closely", "across", "against", "along", "throughout", "per", "if",
    "while", "after", "before", "once", "again", "there", "where", "whereever", "wherever",
    "like", "such", "some", "kind", "sort", "type", "style", "way", "manner", "fashion",
    # politeness, urgency
    "please", "pls", "plz", "kindly", "thanks", "thank", "thx", "hey", "hi", "hello", "yo",
    "quickly", "quick", "fast", "now", "immediately", "asap", "right", "away", "soon",
    "slowly", "carefully", "gently", "together", "everyone", "folks", "team",
    # command verbs
    "form", "forms", "formed", "forming", "make", "makes", "making", "made", "create",
    "creating", "build", "building", "arrange", "arranged", "arranging", "assemble",
    "assembled", "assembling", "gather", "gathered", "gathering", "group", "grouped",
    "organize", "organise", "organized", "organised", "put", "putting", "place", "placed",
    "placing", "position", "positioned", "positioning", "set", "setup", "lay", "laid", "get",
    "got", "getting", "go", "goes", "going", "move", "moving", "moved", "come", "coming",
    "take", "taking", "drive", "driving", "head", "stand", "standing", "stay", "staying",
    "spread", "align", "aligned", "aligning", "deploy", "deployed", "deploying", "want",
    "wanna", "need", "needs", "would", "love", "try", "attempt", "show", "draw", "trace",
    "shape", "shaped", "shapes", "formation", "formations", "pattern", "configuration",
    "layout", "figure", "outline", "arrangement", "perimeter", "cluster", "huddle",
    "assume", "adopt", "become", "turn", "fall", "keep", "hold", "start", "begin",
    "navigate", "travel", "proceed", "relocate", "reposition", "rearrange", "regroup",
    "switch", "switching", "change", "changing", "transform", "transforming", "morph",
    "morphing", "shift", "shifting", "convert", "reshape", "reform", "transition",
    # size and manner words
    "nice", "big", "small", "large", "little", "tight", "wide", "perfect", "neat", "proper",
    "straight", "regular", "equal", "equally", "even", "evenly", "spaced", "spacing", "nicely",
    "good", "great", "giant", "huge", "tiny", "compact", "loose", "exact", "exactly",
    "single", "simple", "basic", "new", "same", "most", "very", "far", "really", "slightly",
    "bit", "tad", "lot", "much", "more", "less", "further", "farther", "closer", "somewhat",
    "directly", "just", "approximately", "roughly",
    # misc
    "is", "located", "sits", "sitting", "currently", "standing", "where", "relative",
    "respect", "regards", "regarding", "thing", "stuff", "guy", "one", "ones", "of",
    "from", "up", "yourself", "themselves", "itself", "selves", "robotic", "all", "yeah",
)

# Kinds whose words are looked up only exactly, never by similarity: either they are so
# short that a typo of them is a different word, or they must never be "found" in noise.
EXACT_ONLY_KINDS: frozenset[Kind] = frozenset(
    {Kind.NUMBER_MARK, Kind.OF, Kind.UP, Kind.AT, Kind.NEAR_MISS}
)


def _build() -> dict[str, Entry]:
    table: dict[str, Entry] = {}

    def add(words: tuple[str, ...] | list[str], kind: Kind, value: str | int | None = None) -> None:
        for word in words:
            if word not in table:  # the first kind listed for a word wins
                table[word] = Entry(word, kind, value)

    for shape, words in _SHAPE_WORDS.items():
        add(words, Kind.SHAPE, shape)
    for word, nearest in _UNKNOWN_SHAPES.items():
        add((word,), Kind.UNKNOWN_SHAPE, nearest)
    add(_SHAPE_NOUNS, Kind.SHAPE_NOUN)
    add(_AROUND_WORDS, Kind.AROUND, "around")
    for word, relation in _RELATION_WORDS.items():
        add((word,), Kind.RELATION, relation)
    for side, words in _SIDE_WORDS.items():
        add(words, Kind.SIDE, side)
    for corner, words in _CORNER_WORDS.items():
        add(words, Kind.CORNER, corner)
    add(("corner", "corners"), Kind.CORNER_WORD)
    add(_CENTER_WORDS, Kind.CENTER, "center")
    add(_INSIDE_WORDS, Kind.INSIDE, "center")
    add(("of", "from"), Kind.OF)
    add(_AGENT_NOUNS, Kind.AGENT)
    add(_NUMBER_MARKS, Kind.NUMBER_MARK)
    for word, value in _CARDINALS.items():
        add((word,), Kind.CARDINAL, value)
    for word, value in _ORDINALS.items():
        add((word,), Kind.ORDINAL, value)
    for word, value in _SCALES.items():
        add((word,), Kind.SCALE, value)
    add(_TOO_BIG, Kind.TOO_BIG)
    add(_FRACTIONS, Kind.FRACTION)
    add(_LAST, Kind.LAST)
    add(_SIDED, Kind.SIDED)
    add(("up",), Kind.UP)
    add(_NEGATIONS, Kind.NEGATION)
    add(_QUESTIONS, Kind.QUESTION)
    for word, why in _UNSUPPORTED.items():
        add((word,), Kind.UNSUPPORTED, why)
    add(_COLLECTIVE_WORDS, Kind.COLLECTIVE)
    add(_PLACE_NOUNS, Kind.PLACE_NOUN)
    add(_ARENA_WORDS, Kind.ARENA)
    add(_AT_WORDS, Kind.AT)
    add(_FILLERS, Kind.FILLER)
    add(_NEAR_MISSES, Kind.NEAR_MISS)
    return table


LEXICON: dict[str, Entry] = _build()
"""Every known surface word → its entry."""

SIDE_TO_RELATION: dict[str, str] = {
    "left": "left_of", "right": "right_of", "top": "above", "bottom": "below",
}
"""A side word before "of" names a relation: "north of agent 2" → above agent 2."""

CORNER_OF: dict[frozenset[str], str] = {
    frozenset({"top", "left"}): "top_left", frozenset({"top", "right"}): "top_right",
    frozenset({"bottom", "left"}): "bottom_left", frozenset({"bottom", "right"}): "bottom_right",
}
"""A vertical and a horizontal side together name a corner ("upper right" → top_right)."""

SIDED_SHAPES: dict[int, str] = {3: "triangle", 4: "square", 5: "pentagon", 6: "hexagon"}
""""five-sided" names a pentagon; "five-pointed" only decorates a star and names nothing."""


COMPASS_ABBREVIATIONS: dict[str, tuple[Kind, str]] = {
    "n": (Kind.SIDE, "top"), "s": (Kind.SIDE, "bottom"), "e": (Kind.SIDE, "right"),
    "w": (Kind.SIDE, "left"), "nw": (Kind.CORNER, "top_left"), "ne": (Kind.CORNER, "top_right"),
    "sw": (Kind.CORNER, "bottom_left"), "se": (Kind.CORNER, "bottom_right"),
}
"""Compass letters ("the NW corner", "e of agent 3"): read only before "corner", "side", "of"
and the like, where no other word fits."""


def _check_values() -> None:
    """Every canonical value in the tables is one the task controller knows."""
    for entry in LEXICON.values():
        if entry.kind in (Kind.SHAPE, Kind.UNKNOWN_SHAPE):
            assert entry.value in SHAPES, entry
        elif entry.kind in (Kind.AROUND, Kind.RELATION):
            assert entry.value in PREPOSITIONS, entry
        elif entry.kind in (Kind.SIDE, Kind.CORNER, Kind.CENTER, Kind.INSIDE):
            assert entry.value in PLACES, entry
    for relation in SIDE_TO_RELATION.values():
        assert relation in PREPOSITIONS
    for place in CORNER_OF.values():
        assert place in PLACES
    for shape in (*SIDED_SHAPES.values(), *REGULAR_SHAPES.values()):
        assert shape in SHAPES
    for kind, place in COMPASS_ABBREVIATIONS.values():
        assert kind in (Kind.SIDE, Kind.CORNER) and place in PLACES
    missing = set(SHAPES) - {e.value for e in LEXICON.values() if e.kind is Kind.SHAPE}
    assert not missing, f"shapes without words: {missing}"


_check_values()
