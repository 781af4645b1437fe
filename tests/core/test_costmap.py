"""Costmaps as ROS/nav2 uses them: the inflation layer, costmap values as traversal costs,
a start inside the inscribed zone, and costmap PGMs in and out of ROS map files."""

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from neurofield.core import exact_distance, plan, plan_many
from neurofield.core.maps import (
    inflate,
    read_map,
    read_ros_costmap,
    read_ros_map,
    squared_distance_to_obstacles,
    traversal_cost,
    write_map,
    write_ros_map,
)
from PIL import Image

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def nav2_compute_cost(distance, resolution, inscribed_radius, cost_scaling_factor):
    """nav2_costmap_2d InflationLayer::computeCost, transcribed: distance in cells."""
    if distance == 0:
        return 254  # LETHAL_OBSTACLE
    if distance * resolution <= inscribed_radius:
        return 253  # INSCRIBED_INFLATED_OBSTACLE
    factor = math.exp(-1.0 * cost_scaling_factor * (distance * resolution - inscribed_radius))
    return int((253 - 1) * factor)


def brute_inflation(free, resolution, inscribed, radius, scaling):
    """Each cell's nearest obstacle by brute force, then nav2's formula within the
    inflation radius (ceil(radius / resolution) cells, nav2's cellDistance)."""
    obstacles = np.argwhere(~free)
    cells_radius = math.ceil(radius / resolution)
    out = np.zeros(free.shape, dtype=np.uint8)
    for cell in itertools.product(*(range(n) for n in free.shape)):
        if not len(obstacles):
            continue
        d = math.sqrt(((obstacles - np.array(cell)) ** 2).sum(axis=1).min())
        if d <= cells_radius:
            out[cell] = nav2_compute_cost(d, resolution, inscribed, scaling)
    return out


@settings(max_examples=40, deadline=None)
@given(
    shape=st.tuples(st.integers(1, 14), st.integers(1, 14)),
    seed=st.integers(0, 2**32 - 1),
    resolution=st.sampled_from([0.05, 0.1, 0.25]),
    inscribed=st.sampled_from([0.0, 0.1, 0.22]),
    radius=st.sampled_from([0.3, 0.55, 1.0]),
    scaling=st.sampled_from([1.0, 3.0, 10.0]),
)
def test_inflate_is_nav2_s_inflation_layer_cell_for_cell(
    shape, seed, resolution, inscribed, radius, scaling
):
    free = np.random.default_rng(seed).random(shape) > 0.1
    got = inflate(free, resolution, inscribed, radius, scaling)
    np.testing.assert_array_equal(
        got, brute_inflation(free, resolution, inscribed, radius, scaling)
    )


def test_the_distance_transform_is_exact_in_n_d():
    rng = np.random.default_rng(4)
    for shape in [(7,), (5, 9), (4, 5, 6)]:
        free = rng.random(shape) > 0.15
        d2 = squared_distance_to_obstacles(free)
        obstacles = np.argwhere(~free)
        for cell in itertools.product(*(range(n) for n in shape)):
            assert d2[cell] == ((obstacles - np.array(cell)) ** 2).sum(axis=1).min()
    assert np.isinf(squared_distance_to_obstacles(np.ones((3, 3), dtype=bool))).all()


def test_unknown_cells_neither_inflate_nor_are_inflated():
    free = np.ones((1, 5), dtype=bool)
    free[0, 0] = False
    unknown = np.zeros((1, 5), dtype=bool)
    unknown[0, 4] = True
    free[0, 4] = False  # map_server's unknown cells are not free either
    got = inflate(free, 1.0, 0.5, 3.0, 1.0, unknown=unknown)
    assert got.tolist() == [[254, 152, 56, 20, 255]]  # 252 e^-0.5, e^-1.5, e^-2.5


def test_traversal_costs_follow_the_documented_table():
    costmap = np.array([[0, 1, 100, 252, 253, 254, 255]])
    assert traversal_cost(costmap).tolist() == [[1.0, 1.0, 6.0, 14.0, math.inf, math.inf, math.inf]]
    assert traversal_cost(costmap, whole=False, factor=0.1)[0, :4].tolist() == [
        1.0,
        1.1,
        11.0,
        pytest.approx(26.2),
    ]
    assert traversal_cost(costmap, unknown="free")[0, 6] == 1.0
    assert traversal_cost(costmap, unknown=7)[0, 6] == 7.0
    with pytest.raises(ValueError, match=r"^unknown must be 'free', 'blocked' or a cost >= 1"):
        traversal_cost(costmap, unknown="maybe")
    with pytest.raises(ValueError, match=r"^costmap values must be in 0..255"):
        traversal_cost(np.array([[300]]))
    with pytest.raises(ValueError, match=r"^costmap must be an array of integers"):
        traversal_cost(np.array([[0.5]]))
    with pytest.raises(ValueError, match=r"^factor must be a finite number >= 0"):
        traversal_cost(costmap, factor=-1)


def _room(door):
    """Two rooms split by a wall (column 9) with a door of rows ``door``."""
    free = np.ones((12, 20), dtype=bool)
    free[:, 9] = False
    free[door, 9] = True
    free[0, :] = free[-1, :] = False
    return free


