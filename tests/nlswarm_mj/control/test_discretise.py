"""Discretiser: node <-> cell centre round trips, bins, one-hot, and clear errors."""

import numpy as np
import pytest

from nlswarm_mj.agents import BICYCLE_MAX_STEER
from nlswarm_mj.control.discretise import Discretiser

CASES = [
    ("holonomic", {"cell_size": 0.5}),
    ("holonomic", {"cell_size": 2.5}),
    ("tank", {"cell_size": 1.0, "n_headings": 8}),
    ("tank", {"cell_size": 2.0, "n_headings": 3}),
    ("bicycle", {"cell_size": 1.0, "n_headings": 8}),
    ("bicycle", {"cell_size": 2.0, "n_headings": 6, "n_steer": 3}),
]


@pytest.mark.parametrize("agent_type,kw", CASES)
def test_round_trip_node_centre_node_for_every_node(agent_type, kw):
    d = Discretiser(agent_type, 10.0, **kw)
    centres = d.centres()
    assert len(centres) == d.n_nodes
    np.testing.assert_array_equal(d.nodes(centres), np.arange(d.n_nodes))
    assert all(d.node(d.centre(n)) == n for n in range(0, d.n_nodes, 7))


def test_node_counts_per_type():
    assert Discretiser("holonomic", 10.0, 0.5).n_nodes == 400
    assert Discretiser("tank", 10.0, 1.0, n_headings=8).n_nodes == 800
    assert Discretiser("bicycle", 10.0, 1.0, n_headings=8, n_steer=3).n_nodes == 2400


def test_holonomic_ignores_its_velocity_columns():
    d = Discretiser("holonomic", 10.0, 1.0)
    assert d.node([0.2, 0.3, 0.9, -0.9]) == d.node([0.2, 0.3, -0.5, 0.5]) == d.node([0.2, 0.3])
    assert d.centre(d.node([0.2, 0.3])) == (0.5, 0.5, 0.0)


def test_heading_bins_are_centred_and_wrap():
    d = Discretiser("tank", 10.0, 1.0, n_headings=4)
    base = [0.1, 0.1]
    assert d.node(base + [np.pi]) == d.node(base + [-np.pi])
    assert (
        d.node(base + [np.pi / 4 - 0.01])
        == d.node(base + [0.0])
        != d.node(base + [np.pi / 4 + 0.01])
    )
    assert d.centre(d.node(base + [np.pi / 2 + 0.3]))[2] == pytest.approx(np.pi / 2)


def test_bicycle_observation_steer_column_picks_the_bin():
    d = Discretiser("bicycle", 10.0, 1.0, n_headings=4, n_steer=3)
    obs = np.array(
        [
            [0, 0, 0, -BICYCLE_MAX_STEER, 1, 0],
            [0, 0, 0, 0.0, 1, 0],
            [0, 0, 0, BICYCLE_MAX_STEER, 1, 0],
        ]
    )
    bins = [d.cell(int(n))[3] for n in d.nodes(obs)]
    assert bins == [0, 1, 2]
    assert d.centre(d.nodes(obs)[1])[3] == pytest.approx(0.0)


def test_outside_points_fall_in_edge_cells_and_one_hot_is_one_hot():
    d = Discretiser("holonomic", 10.0, 1.0)
    assert d.cell(d.node([7.0, -9.0])) == (9, 0)
    hot = d.one_hot(d.nodes([[0.1, 0.1], [-4.9, 4.9]]))
    assert (
        hot.shape == (2, 100) and hot.dtype == np.float32 and hot.sum(axis=1).tolist() == [1.0, 1.0]
    )


@pytest.mark.parametrize(
    "args,kw,match",
    [
        (("boat", 10.0), {}, "unknown agent type"),
        (("tank", 10.0), {"cell_size": 0.0}, "must be > 0"),
        (("tank", 10.0), {"cell_size": 3.0}, "not a whole multiple"),
        (("tank", 10.0), {"cell_size": 20.0}, "larger than the arena"),
        (("tank", 10.0), {"n_headings": 0}, "n_headings must be"),
        (("tank", 10.0), {"n_steer": 3}, "only 'bicycle' has steering"),
    ],
)
def test_bad_resolutions_are_refused(args, kw, match):
    with pytest.raises(ValueError, match=match):
        Discretiser(*args, **kw)


def test_bad_nodes_and_states_are_refused():
    d = Discretiser("tank", 10.0, 1.0)
    with pytest.raises(ValueError, match="node must be an integer in 0..799"):
        d.centre(800)
    with pytest.raises(ValueError, match="at least 3 columns"):
        d.node([0.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        d.node([np.nan, 0.0, 0.0])
