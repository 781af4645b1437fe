"""The README's two commands are the ones CI and users run."""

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
    for target in re.findall(r"\]\(([^)#:]+)(?:#[^)]*)?\)", text):  # relative links
        assert (ROOT / target).exists(), target


def test_the_readme_says_selection_noise_from_0_bits_changes_the_path_not_its_length():
    import numpy as np

    from neurofield import core

    text = " ".join((ROOT / "README.md").read_text().split())
    assert "cannot change the path" not in text
    assert "(>= 0 bits) changes the path" in text and "but not its length" in text
    free, start, goal = core.paper_setup(seed=0)
    clean = core.plan(free, start, goal)
    moved = 0
    for seed in range(3):
        noisy = core.plan(free, start, goal, selection_noise_bits=0, seed=seed)
        assert noisy.reached and noisy.cost == clean.cost
        moved += not np.array_equal(noisy.path, clean.path)
    assert moved > 0


def test_the_costmap_example_runs_and_prints_what_the_readme_says(capsys, monkeypatch):
    text = (ROOT / "README.md").read_text()
    section = text.split("<!-- section:costmaps -->", 1)[1].split("<!-- section:", 1)[0]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    monkeypatch.chdir(ROOT)
    exec(compile(code, "README costmaps", "exec"), {})
    printed = capsys.readouterr().out.splitlines()
    # each print's comment in the README starts with what it prints
    said = [line.split("# ", 1)[1] for line in code.splitlines() if line.startswith("print(")]
    assert len(printed) == len(said) == 4
    assert printed[0] == "True 196.63 [44, 84]" and said[0].startswith(printed[0])
    assert printed[1] == said[1] == "True"
    assert printed[2] == said[2] == "[196.63, 40.66, 185.77]"
    assert printed[3].startswith("False goal (60, 99) is not reachable from start")
    assert "(60, 97)" in printed[3]