def test_a_start_in_the_inscribed_zone_plans_out_of_it_and_never_back_in():
    free = _room(slice(4, 8))  # 4 cells: the middle two are more than a radius from the jambs
    costmap = inflate(free, 0.1, 0.2, 0.6, 5.0)  # inscribed: within 2 cells of a wall
    start, goal = (2, 7), (8, 16)
    assert costmap[start] == 253 and costmap[goal] < 253
    assert (costmap[4:8, 9] == 253).all()  # the door is too narrow for this robot ...
    blocked = traversal_cost(costmap)
    with pytest.raises(ValueError, match=r"^start \(2, 7\) is on a blocked cell"):
        plan(free, start, goal, cost=blocked)
    cost = traversal_cost(costmap, start=start)
    r = plan(free, start, goal, cost=cost, nearest_reachable=True)
    # ... so the robot gets out of the zone, and no further: it never squeezes through
    assert not r.reached and "not reachable" in r.reason
    inscribed = [costmap[tuple(c)] == 253 for c in r.path]
    first_out = inscribed.index(False)
    assert all(inscribed[:first_out]) and not any(inscribed[first_out:])
    thin = inflate(free, 0.1, 0.1, 0.6, 5.0)  # a thinner robot (within 1 cell) fits
    cost = traversal_cost(thin, start=(1, 8))
    r = plan(free, (1, 8), goal, cost=cost)
    assert r.reached and all(thin[tuple(c)] < 253 for c in r.path[1:])
    assert r.cost == exact_distance(free, goal, cost=cost)[1, 8]
    # the field realises the same costs (they are whole numbers)
    field = plan(free, (1, 8), goal, cost=cost, engine="field")
    assert field.cost == r.cost and field.ticks == r.cost + 1


def test_the_ways_out_are_the_shortest_ones():
    costmap = np.full((3, 9), 253, dtype=np.uint8)
    costmap[0, 4] = 0  # the one way out
    cost = traversal_cost(costmap, start=(1, 1), escape_cost=9)
    # two moves reach a zone cell next to it ((0, 3), (1, 3)): the zone within two moves
    # of the start is allowed, the rest of it (columns 4-8) stays blocked
    want = np.zeros((3, 9), dtype=bool)
    want[:, :4] = True
    want[0, 4] = True
    np.testing.assert_array_equal(np.isfinite(cost), want)
    assert cost[1, 1] == 9.0 and cost[0, 4] == 1.0
    assert traversal_cost(costmap, start=(1, 3))[1, 3] == 14.0  # a 252 cell's cost
    assert np.isfinite(traversal_cost(costmap, start=(1, 3))).sum() == 2  # next to the exit


def test_a_roboticist_loads_a_ros_map_inflates_it_and_goes_to_the_nearest_of_three_docks():
    data = read_map(EXAMPLES / "floor.yaml")
    costmap = inflate(data.free, data.resolution, 0.1, 0.4, 8.0, unknown=data.unknown)
    cost = traversal_cost(costmap)
    free = np.isfinite(cost)
    start = tuple(int(v) for v in data.world_to_cell((1.2, 0.4)))
    docks = [
        tuple(int(v) for v in data.world_to_cell(xy)) for xy in [(3.0, 2.5), (4.5, 0.5), (0.5, 3.5)]
    ]
    docks = [d for d in docks if free[d]]
    assert len(docks) == 3 and free[start]
    exact = plan(free, start, docks, cost=cost)
    field = plan(free, start, docks, cost=cost, engine="field")
    dist = exact_distance(free, docks, cost=cost)
    assert exact.reached and field.reached and tuple(exact.stop) in docks
    assert exact.cost == field.cost == dist[start] and field.ticks == dist[start] + 1
    # the path keeps away from the walls where it can: mean costmap value below a
    # plain (cost-free) shortest path's
    plain = plan(free, start, list(exact.stop and [tuple(exact.stop)]))
    assert costmap[tuple(exact.path.T)].mean() <= costmap[tuple(plain.path.T)].mean()
    many = plan_many(free, [start, docks[0]], docks, cost=cost)
    assert many[0].cost == exact.cost and many[1].cost == 0.0


def test_costmap_pgms_round_trip_and_read_as_obstacle_maps_in_a_plain_map_server(tmp_path):
    free = _room(slice(3, 9))
    costmap = inflate(free, 0.1, 0.1, 0.5, 5.0)
    costmap[2, 2] = 255
    image = write_ros_map(tmp_path / "cm.yaml", free, resolution=0.1, costmap=costmap)
    assert image.name == "cm.pgm"
    raw = np.asarray(Image.open(image))
    np.testing.assert_array_equal(raw, costmap)  # pixel = cost, exactly
    values, params = read_ros_costmap(tmp_path / "cm.yaml")
    np.testing.assert_array_equal(values, costmap)
    assert params["resolution"] == 0.1
    data = read_map(tmp_path / "cm.yaml", costmap=True)
    np.testing.assert_array_equal(data.costmap, costmap)
    np.testing.assert_array_equal(data.free, costmap < 253)
    assert data.unknown.sum() == 1 and data.to_meta()["costmap"] is True
    # read without costmap=True (as map_server would): 0..252 free, 253..255 occupied
    plain, unknown, _ = read_ros_map(tmp_path / "cm.yaml")
    np.testing.assert_array_equal(plain, costmap < 253)
    assert not unknown.any()
    # write_map brings a MapData's costmap along
    write_map(tmp_path / "again.yaml", data)
    np.testing.assert_array_equal(read_ros_costmap(tmp_path / "again.yaml")[0], costmap)
    assert "neurofield costmap" in (tmp_path / "again.yaml").read_text()
