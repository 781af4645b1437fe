"""``PlanOptions``: one checked value for how to plan, its defaults defined once, the
engine ``"auto"`` picks chosen once with its reason."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from neurofield.core import OptionError, PathFinder, PlanOptions, plan, plan_many

FREE = np.array([[True, True, True], [False, False, True], [True, True, True]])


def test_keywords_and_an_options_object_plan_the_same_path():
    by_keywords = plan(FREE, (0, 0), (2, 0), metric="octile", selection_noise_bits=2.0, seed=4)
    options = PlanOptions(metric="octile", selection_noise_bits=2.0, seed=4)
    by_object = plan(FREE, (0, 0), (2, 0), options)
    assert by_keywords.path.tolist() == by_object.path.tolist()
    assert (by_keywords.cost, by_keywords.engine) == (by_object.cost, by_object.engine)
    # keywords replace fields of a given object
    field = plan(
        FREE, (0, 0), (2, 0), PlanOptions(metric="octile"), metric="chebyshev", engine="field"
    )
    assert (field.engine, field.ticks, field.cost) == ("field", 5, 4.0)


def test_the_defaults_are_the_dataclass_defaults_and_compare_equal():
    options = PlanOptions()
    assert (options.metric, options.engine, options.selection, options.lta_noise_model) == (
        "chebyshev",
        "auto",
        "argmax",
        "state",
    )
    assert options == PlanOptions() and hash(options) == hash(PlanOptions())
    assert options.inhibition is None and options.inhibition_for(2) == 18.0
    assert PlanOptions(metric=np.ones((3, 3))) == PlanOptions(
        metric=[[1, 1, 1], [1, 0, 1], [1, 1, 1]]
    )
    with pytest.raises(dataclasses.FrozenInstanceError):
        options.engine = "field"


@pytest.mark.parametrize(
    ("kwargs", "field", "message"),
    [
        ({"engine": "warp"}, "engine", r"^engine must be one of 'auto', "),
        (
            {"selection_noise_bits": "x"},
            "selection_noise_bits",
            r"^selection_noise_bits must be a real",
        ),
        ({"max_replans": -1}, "max_replans", r"^max_replans must be >= 0, got -1$"),
        ({"disturbance": 2.0}, "disturbance", r"^disturbance must be in \(0, 1\]"),
        ({"inhibition": 0}, "inhibition", r"^inhibition must be > 0"),
        ({"goal_tolerance": -1.0}, "goal_tolerance", r"^goal_tolerance must be >= 0 cells"),
        ({"metric": "euclid"}, "metric", r"^metric must be one of 'chebyshev'"),
        ({"metric": [[1, 1], [1, 1]]}, "metric", r"^metric kernel must have shape \(3, 3\)"),
        ({"seed": -3}, "seed", r"^seed must be None, a non-negative integer"),
        ({"engine": "exact", "sta_noise_bits": 2.0}, "sta_noise_bits", r"needs engine='field'"),
        ({"engine": "astar", "selection": "maxnet"}, "selection", r"engine 'astar' finds the path"),
        ({"engine": "relaxation", "lta_noise_bits": 1.0}, "lta_noise_model", r"'state' LTA noise"),
    ],
)
def test_a_bad_option_is_refused_when_made_naming_its_field(kwargs, field, message):
    with pytest.raises(OptionError, match=message) as info:
        PlanOptions(**kwargs)
    assert info.value.field == field
    with pytest.raises(ValueError, match=message):  # plan's keywords build the same options
        plan(FREE, (0, 0), (2, 0), **kwargs)


def test_an_unknown_keyword_is_a_type_error():
    with pytest.raises(TypeError, match="unexpected keyword argument 'speed'"):
        plan(FREE, (0, 0), (2, 0), speed=3)


@pytest.mark.parametrize(
    ("kwargs", "engine", "reason"),
    [
        ({}, "exact", "auto chose exact: without STA noise or state LTA noise the field's LTA is"),
        (
            {"metric": "octile"},
            "exact",
            "auto chose exact: without STA noise or state LTA noise Dijkstra",
        ),
        # a custom kernel of ones is the hop metric: the exact engine runs a BFS
        (
            {"metric": np.where(np.eye(3) == 2, 0, 1)},
            "exact",
            "auto chose exact: without STA noise or state LTA noise the field's LTA is",
        ),
        ({"need_lta": False}, "astar", "auto chose astar: no LTA was asked for"),
        (
            {"sta_noise_bits": 3.0, "seed": 1},
            "field",
            "auto chose the field: STA noise acts inside",
        ),
        ({"lta_noise_bits": 3.0, "seed": 1}, "field", "auto chose the field: state LTA noise acts"),
        ({"engine": "relaxation"}, "relaxation", "engine 'relaxation' was asked for"),
    ],
)
def test_the_result_says_which_engine_ran_and_why(kwargs, engine, reason):
    r = plan(FREE, (0, 0), (2, 0), **kwargs)
    assert r.engine == engine and r.engine_reason.startswith(reason)
    assert "engine_reason" not in r.to_dict()


def test_per_cell_costs_make_auto_say_dijkstra():
    cost = np.array([[1, 2, 1], [1, 1, 1], [1, 1, 1]], dtype=float)
    r = plan(FREE, (0, 0), (2, 0), cost=cost)
    assert r.engine == "exact" and "Dijkstra" in r.engine_reason and r.cost == 5.0


def test_plan_many_and_a_path_finder_take_the_options_too():
    options = PlanOptions(metric="octile", corner_cutting=False)
    many = plan_many(FREE, [(0, 0), (2, 2)], (2, 0), options)
    finder = PathFinder(FREE, options)
    for start, r in zip([(0, 0), (2, 2)], many, strict=True):
        one = finder.plan(start, (2, 0))
        assert (one.cost, one.path.tolist()) == (r.cost, r.path.tolist())
    assert PathFinder(FREE, metric="octile", corner_cutting=False).options == finder.options
    with pytest.raises(OptionError, match=r"^engine: a PathFinder runs A\*") as info:
        PathFinder(FREE, engine="field")
    assert info.value.field == "engine"
    with pytest.raises(OptionError, match=r"^goal_tolerance: a PathFinder does not take it"):
        PathFinder(FREE, goal_tolerance=1.0)


def test_a_cell_error_names_the_argument_and_says_it_twice():
    with pytest.raises(OptionError, match=r"^start \(1, 1\) is on an obstacle$") as info:
        plan(FREE, (1, 1), (2, 0))
    assert (info.value.field, info.value.wire) == ("start", "[1, 1] is an obstacle")
    with pytest.raises(
        OptionError, match=r"^goal\[1\] \(9, 0\) is outside the 3 x 3 grid$"
    ) as info:
        plan(FREE, (0, 0), [(2, 0), (9, 0)])
    assert (info.value.field, info.value.wire) == ("goal[1]", "[9, 0] is outside the 3x3 grid")
