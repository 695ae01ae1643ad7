"""Typo-robust word → concept lookup: a hyperdimensional item memory over the lexicon.

Every surface word of :data:`nlp.lexicon.LEXICON` (concept words *and* stop-words) is stored
as its character n-gram hypervector. A word of the input is encoded the same way and read as
the nearest stored word if that one is similar enough; otherwise it is unknown (and ignored,
but remembered for "did you mean"). The stop-words compete in the same memory, so "for" is
read as the filler "for", never as "four", and "round" stays a relation word.

An exact hit is read from a dictionary first: its own stored vector is identical to the
query, so the item memory would return it anyway (``tests`` check this); the dictionary only
saves the matrix product on the common path.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache, lru_cache

import numpy as np

from nlp.hypervectors import BinaryItemMemory, NgramEncoder
from nlp.lexicon import EXACT_ONLY_KINDS, LEXICON, Entry

DIM = 4096
"""Hypervector dimension: noise between unrelated words ~ 1/sqrt(DIM) ≈ 0.016."""

SEED = 20260412
"""Seed of the letter atoms; fixed so the parser is deterministic across runs and machines."""

MIN_FUZZY_LENGTH = 4
"""Words shorter than this are looked up exactly only: a typo of "two" is another word."""


def lengths_compatible(word: str, known: str) -> bool:
    """A typo changes a word's length by a letter or two, not by half ("morning" is no "ring")."""
    return abs(len(word) - len(known)) <= max(2, len(known) // 4)


def accept_threshold(length: int) -> float:
    """Similarity a word of ``length`` letters needs to its nearest lexicon word to be read as it.

    Short words share a larger fraction of n-grams by chance, so they need more.
    """
    return 0.58 if length <= 4 else 0.5 if length <= 6 else 0.45


SUGGEST_THRESHOLD = 0.3
"""Similarity above which an unknown word's nearest concept word is offered as "did you mean"."""

SHAPE_THRESHOLD = 0.38
"""Similarity enough for the one unknown word most like a shape when no shape is named."""

SHORT_SHAPE_THRESHOLD = 0.45
"""The same for a three-letter word ("lin"), which shares n-grams with more words by chance."""

CONTEXT_THRESHOLD = 0.36
"""Similarity enough for an unknown word when its place in the sentence allows only a few kinds.

Before a number only an agent noun fits ("agnet 3"), before "of" only a side ("rigth of"),
and when no shape is named only a shape word can supply one: the small vocabulary of that
slot is searched with this lower bar, so a typo is read where a general lookup must refuse.
"""


VERIFIED_THRESHOLD = 0.2
"""Similarity enough for a candidate that is also one keystroke from the word (see below)."""

VERIFY_BELOW = 6
"""Words shorter than this are read fuzzily only when one keystroke from the word they become.

In a short word one typo breaks most of its bigrams and trigrams, so n-gram similarity alone
either misses "satr" (star) and "bto" (bot) or admits "looks" (loop) and "list" (line). The
item memory proposes, the edit check decides: "satr", "fuor", "bleow" are one keystroke from
"star", "four", "below"; "looks" and "list" are two from "loop" and "line".
"""


def one_keystroke(word: str, known: str) -> bool:
    """True if ``known`` is ``word`` with one letter changed, added, dropped or two swapped.

    Three-letter words allow only a swap ("bto" → bot): any other edit of a three-letter word
    is usually another word ("too", "bit", "but").
    """
    if word == known:
        return True
    n, m = len(word), len(known)
    if n == m:
        diff = [i for i in range(n) if word[i] != known[i]]
        swap = len(diff) == 2 and diff[1] == diff[0] + 1 and (
            word[diff[0]] == known[diff[1]] and word[diff[1]] == known[diff[0]]
        )
        return swap or (len(diff) == 1 and min(n, m) > 3)
    if abs(n - m) != 1 or min(n, m) < 3:
        return False
    short, long_ = (word, known) if n < m else (known, word)
    return any(long_[:i] + long_[i + 1:] == short for i in range(len(long_)))


def keystrokes(word: str, known: str) -> int:
    """Letters changed, added, dropped or swapped with a neighbour to turn one word into the other."""
    prev2: list[int] = []
    prev = list(range(len(known) + 1))
    for i, a in enumerate(word, start=1):
        row = [i]
        for j, b in enumerate(known, start=1):
            cost = min(prev[j] + 1, row[j - 1] + 1, prev[j - 1] + (a != b))
            if i > 1 and j > 1 and a == known[j - 2] and word[i - 2] == b:
                cost = min(cost, prev2[j - 2] + 1)
            row.append(cost)
        prev2, prev = prev, row
    return prev[-1]


def _verified(word: str, allowed: np.ndarray) -> tuple[str | None, float]:
    """The most similar allowed lexicon word one keystroke away; None if none, or two disagree.

    Two candidates that are both one keystroke away but mean different things ("est": east or
    west) leave the word unread: a guess there could move the robots to the wrong side.
    """
    _, memory = _memory()
    sims = np.where(allowed, _similarities(word), -np.inf)
    found: list[tuple[str, float]] = []
    for index in np.argsort(-sims)[:12]:
        sim = float(sims[index])
        if sim < VERIFIED_THRESHOLD:
            break
        label = memory.labels[int(index)]
        if one_keystroke(word, label):
            found.append((label, sim))
    meanings = {(LEXICON[w].kind, LEXICON[w].value) for w, _ in found}
    if len(meanings) != 1:
        return None, 0.0
    return found[0]


@dataclass(frozen=True)
class Reading:
    """How one input word was read."""

    word: str
    entry: Entry | None  # None: unknown word
    similarity: float
    nearest: str  # the most similar lexicon word (for suggestions), even when not accepted


@cache
def _memory() -> tuple[NgramEncoder, BinaryItemMemory]:
    """The encoder and the item memory over the whole lexicon, built once on first use."""
    encoder = NgramEncoder(DIM, SEED)
    words = [w for w, e in LEXICON.items() if e.kind not in EXACT_ONLY_KINDS]
    return encoder, BinaryItemMemory(words, encoder.encode_many(words))


@lru_cache(maxsize=4096)
def _similarities(word: str) -> np.ndarray:
    """Similarity of ``word``'s hypervector to every stored lexicon word (read-only)."""
    encoder, memory = _memory()
    sims = memory.similarities(encoder.encode(word))
    sims.flags.writeable = False
    return sims


@lru_cache(maxsize=4096)
def read_word(word: str) -> Reading:
    """Read one lower-case word as a lexicon entry, tolerating typos.

    Returns:
        The reading; ``entry`` is None when no lexicon word is similar enough.
    """
    entry = LEXICON.get(word)
    if entry is not None:
        return Reading(word, entry, 1.0, word)
    _, memory = _memory()
    sims = _similarities(word)
    best = int(np.argmax(sims))
    nearest, similarity = memory.labels[best], float(sims[best])
    if len(word) < MIN_FUZZY_LENGTH:
        return Reading(word, None, similarity, nearest)
    if len(word) < VERIFY_BELOW:
        found, sim = _verified(word, np.ones(len(memory.labels), dtype=bool))
        if found is None:
            return Reading(word, None, similarity, nearest)
        return Reading(word, LEXICON[found], sim, found)
    accepted = similarity >= accept_threshold(len(word)) and lengths_compatible(word, nearest)
    return Reading(word, LEXICON[nearest] if accepted else None, similarity, nearest)


@lru_cache(maxsize=4096)
def nearest_of_kinds(
    word: str, kinds: frozenset, any_length: bool = False
) -> tuple[str | None, float]:
    """The lexicon word of one of ``kinds`` most similar to ``word`` (a slot's own vocabulary).

    Only words of a compatible length compete (see :func:`lengths_compatible`), unless
    ``any_length`` (for a "did you mean" suggestion, where "sqr" may still mean "square").
    """
    _, memory = _memory()
    sims = _similarities(word)
    allowed = _kind_mask(kinds) if any_length else _kind_mask(kinds) & _length_mask(len(word))
    if len(word) < VERIFY_BELOW and not any_length:
        return _verified(word, allowed)
    if not allowed.any():
        return None, 0.0
    index = int(np.argmax(np.where(allowed, sims, -np.inf)))
    return memory.labels[index], float(sims[index])


@lru_cache(maxsize=64)
def _length_mask(length: int) -> np.ndarray:
    """Which stored words a word of ``length`` letters may be a typo of."""
    _, memory = _memory()
    probe = "x" * length
    return np.array([lengths_compatible(probe, w) for w in memory.labels])


@lru_cache(maxsize=64)
def _kind_mask(kinds: frozenset) -> np.ndarray:
    """Which stored words are of one of ``kinds``."""
    _, memory = _memory()
    return np.array([LEXICON[w].kind in kinds for w in memory.labels])


_VOWELS = frozenset("aeiouy")


def _collapse(word: str) -> str:
    """Doubled letters as one ("bttm" → "btm", "middle" → "midle")."""
    return "".join(ch for i, ch in enumerate(word) if i == 0 or ch != word[i - 1])


def _skeleton(word: str) -> str:
    """The first letter and the consonants after it: "center" → "cntr", "bottom" → "bttm"."""
    return word[0] + "".join(ch for ch in word[1:] if ch not in _VOWELS)


def _subsequence(short: str, long_: str) -> bool:
    letters = iter(long_)
    return all(ch in letters for ch in short)


@lru_cache(maxsize=4096)
def abbreviation_of(word: str, kinds: frozenset, min_length: int = 3) -> str | None:
    """The lexicon word of ``kinds`` that ``word`` abbreviates by dropping vowels, or None.

    Terse operators write "ctr", "rt", "btm", "agt", "sqr": the first letter and some of the
    consonants, in order, ending on the word's last consonant and keeping at least half of
    them. The words it keeps most of compete ("lft": left, not lowerleft); it is read only if
    they all mean the same ("rt" is right or robot: in a place phrase only the side fits). A
    word with a vowel after its first letter is no such abbreviation, so no English word
    ("pen", "cent") is read as one, nor is a word one keystroke from a lexicon word: that is a
    typo, and "est" may be east or west.
    """
    short = word  # as typed: "bbt" has a letter "bot" lacks
    if not (min_length <= len(short) <= 5 and word.isalpha()) or any(
        ch in _VOWELS for ch in short[1:]
    ) or any(one_keystroke(word, known) for known in LEXICON):
        return None
    found: list[tuple[float, str]] = []
    for known, entry in LEXICON.items():
        if entry.kind not in kinds or known[0] != short[0] or len(known) < len(short) + 1:
            continue
        skeleton = _skeleton(known)
        if (skeleton[-1] == short[-1] and _subsequence(short, skeleton)
                and 2 * len(short) >= len(skeleton)):
            found.append((len(short) / len(skeleton), known))
    best = max((kept for kept, _ in found), default=0.0)
    closest = [w for kept, w in found if kept == best]
    if len({(LEXICON[w].kind, LEXICON[w].value) for w in closest}) != 1:
        return None
    return min(closest, key=len)


_SOUNDS = (("ph", "f"), ("ck", "k"), ("qu", "kw"), ("wr", "r"), ("kn", "n"), ("gh", ""),
           ("x", "ks"), ("z", "s"), ("q", "k"))


@lru_cache(maxsize=4096)
def sound_key(word: str) -> str:
    """A rough English sound key: consonants as heard, vowels dropped ("sircull" ~ "circle").

    Dictation splits a long word into short ones that sound like it ("sir cull", "try angle",
    "pent a gone"); the parser joins neighbours whose key is a shape word's key.
    """
    for spelled, heard in _SOUNDS:
        word = word.replace(spelled, heard)
    out = []
    for i, ch in enumerate(word):
        if ch == "c":
            ch = "s" if i + 1 < len(word) and word[i + 1] in "eiy" else "k"
        if ch in _VOWELS or (ch in "hw" and i > 0):
            continue
        out.append(ch)
    return _collapse("".join(out))
