"""The README is the entry: the two commands CI and users run, one picture, links that resolve."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _readme_commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    return re.findall(r"```bash\n(python3 -m venv .venv[^\n]*)\n```", text)


def test_readme_shows_exactly_the_two_setup_commands():
    commands = _readme_commands()
    assert len(commands) == 2
    assert commands[0].endswith(".venv/bin/neurofield serve")
    assert commands[1].endswith(".venv/bin/python -m pytest")


def test_ci_runs_the_readme_test_command_verbatim():
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert _readme_commands()[1] in ci


def test_the_readme_names_no_file_outside_the_repository():
    # A fresh clone has nothing beside it: DESIGN.md, STYLE.md and ../shared are not there.
    text = (ROOT / "README.md").read_text()
    for outside in ("DESIGN", "STYLE.md", "../shared", "../"):
        assert outside not in text, outside
    targets = re.findall(r"\]\(([^)#:]+)(?:#[^)]*)?\)", text)  # relative links
    targets += re.findall(r'<img src="([^":]+)"', text)
    assert len(targets) >= 10
    for target in targets:
        assert (ROOT / target).exists(), target


def test_the_readme_is_an_entry_that_links_into_every_guide_page():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 300
    linked = set(re.findall(r"\]\(docs/([\w.]+\.md)", text))
    guide = {"python.md", "nd.md", "costmaps.md", "living.md", "arm.md", "maps.md", "page.md",
             "scene.md", "rest.md", "design.md", "reproduce.md", "benchmarks.md"}  # fmt: skip
    assert guide <= linked, guide - linked
