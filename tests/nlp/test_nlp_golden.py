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
    # one keystroke from a short word, verified: the item memory proposes, the edit check decides
    ("form a satr around agent 8", ("star", "around", "agent 8")),
    ("circle around bto 7", ("circle", "around", "agent 7")),
    ("hexagon abve agent 2", ("hexagon", "above", "agent 2")),
    ("square blow agent 3", ("square", "below", "agent 3")),
    ("fomr a circle", ("circle", "at", "center")),
]

# what users reported (issue 12), each as its general rule
REPORTED: list[tuple[str, tuple[str, str, str]]] = [
    # shapes described by counts and nouns, with or without a shape noun; round → circle
    ("make a polygon that has five sides", ("pentagon", "at", "center")),
    ("a polygon with 5 vertices below agent 6", ("pentagon", "below", "agent 6")),
    ("a figure with three corners to the left of agent 7", ("triangle", "left_of", "agent 7")),
    ("a figure with 4 equal sides and right angles at the bottom right",
     ("square", "at", "bottom_right")),
    ("a six-vertex polygon below agent 0", ("hexagon", "below", "agent 0")),
    ("a shape with 3 points", ("triangle", "at", "center")),
    ("make a round shape at the top", ("circle", "at", "top")),
    ("form a round ring in the center", ("circle", "at", "center")),
    # a verb that contains a shape word only implies it; the shape in the object decides
    ("line up in a five-sidd shape", ("pentagon", "at", "center")),
    ("line up in a fiev-sided shape", ("pentagon", "at", "center")),
    ("line the bots up in a circle to the left of agent 3", ("circle", "left_of", "agent 3")),
    ("round up the robots into a square at the top right", ("square", "at", "top_right")),
    ("square up the swarm into a line on the left side", ("line", "at", "left")),
    ("circle back and form a triangle below agent 9", ("triangle", "below", "agent 9")),
    ("fall in line and make a pentagon above agent 0", ("pentagon", "above", "agent 0")),
    ("ring agent 6 with a pentagon", ("pentagon", "around", "agent 6")),
    # the specific reading a person takes, not a refusal
    ("put a round shape right of the second robot", ("circle", "right_of", "agent 2")),
    ("Top priority: circle at the bottom", ("circle", "at", "bottom")),
    ("bottom line: a triangle on the right side", ("triangle", "at", "right")),
    ("Above all, put a hexagon below agent 5", ("hexagon", "below", "agent 5")),
    ("form a square around agent 2 -- no circle this time", ("square", "around", "agent 2")),
    ("form a square, not a circle", ("square", "at", "center")),
    ("kite-like diamond figure below agent 5", ("diamond", "below", "agent 5")),
    ("what I want is a line, at the bottom right corner", ("line", "at", "bottom_right")),
    # possessive and compound relations, filler words
    ("a square on agent 4's right", ("square", "right_of", "agent 4")),
    ("circle on agent 2's left-hand side", ("circle", "left_of", "agent 2")),
    ("form a pentagon beside agent 7, on its left", ("pentagon", "left_of", "agent 7")),
    ("a triangle to the right of agent 2", ("triangle", "right_of", "agent 2")),
    ("set up a hexagon over at the bottom right corner", ("hexagon", "at", "bottom_right")),
    ("form a triangle in the north-east corner", ("triangle", "at", "top_right")),
    ("Please, robots make for me one hexagon up of agent 2", ("hexagon", "above", "agent 2")),
    # a bare number right after a relation, in a sentence with a shape: only an agent fits
    ("square around 7", ("square", "around", "agent 7")),
    ("form a circle to the left of 3", ("circle", "left_of", "agent 3")),
    # typos in ordinals, nouns and short relation words together
    ("a circle below the sceond bto", ("circle", "below", "agent 2")),
    ("make a squar below the fourht robot", ("square", "below", "agent 4")),
    ("sqare to the rigt of agent fuor", ("square", "right_of", "agent 4")),
    ("lnie bleow agent 0", ("line", "below", "agent 0")),
]

