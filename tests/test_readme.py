"""The README's observation table is the one the code generates."""

from pathlib import Path

from safegrasp.envs.observation import markdown_table


def test_readme_observation_table_is_in_sync():
    text = (Path(__file__).parent.parent / "README.md").read_text()
    start = text.index("<!-- observation-table")
    block = text[text.index("\n", start) + 1 : text.index("<!-- /observation-table -->")]
    assert block.strip() == markdown_table("full").strip()
