"""The repository's docs stand alone: every relative link in a Markdown file points at a file
that exists (files moved with the layout must not leave dead links), and no doc or docstring
cites a design note that lives outside the repository."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OUTSIDE = re.compile(r"RESEARCH\.md|STYLE\.md|DESIGN\.md|\.\./shared/")
LINK = re.compile(r"\]\(([^)#\s]+)(?:#[^)]*)?\)")


def tracked(*patterns: str) -> list[Path]:
    """Files git tracks (or would: untracked, not ignored) that match the patterns."""
    out = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard", *patterns],
                         cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    return [ROOT / p for p in out if (ROOT / p).is_file()]


def test_markdown_links_point_at_files_that_exist() -> None:
    dead = []
    for doc in tracked("*.md"):
        for target in LINK.findall(doc.read_text()):
            if "://" in target or target.startswith("mailto:"):
                continue
            if not (doc.parent / target).exists():
                dead.append(f"{doc.relative_to(ROOT)} -> {target}")
    assert dead == []


def test_nothing_cites_a_file_outside_the_repository() -> None:
    me = Path(__file__).resolve()
    cites = [f"{p.relative_to(ROOT)}:{n}" for p in tracked("*.md", "*.py") if p.resolve() != me
             for n, line in enumerate(p.read_text().splitlines(), 1) if OUTSIDE.search(line)]
    assert cites == []
