"""The adapted LLM's refusal margin, chosen on a labelled set (``dev``; never a reported one).

An adapted model refuses when its refusal score exceeds a margin: log p("none") minus the
likeliest shape's (``nlp.llm_parser.REFUSAL_MARGIN``), or, for an adapter with a refusal head
(``nlp/llm_refusal_head.py``), the head's log-odds of refusing, or, for one with slot heads
(``nlp/llm_slot_heads.py``), the intent head's log-odds of "refuse" (either margin is stored
with the adapter). This parses every example once with refusal by margin
switched off, keeps each one's gap and answer, and scores every candidate margin from them:
exact match over the commands, and refusals, for each. The margin chosen maximises their sum
(commands and non-commands weigh equally whatever their counts), the smaller on a tie.

Run:  PYTHONPATH=. .venv/bin/python bench/llm_refusal_margin.py [--set dev] [--adapter PATH]
                                                               [--threads 1] [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path


def gaps_and_answers(parser, examples) -> list[tuple[float, object]]:
    """Per example (gap, Command or None) with refusal by margin switched off."""
    from nlp.errors import ParseError

    parser.refusal_margin = math.inf
    out = []
    for example in examples:
        parser.last_refusal_gap = math.inf  # text refused before the model reads it
        try:
            answer = parser.parse(example.text)
        except ParseError:
            answer = None
        out.append((parser.last_refusal_gap, answer))
    return out


def score(examples, measured, margin: float) -> dict:
    """Exact match over the commands and accuracy over the non-commands at ``margin``."""
    exact = refused = commands = refusals = 0
    for example, (gap, answer) in zip(examples, measured):
        answer = None if gap > margin else answer
        if example.expected is None:
            refusals += 1
            refused += answer is None
        else:
            commands += 1
            exact += answer == example.expected
    return {"margin": margin, "exact_match": exact / max(commands, 1),
            "refusal_accuracy": refused / max(refusals, 1)}


def choose(examples, measured) -> tuple[dict, list[dict]]:
    """The best margin (see the module docstring) and the whole curve."""
    finite = sorted({g for g, _ in measured if math.isfinite(g)})
    candidates = sorted({round(m, 2) for m in [-2.0, *finite, max(finite, default=0) + 1]})
    curve = [score(examples, measured, m) for m in candidates]
    best = max(curve, key=lambda r: (r["exact_match"] + r["refusal_accuracy"], -r["margin"]))
    return best, curve


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--set", default="dev")
    parser.add_argument("--adapter", default="auto", help="adapter path (default: the shipped one)")
    parser.add_argument("--model", default=None)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    if args.set in ("eval", "holdout") or args.set.startswith("blind"):
        parser.error(f"the margin is chosen on dev, never on the reported set {args.set!r}")
    import torch

    torch.set_num_threads(args.threads)
    from nlp.evaluation import load_examples
    from nlp.llm_parser import LLMParser

    llm = LLMParser(args.model, adapter=args.adapter)
    if llm.adapter is None:
        parser.error("no adapter loaded: the margin applies to an adapted model only")
    examples = load_examples(args.set)
    measured = gaps_and_answers(llm, examples)
    best, curve = choose(examples, measured)
    for row in curve:
        mark = "  <- chosen" if row is best else ""
        print(f"margin {row['margin']:7.2f}: exact {100 * row['exact_match']:5.1f} %, "
              f"refusals {100 * row['refusal_accuracy']:5.1f} %{mark}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps({"set": args.set, "adapter": str(llm.adapter),
                                         "chosen": best, "curve": curve}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
