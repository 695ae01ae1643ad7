"""Refusal as its own trained decision: a logistic head on the adapted model's hidden states.

The adapted SmolLM2 refused by one token's log-odds ("none" against the likeliest shape), a
decision trained on a quarter of the data and competing with the shape tokens; its slots were
right far more often than that decision (BENCHMARKS.md, "The LLM backend, step by step"). This
head decides "command or not" on its own, from the states the parse's first forward pass
already computes (so it costs no extra step): for each chosen layer the state at the last
prompt token (the colon of ``Answer:``) and the mean over the prompt's tokens, standardised,
into a logistic regression with an L2 penalty, trained on a balanced share of generated
commands and non-commands (:func:`nlp.llm_data.generate_balanced`, never the labelled sets).

Its score is the head's log-odds and the adapter's own token gap (log p("none") minus the
likeliest shape's), each standardised by its spread on the training data and added with equal
weight: on ``dev`` the two err on different texts (the head on short bare commands such as
"form a circle", the gap on near-commands such as "between"), and their sum refuses more
non-commands at every rate of kept commands than either alone (BENCHMARKS.md). The parser
compares the score with the adapter's refusal margin exactly as it compared the token gap, so
``bench/llm_refusal_margin.py`` chooses the threshold on ``dev``. The head is stored in the
adapter's safetensors file (``refusal_head.*`` tensors, a ``refusal_head`` JSON metadata entry
with its layers, and ``refusal_margin``).

Train (one torch thread):
    .venv/bin/python -m nlp.llm_refusal_head --adapter A.safetensors --out A_head.safetensors \\
        --examples 3000 --threads 1
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

FINAL = -1
"""Layer index for the model's output (after its final norm)."""

HEAD_KEY = "refusal_head"


class StateCapture:
    """Forward hooks that keep the output of chosen decoder layers for one forward pass."""

    def __init__(self, model, layers: tuple[int, ...]) -> None:
        self.layers = layers
        self.states: dict[int, object] = {}
        self._handles = []
        decoder = model.get_decoder()
        for index in layers:
            module = decoder.norm if index == FINAL else decoder.layers[index]
            self._handles.append(module.register_forward_hook(self._keeper(index)))

    def _keeper(self, index: int):
        def keep(_module, _inputs, output):
            self.states[index] = output[0] if isinstance(output, tuple) else output
        return keep

    def close(self) -> None:
        for handle in self._handles:
            handle.remove()


def pooled(states: dict, layers: tuple[int, ...], start: int, end: int, row: int = 0):
    """The head's features of one prompt: per layer, the state at position ``end - 1`` and the
    mean over positions ``start .. end - 1`` (the prompt's tokens), concatenated."""
    import torch

    parts = []
    for index in layers:
        h = states[index][row].float()
        parts += [h[end - 1], h[start:end].mean(dim=0)]
    return torch.cat(parts)


def load(path: Path):
    """``(weight, bias, gap weight, layers, margin)`` of the head stored with an adapter, or
    None: its score is ``features @ weight + bias + gap weight * token gap``."""
    from safetensors import safe_open

    with safe_open(str(path), "pt") as f:
        meta = f.metadata() or {}
        if HEAD_KEY not in meta:
            return None
        info = json.loads(meta[HEAD_KEY])
        return (f.get_tensor(HEAD_KEY + ".weight").float(), f.get_tensor(HEAD_KEY + ".bias").float(),
                float(f.get_tensor(HEAD_KEY + ".gap")), tuple(info["layers"]),
                float(meta.get("refusal_margin", "0")))