# blind_r2's misses, each category as its general rule: sentences of our own that exercise the
# rule, and a few of the set's (marked r2)
BLIND_R2: list[tuple[str, tuple[str, str, str]]] = [
    # dictation: number homophones where a number must stand, "write"/"rite" where a side must
    ("line to the left of agent for", ("line", "left_of", "agent 4")),
    ("square around agent too", ("square", "around", "agent 2")),
    ("a dye mond below agent ate", ("diamond", "below", "agent 8")),
    ("a shape with for corners above agent 6", ("square", "above", "agent 6")),
    ("star write of agent 3", ("star", "right_of", "agent 3")),
    ("a square on the rite side of bot 4", ("square", "right_of", "agent 4")),
    ("hexagon rite of agent 8", ("hexagon", "right_of", "agent 8")),
    ("circle on the right side off agent 9", ("circle", "right_of", "agent 9")),
    ("hex a gone below agent to", ("hexagon", "below", "agent 2")),  # r2
    ("circle to the write of agent won", ("circle", "right_of", "agent 1")),  # r2
    # dictation: neighbours that sound like one shape name
    ("sir cull around agent 3", ("circle", "around", "agent 3")),
    ("make a try angle at the top", ("triangle", "at", "top")),
    ("form a pent a gone left of agent won", ("pentagon", "left_of", "agent 1")),
    ("hexagon e of agent 3", ("hexagon", "right_of", "agent 3")),  # no split: compass "e"
    # terse operators: vowels dropped, compass letters before "corner"/"of"
    ("make a crcl abv agt 5", ("circle", "above", "agent 5")),
    ("square ctr pls", ("square", "at", "center")),
    ("line btm left", ("line", "at", "bottom_left")),
    ("form a sqr", ("square", "at", "center")),
    ("triangle in the SE corner", ("triangle", "at", "bottom_right")),
    ("circle s of agent 2", ("circle", "below", "agent 2")),
    ("need circle top rt corner, thx", ("circle", "at", "top_right")),  # r2
    # long, polite sentences with reasons: the reason clause neither negates nor states
    ("since agent 2 is our leader, surround it with a square please",
     ("square", "around", "agent 2")),
    ("as robot 3 cannot move, form a line below it", ("line", "below", "agent 3")),
    ("the robots can see agent 7, make a pentagon to the right of it",
     ("pentagon", "right_of", "agent 7")),
    ("is it possible to form a hexagon at the top?", ("hexagon", "at", "top")),
    ("are you able to make a line left of agent 2?", ("line", "left_of", "agent 2")),
    ("a plain hexagon pattern please, nothing else", ("hexagon", "at", "center")),
    ("a shape that has five sides at the top", ("pentagon", "at", "top")),
    ("Is possible to make the star at down right corner?", ("star", "at", "bottom_right")),  # r2
    # words by their use: a centre a relation places, adverbs, adjectives, shape words as verbs
    ("put a hexagon centered 2 m north of agent 6", ("hexagon", "above", "agent 6")),
    ("a diamond centred on agent 4", ("diamond", "around", "agent 4")),
    ("robots form something round below agent 3", ("circle", "below", "agent 3")),
    ("spin around, then form a star at the top", ("star", "at", "top")),
    ("look around and make a circle", ("circle", "at", "center")),
    ("circle the robots into a star", ("star", "at", "center")),
    ("have the drones line themselves up below agent 1", ("line", "below", "agent 1")),
    ("diamond located on agent 0's eastern side", ("diamond", "right_of", "agent 0")),  # r2
    # a clause break ends a phrase; the clause that places the formation names its shape
    ("ok, left of agent 2, a hexagon please", ("hexagon", "left_of", "agent 2")),
    ("Right, circle at the top", ("circle", "at", "top")),
    ("forget the square, make a triangle at the top left", ("triangle", "at", "top_left")),
    ("full circle: a hexagon around agent 2", ("hexagon", "around", "agent 2")),
    ("back to square one: form a pentagon left of agent 1", ("pentagon", "left_of", "agent 1")),
    # names of the buildable shapes: the star is a pentagram, a regular quadrilateral a square
    ("a pentagram at the top", ("star", "at", "top")),
    ("a regular quadrilateral below agent 2", ("square", "below", "agent 2")),
    # the swarm's size is not the parser's to know
    ("make a square around agent 12", ("square", "around", "agent 12")),
]

