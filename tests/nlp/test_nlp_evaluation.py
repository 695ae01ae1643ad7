"""Loading labelled sets: shipped names, paths, and a clear error for anything else."""

import pytest

from nlp.evaluation import SETS, load_examples


def test_every_shipped_set_loads_with_commands_and_refusals() -> None:
    for name in SETS:
        examples = load_examples(name)
        assert any(e.expected is None for e in examples), name
        assert any(e.expected is not None for e in examples), name


def test_an_unknown_set_names_the_allowed_ones(tmp_path) -> None:
    with pytest.raises(ValueError, match="no labelled set 'blind_r99': give one of dev, eval"):
        load_examples("blind_r99")
    with pytest.raises(ValueError, match="or a JSONL file"):
        load_examples(tmp_path / "missing.jsonl")


def test_a_path_loads_and_a_bad_line_names_its_number(tmp_path) -> None:
    good = tmp_path / "set.jsonl"
    good.write_text('{"text": "make a star", "expected": {"shape": "star", "preposition": "at", '
                    '"object": "center"}}\n{"text": "hello", "expected": null}\n', "utf-8")
    examples = load_examples(good)
    assert [e.expected is None for e in examples] == [False, True]
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"text": "make a star", "expected": {"shape": "blob"}}\n', "utf-8")
    with pytest.raises(ValueError, match="line 1 is not an example"):
        load_examples(bad)
