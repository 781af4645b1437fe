"""The layers hold and no package's modules import each other in a circle.

The layers are import-linter contracts in pyproject.toml (``[tool.importlinter]``): core
imports no web, plotting, server or CLI code; experiments no server; the server no CLI; the
REST schemas nothing of the server. The circles are grimp's graph, imports inside functions
and ``TYPE_CHECKING`` blocks included, cut into strongly connected components.

grimp reads a package from the folder its import finds, and the checkout maps
``neurofield.core`` to ``core/`` and so on (setuptools ``package-dir``), so an editable
install has no ``neurofield/core`` folder to read. The test lays the sources out as a wheel
would (the ``.py`` files of each mapped folder under ``neurofield/``) in a temporary folder,
and runs grimp and import-linter there, in a fresh interpreter whose path starts with it.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = ROOT / "pyproject.toml"

# every package pyproject lists, each checked over all its modules (its subpackages' too);
# "neurofield" is the whole namespace
PACKAGES = [
    p
    for p in tomllib.loads(PYPROJECT.read_text())["tool"]["setuptools"]["packages"]
    if p != "neurofield.static"  # the page's files, no modules
]


# Strongly connected components of more than one module (or a module importing itself)
# among each package's modules, as a JSON object {package: [[module, ...], ...]}.
CYCLES = """
import json, sys
import grimp

graph = grimp.build_graph("neurofield", include_external_packages=False)
out = {}
for package in sys.argv[1:]:
    nodes = sorted(m for m in graph.modules if m == package or m.startswith(package + "."))
    inside = set(nodes)
    edges = {m: sorted(inside & graph.find_modules_directly_imported_by(m)) for m in nodes}
    index, low, stack, on_stack, found = {}, {}, [], set(), []
    for root in nodes:  # Tarjan's algorithm, iterative
        if root in index:
            continue
        work = [(root, 0)]
        while work:
            node, i = work.pop()
            if i == 0:
                index[node] = low[node] = len(index)
                stack.append(node)
                on_stack.add(node)
            if i < len(edges[node]):
                work.append((node, i + 1))
                nxt = edges[node][i]
                if nxt not in index:
                    work.append((nxt, 0))
                elif nxt in on_stack:
                    low[node] = min(low[node], index[nxt])
                continue
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1 or node in edges[node]:
                    found.append(sorted(component))
            if work:
                parent = work[-1][0]
                low[parent] = min(low[parent], low[node])
    out[package] = found
print(json.dumps(out))
"""

LINT = """
import sys
from importlinter.cli import lint_imports

sys.exit(lint_imports(config_filename=sys.argv[1], no_cache=True, no_logo=True))
"""


@pytest.fixture(scope="module")
def layout(tmp_path_factory) -> Path:
    """The package as a wheel lays it out: ``neurofield/<sub>`` for each mapped folder."""
    setuptools = tomllib.loads(PYPROJECT.read_text())["tool"]["setuptools"]
    out = tmp_path_factory.mktemp("layout")
    skip = shutil.ignore_patterns("__pycache__", "*.pyc", "*.js", "*.css", "*.html")
    for package, folder in sorted(setuptools["package-dir"].items()):
        shutil.copytree(ROOT / folder, out.joinpath(*package.split(".")), ignore=skip)
    return out


def run(layout: Path, code: str, *args: str) -> subprocess.CompletedProcess:
    # -P: the interpreter's path starts with nothing but the layout (cwd), not ROOT
    return subprocess.run(
        [sys.executable, "-P", "-c", code, *args],
        cwd=layout,
        env={"PYTHONPATH": str(layout), "PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
        timeout=300,
    )


@pytest.fixture(scope="module")
def cycles(layout) -> dict[str, list[list[str]]]:
    done = run(layout, CYCLES, *PACKAGES)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def test_the_layout_is_the_whole_package(layout):
    # every package of modules that pyproject lists is in the layout: grimp reads all of it
    for package in PACKAGES:
        assert (layout.joinpath(*package.split(".")) / "__init__.py").is_file(), package


def test_the_import_contracts_hold(layout):
    done = run(layout, LINT, str(PYPROJECT))
    assert done.returncode == 0, done.stdout + done.stderr
    assert "0 broken" in done.stdout, done.stdout


@pytest.mark.parametrize("package", PACKAGES)
def test_no_package_imports_itself_in_a_circle(cycles, package):
    assert cycles[package] == [], f"{package}: import circles {cycles[package]}"


def test_the_circle_finder_counts_imports_inside_functions(tmp_path):
    # a circle held open by an import inside a function, and one through TYPE_CHECKING
    package = tmp_path / "neurofield"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "a.py").write_text("def f():\n    from neurofield import b\n")
    (package / "b.py").write_text("import neurofield.a\n")
    (package / "c.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from neurofield import d\n"
    )
    (package / "d.py").write_text("from neurofield.c import TYPE_CHECKING\n")
    (package / "e.py").write_text("from neurofield import a\n")  # on no circle
    done = run(tmp_path, CYCLES, "neurofield")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == {
        "neurofield": [["neurofield.a", "neurofield.b"], ["neurofield.c", "neurofield.d"]]
    }


def test_the_contracts_catch_a_forbidden_import(layout, tmp_path):
    # the same layout with core importing the server inside a function: a broken contract
    broken = tmp_path / "layout"
    shutil.copytree(layout, broken)
    (broken / "neurofield" / "core" / "_leak.py").write_text(
        "def f():\n    from neurofield.server import app\n"
    )
    done = run(broken, LINT, str(PYPROJECT))
    assert done.returncode != 0
    assert "core imports no web, plotting, server, experiments or CLI code BROKEN" in done.stdout
    assert "neurofield.core._leak -> neurofield.server.app" in done.stdout
