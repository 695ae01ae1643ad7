"""Slot-wise heads: the adapted LLM parses in ONE forward pass over the prompt, no decoding.

Decoding the answer token by token costs a forward pass per slot value and agent digit (five
in all, ~180 ms each on a loaded 2-core CPU), and refusal by one token's log-odds was the
adapter's weakest decision (BENCHMARKS.md, "The LLM backend, step by step"). Here a small
network reads the adapted model's output states of the prompt ``Command: <text>\\nAnswer:`` —
the state at its last token, the mean over the text's tokens and (by default) the text's states
pooled by attention to a learned query, layer-normalised — through
one hidden layer into one classifier per slot: intent (command / refuse), shape, preposition,
object (the nine places or "agent"), and the agent number's hundreds, tens and units digits
(0..999, the schema's range). The heads are trained jointly with the LoRA of the top layers
(the adapted layers see the slot losses), on balanced generated data
(:func:`nlp.llm_data.generate_for_heads`, never the labelled sets).

The heads are a property of an adapter file that has them (``slot_heads.*`` tensors and a
``slot_heads`` JSON metadata entry; ``intent_margin``, chosen on ``dev``): a parser whose
adapter has none decodes as before (the 8B local-folder path included).

Train (one torch thread, resuming from adapter A; adapter E of BENCHMARKS.md, ~24 minutes on two
shared CPU cores, with the generator of commit 1c2f78c; its margin then chosen on ``dev`` with
``bench/llm_refusal_margin.py`` and written with ``--only-margin``):
    .venv/bin/python -m nlp.llm_slot_heads --resume bench/results/llm_adapter_issue12_a.safetensors \\
        --examples 5000 --epochs 2 --threads 1 --save-every 50 --out E.safetensors
Adapter F continues E's LoRA and heads on the widened generator (~39 minutes; margin 1.68):
    .venv/bin/python -m nlp.llm_slot_heads --resume bench/results/llm_adapter_issue12_e.safetensors \\
        --examples 5000 --seed 1 --epochs 4 --lr 5e-4 --head-lr 2e-3 --threads 1 --save-every 100 \\
        --out F.safetensors
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from nlp.command_vectors import DIGITS
from tasks.command import PLACES, PREPOSITIONS, SHAPES, Command

HEADS_KEY = "slot_heads"
INTENTS = ("command", "refuse")
OBJECTS = (*PLACES, "agent")
SLOTS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("intent", INTENTS), ("shape", SHAPES), ("preposition", PREPOSITIONS), ("object", OBJECTS),
    *((f"digit{i}", tuple("0123456789")) for i in range(DIGITS)),
)
"""Each head's name and classes, in the order of the output layer's rows; ``digit0`` is the
hundreds digit of the agent number."""


def pooled_states(states, start: int, lengths, query=None):
    """Per row: the output state at its last real token, the mean over positions ``start ..
    length - 1`` (the text's tokens) and, given a learned ``query``, the text's states averaged
    by their softmax attention to it (a pointer to, e.g., the agent number's tokens, which the
    last token and the mean blur), layer-normalised: the heads' input."""
    import torch

    width = states.shape[1]
    positions = torch.arange(width).unsqueeze(0)
    lengths = torch.as_tensor(lengths).unsqueeze(1)
    inside = (positions >= start) & (positions < lengths)
    weights = inside.float().unsqueeze(-1)
    parts = [states[torch.arange(states.shape[0]), lengths[:, 0] - 1],
             (states * weights).sum(dim=1) / weights.sum(dim=1)]
    if query is not None:
        scores = (states.float() @ query).masked_fill(~inside, float("-inf"))
        parts.append((torch.softmax(scores, dim=1).unsqueeze(-1) * states).sum(dim=1))
    features = torch.cat(parts, dim=-1).float()
    return torch.nn.functional.layer_norm(features, features.shape[-1:])


def head_logits(params: dict, features) -> dict:
    """Each slot's logits from the pooled features (one hidden layer, GELU)."""
    import torch

    hidden = torch.nn.functional.gelu(features @ params["w1"] + params["b1"])
    out = hidden @ params["w2"] + params["b2"]
    logits, at = {}, 0
    for name, classes in SLOTS:
        logits[name] = out[..., at: at + len(classes)]
        at += len(classes)
    return logits


def init_params(width: int, hidden: int, seed: int, attention: bool = True) -> dict:
    """Fresh heads for output states of ``width``; ``attention`` adds the pointer ``query``
    (zero: it starts as the mean)."""
    import torch

    g = torch.Generator().manual_seed(seed)
    outputs = sum(len(c) for _, c in SLOTS)
    features = (3 if attention else 2) * width
    params = {"w1": torch.randn(features, hidden, generator=g) / features ** 0.5,
              "b1": torch.zeros(hidden),
              "w2": torch.randn(hidden, outputs, generator=g) / hidden ** 0.5 * 0.1,
              "b2": torch.zeros(outputs)}
    if attention:
        params["query"] = torch.zeros(width)
    return params


def targets(command: Command | None) -> list[int]:
    """The class of each slot for a training pair; -100 (ignored) where a slot does not apply."""
    if command is None:
        return [1] + [-100] * (len(SLOTS) - 1)
    obj = "agent" if command.agent is not None else command.object
    digits = [int(d) for d in f"{command.agent:0{DIGITS}d}"] if command.agent is not None \
        else [-100] * DIGITS
    return [0, SHAPES.index(command.shape), PREPOSITIONS.index(command.preposition),
            OBJECTS.index(obj), *digits]


def read(params: dict, features) -> tuple[float, Command]:
    """What the heads read from one prompt's features, from one evaluation of them: the intent
    head's log-odds of "refuse", and the command the other heads pick.

    Raises:
        ValueError: the answer is no valid command (it cannot be: every class is a schema value).
    """
    logits = head_logits(params, features)
    intent = logits["intent"]
    pick = {name: int(logits[name].argmax()) for name, _ in SLOTS}
    obj = OBJECTS[pick["object"]]
    if obj == "agent":
        obj = "agent " + str(int("".join(str(pick[f"digit{i}"]) for i in range(DIGITS))))
    return float(intent[1] - intent[0]), Command(SHAPES[pick["shape"]], PREPOSITIONS[pick["preposition"]], obj)


def decide(params: dict, features, margin: float) -> Command | None:
    """The command the heads read from one prompt's features, or None (refuse): refusal when the
    intent head's log-odds of "refuse" exceed ``margin``."""
    gap, command = read(params, features)
    return None if gap > margin else command


def intent_gap(params: dict, features) -> float:
    """The intent head's log-odds of "refuse" (what ``decide`` compares with its margin)."""
    intent = head_logits(params, features)["intent"]
    return float(intent[1] - intent[0])


def load(path: Path):
    """``(params, margin)`` of the heads stored with an adapter, or None."""
    from safetensors import safe_open

    with safe_open(str(path), "pt") as f:
        meta = f.metadata() or {}
        if HEADS_KEY not in meta:
            return None
        params = {k.split(".", 1)[1]: f.get_tensor(k).float() for k in f.keys()
                  if k.startswith(HEADS_KEY + ".")}
        return params, float(meta.get("intent_margin", "0"))


def with_margin(adapter: Path, out: Path, margin: float) -> None:
    """A copy of ``adapter`` (which has heads) whose intent margin is ``margin`` (atomically)."""
    from nlp.llm_adapter import read_tensors, save_tensors

    tensors, meta = read_tensors(adapter)
    if HEADS_KEY not in meta:
        raise ValueError(f"adapter {str(adapter)!r} has no slot heads")
    meta["intent_margin"] = repr(float(margin))
    save_tensors(tensors, out, meta)


def loss(params: dict, features, labels):
    """The sum of the slots' cross-entropies, each over the rows it applies to."""
    import torch

    logits = head_logits(params, features)
    total = 0.0
    for column, (name, _) in enumerate(SLOTS):
        target = labels[:, column]
        if (target != -100).any():
            total = total + torch.nn.functional.cross_entropy(logits[name], target,
                                                              ignore_index=-100)
    return total


def train(resume: Path, out: Path, examples: int = 4000, epochs: int = 2, seed: int = 0,
          hidden: int = 256, lr: float = 5e-4, head_lr: float = 3e-3, batch: int = 16,
          threads: int = 1, margin: float = 0.0, save_every: int = 0,
          model_path: str | None = None, attention: bool = True, log=print) -> dict:
    """Train slot heads jointly with the LoRA of ``resume`` (its layers, rank and alpha) on
    generated data and write adapter + heads to ``out``. If ``resume`` has heads, training
    continues from them (their hidden width and attention query; ``hidden`` and ``attention``
    are then ignored), otherwise they start fresh."""
    import torch
    from safetensors import safe_open

    from nlp.llm_adapter import (frozen_base, load_lora, lora_tensors, lower_states, reported_texts,
                                 run_steps, save_tensors, top_states, warm_cosine,
                                 wrap_top_layers)
    from nlp.llm_data import generate_for_heads

    parser = frozen_base(model_path, seed, threads)
    model = parser.model
    with safe_open(str(resume), "pt") as f:
        old = dict(f.metadata() or {})
        first = int(old["layers"].split("-")[0])
        rank, alpha = int(old["rank"]), float(old["alpha"])
        wrapped = wrap_top_layers(model, first, rank, alpha)
        load_lora(wrapped, f)
    data = generate_for_heads(examples, seed=seed, exclude=reported_texts())
    prefix = parser._ids(parser._prefix_text)
    prompts = [prefix + parser.teacher_ids(text, None)[0] for text, _ in data]
    labels = [targets(command) for _, command in data]
    order = sorted(range(len(prompts)), key=lambda i: len(prompts[i]))
    batches = [order[i: i + batch] for i in range(0, len(order), batch)]
    pad = parser.tokenizer.eos_token_id or 0
    start = time.perf_counter()
    # the lower layers are below the LoRA's, so their states do not change while it trains
    states = lower_states(model, [[prompts[i] for i in b] for b in batches], first, pad, log)
    cached = [(h, [len(prompts[i]) for i in b], torch.tensor([labels[i] for i in b]))
              for h, b in zip(states, batches)]
    previous = load(resume)  # heads of an adapter that has them are trained on, not redrawn
    start_params = previous[0] if previous else \
        init_params(model.config.hidden_size, hidden, seed, attention)
    attention = "query" in start_params
    hidden = start_params["w1"].shape[1]
    params = {k: torch.nn.Parameter(v.clone()) for k, v in start_params.items()}
    lora = [p for m in wrapped.values() for p in (m.lora_A, m.lora_B)]
    optimizer = torch.optim.AdamW([{"params": lora, "lr": lr},
                                   {"params": list(params.values()), "lr": head_lr}],
                                  weight_decay=0.01)
    total = epochs * len(cached)
    schedule = warm_cosine(optimizer, total)
    recipe = json.loads(old.get("recipe", "[]"))
    info = {"hidden": hidden, "examples": examples, "epochs": epochs, "seed": seed, "lr": lr,
            "head_lr": head_lr, "batch": batch, "resumed_from": resume.name,
            "resumed_heads": previous is not None,
            "attention": attention,
            "features": "output state at the last prompt token and mean over the text, "
                        "layer-normalised; one GELU layer; a classifier per slot",
            "slots": [[name, list(classes)] for name, classes in SLOTS]}

    def write(step: int, loss_text: str) -> None:
        tensors = lora_tensors(wrapped)
        for k, v in params.items():
            tensors[f"{HEADS_KEY}.{k}"] = v.detach().float().contiguous()
        meta = {k: v for k, v in old.items() if k not in ("refusal_head", "refusal_margin")}
        meta.update({"recipe": json.dumps(recipe + [dict(info, stage="slot heads")]),
                     HEADS_KEY: json.dumps(dict(info, steps=step, loss=loss_text)),
                     "intent_margin": repr(float(margin))})
        save_tensors(tensors, out, meta)

    def step_loss(item):
        hidden_states, lengths, target = item
        h = model.model.norm(top_states(model, hidden_states, first))
        return loss(params, pooled_states(h, len(prefix), lengths, params.get("query")), target)

    running, step = run_steps(cached, epochs, seed, optimizer, schedule, step_loss, write,
                              save_every, log, start)
    final = f"{sum(running[-len(cached):]) / max(len(cached), 1):.5f}"
    write(step, final)
    log(f"wrote {out} ({out.stat().st_size / 2**20:.1f} MB) in {time.perf_counter() - start:.0f} s;"
        f" last epoch's loss {final}")
    return info


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resume", type=Path, required=True,
                        help="the LoRA adapter to start from (its layers, rank and alpha)")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--model", default=None, help="base model path (default: the SmolLM2 GGUF)")
    parser.add_argument("--examples", type=int, default=4000)
    parser.add_argument("--epochs", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--hidden", type=int, default=256)
    parser.add_argument("--lr", type=float, default=5e-4, help="the LoRA's learning rate")
    parser.add_argument("--head-lr", type=float, default=3e-3)
    parser.add_argument("--batch", type=int, default=16)
    parser.add_argument("--margin", type=float, default=0.0,
                        help="refuse when the intent head's log-odds exceed this (chosen on dev)")
    parser.add_argument("--save-every", type=int, default=0)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--no-attention", action="store_true",
                        help="no attention-pooled features (the last token and the mean only)")
    parser.add_argument("--only-margin", action="store_true",
                        help="--resume has heads: only write it to --out with this --margin")
    args = parser.parse_args(argv)
    if not args.resume.is_file():
        parser.error(f"adapter {str(args.resume)!r} does not exist")
    if args.only_margin:
        try:
            with_margin(args.resume, args.out, args.margin)
        except ValueError as error:
            parser.error(str(error))
        return 0
    train(args.resume, args.out, args.examples, args.epochs, args.seed, args.hidden, args.lr,
          args.head_lr, args.batch, args.threads, args.margin, args.save_every, args.model,
          not args.no_attention, log=lambda line: print(line, flush=True))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
