"""The docstring examples in core/ run and stay true."""

import doctest
import importlib

import pytest

MODULES = [
    "core._constants",
    "core._lattice",
    "core._closed_form",
    "core._coupling",
    "core._metrics",
    "core._exact",
    "core._repair",
    "core._field",
    "core._relax",
    "core._controller",
    "core._plan",
    "core._astar",
    "core._pathfinder",
    "core._maps_gen",
    "core._spurious",
    "core.maps._text",
    "core.maps._voxel",
]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples_hold(name):
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.failed == 0
