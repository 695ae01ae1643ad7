"""Heading-conditioned codes agree with a lattice built from plain codes plus the heading."""

import numpy as np
import pytest

from cml.action_codes import decode, encode, expand_mask
from cml.graphs import HeadingLattice


def test_expanded_mask_and_decoded_codes_reproduce_the_heading_conditioned_lattice():
    plain, coded = HeadingLattice(5, 4, 8, heading_conditioned=False), HeadingLattice(5, 4, 8)
    nodes = np.arange(plain.world.n_states)
    headings = nodes % 8
    mask = expand_mask(plain.world.mask(nodes), headings, 8)
    assert np.array_equal(mask, coded.world.mask(nodes))
    rows, codes = np.nonzero(mask)
    assert np.array_equal(coded.world.table[rows, codes], plain.world.table[rows, decode(codes, 4)])
    assert np.array_equal(encode(headings[rows], decode(codes, 4), 4), codes)


def test_bad_codes_are_refused():
    with pytest.raises(ValueError, match=r"env actions must be in \[0, 4\)"):
        encode([0], [4], 4)
    with pytest.raises(ValueError, match=r"heading bins must be in \[0, 8\)"):
        expand_mask(np.ones((1, 4)), [8], 8)
