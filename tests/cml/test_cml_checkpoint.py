"""Checkpoints round-trip exactly; corrupt or incompatible files give CheckpointError."""

import json

import numpy as np
import pytest
import safetensors.torch
import torch

from cml.checkpoint import METADATA_KEY, CheckpointError, load_checkpoint, save_checkpoint
from cml.model import CognitiveMapLearner


@pytest.fixture
def model():
    m = CognitiveMapLearner(12, 5, dim=24, lr_q=0.2, seed=4)
    rng = np.random.default_rng(0)
    for _ in range(20):
        m.update(*rng.integers([12, 5, 12], size=(16, 3)).T)
    return m


def test_round_trip_keeps_weights_settings_metadata_and_decisions(model, tmp_path):
    meta = {"agent_type": "tank", "simulator": "kinematic", "cell_size_m": 0.5, "n_heading_bins": 8}
    successors = torch.ones(5, 5, dtype=torch.bool)
    path = save_checkpoint(
        tmp_path / "cml.safetensors", model, meta, tensors={"successors": successors}
    )
    loaded = load_checkpoint(path)
    assert torch.equal(loaded.model.W_q, model.W_q) and torch.equal(loaded.model.W_v, model.W_v)
    assert loaded.model.config() == model.config()
    assert loaded.metadata == meta
    assert torch.equal(loaded.tensors["successors"], successors)
    assert loaded.versions["torch"] == torch.__version__
    nodes, goals = np.arange(12), np.arange(12)[::-1].copy()
    assert np.array_equal(loaded.model.act(nodes, goals), model.act(nodes, goals))
    assert [p.name for p in tmp_path.iterdir()] == ["cml.safetensors"]  # no temporary file left


def test_truncated_file_gives_checkpoint_error(model, tmp_path):
    path = save_checkpoint(tmp_path / "cml.safetensors", model)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(CheckpointError, match="truncated or corrupt"):
        load_checkpoint(path)


def test_not_a_safetensors_file_gives_checkpoint_error(tmp_path):
    path = tmp_path / "junk.safetensors"
    path.write_bytes(b"\x00not a checkpoint at all" * 10)
    with pytest.raises(CheckpointError):
        load_checkpoint(path)


def rewrite(path, header_edit=None, weights_edit=None):
    weights = safetensors.torch.load(path.read_bytes())
    with safetensors.safe_open(str(path), framework="pt") as f:
        header = json.loads(f.metadata()[METADATA_KEY])
    if header_edit:
        header_edit(header)
    if weights_edit:
        weights_edit(weights)
    safetensors.torch.save_file(weights, str(path), metadata={METADATA_KEY: json.dumps(header)})


def test_wrong_shape_gives_checkpoint_error(model, tmp_path):
    path = save_checkpoint(tmp_path / "cml.safetensors", model)
    rewrite(path, weights_edit=lambda w: w.update(W_v=torch.zeros(24, 7)))
    with pytest.raises(CheckpointError, match=r"W_v has shape \(24, 7\)"):
        load_checkpoint(path)


def test_other_format_version_and_missing_keys_give_checkpoint_error(model, tmp_path):
    path = save_checkpoint(tmp_path / "a.safetensors", model)
    rewrite(path, header_edit=lambda h: h.update(format_version=99))
    with pytest.raises(CheckpointError, match="format version 99"):
        load_checkpoint(path)
    path = save_checkpoint(tmp_path / "b.safetensors", model)
    rewrite(path, header_edit=lambda h: h["model"].pop("dim"))
    with pytest.raises(CheckpointError, match="model.dim"):
        load_checkpoint(path)
    path = save_checkpoint(tmp_path / "c.safetensors", model)
    rewrite(path, weights_edit=lambda w: w.pop("W_q"))
    with pytest.raises(CheckpointError, match="lacks the tensor 'W_q'"):
        load_checkpoint(path)
    plain = tmp_path / "d.safetensors"
    safetensors.torch.save_file({"x": torch.zeros(2)}, str(plain))
    with pytest.raises(CheckpointError, match="not an nlswarm CML checkpoint"):
        load_checkpoint(plain)
    with pytest.raises(FileNotFoundError):
        load_checkpoint(tmp_path / "missing.safetensors")


def test_bad_metadata_is_refused_before_writing(model, tmp_path):
    with pytest.raises(ValueError, match="JSON-serialisable"):
        save_checkpoint(tmp_path / "x.safetensors", model, {"f": object()})
    assert list(tmp_path.iterdir()) == []
