"""Hyperdimensional-computing primitives: bipolar atoms, binding, bundling, permutation, cleanup.

The vector-symbolic operations of the embedded parser (Kanerva's MAP model): random bipolar
vectors in {-1, +1}^d are nearly orthogonal, elementwise multiplication *binds* two vectors
(a role to its filler; self-inverse), addition *bundles* several into one that stays similar to
each, and a cyclic shift *permutes* (marks position in a sequence). A word is the bundle of its
character n-grams, each n-gram the binding of its letters shifted by their place, so words that
share most n-grams (typos) get similar vectors. Everything derives from one seed: the same seed
gives bit-identical vectors.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

ALPHABET = "#abcdefghijklmnopqrstuvwxyz0123456789"
"""Symbols with their own atom; '#' marks a word's boundaries, anything else maps to one more."""

_OTHER = len(ALPHABET)


def random_bipolar(rng: np.random.Generator, count: int, dim: int) -> NDArray[np.int8]:
    """``count`` independent random vectors in {-1, +1}^dim (the atoms of an item memory)."""
    return (rng.integers(0, 2, size=(count, dim), dtype=np.int8) * 2 - 1).astype(np.int8)


def bind(a: NDArray, b: NDArray) -> NDArray:
    """Bind two bipolar vectors (elementwise product): dissimilar to both, and self-inverse."""
    return a * b


def permute(a: NDArray, shift: int = 1) -> NDArray:
    """Cyclic shift along the last axis: marks a position in a sequence."""
    return np.roll(a, shift, axis=-1)


def bipolarize(total: NDArray, tiebreak: NDArray[np.int8]) -> NDArray[np.int8]:
    """Threshold a bundle (a sum of bipolar vectors) back to {-1, +1}; ties go to ``tiebreak``."""
    return np.where(total > 0, 1, np.where(total < 0, -1, tiebreak)).astype(np.int8)


def cosine(queries: NDArray, memory: NDArray) -> NDArray[np.float32]:
    """Cosine similarity of each query row to each memory row (shape ``(queries, memory)``)."""
    q = np.atleast_2d(queries).astype(np.float32)
    m = np.atleast_2d(memory).astype(np.float32)
    qn = np.linalg.norm(q, axis=1, keepdims=True)
    mn = np.linalg.norm(m, axis=1, keepdims=True)
    return (q @ m.T) / np.maximum(qn * mn.T, 1e-12)


class NgramEncoder:
    """Character n-gram hypervectors for words: typo-robust because typos keep most n-grams.

    A word w is padded to ``#w#``; each n-gram c1..cn (n in ``orders``) is encoded as
    ``permute(L[c1], n-1) * ... * permute(L[cn], 0)`` (order matters: "ab" ≠ "ba"), and the
    word is the bipolarized bundle of all its n-grams. Unigrams make transpositions cheap
    ("cirlce" keeps every letter of "circle"), bigrams and trigrams keep the order.

    Args:
        dim: dimension d of the hypervectors.
        seed: seed of the letter atoms.
        orders: n-gram lengths bundled into a word vector.
    """

    def __init__(self, dim: int, seed: int, orders: tuple[int, ...] = (1, 2, 3)) -> None:
        if dim < 64:
            raise ValueError(f"hypervector dimension must be at least 64, got {dim}")
        if not orders or min(orders) < 1 or max(orders) > 3:
            raise ValueError(f"n-gram orders must be in 1..3, got {orders}")
        rng = np.random.default_rng(seed)
        letters = random_bipolar(rng, len(ALPHABET) + 1, dim)
        # shifted copies of the letter atoms, so an n-gram is a product of table rows
        self._shifted = [permute(letters, k) for k in range(3)]
        self._tiebreak = random_bipolar(rng, 1, dim)[0]
        self.dim = dim
        self.orders = orders
        self._index = {ch: i for i, ch in enumerate(ALPHABET)}

    def _codes(self, word: str) -> NDArray[np.intp]:
        return np.fromiter((self._index.get(ch, _OTHER) for ch in f"#{word}#"), dtype=np.intp)

    def encode(self, word: str) -> NDArray[np.int8]:
        """The bipolar hypervector of one word (lower-case letters and digits expected)."""
        codes = self._codes(word)
        s0, s1, s2 = self._shifted
        total = np.zeros(self.dim, dtype=np.int32)
        if 1 in self.orders and len(codes) > 2:
            total += s0[codes[1:-1]].sum(axis=0, dtype=np.int32)
        if 2 in self.orders:
            total += (s1[codes[:-1]] * s0[codes[1:]]).sum(axis=0, dtype=np.int32)
        if 3 in self.orders and len(codes) >= 3:
            total += (s2[codes[:-2]] * s1[codes[1:-1]] * s0[codes[2:]]).sum(axis=0, dtype=np.int32)
        return bipolarize(total, self._tiebreak)

    def encode_many(self, words: list[str] | tuple[str, ...]) -> NDArray[np.int8]:
        """Hypervectors of several words, one row each."""
        if not words:
            return np.zeros((0, self.dim), dtype=np.int8)
        return np.stack([self.encode(w) for w in words])


