"""The LLM backend's slot heads: their training data, that the classes they are trained on are
the ones they decide by, their storage, and (with the real model) that a parse is one forward
pass scoring the heads on the features they were trained on."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from tasks.command import PLACES, SHAPES, Command


def test_head_data_is_balanced_short_as_often_as_refusals_and_never_reported() -> None:
    from nlp.llm_adapter import reported_texts
    from nlp.llm_data import generate_for_heads

    reported = reported_texts()
    data = generate_for_heads(900, seed=0, exclude=reported)
    texts = [text.lower() for text, _ in data]
    assert len(set(texts)) == 900 and not set(texts) & reported
    commands = [(t, c) for t, c in data if c is not None]
    refusals = [t for t, c in data if c is None]
    assert len(commands) == len(refusals) == 450
    assert all(Command.from_dict(c.as_dict()) == c for _, c in commands)
    assert {c.shape for _, c in commands} == set(SHAPES)
    assert {c.object for _, c in commands} >= set(PLACES)
    # short texts are a weak sign of a refusal: of four words or fewer, 87 commands and 125
    # refusals at seed 0 (the adapter's own generator wrote almost no short commands)
    short_commands = sum(len(t.split()) <= 4 for t, _ in commands)
    short_refusals = sum(len(t.split()) <= 4 for t in refusals)
    assert short_commands >= 0.6 * short_refusals > 0
    bare = [c for t, c in commands if len(t.split()) <= 3 and c.preposition == "at"
            and c.object == "center"]
    assert bare  # "form a circle"
    assert generate_for_heads(40, seed=5) == generate_for_heads(40, seed=5)


def test_short_commands_follow_the_conventions() -> None:
    import random

    from nlp.llm_data import short_command

    rng = random.Random(0)
    lengths = []
    for _ in range(300):
        text, command = short_command(rng)
        words = text.lower().split()
        lengths.append(len(words))
        if command.agent is not None:  # "square around 7": the number is the agent's
            assert words[-1] == str(command.agent)
        elif command.object == "center" and command.preposition == "at":
            assert not any(w in words for w in ("left", "right", "top", "bottom"))
    assert sorted(lengths)[len(lengths) // 2] <= 5


def test_spoken_agents_and_implied_circles_are_labelled_as_the_rule_parser_reads_them() -> None:
    """The new command kinds follow docs/nlp.md's conventions: the project's rule-based parser
    (which parses every labelled set) reads nearly all of their clean texts as labelled; the
    few it does not are its own gaps ("wedge")."""
    import random

    from nlp.errors import ParseError
    from nlp.hdc_parser import parse_hdc
    from nlp.llm_data import implied_circle, spoken_agent_command

    def read(text: str):
        try:
            return parse_hdc(text)
        except ParseError:
            return None

    rng = random.Random(0)
    for kind in (implied_circle, spoken_agent_command):
        pairs = [kind(rng) for _ in range(200)]
        assert sum(read(text) == command for text, command in pairs) >= 190, kind.__name__
    circles = [implied_circle(rng)[1] for _ in range(100)]
    assert {(c.shape, c.preposition) for c in circles} == {("circle", "around")}
    assert any(c.agent is None for c in circles) and any(c.agent is not None for c in circles)


def test_mirrored_commands_differ_only_in_the_direction() -> None:
    import random

    from nlp.llm_data import MIRROR, mirrored_commands

    rng = random.Random(3)
    for _ in range(100):
        (text, command), (mirror_text, mirror) = mirrored_commands(rng)
        assert MIRROR[command.preposition] == mirror.preposition
        assert (command.shape, command.object) == (mirror.shape, mirror.object)
        assert text != mirror_text


def test_heads_trained_on_separable_features_decide_every_slot_back() -> None:
    """``targets`` and ``decide`` agree on every slot's classes (agent digits included)."""
    import torch

    from nlp.llm_slot_heads import decide, init_params, loss, targets

    commands = [Command("circle", "around", "agent 1"), Command("star", "at", "top_left"),
                Command("line", "above", "agent 907"), Command("hexagon", "left_of", "center"),
                Command("diamond", "below", "agent 40"), None,
                Command("triangle", "right_of", "agent 0"), Command("pentagon", "at", "bottom")]
    g = torch.Generator().manual_seed(0)
    features = torch.randn(len(commands), 64, generator=g)  # two pooled states of 32
    labels = torch.tensor([targets(c) for c in commands])
    params = {k: torch.nn.Parameter(v)
              for k, v in init_params(32, 64, seed=0, attention=False).items()}
    optimizer = torch.optim.Adam(params.values(), lr=1e-2)
    for _ in range(300):
        optimizer.zero_grad()
        loss(params, features, labels).backward()
        optimizer.step()
    with torch.no_grad():
        assert [decide(params, f, 0.0) for f in features] == commands


