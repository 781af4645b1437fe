"""The docstring examples in core/ run and stay true."""

import doctest
import importlib

import pytest

MODULES = [  # the modules whose docstrings hold examples (private ones too)
    "neurofield.core._constants",
    "neurofield.core._lattice",
    "neurofield.core._closed_form",
    "neurofield.core._coupling",
    "neurofield.core._metrics",
    "neurofield.core._exact",
    "neurofield.core._repair",
    "neurofield.core._field",
    "neurofield.core._relax",
    "neurofield.core._controller",
    "neurofield.core._plan",
    "neurofield.core._cancel",
    "neurofield.core._astar",
    "neurofield.core._pathfinder",
    "neurofield.core._maps_gen",
    "neurofield.core._spurious",
    "neurofield.core.maps._text",
    "neurofield.core.maps._voxel",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_hold(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0
