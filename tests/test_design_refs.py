"""Every reference to the design ("docs/design.md §N", a link to one of its anchors, "contract C1")
names a section that docs/design.md has, and nothing cites the design file that used to
live outside the repository."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DESIGN = ROOT / "docs" / "design.md"
SCANNED = ("core", "server", "experiments", "neurofield", "static", "tests", "benchmarks",
           "examples", "docs")  # fmt: skip
SUFFIXES = {".py", ".js", ".md", ".html", ".css", ".toml", ".yml", ".yaml", ".txt"}
TOP_FILES = ("README.md", "Dockerfile", "pyproject.toml", "mkdocs.yml", ".ci/run")
# "docs/design.md §2-§6", "§3, §10.1", "§1-§4 and §10", "§10.4's"
SECTIONS = re.compile(r"design\.md\s*\(?((?:§\s*\d+(?:\.\d+)*(?:\s*(?:-|–|,|and)\s*)?)+)")
ANCHOR = re.compile(r"design\.md#([A-Za-z0-9_-]+)")
CONTRACT = re.compile(r"\bcontracts? (C[0-9]+(?:\s*[-–]\s*C[0-9]+)?)|\((C[0-9]+)\)")
# these two tests name the old file to check that nothing else does
NAMES_THE_OLD_FILE = {Path(__file__).name, "test_readme.py"}


def design_sections() -> tuple[set[str], set[str]]:
    """The section numbers ("1", "1.2", "C1") and heading anchors of docs/design.md."""
    numbers, anchors = set(), set()
    for line in DESIGN.read_text().splitlines():
        heading = re.match(r"#{2,4} (.*)", line)
        if not heading:
            continue
        title = heading.group(1)
        number = re.match(r"(\d+(?:\.\d+)*|C\d+)\.? ", title)
        if number:
            numbers.add(number.group(1))
        explicit = re.search(r"\{#([\w-]+)\}\s*$", title)
        if explicit:
            anchors.add(explicit.group(1))
            title = title[: explicit.start()]
        anchors.add(slug(title))
    return numbers, anchors


def slug(title: str) -> str:
    """The anchor MkDocs gives a heading (python-markdown's toc slugify)."""
    text = re.sub(r"[^\w\s-]", "", title.strip().lower())
    return re.sub(r"[-\s]+", "-", text)


def scanned_files() -> list[Path]:
    files = [ROOT / name for name in TOP_FILES if (ROOT / name).exists()]
    for folder in SCANNED:
        for path in sorted((ROOT / folder).rglob("*")):
            if path.suffix in SUFFIXES and path.is_file() and "__pycache__" not in path.parts:
                files.append(path)
    return files


def cited_numbers(run: str) -> list[str]:
    """The sections a run like "§2-§6, §10.1" names (a range of whole sections expanded)."""
    out = []
    for first, last in re.findall(r"§\s*(\d+(?:\.\d+)*)(?:\s*[-–]\s*§?\s*(\d+(?:\.\d+)*))?", run):
        if last and "." not in first + last:
            out += [str(n) for n in range(int(first), int(last) + 1)]
        else:
            out += [first, last] if last else [first]
    return out


def references() -> list[tuple[str, int, str, str]]:
    """(file, line, kind, target) for every design reference in the repository."""
    found = []
    for path in scanned_files():
        rel = path.relative_to(ROOT).as_posix()
        for i, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            for run in SECTIONS.findall(line):
                found += [(rel, i, "section", n) for n in cited_numbers(run)]
            found += [(rel, i, "anchor", a) for a in ANCHOR.findall(line)]
            for named, bare in CONTRACT.findall(line):
                c = named or bare
                bounds = [int(x) for x in re.findall(r"C(\d+)", c)]
                found += [(rel, i, "section", f"C{n}") for n in range(bounds[0], bounds[-1] + 1)]
    return found


def test_the_code_cites_the_design_many_times_and_in_every_layer():
    cited = {path.split("/")[0] for path, _, _, _ in references()}
    assert {"core", "server", "static", "tests", "benchmarks", "docs"} <= cited
    assert len(references()) >= 70


def test_every_design_reference_names_a_section_that_exists():
    numbers, anchors = design_sections()
    assert {"1", "1.4", "2.2", "5.2", "7.3", "10.4", "11.1", "C1", "C5"} <= numbers
    missing = [
        f"{path}:{line}: {kind} {target}"
        for path, line, kind, target in references()
        if target not in (numbers if kind == "section" else anchors)
    ]
    assert not missing, "\n".join(missing)


def test_nothing_cites_the_old_design_file_or_the_folder_beside_the_repository():
    old = re.compile(r"DESIGN(\.md)?\s*§|DESIGN\.md|\.\./shared|STYLE\.md")
    hits = [
        f"{path.relative_to(ROOT)}:{i}: {line.strip()}"
        for path in scanned_files()
        if path.name not in NAMES_THE_OLD_FILE
        for i, line in enumerate(path.read_text(errors="replace").splitlines(), 1)
        if old.search(line)
    ]
    assert not hits, "\n".join(hits)


def test_the_reference_scanner_reads_ranges_lists_and_subsections():
    assert cited_numbers("§2-§6") == ["2", "3", "4", "5", "6"]
    assert cited_numbers("§3, §10.1") == ["3", "10.1"]
    assert cited_numbers("§1-§4, §10") == ["1", "2", "3", "4", "10"]
    assert SECTIONS.findall("(docs/design.md §10.4's direction rule)") == ["§10.4"]
    assert slug("7.5 Service contracts C1-C5") == "75-service-contracts-c1-c5"
    assert slug("1. The model, exactly") == "1-the-model-exactly"
    assert CONTRACT.findall("(contract C2) and contracts C1-C4, or (C5)") == [
        ("C2", ""),
        ("C1-C4", ""),
        ("", "C5"),
    ]
