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
