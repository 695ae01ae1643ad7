"""LLM parse latency: scoring only the answer vocabulary against the whole output layer.

Both ways run in one process on one loaded model, text by text in alternating order, so the
machine's load falls on both alike; the figure is the ratio of the medians. Every answer is
compared too (they must be the same).

Run:  PYTHONPATH=. .venv/bin/python bench/llm_scoring_latency.py [--set dev] [--limit 40]
                                                                [--threads 1] [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path


def timed_parse(llm, text: str) -> tuple[float, object]:
    """Milliseconds for one parse, and its answer (None: refused)."""
    from nlp.errors import ParseError

    start = time.perf_counter()
    try:
        answer = llm.parse(text)
    except ParseError:
        answer = None
    return (time.perf_counter() - start) * 1000.0, answer


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--set", default="dev")
    parser.add_argument("--limit", type=int, default=40)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    import torch

    torch.set_num_threads(args.threads)
    from nlp.evaluation import load_examples
    from nlp.llm_parser import LLMParser

    llm = LLMParser()
    texts = [e.text for e in load_examples(args.set) if e.text.strip()][: args.limit]
    times: dict[bool, list[float]] = {True: [], False: []}
    same = 0
    timed_parse(llm, texts[0])  # warm-up
    for number, text in enumerate(texts):
        answers = {}
        for vocabulary_only in ((True, False) if number % 2 else (False, True)):
            llm.vocabulary_only = vocabulary_only
            ms, answers[vocabulary_only] = timed_parse(llm, text)
            times[vocabulary_only].append(ms)
        same += answers[True] == answers[False]
    result = {"set": args.set, "texts": len(texts), "adapter": str(llm.adapter),
              "same_answers": same,
              "median_ms_answer_vocabulary": statistics.median(times[True]),
              "median_ms_whole_vocabulary": statistics.median(times[False])}
    result["ratio"] = result["median_ms_answer_vocabulary"] / result["median_ms_whole_vocabulary"]
    print(json.dumps(result, indent=2))
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