# blind_r3's categories, each a general rule, in sentences of our own
BLIND_R3: list[tuple[str, tuple[str, str, str]]] = [
    # a correction: in each slot said again after it, the last choice wins
    ("form a triangle, no wait, a hexagon, around agent 2", ("hexagon", "around", "agent 2")),
    ("make a square above agent 3, actually below agent 3", ("square", "below", "agent 3")),
    ("put a line at the bottom, I mean the top", ("line", "at", "top")),
    ("circle around robot 2, sorry, robot 7", ("circle", "around", "agent 7")),
    ("form a star, make that a diamond, on the right side", ("diamond", "at", "right")),
    ("a pentagon left of unit 4 - scratch that - right of unit 4",
     ("pentagon", "right_of", "agent 4")),
    ("hexagon at the top left, wait, bottom right", ("hexagon", "at", "bottom_right")),
    # a negated choice, then another of the same slot
    ("do not make a square, make a triangle around agent 6", ("triangle", "around", "agent 6")),
    ("not above agent 3, put the star below agent 3", ("star", "below", "agent 3")),
    ("don't form a line, form a circle at the center", ("circle", "at", "center")),
    # numbers that count robots or measure are no agent numbers
    ("use all 8 robots to form a circle around agent 2", ("circle", "around", "agent 2")),
    ("form a square 4 m wide at the top", ("square", "at", "top")),
    ("a line of five bots left of agent 3", ("line", "left_of", "agent 3")),
    ("form a pentagon around agent 4 in 3 minutes", ("pentagon", "around", "agent 4")),
    # "left to right", "top to bottom": which way it runs, not where it goes
    ("form a line from top to bottom on the left side", ("line", "at", "left")),
    ("a line left to right at the top", ("line", "at", "top")),
    # a shape word after the robots is their verb; the shape named decides
    ("let the robots circle around agent 3 in a hexagon", ("hexagon", "around", "agent 3")),
    # an opinion with a formation verb besides is a command
    ("i love circles, make one around agent 2", ("circle", "around", "agent 2")),
    ("i would really like a circle around agent 3", ("circle", "around", "agent 3")),
]

# blind_r4's kinds of miss, each a general rule, in sentences of our own
BLIND_R4: list[tuple[str, tuple[str, str, str]]] = [
    # a clause that states beside one that asks is background; "it" still takes its agent
    ("robot 4 is on the left; make a hexagon above it", ("hexagon", "above", "agent 4")),
    ("the robots are in a line at the top; now make a circle around agent 3",
     ("circle", "around", "agent 3")),
    ("that square looked bad, form a triangle", ("triangle", "at", "center")),
    ("the line is finished; transform into a star", ("star", "at", "center")),
    # a linking verb in a relative clause ("where ... is") states nothing
    ("a star right below where agent 6 is", ("star", "below", "agent 6")),
    # comparatives with "than" are relations
    ("a square further left than robot 3", ("square", "left_of", "agent 3")),
    ("a line higher up than agent 7", ("line", "above", "agent 7")),
    ("put a circle lower than agent 2", ("circle", "below", "agent 2")),
    ("hexagon farther east than bot 6", ("hexagon", "right_of", "agent 6")),
    ("form a star higher than agent 1", ("star", "above", "agent 1")),
    # "not", "instead of", "rather than" before an alternative reject it, not the command
    ("form a circle around agent 3, not agent 4", ("circle", "around", "agent 3")),
    ("a hexagon above robot 2 and not below it", ("hexagon", "above", "agent 2")),
    ("a square at the bottom, not at the top", ("square", "at", "bottom")),
    ("make a circle instead of a square around agent 2", ("circle", "around", "agent 2")),
    ("put a hexagon left of agent 1 rather than right of it", ("hexagon", "left_of", "agent 1")),
    # a title before the agent it names; a shape word qualifying a robot names no shape
    ("the lead robot unit 3 needs a circle around it", ("circle", "around", "agent 3")),
    ("my star drone robot 2 wants a hexagon above it", ("hexagon", "above", "agent 2")),
    # verbs of changing formation
    ("now switch to a hexagon", ("hexagon", "at", "center")),
    ("shift into a triangle", ("triangle", "at", "center")),
    # an around-word after a preposition and an article is an adjective
    ("form a ring in the surrounding area", ("circle", "at", "center")),
]


