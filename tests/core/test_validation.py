"""Bad input raises ValueError naming the argument (never a crash deep inside)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core import (
    NeuralField,
    count_spurious_maxima,
    exact_distance,
    metric_kernel,
    plan,
    random_map,
)

FREE = np.ones((4, 5), dtype=bool)
FREE[1, 1] = False


@pytest.mark.parametrize(
    ("free", "match"),
    [
        (np.ones((4, 5), dtype=int), "free must be a boolean array"),
        (np.ones((4, 5), dtype=float), "free must be a boolean array"),
        (np.ones((), dtype=bool), "free must have at least one axis"),
        (np.ones((0, 3), dtype=bool), "free must have at least one row"),
        (np.ones((2, 0, 2), dtype=bool), "free must have at least one cell on every axis"),
        ("....", "free must be a boolean array"),
    ],
)
def test_bad_grids_are_refused(free, match):
    with pytest.raises(ValueError, match=match):
        plan(free, (0, 0), (0, 1))
    with pytest.raises(ValueError, match=match):
        NeuralField(free, (0, 0))
    with pytest.raises(ValueError, match=match):
        exact_distance(free, (0, 0))


@pytest.mark.parametrize(
    ("cell", "match"),
    [
        ((4, 0), r"outside the 4 x 5 grid"),
        ((0, -1), r"outside the 4 x 5 grid"),
        ((1, 1), r"on an obstacle"),
        ((0,), r"\(row, col\) pair"),
        ((0.5, 1), r"pair of integers"),
        ((True, 1), r"pair of integers"),
        ("ab", r"\(row, col\) pair"),
        (None, r"\(row, col\) pair"),
    ],
)
@pytest.mark.parametrize("name", ["start", "goal"])
def test_bad_start_and_goal_are_refused(cell, match, name):
    cells = {"start": (0, 0), "goal": (3, 4)}
    cells[name] = cell
    with pytest.raises(ValueError, match=rf"^{name}.*{match}"):
        plan(FREE, cells["start"], cells["goal"])


@pytest.mark.parametrize(
    ("cell", "match"),
    [
        ((0, 0), r"a cell of 3 integers \(one per axis\), got \(0, 0\)"),
        ((0, 0, 0.5), r"a cell of 3 integers"),
        ((0, 0, 6), r"\(0, 0, 6\) is outside the 2 x 3 x 4 grid"),
        ((1, 1, 1), r"\(1, 1, 1\) is on an obstacle"),
    ],
)
def test_n_d_cells_are_checked_by_name(cell, match):
    free = np.ones((2, 3, 4), dtype=bool)
    free[1, 1, 1] = False
    with pytest.raises(ValueError, match=rf"^start.*{match}"):
        plan(free, cell, (0, 0, 0))
    with pytest.raises(ValueError, match=rf"^goal.*{match}"):
        NeuralField(free, cell)


@pytest.mark.parametrize(
    ("periodic", "match"),
    [
        ("yes", r"^periodic must be a bool or one bool per axis \(2\)"),
        ((True,), r"^periodic must be a bool or one bool per axis \(2\), got 1 values"),
        ((True, 1), r"^periodic must be True or False"),
        (True, r"^periodic: axis 1 has 2 cells; a periodic axis needs at least 3"),
        ((False, True), r"^periodic: axis 1 has 2 cells"),
    ],
)
def test_bad_periodic_flags_are_refused_by_name(periodic, match):
    free = np.ones((4, 2), dtype=bool)
    for call in (
        lambda: plan(free, (0, 0), (3, 1), periodic=periodic),
        lambda: NeuralField(free, (0, 0), periodic=periodic),
        lambda: exact_distance(free, (0, 0), periodic=periodic),
        lambda: count_spurious_maxima(np.zeros((4, 2)), free, (0, 0), periodic=periodic),
    ):
        with pytest.raises(ValueError, match=match):
            call()
    assert plan(free, (0, 0), (3, 1), periodic=(True, False)).reached


def test_n_d_metric_kernels_are_checked_by_shape():
    free = np.ones((3, 3, 3), dtype=bool)
    with pytest.raises(
        ValueError, match=r"^metric kernel must have shape \(3, 3, 3\), got \(3, 3\)"
    ):
        plan(free, (0, 0, 0), (2, 2, 2), metric=np.ones((3, 3)))
    with pytest.raises(ValueError, match=r"^metric kernel must have shape \(3,\)"):
        exact_distance(np.ones(4, dtype=bool), (0,), metric=[[1, 0, 1]])
    k = np.ones((3, 3, 3))
    k[0, 0, 0] = -1
    with pytest.raises(ValueError, match=r"^metric kernel entry \[0, 0, 0\] must be a positive"):
        plan(free, (0, 0, 0), (2, 2, 2), metric=k)


def test_numpy_integer_cells_are_accepted():
    r = plan(FREE, np.array([0, 0]), (np.int64(3), np.int32(4)))
    assert r.reached


@pytest.mark.parametrize(
    "kernel",
    [
        [[1, 1, 1], [1, 0, 1], [1, 1, 0]],
        [[1, 1, 1], [1, 0, 1], [1, 1, -2]],
        [[1, 1, 1], [1, 0, 1], [1, 1, math.nan]],
        [[1, 1, 1], [1, 0, 1], [1, 1, "x"]],
        [[1, 1], [1, 1]],
        [[math.inf] * 3, [math.inf, 0, math.inf], [None] * 3],
    ],
)
def test_bad_metric_kernels_are_refused(kernel):
    with pytest.raises(ValueError, match="metric"):
        metric_kernel(kernel)
    with pytest.raises(ValueError, match="metric"):
        plan(FREE, (0, 0), (3, 4), metric=kernel)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        (dict(metric="euclid"), "metric"),
        (dict(engine="gpu"), "engine"),
        (dict(selection="softmax"), "selection"),
        (dict(lta_noise_model="both"), "lta_noise_model"),
        (dict(selection_noise_bits=math.nan), "selection_noise_bits"),
        (dict(lta_noise_bits="3"), "lta_noise_bits"),
        (dict(sta_noise_bits=math.inf), "sta_noise_bits"),
        (dict(corner_cutting="yes"), "corner_cutting"),
        (dict(replan=1), "replan"),
        (dict(max_replans=-1), "max_replans"),
        (dict(max_steps=2.5), "max_steps"),
        (dict(seed=-3), "seed"),
        (dict(seed="abc"), "seed"),
        (dict(inhibition=0), "inhibition"),
        (dict(disturbance=1.5), "disturbance"),
    ],
)
def test_bad_plan_options_are_refused_by_name(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name}"):
        plan(FREE, (0, 0), (3, 4), **kwargs)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        (dict(inhibition=0.0), "inhibition"),
        (dict(inhibition=-18.0), "inhibition"),
        (dict(inhibition=math.nan), "inhibition"),
        (dict(disturbance=0.0), "disturbance"),
        (dict(disturbance=1.01), "disturbance"),
        (dict(disturbance=math.nan), "disturbance"),
        (dict(sta_noise_bits=math.nan), "sta_noise_bits"),
        (dict(lta_noise_model="x"), "lta_noise_model"),
        (dict(corner_cutting=None), "corner_cutting"),
        (dict(implementation="binary", inhibition=9.0), "implementation"),
        (dict(implementation="gpu"), "implementation"),
    ],
)
def test_bad_field_parameters_are_refused_by_name(kwargs, name):
    with pytest.raises(ValueError, match=rf"^{name}"):
        NeuralField(FREE, (0, 0), **kwargs)


def test_run_until_active_checks_its_cell_and_limit():
    field = NeuralField(FREE, (0, 0))
    with pytest.raises(ValueError, match=r"^cell"):
        field.run_until_active((1, 1))
    with pytest.raises(ValueError, match=r"^max_ticks"):
        field.run_until_active((3, 4), max_ticks=-1)
    assert not field.run_until_active((3, 4), max_ticks=2) and field.tick == 2


def test_other_entry_points_check_their_arguments():
    with pytest.raises(ValueError, match=r"^density"):
        random_map((3, 3), 1.5)
    with pytest.raises(ValueError, match=r"^shape"):
        random_map((), 0.1)
    with pytest.raises(ValueError, match=r"^shape"):
        random_map((3, 0), 0.1)
    with pytest.raises(ValueError, match=r"^keep_free"):
        random_map((3, 3), 0.1, keep_free=[(5, 5)])
    with pytest.raises(ValueError, match=r"^lta"):
        count_spurious_maxima(np.zeros((2, 2)), FREE, (0, 0))
    with pytest.raises(ValueError, match=r"^reached"):
        count_spurious_maxima(np.zeros((4, 5)), FREE, (0, 0), reached=np.ones((4, 5)))


def test_core_constants_load_without_numba_or_numpy():
    # core/__init__ loads names on first use (PEP 562): the CLI and the server's config
    # read the shared lists without paying for numba's start-up
    import subprocess
    import sys

    code = (
        "import sys; import neurofield.core as core; "
        "names = (core.METRIC_PRESETS, core.ENGINES, core.SELECTIONS, "
        "core.LTA_NOISE_MODELS, core.inhibition_bound(3, 0.5), core.default_inhibition(3)); "
        "print(names, 'numba' in sys.modules, 'numpy' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip().endswith("False False"), out.stdout
    assert (
        "('auto', 'field', 'relaxation', 'exact', 'astar')" in out.stdout
        and "27.0, 54.0" in out.stdout
    )
    from neurofield import core

    assert set(core.__all__) <= set(dir(core))
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        _ = core.nope


@settings(max_examples=300, deadline=None)
@given(
    r=st.integers(-3, 8),
    c=st.integers(-3, 8),
    as_list=st.booleans(),
    allow_blocked=st.booleans(),
)
def test_the_plain_int_cell_check_agrees_with_the_general_one(r, c, as_list, allow_blocked):
    # (r, c) of plain ints takes check_cell's short path; numpy ints take the general one
    from neurofield.core import check_cell, check_goals

    cell = [r, c] if as_list else (r, c)
    general = (np.int64(r), np.int64(c))
    try:
        expected = check_cell(general, FREE, "start", allow_blocked=allow_blocked)
    except ValueError:
        with pytest.raises(ValueError, match=r"^start "):
            check_cell(cell, FREE, "start", allow_blocked=allow_blocked)
        with pytest.raises(ValueError, match=r"^goal "):
            check_goals((r, c), FREE, allow_blocked=allow_blocked)
        return
    got = check_cell(cell, FREE, "start", allow_blocked=allow_blocked)
    assert got == expected == (r, c) and type(got) is tuple
    assert all(type(v) is int for v in got)
    assert check_goals((r, c), FREE, allow_blocked=allow_blocked) == ((r, c),)