def test_pooled_states_ignore_right_padding() -> None:
    import torch

    from nlp.llm_slot_heads import pooled_states

    g = torch.Generator().manual_seed(1)
    states = torch.randn(2, 7, 5, generator=g)
    for query in (None, torch.randn(5, generator=g)):
        both = pooled_states(states, 2, [7, 4], query)
        assert both.shape == (2, 10 if query is None else 15)
        alone = pooled_states(states[1:, :4], 2, [4], query)[0]
        assert torch.allclose(both[1], alone, atol=1e-6)
        assert torch.allclose(both[0], pooled_states(states[:1], 2, [7], query)[0], atol=1e-6)


def test_heads_round_trip_through_the_adapter_file(tmp_path) -> None:
    import torch
    from safetensors.torch import save_file

    from nlp.llm_slot_heads import HEADS_KEY, init_params, load, with_margin

    adapter = tmp_path / "a.safetensors"
    params = init_params(6, 4, seed=2)
    tensors = {f"{HEADS_KEY}.{k}": v.contiguous() for k, v in params.items()}
    save_file({"x.lora_A": torch.ones(2, 3)}, str(tmp_path / "bare.safetensors"),
              metadata={"rank": "2"})
    assert load(tmp_path / "bare.safetensors") is None
    with pytest.raises(ValueError, match="no slot heads"):
        with_margin(tmp_path / "bare.safetensors", adapter, 1.0)
    save_file(tensors, str(adapter), metadata={HEADS_KEY: "{}", "intent_margin": "0.0"})
    out = tmp_path / "b.safetensors"
    with_margin(adapter, out, -1.25)
    loaded, margin = load(out)
    assert margin == -1.25 and all(torch.equal(loaded[k], params[k]) for k in params)
    assert not list(tmp_path.glob("*.partial"))


@pytest.mark.llm
@pytest.mark.slow
def test_a_parse_with_heads_is_one_pass_on_the_features_they_were_trained_on() -> None:
    """Training's batched, right-padded features of prefix + prompt equal the parse's one
    forward pass after the cached prefix, and the parse runs the model exactly once."""
    import torch

    from nlp.errors import ParseError
    from nlp.llm_adapter import DEFAULT_ADAPTER
    from nlp.llm_parser import ADAPTER_ENV_VAR, get_parser
    from nlp.llm_slot_heads import intent_gap, pooled_states

    adapter = Path(os.environ.get(ADAPTER_ENV_VAR) or DEFAULT_ADAPTER)  # or one to check
    if not adapter.is_file():
        pytest.skip("no LoRA adapter is shipped yet")
    llm = get_parser(adapter=adapter)
    if llm.slot_heads is None:
        pytest.skip("the adapter has no slot heads")
    texts = ["form a circle around agent 1", "hello there", "a star at the top"]
    prefix = llm._ids(llm._prefix_text)
    seqs = [prefix + llm.teacher_ids(text, None)[0] for text in texts]
    width = max(len(s) for s in seqs)
    with torch.inference_mode():
        states = llm.model.get_decoder()(torch.tensor([s + [0] * (width - len(s)) for s in seqs]),
                                         use_cache=False).last_hidden_state
        batched = pooled_states(states, len(prefix), [len(s) for s in seqs],
                                llm.slot_heads.get("query"))
    calls = []
    hook = llm.model.get_decoder().register_forward_hook(lambda *_: calls.append(1))
    try:
        for text, features in zip(texts, batched):
            try:
                llm.parse(text)
            except ParseError:
                pass
            assert llm.last_refusal_gap == pytest.approx(intent_gap(llm.slot_heads, features),
                                                         abs=1e-3)
    finally:
        hook.remove()
    assert len(calls) == len(texts)