BLIND_R5: list[tuple[str, tuple[str, str, str]]] = [
    # a cancellation clause followed by a new choice corrects, like "no wait"
    ("form a star at the top left... scratch that, a circle around agent 5",
        ("circle", "around", "agent 5")),
    ("put a diamond at the right, never mind, a line at the left", ("line", "at", "left")),
    ("forget the square, make a circle", ("circle", "at", "center")),
    ("ignore the hexagon, a star below robot 2 please", ("star", "below", "agent 2")),
    # a clause of condition before the command is background; "it" still takes its agent
    ("when bot 3 gets back, form a pentagon around robot 5", ("pentagon", "around", "agent 5")),
    ("after unit 1 finishes, make a star above unit 2", ("star", "above", "agent 2")),
    ("as soon as agent 6 is charged, build a line to the left of it",
        ("line", "left_of", "agent 6")),
    ("until agent 8 returns, make a hexagon at the centre", ("hexagon", "at", "center")),
    ("when you are ready, form a circle", ("circle", "at", "center")),
    # a spaced hyphen is a dash between clauses: a statement, then the request
    ("agent 5 seems tired - form a ring around it", ("circle", "around", "agent 5")),
    ("the floor is wet -- make a square at the top", ("square", "at", "top")),
    # "shape up" is a formation verb; "go ahead" is leave to proceed, no heading
    ("shape up into a triangle around agent 0", ("triangle", "around", "agent 0")),
    ("go ahead, form a star below robot 2", ("star", "below", "agent 2")),
    # the diamond is the square turned by 45 degrees, and the other way round
    ("arrange a square turned 45 degrees below robot 2", ("diamond", "below", "agent 2")),
    ("build a diamond rotated by 45 degrees around agent 3", ("square", "around", "agent 3")),
    ("make a triangle tilted 45 degrees", ("triangle", "at", "center")),
    ("a square tilted above agent 1", ("square", "above", "agent 1")),
    # turning is still a formation verb without one robot as its object
    ("turn into a circle around agent 4", ("circle", "around", "agent 4")),
]

BLIND_R7: list[tuple[str, tuple[str, str, str]]] = [
    # "circle around" is a motion when a purpose or "into" follows: the named shape and relation decide
    ("swing around to make a hexagon left of robot 6", ("hexagon", "left_of", "agent 6")),
    ("circle round into a five-sided shape at the bottom", ("pentagon", "at", "bottom")),
    ("gather around to make a circle", ("circle", "at", "center")),
    # a place in the agent's own clause is where it stands, not a second object
    ("form a circle around agent 3 in the center", ("circle", "around", "agent 3")),
    ("turn around and make a square", ("square", "at", "center")),
]

BLIND_R8: list[tuple[str, tuple[str, str, str]]] = [
    # a clause the speaker adds after the command ("we"/"i"/"they", punctuated or run on) that
    # chooses nothing is an aside: a place there that describes another noun is not the object
    ("form a diamond below agent 0 we need eyes on the south gate", ("diamond", "below", "agent 0")),
    ("form a diamond below agent 0 we need eyes on the south west gate", ("diamond", "below", "agent 0")),
    ("make a line above robot 2, they watch the west door", ("line", "above", "agent 2")),
    ("make a line above robot 2 i have to check the left wheel", ("line", "above", "agent 2")),
    # ... but a place it names is still one ("we like the top left"), and asks for the place
    ("form a square, we like the top left", ("square", "at", "top_left")),
    ("form a star we need it on the left", ("star", "at", "left")),
    # a radio sign-off ends the message
    ("hexagon at the left side of the arena. over and out", ("hexagon", "at", "left")),
    ("hexagon at the left side of the arena over and out", ("hexagon", "at", "left")),
    ("form a circle around agent 2, over", ("circle", "around", "agent 2")),
]

