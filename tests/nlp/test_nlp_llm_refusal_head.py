"""The LLM backend's refusal head: its balanced generated data, its fit, its storage, and that
parsing scores it on exactly the features it was trained on (the last with the real model)."""

from __future__ import annotations

import pytest

from tasks.command import Command


def test_balanced_data_is_half_refusals_of_the_conventions_and_never_reported() -> None:
    from nlp.llm_adapter import reported_texts
    from nlp.llm_data import generate_balanced

    reported = reported_texts()
    data = generate_balanced(600, seed=0, exclude=reported)
    texts = [text.lower() for text, _ in data]
    assert len(set(texts)) == 600 and not set(texts) & reported
    refusals = [text for text, command in data if command is None]
    assert len(refusals) == 300
    assert all(Command.from_dict(c.as_dict()) == c for _, c in data if c is not None)
    # kinds the conventions name that the adapter's own generator never wrote
    for marks in (("never mind", "cancel", "scratch that", "abort", "forget"),
                  ("drive ", "send ", "move ", "park "), ("the last ", "the next "),
                  (".json", ".txt", "file", "disk"), ("stop ",)):
        assert any(m in t.lower() for t in refusals for m in marks), marks
    assert generate_balanced(40, seed=5) == generate_balanced(40, seed=5)


def test_fit_separates_and_folds_the_standardisation_into_the_weights() -> None:
    import torch

    from nlp.llm_refusal_head import fit

    g = torch.Generator().manual_seed(0)
    scale = torch.tensor([100.0, 0.01, 1.0])  # features on very different scales
    commands = (torch.randn(200, 3, generator=g) + torch.tensor([1.0, -1.0, 0.0])) * scale
    refusals = (torch.randn(200, 3, generator=g) + torch.tensor([-1.0, 1.0, 0.0])) * scale
    x = torch.cat([commands, refusals])
    refuse = torch.cat([torch.zeros(200), torch.ones(200)]).bool()
    weight, bias = fit(x, refuse)
    predicted = (x @ weight + bias) > 0
    assert (predicted == refuse).float().mean() > 0.9
    assert float(torch.tensor([-100.0, 0.01, 0.0]) @ weight + bias) > 0  # a refusal-side point


def test_head_round_trips_through_the_adapter_file(tmp_path) -> None:
    import torch
    from safetensors.torch import save_file

    from nlp.llm_refusal_head import load, write

    adapter = tmp_path / "a.safetensors"
    lora = {"model.layers.0.mlp.up_proj.lora_A": torch.ones(2, 3, dtype=torch.float16)}
    save_file(lora, str(adapter), metadata={"rank": "2", "base": "{}"})
    assert load(adapter) is None
    out = tmp_path / "b.safetensors"
    write(adapter, out, torch.arange(4.0), torch.tensor(0.5), 0.25, {"layers": [21, -1]}, -0.75)
    weight, bias, gap, layers, margin = load(out)
    assert weight.tolist() == [0.0, 1.0, 2.0, 3.0] and float(bias) == 0.5 and gap == 0.25
    assert layers == (21, -1) and margin == -0.75
    write(out, out, torch.zeros(4), torch.tensor(0.0), 1.0, {"layers": [-1]}, 0.0)  # replaces it
    assert load(out)[3] == (-1,) and not list(tmp_path.glob("*.partial"))


@pytest.mark.llm
@pytest.mark.slow
def test_parsing_scores_the_head_on_the_features_it_was_trained_on() -> None:
    """The batched, right-padded features of training equal those of the parse's first pass
    after the cached prefix: the score parsing compares with the margin is the trained one."""
    from nlp.errors import ParseError
    from nlp.llm_adapter import DEFAULT_ADAPTER
    from nlp.llm_parser import get_parser
    from nlp.llm_refusal_head import features

    if not DEFAULT_ADAPTER.is_file():
        pytest.skip("no LoRA adapter is shipped yet")
    llm = get_parser()
    if llm.refusal_head is None:
        pytest.skip("the shipped adapter has no refusal head")
    weight, bias, gap_weight, layers, _ = llm.refusal_head
    texts = ["form a circle around agent 1", "hello there", "a star at the top"]
    x, gaps = features(llm, texts, layers, batch=3)
    batched = x @ weight + bias + gap_weight * gaps
    for text, expected in zip(texts, batched.tolist()):
        try:
            llm.parse(text)
        except ParseError:
            pass
        assert llm.last_refusal_gap == pytest.approx(expected, abs=1e-2 * max(1.0, abs(expected)))
