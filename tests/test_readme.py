"""The README agrees with the code and with the docs it links to."""

import re
from pathlib import Path

import pytest

from safegrasp.envs.observation import markdown_table


def test_readme_observation_table_is_in_sync():
    text = (Path(__file__).parent.parent / "README.md").read_text()
    start = text.index("<!-- observation-table")
    block = text[text.index("\n", start) + 1 : text.index("<!-- /observation-table -->")]
    assert block.strip() == markdown_table("full", "moving").strip()


def github_anchor(heading):
    """The anchor GitHub gives a Markdown heading: lower case, punctuation dropped."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


@pytest.mark.parametrize("page", ["README.md", "docs/results.md", "docs/reliability.md"])
def test_links_between_the_pages_find_their_files_and_sections(page):
    root = Path(__file__).parent.parent
    source = root / page
    links = re.findall(r"\]\(([^)#\s]*)(?:#([^)\s]+))?\)", source.read_text())
    for path, anchor in links:
        if path.startswith("http"):
            continue
        target = (source.parent / path).resolve() if path else source
        assert target.exists(), (page, path)
        if anchor:
            text = target.read_text()
            headings = [
                line.lstrip("#").strip() for line in text.split("\n") if line.startswith("#")
            ]
            assert anchor in {github_anchor(h) for h in headings}, (page, path, anchor)