def features(parser, texts: list[str], layers: tuple[int, ...], batch: int = 16, log=None):
    """The head's features of ``texts``, as :meth:`LLMParser.parse` sees them (its prompt
    after the cached ``Command:``), computed in right-padded batches (causal attention: padding
    only follows, so every real token's state is exact), and each text's token gap.

    Returns:
        ``(features, gaps)``.
    """
    import torch

    prefix = parser._ids(parser._prefix_text)
    prompts = [parser.teacher_ids(text, None)[0] for text in texts]
    pad = parser.tokenizer.eos_token_id or 0
    capture = StateCapture(parser.model, tuple(dict.fromkeys((*layers, FINAL))))
    gaps: list = [None] * len(prompts)
    order = sorted(range(len(prompts)), key=lambda i: len(prompts[i]))  # little padding
    rows: list = [None] * len(prompts)
    start = time.perf_counter()
    try:
        with torch.inference_mode():
            for first in range(0, len(prompts), batch):
                members = order[first: first + batch]
                chunk = [prefix + prompts[i] for i in members]
                width = max(len(s) for s in chunk)
                ids = torch.tensor([s + [pad] * (width - len(s)) for s in chunk])
                parser.model.get_decoder()(ids, use_cache=False)
                for row, (i, seq) in enumerate(zip(members, chunk)):
                    rows[i] = pooled(capture.states, layers, len(prefix), len(seq), row)
                    gaps[i] = parser.gap_after(capture.states[FINAL][row, len(seq) - 1])
                if log and (first // batch) % 25 == 0:
                    log(f"features: {first}/{len(prompts)}, {time.perf_counter() - start:.0f} s")
    finally:
        capture.close()
    return torch.stack(rows), torch.tensor(gaps)


def fit(x, refuse, l2: float = 1e-3, steps: int = 300):
    """Logistic regression of ``refuse`` (1 = refuse) on standardised ``x``; returns the weight
    and bias on the raw features (the standardisation folded in)."""
    import torch

    mean, std = x.mean(dim=0), x.std(dim=0).clamp_min(1e-6)
    z = (x - mean) / std
    y = refuse.float()
    w = torch.zeros(x.shape[1], requires_grad=True)
    b = torch.zeros(1, requires_grad=True)
    optimizer = torch.optim.LBFGS([w, b], lr=1.0, max_iter=steps, line_search_fn="strong_wolfe")

    def closure():
        optimizer.zero_grad()
        loss = torch.nn.functional.binary_cross_entropy_with_logits(z @ w + b, y) + l2 * (w @ w)
        loss.backward()
        return loss

    optimizer.step(closure)
    with torch.no_grad():
        weight = w / std
        bias = b - (weight * mean).sum()
    return weight.detach(), bias.detach()


def write(adapter: Path, out: Path, weight, bias, gap: float, info: dict, margin: float) -> None:
    """A copy of ``adapter`` with the head added (atomically)."""
    import torch

    from nlp.llm_adapter import read_tensors, save_tensors

    tensors, meta = read_tensors(adapter)
    tensors = {k: v for k, v in tensors.items() if not k.startswith(HEAD_KEY)}
    tensors[HEAD_KEY + ".weight"] = weight.float().contiguous()
    tensors[HEAD_KEY + ".bias"] = bias.float().reshape(1).contiguous()
    tensors[HEAD_KEY + ".gap"] = torch.tensor([float(gap)])
    meta[HEAD_KEY] = json.dumps(info)
    meta["refusal_margin"] = repr(float(margin))
    save_tensors(tensors, out, meta)


def train(adapter: Path, out: Path, examples: int = 3000, seed: int = 0,
          layers: tuple[int, ...] = (FINAL,), l2: float = 1e-3, margin: float = 0.0,
          threads: int = 1, model_path: str | None = None, log=print) -> dict:
    """Train the head on ``examples`` balanced generated texts and write ``adapter`` + head."""
    import torch

    from nlp.llm_adapter import reported_texts
    from nlp.llm_data import generate_balanced
    from nlp.llm_parser import LLMParser

    torch.manual_seed(seed)
    torch.set_num_threads(threads)
    parser = LLMParser(model_path, adapter=adapter)
    data = generate_balanced(examples, seed=seed, exclude=reported_texts())
    x, gaps = features(parser, [text for text, _ in data], layers, log=log)
    refuse = torch.tensor([command is None for _, command in data])
    weight, bias = fit(x, refuse, l2)
    with torch.no_grad():
        head = x @ weight + bias
        accuracy = float(((head > 0) == refuse).float().mean())
        # equal weights for the head's log-odds and the token gap, each over its spread here
        spread_head, spread_gap = float(head.std()), float(gaps.std())
        weight, gap_weight = weight / spread_head, 1.0 / spread_gap
        bias = (bias - head.mean()) / spread_head - gaps.mean() / spread_gap
        score = x @ weight + bias + gap_weight * gaps
        combined = float(((score > 0) == refuse).float().mean())
    info = {"layers": list(layers), "examples": examples, "seed": seed, "l2": l2,
            "features": "per layer: last prompt token, mean over prompt tokens; plus token gap",
            "train_accuracy_head": round(accuracy, 4), "train_accuracy": round(combined, 4)}
    write(adapter, out, weight, bias, gap_weight, info, margin)
    log(f"wrote {out}: head on {examples} examples, training accuracy {accuracy:.3f}")
    return info


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--adapter", type=Path, required=True, help="the LoRA adapter to extend")
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--model", default=None, help="base model path (default: the SmolLM2 GGUF)")
    parser.add_argument("--examples", type=int, default=3000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--layers", default=str(FINAL),
                        help="comma-separated decoder layers (-1: the output after the final norm)")
    parser.add_argument("--l2", type=float, default=1e-3)
    parser.add_argument("--margin", type=float, default=0.0,
                        help="refuse when the head's log-odds exceed this (chosen on dev)")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--only-margin", action="store_true",
                        help="keep the adapter's head, only set its --margin (chosen on dev)")
    args = parser.parse_args(argv)
    try:
        layers = tuple(int(v) for v in args.layers.split(","))
    except ValueError:
        parser.error(f"--layers takes comma-separated integers, got {args.layers!r}")
    if not args.adapter.is_file():
        parser.error(f"adapter {str(args.adapter)!r} does not exist")
    if args.only_margin:
        head = load(args.adapter)
        if head is None:
            parser.error(f"adapter {str(args.adapter)!r} has no refusal head to set a margin of")
        from safetensors import safe_open

        with safe_open(str(args.adapter), "pt") as f:
            info = json.loads(f.metadata()[HEAD_KEY])
        write(args.adapter, args.out, head[0], head[1], head[2], info, args.margin)
        return 0
    train(args.adapter, args.out, args.examples, args.seed, layers, args.l2, args.margin,
          args.threads, args.model, log=lambda line: print(line, flush=True))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