REFUSALS: list[tuple[str, str]] = [
    ("", "empty"),
    # blind_r8: a negation in the speaker's aside still refuses, and "over" in the command asks
    ("form a circle, i dont think so", "negates"),
    ("make a circle around agent 3 i dont want a square", "negates"),
    ("put a square above. over", "'above' of what"),
    # blind_r7: an agent and a place joined by "and"/"or" are two objects; two relations to one
    # object are two relations
    ("make a star around robot 4 and the middle", "two different objects"),
    ("a line at the top or agent 2", "two different objects"),
    ("put a square left of agent 1 or the bottom right corner", "two different objects"),
    ("form a star at the bottom right corner and agent 4", "two different objects"),
    ("a hexagon above or below unit 3", "two different prepositions"),
    # blind_r5: a command called off, a choice taken back, one robot turned in place
    ("make a hexagon below agent 2. oh, never mind", "called off"),
    ("line up at the bottom - cancel that", "called off"),
    ("a triangle around unit 3, no, forget that", "called off"),
    ("forget the square around agent 3", "takes back"),
    ("ignore the circle at the top", "takes back"),
    ("please turn agent 2 around", "moves one robot"),
    ("rotate unit 8 in place", "moves one robot"),
    ("when will agent 3 form a circle", "question"),
    ("    ", "empty"),
    ("asdfgh qwerty", "no shape"),
    ("the cat sat on the mat", "no shape"),
    ("form a dodecahedron", "unknown shape 'dodecahedron'"),
    ("form a rectangle around agent 2", "did you mean 'square'"),
    ("form a sq", "did you mean 'square'"),
    ("around agent", "missing agent number"),
    ("form a circle around the robot", "missing agent number"),
    ("form a circle around agent -2", "'-2' is not a whole number"),
    ("form a circle around agent 2.5", "'2.5' is not a whole number"),
    ("form a circle around agent 1e9", "'1e9' is not a whole number"),
    ("form a circle around agent 5000", "larger than 999"),
    ("form a circle around agent one million", "'million'"),
    ("form a circle around the last robot", "names no agent number"),
    ("surround 4", "did you mean 'agent 4'"),  # no shape named: "around 4" may be "about 4"
    ("form a circle around 7 m", "did you mean 'agent 7'"),  # a quantity, not an agent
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
    ("form a stxyr around agent 8", "did you mean 'star'"),
    ("circle around bbt 7", "did you mean 'agent 7'"),
    ("form a line to the left of", "of' what"),
    ("form a circle around me", "around' what"),
    ("form a circle around robot 1 and 2", "two agent numbers"),
    # no formation intent: a shape word alone, never completed by a fuzzy match
    ("erase all the files", "no formation asked for"),
    ("list all files", "no formation asked for"),
    ("copy every file", "no formation asked for"),
    ("charge the files now", "no formation asked for"),  # "charge" is a robot errand, not a typo of "change"
    ("make a copy of the file", "no formation asked for"),
    ("define pentagon", "no formation asked for"),
    ("move agent 3 forward", "no shape"),
    ("agent 8 looks like it's stuck", "no shape"),
    ("that triangle looked crooked lol", "statement ('looked')"),
    ("the star of the show was agent 6", "statement ('was')"),
    ("is a square a kind of rectangle?", "question"),
    ("form a shape around agent 5", "which shape?"),
    ("make a polygon", "which shape?"),
    ("a figure with 8 sides", "no shape has 8 sides"),
    ("no circle this time", "'no circle' leaves no shape"),
    ("a circle or square", "two different shapes"),
    ("circle or square", "two different shapes"),
    ("form a rectangle", "unknown shape 'rectangle'"),
    ("hexagon ryte of agent 8", "'ryte of' names no relation"),
    ("form a circl est of agent 4", "'est of' names no relation"),  # east or west?
    # blind_r2: statements about shapes, a shape qualifying something else, homophones
    # outside their slot, reasons that do not make a command, ties that stay ties
    ("a square has four equal sides", "statement ('has')"),
    ("a triangle has three corners", "statement ('has')"),
    ("i live in a square house near the center of town", "no formation asked for"),
    ("a star sticker on agent 3", "drawn, printed or named"),
    ("please write a circle", "no formation asked for"),
    ("send agent to the top", "missing agent number"),
    ("tell agent to form a circle", "missing agent number"),
    ("is it hard to make a circle?", "question"),
    ("form a quadrilateral at the top", "unknown shape 'quadrilateral'"),
    ("don't form a circle because agent 5 is busy", "negates"),
    ("because agent 5 isn't ready, don't form a circle", "negates"),
    ("form a circle, or a square at the top", "two different shapes"),
    ("a circle at the top, a square at the bottom", "two different shapes"),
    ("a star right above it", "of what"),
    ("form a line to the left of it", "of' what"),
    ("form a circle around", "around' what"),
    # a past tense describes; a four-letter word is a typo of a verb only by a swap
    ("he drew a line in the sand", "statement ('drew')"),
    ("something round fell off the table", "statement ('fell')"),
    ("a square meal at the center of the table", "no formation asked for"),
    # blind_r3: a shape on another medium or in an opinion is no formation; a correction to
    # two shapes is still two; a negation with nothing chosen instead still negates
    ("paint a star on the wall", "'paint' puts a shape on something else"),
    ("sketch a hexagon for me", "'sketch' puts a shape"),
    ("show me an image of a pentagon", "drawn, printed or named"),
    ("draw a square on the paper", "drawn, printed or named"),
    ("we love hexagons", "states an opinion ('love')"),
    ("i really hate circles", "states an opinion ('hate')"),
    ("the robots seem like a triangle", "statement ('seem')"),
    ("form a circle, no wait, a square or a star", "two different shapes"),
    ("don't form a circle, agent 5 is busy", "negates"),
    ("don't form a circle, form it at the top", "negates"),
    # blind_r4: one robot driven somewhere is another kind of command; a mention of a shape
    # in a statement, a verb's word as a noun, a comparison; a negation of an action negates
    ("drive rover 2 around the warehouse", "moves one robot"),
    ("steer bot 2 in a circle", "moves one robot"),
    ("bring robot 3 to the ringing bell", "moves one robot"),
    ("move robot 2 to the docking station", "no shape"),
    ("the Pentagon is in Washington", "statement ('is')"),
    ("our team is the best at building hexagons", "statement ('is')"),
    ("a tower shaped like a star", "statement ('like')"),
    ("the triangle was nice", "statement ('was')"),
    ("form a line above agent 2 and do not move agent 5", "negates"),
    ("form a star at the top, not now", "negates"),
    ("not the bottom left", "negates"),
]


@pytest.mark.parametrize(("text", "expected"), GOLDEN + REPORTED + BLIND_R2 + BLIND_R3
                         + BLIND_R4 + BLIND_R5 + BLIND_R7 + BLIND_R8)
def test_golden_command(text: str, expected: tuple[str, str, str]) -> None:
    assert nlp.parse(text) == Command(*expected)


@pytest.mark.parametrize(("text", "message"), REFUSALS)
def test_golden_refusal(text: str, message: str) -> None:
    with pytest.raises(nlp.ParseError) as info:
        nlp.parse(text)
    assert message in str(info.value)


def test_an_agent_beyond_the_swarm_is_refused_by_the_task_layer() -> None:
    # the parser cannot know the swarm's size; tasks refuses agent 12 in a swarm of 10
    from tasks.formation import check_object_agent

    command = nlp.parse("make a square around agent 12")
    with pytest.raises(ValueError, match="agent 12 does not exist: agents are numbered 0..9"):
        check_object_agent(command, 10)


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
