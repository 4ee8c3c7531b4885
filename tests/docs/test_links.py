"""Relative links in the README and docs/ resolve: the file exists and, for `file#anchor`, a heading
of that file has that GitHub anchor (the decision logs are indexed by such links)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def github_anchor(heading: str) -> str:
    """The id GitHub gives a heading: lower case, punctuation but '-' and '_' dropped, spaces to '-'."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def anchors(md: Path) -> set[str]:
    text = re.sub(r"```.*?```", "", md.read_text(), flags=re.S)  # a '#' line in a code block is no heading
    return {github_anchor(m.group(1)) for m in re.finditer(r"^#{1,6} (.+)$", text, re.M)}


def relative_links(md: Path) -> list[str]:
    return [t for t in LINK.findall(md.read_text()) if not re.match(r"[a-z]+:", t)]


def broken(md: Path) -> list[str]:
    bad = []
    for target in relative_links(md):
        path, _, anchor = target.partition("#")
        dest = (md.parent / path).resolve() if path else md
        if not dest.exists() or (anchor and dest.is_file() and anchor not in anchors(dest)):
            bad.append(target)
    return bad


def test_anchor_rule():
    assert github_anchor("The 8 m/s cruise (2026-12-20), not adopted") == "the-8-ms-cruise-2026-12-20-not-adopted"
    assert github_anchor("A by-size fix of `cnn eval`") == "a-by-size-fix-of-cnn-eval"


def test_a_broken_link_is_found(tmp_path):
    (tmp_path / "b.md").write_text("# Only heading\n")
    a = tmp_path / "a.md"
    a.write_text("[x](b.md#only-heading) [y](b.md#gone) [z](c.md)\n")
    assert broken(a) == ["b.md#gone", "c.md"]


@pytest.mark.parametrize("md", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_links_resolve(md):
    assert broken(md) == [], f"{md.relative_to(ROOT)}: broken relative links"
