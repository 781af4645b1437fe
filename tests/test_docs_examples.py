"""Every ```python block of README.md and docs/*.md runs, and prints what its comments say.

A page's blocks run in order in one namespace, from the repository's root (a later block may
use an earlier one's names, as a reader would). A block the page marks
``<!-- not-run: REASON -->`` is skipped (few of them, each with its reason); one marked
``<!-- run: against a live server ... -->`` runs with ``127.0.0.1:8000`` pointed at a real
server started for the test. A ``print(...)  # X`` line must print X: the comment starts with
what it prints (the rest explains), or, where the comment elides with "...", what it prints
holds the comment's pieces in order.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from neurofield import core

ROOT = Path(__file__).resolve().parents[1]
PAGES = ["README.md", *sorted(p.relative_to(ROOT).as_posix() for p in (ROOT / "docs").glob("*.md"))]
BLOCK = re.compile(r"(?:<!-- (not-run|run): ([^>]*?) -->\n)?```python\n(.*?)```", re.S)
SERVER = "127.0.0.1:8000"


@dataclass
class Block:
    line: int
    code: str
    marker: str | None
    reason: str


@dataclass
class PageRun:
    namespace: dict = field(default_factory=dict)
    printed: list[list[str]] = field(default_factory=list)  # per block run


def blocks(page: str) -> list[Block]:
    text = (ROOT / page).read_text()
    return [
        Block(text.count("\n", 0, m.start(3)) + 1, m.group(3), m.group(1), m.group(2) or "")
        for m in BLOCK.finditer(text)
    ]


_RUNS: dict[str, PageRun] = {}


def run_page(page: str, server_url: str | None = None) -> PageRun:
    """Run the page's blocks once per test session (the specific tests below read the result)."""
    if page in _RUNS:
        return _RUNS[page]
    run = PageRun()
    here = os.getcwd()
    os.chdir(ROOT)  # the docs' paths (examples/...) are relative to the checkout
    try:
        for block in blocks(page):
            if block.marker == "not-run":
                continue
            code = block.code
            if block.marker == "run":
                assert server_url, f"{page}:{block.line} needs a live server"
                code = code.replace(SERVER, server_url.removeprefix("http://"))
            out = io.StringIO()
            with contextlib.redirect_stdout(out):
                exec(compile(code, f"{page}:{block.line}", "exec"), run.namespace)
            run.printed.append(out.getvalue().splitlines())
            check_prints(page, block, run.printed[-1])
    finally:
        os.chdir(here)
    _RUNS[page] = run
    return run


def check_prints(page: str, block: Block, printed: list[str]) -> None:
    said = [line.split("  # ", 1)[1] if "  # " in line else None
            for line in block.code.splitlines() if line.startswith("print(")]  # fmt: skip
    assert len(printed) == len(said), f"{page}:{block.line}: {printed} for {len(said)} prints"
    for out, comment in zip(printed, said, strict=True):
        if comment is None:
            continue
        assert out, f"{page}:{block.line}: an empty line for # {comment}"
        pieces = [p.strip() for p in comment.split("...") if p.strip()]
        if len(pieces) == 1:
            assert comment.startswith(out), f"{page}:{block.line}: printed {out!r}: {comment!r}"
        else:
            assert out.startswith(pieces[0]), f"{page}:{block.line}: {out!r} vs {comment!r}"
            at = 0
            for piece in pieces:
                at = out.find(piece, at)
                assert at >= 0, f"{page}:{block.line}: {piece!r} not in {out!r}"


def test_the_pages_have_examples_and_few_are_not_run():
    every = {page: blocks(page) for page in PAGES}
    assert sum(len(b) for b in every.values()) >= 10
    skipped = [(p, b) for p, bs in every.items() for b in bs if b.marker == "not-run"]
    assert len(skipped) <= 3
    assert all(len(b.reason) > 20 for _, b in skipped), "a not-run block says why"


@pytest.mark.parametrize("page", [p for p in PAGES if blocks(p)])
def test_every_python_block_runs_and_prints_what_it_says(page, request):
    needs_server = any(b.marker == "run" for b in blocks(page))
    server = request.getfixturevalue("live_server").url if needs_server else None
    run_page(page, server)


def test_the_readme_tour_plans_around_the_wall_and_the_field_agrees():
    ns = run_page("README.md").namespace
    r, field = ns["r"], ns["field"]
    assert r.reached and r.cost == 84.0 and r.engine == "exact"
    assert field.tick == r.cost + 1 and field.lta[10, 90] == 1.0  # LTA = n - distance


def test_the_costmap_example_prints_what_the_page_says():
    printed = run_page("docs/costmaps.md").printed[0]
    assert printed[0] == "True 196.63 [44, 84]"
    assert printed[1] == "True"
    assert printed[2] == "[196.63, 40.66, 185.77]"
    assert printed[3].startswith("False goal (60, 99) is not reachable from start")
    assert "(60, 97)" in printed[3]


def test_the_nd_example_runs_and_the_torus_goal_is_five_moves_away():
    ns = run_page("docs/nd.md").namespace
    assert ns["r"].reached and ns["r"].cost == 38.0  # the cylinder: columns wrap
    torus = core.random_map((40, 60), 0.3, seed=4)
    assert np.array_equal(torus, np.load(ROOT / "examples" / "torus.npy"))
    assert core.plan(torus, (0, 0), (38, 55), periodic=True).cost == 5.0


def test_the_arm_example_plans_on_the_torus_and_the_path_stays_free():
    ns = run_page("docs/arm.md").namespace
    cs, path = ns["cs"], ns["path"]
    assert cs.periodic == (True, True) and path.reached
    assert all(cs.free[tuple(c)] for c in path.cells)


def test_the_reproduction_page_says_selection_noise_from_0_bits_changes_the_path_not_its_length():
    text = " ".join((ROOT / "docs" / "reproduce.md").read_text().split())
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


def test_a_print_that_does_not_print_its_comment_fails():
    block = Block(1, "print(1 + 1)  # 3\n", None, "")
    with pytest.raises(AssertionError, match="printed '2'"):
        check_prints("x.md", block, ["2"])
    check_prints("x.md", Block(1, "print(x)  # False a ... (60, 97) ...\n", None, ""),
                 ["False a b (60, 97) c"])  # fmt: skip
