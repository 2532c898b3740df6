"""Every relative link of the README points at a file of the repository, and every anchor
it names at a heading of that file. GitHub renders the README, not mkdocs, so this is the
README's own check; ``mkdocs build --strict`` checks the pages of docs/."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FENCE = re.compile(r"^(```|~~~).*?^\1", flags=re.S | re.M)
CODE_SPAN = re.compile(r"(`+).+?\1", flags=re.S)
INLINE = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
REFERENCE = re.compile(r"^ {0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s.*)?$", flags=re.M)
HEADING = re.compile(r"^#{1,6}\s+(.+?)\s*#*\s*$", flags=re.M)


def _prose(text: str) -> str:
    """The Markdown ``text`` without its fenced code blocks and code spans."""
    return CODE_SPAN.sub("", FENCE.sub("", text))


def _anchors(text: str) -> set[str]:
    """The anchors GitHub makes for the headings of ``text``: lower case, punctuation but
    ``-`` and ``_`` dropped, spaces as ``-``; a repeated heading gets ``-1``, ``-2``, ..."""
    seen: dict[str, int] = {}
    anchors = set()
    for heading in HEADING.findall(FENCE.sub("", text)):
        slug = re.sub(r"[^\w\- ]", "", heading.replace("`", "").lower()).replace(" ", "-")
        count = seen.get(slug, 0)
        seen[slug] = count + 1
        anchors.add(slug if count == 0 else f"{slug}-{count}")
    return anchors


def broken_links(markdown: Path) -> list[str]:
    """Each relative link of ``markdown`` whose file does not exist, or whose ``#anchor``
    is no heading of the Markdown file it names: ["docs/x.md: no such file", ...]."""
    text = markdown.read_text(encoding="utf-8")
    prose = _prose(text)
    broken = []
    for target in INLINE.findall(prose) + REFERENCE.findall(prose):
        if re.match(r"[a-z][a-z0-9+.-]*:", target, flags=re.I) or target.startswith("//"):
            continue  # https:, mailto: and the like: not a file of the repository
        path, _, anchor = target.partition("#")
        linked = (markdown.parent / path).resolve() if path else markdown
        if not linked.exists():
            broken.append(f"{target}: no such file")
        elif (
            anchor
            and linked.suffix == ".md"
            and anchor not in _anchors(linked.read_text(encoding="utf-8"))
        ):
            broken.append(f"{target}: no heading makes #{anchor}")
    return broken


def test_every_relative_link_of_the_readme_resolves():
    assert broken_links(ROOT / "README.md") == []


def test_a_missing_file_and_a_missing_anchor_are_found(tmp_path):
    """Links written by hand, with the answer known: two resolve, two do not, and the
    ones inside code are no links."""
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "page.md").write_text("# Page\n\n## The `run` command\n")
    readme = tmp_path / "README.md"
    readme.write_text(
        "# Top\n\n"
        "[page](docs/page.md#the-run-command) and ![figure](docs/page.md)\n"
        "[gone](docs/gone.md), [site](https://example.org/x.md), [top](#top)\n"
        "[anchor](docs/page.md#no-such-heading)\n"
        "`[code](docs/code.md)`\n\n"
        "```text\n[fenced](docs/fenced.md)\n```\n\n"
        "[ref]: docs/missing.png\n"
    )
    assert broken_links(readme) == [
        "docs/gone.md: no such file",
        "docs/page.md#no-such-heading: no heading makes #no-such-heading",
        "docs/missing.png: no such file",
    ]
