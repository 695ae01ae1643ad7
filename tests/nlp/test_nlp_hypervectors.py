"""The hyperdimensional machinery: atoms, n-gram words, the lexicon memory, the command vector."""

from __future__ import annotations

import numpy as np
import pytest

from nlp.command_vectors import MAX_AGENT_NUMBER, CommandSpace
from nlp.hypervectors import BinaryItemMemory, ItemMemory, NgramEncoder, bind, random_bipolar
from nlp.lexicon import EXACT_ONLY_KINDS, LEXICON
from nlp.word_memory import _memory, read_word
from tasks.command import PLACES, PREPOSITIONS, SHAPES


def test_atoms_are_bipolar_nearly_orthogonal_and_seeded() -> None:
    a = random_bipolar(np.random.default_rng(1), 50, 4096)
    b = random_bipolar(np.random.default_rng(1), 50, 4096)
    assert set(np.unique(a)) == {-1, 1}
    assert np.array_equal(a, b)
    sims = ItemMemory(list(range(50)), a).similarities(a)
    off_diagonal = sims[~np.eye(50, dtype=bool)]
    assert np.abs(off_diagonal).max() < 0.1


def test_packed_hamming_memory_equals_cosine_memory() -> None:
    vectors = random_bipolar(np.random.default_rng(4), 30, 1024)
    query = random_bipolar(np.random.default_rng(5), 1, 1024)
    packed = BinaryItemMemory(list(range(30)), vectors).similarities(query)
    dense = ItemMemory(list(range(30)), vectors).similarities(query)[0]
    assert np.allclose(packed, dense, atol=1e-6)


def test_binding_is_self_inverse() -> None:
    a, b = random_bipolar(np.random.default_rng(2), 2, 1024)
    assert np.array_equal(bind(bind(a, b), b), a)


def test_a_typo_stays_closer_to_its_word_than_other_words_do() -> None:
    encoder = NgramEncoder(4096, seed=3)
    memory = ItemMemory(["circle", "square", "triangle", "agent"], encoder.encode_many(
        ["circle", "square", "triangle", "agent"]))
    for typo, word in [("cirlce", "circle"), ("sqaure", "square"), ("trinagle", "triangle"),
                       ("agnet", "agent")]:
        assert memory.nearest(encoder.encode(typo))[0] == word


def test_exact_lookup_shortcut_agrees_with_the_item_memory() -> None:
    """The dictionary fast path returns what the similarity search would return."""
    encoder, memory = _memory()
    words = [w for w, e in LEXICON.items() if e.kind not in EXACT_ONLY_KINDS]
    nearest = [memory.labels[int(np.argmax(memory.similarities(encoder.encode(w))))]
               for w in words]
    assert nearest == words
    assert all(read_word(w).entry == LEXICON[w] for w in words)


def test_unknown_gibberish_is_read_as_nothing() -> None:
    assert read_word("xqzvkj").entry is None


@pytest.mark.parametrize("shape", SHAPES)
def test_command_vector_round_trips_every_slot_value(shape: str) -> None:
    space = CommandSpace()
    for preposition in PREPOSITIONS:
        for obj in (*PLACES, 0, 7, 42, MAX_AGENT_NUMBER):
            vector = space.encode([("shape", shape, 2.0), ("preposition", preposition, 2.0),
                                   ("object", obj, 2.0)])
            assert space.read_shape(vector).value == shape
            assert space.read_preposition(vector).value == preposition
            expected = f"agent {obj}" if isinstance(obj, int) else obj
            reading = space.read_object(vector)
            assert reading.value == expected and not reading.ambiguous


def test_stronger_evidence_wins_and_equal_evidence_is_a_tie() -> None:
    space = CommandSpace()
    weighted = space.encode([("shape", "square", 2.0), ("shape", "circle", 1.0)])
    assert space.read_shape(weighted).value == "square"
    assert not space.read_shape(weighted).ambiguous
    tie = space.encode([("shape", "square", 2.0), ("shape", "circle", 2.0)])
    assert space.read_shape(tie).ambiguous
    two_agents = space.encode([("object", 1, 2.0), ("object", 2, 2.0)])
    assert space.read_object(two_agents).ambiguous
    agent_and_place = space.encode([("object", 3, 2.0), ("object", "top_left", 2.0)])
    assert space.read_object(agent_and_place).ambiguous


def test_agent_numbers_outside_the_range_are_refused() -> None:
    with pytest.raises(ValueError, match="0..999"):
        CommandSpace().number_vector(MAX_AGENT_NUMBER + 1)