class ItemMemory:
    """A cleanup memory: labelled bipolar vectors; a noisy query is read as its nearest label.

    Args:
        labels: one label per row.
        vectors: the stored vectors, shape ``(len(labels), d)``.
    """

    def __init__(self, labels: list, vectors: NDArray) -> None:
        if len(labels) != len(vectors):
            raise ValueError(f"{len(labels)} labels for {len(vectors)} vectors")
        self.labels = list(labels)
        self._matrix = np.asarray(vectors, dtype=np.float32)
        self._norms = np.maximum(np.linalg.norm(self._matrix, axis=1), 1e-12)

    def similarities(self, queries: NDArray) -> NDArray[np.float32]:
        """Cosine similarity of each query (rows) to every stored item (columns)."""
        q = np.atleast_2d(queries).astype(np.float32)
        qn = np.maximum(np.linalg.norm(q, axis=1, keepdims=True), 1e-12)
        return (q @ self._matrix.T) / (qn * self._norms[None, :])

    def nearest(self, query: NDArray) -> tuple[object, float]:
        """The label of the stored item most similar to ``query``, and that similarity."""
        sims = self.similarities(query)[0]
        best = int(np.argmax(sims))
        return self.labels[best], float(sims[best])

    @property
    def vectors(self) -> NDArray[np.float32]:
        """The stored vectors (read-only view)."""
        view = self._matrix.view()
        view.flags.writeable = False
        return view


class BinaryItemMemory:
    """An item memory of bipolar vectors stored as packed bits, searched by Hamming distance.

    For bipolar vectors cosine similarity is ``1 - 2 * hamming / d``, so this gives the same
    answers as :class:`ItemMemory` at 1/32 of the memory, with XOR and popcount instead of a
    floating-point product (what edge hardware for HDC does; no BLAS threads involved).

    Args:
        labels: one label per row.
        vectors: bipolar vectors in {-1, +1}, shape ``(len(labels), d)``, d a multiple of 64.
    """

    def __init__(self, labels: list, vectors: NDArray[np.int8]) -> None:
        vectors = np.asarray(vectors)
        if len(labels) != len(vectors):
            raise ValueError(f"{len(labels)} labels for {len(vectors)} vectors")
        if vectors.shape[1] % 64:
            raise ValueError(f"dimension must be a multiple of 64, got {vectors.shape[1]}")
        self.labels = list(labels)
        self.dim = int(vectors.shape[1])
        self._bits = self.pack(vectors)

    @staticmethod
    def pack(vectors: NDArray) -> NDArray[np.uint64]:
        """Bipolar rows → packed bits (+1 → 1), 64 components per word."""
        rows = np.atleast_2d(vectors) > 0
        return np.packbits(rows, axis=1).view(np.uint64)

    def similarities(self, query: NDArray[np.int8]) -> NDArray[np.float32]:
        """Cosine similarity of one bipolar query to every stored item."""
        bits = self.pack(query)[0]
        hamming = np.bitwise_count(self._bits ^ bits).sum(axis=1, dtype=np.int32)
        return (1.0 - 2.0 * hamming / self.dim).astype(np.float32)

    @property
    def nbytes(self) -> int:
        """Bytes held by the packed vectors."""
        return int(self._bits.nbytes)

