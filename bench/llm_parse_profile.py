"""Where an adapted LLM parse spends its time: forward passes, their tokens, and the rest.

Each parse of the set is timed whole, and every forward pass inside it is timed and counted
with the number of tokens it feeds (the first pass is the prompt; the others are one slot
value's forced tokens or one branching step or digit). What is left (tokenizing the slot
values, building the JSON, validating) is the parse time minus the passes. Figures are medians
over the texts, on the machine's load at the time (say it with them).

Run:  PYTHONPATH=. .venv/bin/python bench/llm_parse_profile.py [--set dev] [--limit 40]
                                        [--adapter PATH] [--threads 1] [--json PATH]
                                        [--without-head]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path


class PassTimer:
    """Wraps a parser's ``_forward`` to time each pass and count the tokens it feeds."""

    def __init__(self, llm) -> None:
        self.passes: list[tuple[int, float]] = []
        inner = llm._forward

        def timed(batch):
            start = time.perf_counter()
            try:
                return inner(batch)
            finally:
                self.passes.append((int(batch.shape[1]), (time.perf_counter() - start) * 1e3))

        llm._forward = timed


def profile(llm, texts: list[str], timer: PassTimer | None = None) -> list[dict]:
    """Per text: parse ms, passes, prompt tokens, prompt-pass ms, later-passes ms."""
    from nlp.errors import ParseError

    timer = timer or PassTimer(llm)
    rows = []
    for text in texts:
        timer.passes.clear()
        start = time.perf_counter()
        try:
            llm.parse(text)
            refused = False
        except ParseError:
            refused = True
        total = (time.perf_counter() - start) * 1e3
        passes = list(timer.passes)
        rows.append({"text": text, "ms": total, "refused": refused, "passes": len(passes),
                     "prompt_tokens": passes[0][0] if passes else 0,
                     "prompt_ms": passes[0][1] if passes else 0.0,
                     "steps_ms": sum(ms for _, ms in passes[1:]),
                     "other_ms": total - sum(ms for _, ms in passes)})
    return rows


def summary(rows: list[dict]) -> dict:
    keys = ("ms", "passes", "prompt_tokens", "prompt_ms", "steps_ms", "other_ms")
    out = {f"median_{k}": statistics.median(r[k] for r in rows) for k in keys}
    steps = [r["steps_ms"] / (r["passes"] - 1) for r in rows if r["passes"] > 1]
    out["median_ms_per_step"] = statistics.median(steps) if steps else 0.0
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--set", default="dev")
    parser.add_argument("--limit", type=int, default=40)
    parser.add_argument("--adapter", default="auto")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--without-head", action="store_true",
                        help="also parse each text with the refusal head off (refusal off too)")
    args = parser.parse_args(argv)
    import torch

    torch.set_num_threads(args.threads)
    from nlp.evaluation import load_examples
    from nlp.llm_parser import LLMParser

    llm = LLMParser(adapter=args.adapter)
    texts = [e.text for e in load_examples(args.set)][: args.limit]
    llm.parse(texts[0])  # warm-up
    head = llm.refusal_head
    timer = PassTimer(llm)
    rows, without = [], []
    for text in texts:  # alternating, so the machine's load falls on both alike
        rows += profile(llm, [text], timer)
        if args.without_head and head is not None:
            llm.refusal_head, margin = None, llm.refusal_margin
            llm.refusal_margin = float("inf")
            without += profile(llm, [text], timer)
            llm.refusal_head, llm.refusal_margin = head, margin
    result = summary(rows)
    if without:
        result["median_ms_without_head"] = statistics.median(r["ms"] for r in without)
        result["ratio_with_to_without_head"] = result["median_ms"] / result["median_ms_without_head"]
    for key, value in result.items():
        print(f"{key}: {value:.1f}")
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        partial = args.json.with_name(args.json.name + ".partial")
        partial.write_text(json.dumps({"set": args.set, "adapter": str(llm.adapter),
                                       "threads": args.threads, "summary": result,
                                       "rows": rows}, indent=2))
        partial.replace(args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
