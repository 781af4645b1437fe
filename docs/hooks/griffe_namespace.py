"""A griffe extension: mount core/, server/ and experiments/ under ``neurofield`` for the API pages.

pyproject maps the repository's top-level folders into one import package
(``[tool.setuptools.package-dir]``: ``neurofield.core`` is ``core/``). griffe reads the
sources without importing them and finds ``neurofield/`` alone, so this extension loads
each mapped folder and hangs it under the package, where an import would find it.
"""

from __future__ import annotations

import griffe

MOUNTED = ("core", "server", "experiments")  # pyproject's package-dir, less neurofield/static


class Namespace(griffe.Extension):
    def on_package(self, *, pkg: griffe.Module, loader: griffe.GriffeLoader, **kwargs) -> None:
        if pkg.name != "neurofield":
            return
        for name in MOUNTED:
            if name not in pkg.members:
                pkg.set_member(name, loader.load(name))


class DoctestBlocks(griffe.Extension):
    """Show a docstring's ``>>>`` examples as code: outside a fence their output, such as
    ``[[1.0, 0.0]]``, would read as Markdown (a reference link that resolves nowhere)."""

    def on_instance(self, *, obj: griffe.Object, **kwargs) -> None:
        if obj.docstring is not None:
            obj.docstring.value = fence_doctests(obj.docstring.value)


def fence_doctests(text: str) -> str:
    """``text`` with each run of ``>>>`` lines and their output (up to a blank line) fenced."""
    out: list[str] = []
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        line = lines[i]
        if not line.lstrip().startswith(">>>"):
            out.append(line)
            i += 1
            continue
        indent = line[: len(line) - len(line.lstrip())]
        block = []
        while i < len(lines) and lines[i].strip():
            block.append(lines[i].removeprefix(indent))
            i += 1
        out += [f"{indent}```pycon", *(indent + b for b in block), f"{indent}```"]
    return "\n".join(out)
