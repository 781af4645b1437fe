"""A 3-D session in the scene: the voxel geometry (server/scene/_voxels.py) against
brute-force references, and a real viser server showing a 3-D building to a protocol
client: obstacle surface, slice control, wavefront shell, LTA on the cut, robot walk."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from neurofield.server.scene import _surface, _voxels

from neurofield import core
from tests.scenesupport import paper_session, running_scene, wait_until

OBSTACLES = "/neurofield/voxels/obstacles"
FRONT = "/neurofield/voxels/front"
CUT = "/neurofield/voxels/cut"


def surface_by_hand(blocked, top):
    """Blocked voxels at z <= top with a face towards a free voxel, the boundary or the
    cut, found one voxel at a time."""
    d, h, w = blocked.shape
    out = []
    for z, r, c in itertools.product(range(d), range(h), range(w)):
        if z > top or not blocked[z, r, c]:
            continue
        for dz, dr, dc in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)):
            n = (z + dz, r + dr, c + dc)
            inside = all(0 <= n[i] < blocked.shape[i] for i in range(3))
            if not inside or n[0] > top or not blocked[n]:
                out.append((z, r, c))
                break
    return out


volumes = st.lists(st.integers(1, 6), min_size=3, max_size=3).flatmap(
    lambda s: arrays(bool, tuple(s))
)


@settings(max_examples=80, deadline=None)
@given(volumes, st.integers(0, 6))
def test_the_obstacle_surface_is_every_blocked_voxel_with_a_visible_face(blocked, top):
    top = min(top, blocked.shape[0] - 1)
    got = [tuple(v) for v in _voxels.obstacle_surface(blocked, top).tolist()]
    assert got == surface_by_hand(blocked, top)  # C order, like np.argwhere


@settings(max_examples=40, deadline=None)
@given(volumes, st.integers(2, 3))
def test_blocks_reduce_every_cube_of_cells(mask, factor):
    values = np.arange(mask.size, dtype=np.float64).reshape(mask.shape) * mask
    anyb, maxb = _voxels.block_any(mask, factor), _voxels.block_max(values, factor)
    for b in itertools.product(*(range(n) for n in anyb.shape)):
        cube = tuple(slice(i * factor, (i + 1) * factor) for i in b)
        assert anyb[b] == mask[cube].any()
        assert maxb[b] == values[cube].max()


def test_a_volume_over_the_limit_is_shown_in_cubic_blocks():
    layout = _voxels.VoxelLayout.for_shape((64, 64, 64))
    assert layout.factor == 2 and layout.display_shape == (32, 32, 32)
    assert np.prod(layout.display_shape) <= _voxels.MAX_VOXEL_BLOCKS
    assert _voxels.VoxelLayout.for_shape((12, 32, 40)).factor == 1


def test_voxels_stand_where_the_2d_scene_puts_their_floor_cells():
    layout = _voxels.VoxelLayout.for_shape((4, 5, 6))
    flat = _surface.Layout.for_shape((5, 6))
    for cell in [(0, 0, 0), (3, 4, 5), (2, 1, 3)]:
        x, y, z = layout.xyz(cell)[0]
        assert (x, y) == flat.cell_xy(cell[1:]) and z == cell[0] + 0.5
    assert layout.xyz((1.5, 2.0, 3.0))[0].tolist() == [3.5, 2.5, 2.0]  # between two cells


def test_the_cut_shows_lta_on_one_scale_and_unreached_voxels_grey():
    lta = np.zeros((2, 1, 3))
    lta[0, 0] = [0.0, 2.0, 4.0]
    lta[1, 0] = [8.0, 0.0, 0.0]
    tiles = np.array([[0, 0, 0], [0, 0, 1], [0, 0, 2]])
    rgb = _voxels.cut_colours(lta, tiles)
    assert tuple(rgb[0]) == _voxels.UNREACHED_RGB
    ramp = _surface.height_colours(np.array([2.0, 4.0, 8.0]))  # 8 = the volume's top
    np.testing.assert_array_equal(rgb[1:], ramp[:2])


def _box_entry(o, d, lo, hi):
    """Ray parameter t >= 0 where the ray enters the box [lo, hi] (None: it misses)."""
    t0, t1 = 0.0, np.inf
    for a in range(3):
        if d[a] == 0:
            if not lo[a] <= o[a] <= hi[a]:
                return None
            continue
        ta, tb = (lo[a] - o[a]) / d[a], (hi[a] - o[a]) / d[a]
        t0, t1 = max(t0, min(ta, tb)), min(t1, max(ta, tb))
    return t0 if t0 <= t1 else None


def pick_by_hand(blocked, top, o, d):
    """The nearest of: every shown obstacle's box, every tile of slice top (its floor, from
    above), the ground under slice 0 -- each intersected on its own."""
    _, height, width = blocked.shape
    hits = []
    for z, r, c in itertools.product(range(top + 1), range(height), range(width)):
        lo = np.array([c, height - r - 1, z], dtype=float)
        if blocked[z, r, c]:
            t = _box_entry(o, d, lo, lo + 1)
            if t is not None:
                hits.append((t, 1, "obstacle", (z, r, c)))
        elif z in (top, 0) and d[2] < 0:
            t = (z - o[2]) / d[2]
            x, y = o[0] + t * d[0], o[1] + t * d[1]
            if t >= 0 and lo[0] <= x <= lo[0] + 1 and lo[1] <= y <= lo[1] + 1:
                # a tile lies on the top face of an obstacle below it: at one t, the tile
                hits.append((t, 0, "cut" if z == top else "floor", (z, r, c)))
    if not hits:
        return None
    t, _, kind, cell = min(hits)
    previous = None
    if kind == "obstacle":  # the cell just before the obstacle's face, inside the shown box
        x, y, z = o + d * (t - 1e-7)
        before = (int(np.floor(z)), int(np.floor(height - y)), int(np.floor(x)))
        inside = 0 <= before[0] <= top and 0 <= before[1] < height and 0 <= before[2] < width
        previous = before if inside and before != cell else None
    return kind, cell, previous


rays = st.tuples(
    # origins off every cell boundary: a ray grazing an edge may go either way
    st.tuples(
        st.floats(-4, 12, allow_nan=False).map(lambda v: round(v, 2) + 0.00137),
        st.floats(-4, 12, allow_nan=False).map(lambda v: round(v, 2) + 0.00291),
        st.floats(-2, 14, allow_nan=False).map(lambda v: round(v, 2) + 0.00413),
    ),
    st.tuples(*[st.integers(-1000, 1000).map(lambda v: v / 1000)] * 3).filter(
        lambda v: max(map(abs, v)) > 0.05
    ),
)


def _tile_over_an_obstacle() -> np.ndarray:
    blocked = np.zeros((5, 1, 6), dtype=bool)
    blocked[3, 0, 4] = True  # under the free cell (4, 0, 4) of slice top
    return blocked


@settings(max_examples=300, deadline=None)
@given(volumes, st.integers(0, 6), rays)
# CI found it: the ray meets the tile of (4, 0, 4) where it lies on the obstacle's top face
@example(_tile_over_an_obstacle(), 4, ((0.00137, 0.00291, 9.00413), (0.041, 0.0, -0.051)))
def test_a_click_picks_what_the_ray_meets_first(blocked, top, ray):
    top = min(top, blocked.shape[0] - 1)
    layout = _voxels.VoxelLayout.for_shape(blocked.shape)
    origin, direction = (np.array(v, dtype=float) for v in ray)
    got = _voxels.pick_voxel(layout, blocked, top, origin, direction)
    assert got == pick_by_hand(blocked, top, origin, direction)


def test_a_click_from_above_picks_the_tile_or_the_wall_under_the_pointer():
    blocked = np.zeros((3, 4, 5), dtype=bool)
    blocked[:, 1, 2] = True  # a pillar at row 1, column 2
    layout = _voxels.VoxelLayout.for_shape(blocked.shape)
    down = (0.0, 0.0, -1.0)
    x, y, _ = layout.xyz((0, 1, 2))[0]
    assert _voxels.pick_voxel(layout, blocked, 2, (x, y, 50), down) == (
        "obstacle",
        (2, 1, 2),
        None,
    )
    x, y, _ = layout.xyz((0, 3, 4))[0]
    assert _voxels.pick_voxel(layout, blocked, 1, (x, y, 50), down) == ("cut", (1, 3, 4), None)
    # from the side at z = 0.5: the pillar's face, the free voxel in front of it
    _, py, _ = layout.xyz((0, 1, 2))[0]
    assert _voxels.pick_voxel(layout, blocked, 2, (-3, py, 0.5), (1, 0, 0)) == (
        "obstacle",
        (0, 1, 2),
        (0, 1, 1),
    )
    assert _voxels.pick_voxel(layout, blocked, 2, (x, y, 50), (0, 0, 1)) is None  # away


# --- the live scene -------------------------------------------------------------------


@pytest.fixture
def scene():
    with running_scene() as rig:
        yield rig


def _points(client, name, width=3):
    return client.nodes[name]["props"]["batched_positions" if name != FRONT else "points"].reshape(
        -1, width
    )


def _as_set(points):
    return {tuple(np.round(p, 3)) for p in np.asarray(points, dtype=np.float64)}


def test_a_3d_session_is_shown_as_voxels_cut_by_the_slice_and_walked_through(scene):
    manager, _, connect = scene
    free = core.random_building((6, 12, 14), seed=2)
    start, goal = core.far_apart_pair(free)
    session = manager.create(free, start=start, goal=goal)
    client, view = connect(session.id)
    layout = view.voxels.layout
    assert (layout.depth, layout.height, layout.width, layout.factor) == (6, 12, 14, 1)
    assert view.field.layout is None and "/neurofield/field" not in client.nodes

    def obstacles_at(top):
        return _as_set(layout.xyz(_voxels.obstacle_surface(~free, top)))

    client.wait_for(
        lambda c: _as_set(_points(c, OBSTACLES)) == obstacles_at(5),
        what="the obstacles",
        timeout=30,
    )
    slider = client.gui_by_label("slice z ≤")["props"]
    assert slider["max"] == 5 and slider["value"] == 5
    # the start and goal spheres sit in their voxels
    for name, cell in (("start", start), ("goal", goal)):
        client.wait_for(
            lambda c, n=name, cl=cell: (
                c.nodes[f"/neurofield/voxels/{n}"].get("position")
                == pytest.approx(tuple(layout.xyz(cl)[0]))
            ),
            what=f"the {name} sphere",
        )

    # the slice control: only z <= 2 is drawn, the cut's free voxels as tiles
    client.set_gui("slice z ≤", 2)
    client.wait_for(
        lambda c: _as_set(_points(c, OBSTACLES)) == obstacles_at(2), what="the cut", timeout=30
    )
    tiles = _points(client, CUT)
    cut_cells = np.argwhere(free[2])
    assert len(tiles) == len(cut_cells)
    assert np.all(tiles[:, 2] < 2.5)
    wait_until(lambda: "showing z ≤ 2 of 0..5" in view.controls.info.content, what="the info")

    # the wavefront shell: one tick at a time, the voxels active for the first time
    seen = session.active
    for _ in range(3):
        session.step(1)
        active = session.active
        front = active & ~seen
        seen |= active
        front[3:] = False  # above the cut
        want = _as_set(layout.xyz(np.argwhere(front)))
        client.wait_for(
            lambda c, w=want: _as_set(_points(c, FRONT)) == w, what="the shell", timeout=30
        )
        assert want  # the wave is moving

    # the LTA on the cut, once the wave has run
    assert session.run()
    lta = np.where(free, session.lta, 0.0)
    colours = _voxels.cut_colours(lta, np.c_[np.full(len(cut_cells), 2), cut_cells])

    def cut_colours(c):
        return c.nodes[CUT]["props"]["batched_colors"].reshape(-1, 3)

    client.wait_for(
        lambda c: np.array_equal(cut_colours(c), colours), what="the LTA colours", timeout=30
    )
    assert len({tuple(v) for v in colours}) > 3  # a ramp, not one colour

    # plan & walk: the path through the volume, the robot at the goal
    client.set_gui("slice z ≤", 5)
    client.set_gui("walk speed [cells/s]", 60.0)
    wait_until(lambda: view.controls.speed.value == 60.0, what="the speed")
    client.click_button("plan & walk")
    path_name, robot_name = "/neurofield/voxels/path", "/neurofield/voxels/robot"
    client.wait_for(
        lambda c: path_name in c.nodes and robot_name in c.nodes, what="the robot", timeout=30
    )
    result = session.last_plan
    assert result.reached and result.path.shape[1] == 3
    segments = client.nodes[path_name]["props"]["points"].reshape(-1, 2, 3)
    np.testing.assert_allclose(segments[:, 0], layout.xyz(result.path[:-1]))
    np.testing.assert_allclose(segments[:, 1], layout.xyz(result.path[1:]))
    goal_xyz = tuple(layout.xyz(goal)[0])
    client.wait_for(
        lambda c: c.nodes[robot_name].get("position") == pytest.approx(goal_xyz),
        timeout=40,
        what="the robot at the goal",
    )
    wait_until(lambda: "reached the goal" in view.controls.info.content, what="the outcome")

    # back to a 2-D session: the voxels go, the slice control hides
    flat = paper_session(manager)
    client.set_gui("session", flat.id)
    client.wait_for(
        lambda c: "/neurofield/field" in c.nodes and OBSTACLES not in c.nodes, what="2-D view"
    )
    wait_until(lambda: view.controls.volume.visible is False, what="the slice control hidden")


def test_clicks_on_the_voxels_paint_erase_and_place_the_goal(scene):
    manager, _, connect = scene
    free = np.ones((4, 6, 7), dtype=bool)
    free[:, 2, 3] = False  # a pillar
    session = manager.create(free, start=(0, 0, 0), goal=(3, 5, 6))
    client, view = connect(session.id)
    layout = view.voxels.layout

    def down_on(cell):
        x, y, _ = layout.xyz(cell)[0]
        return (float(x), float(y), 60.0), (0.0, 0.0, -1.0)

    client.set_gui("slice z ≤", 1)
    wait_until(lambda: view.voxels.geometry and view.voxels.geometry[2] == 1, what="the cut")
    client.set_gui("mode", "paint")
    wait_until(lambda: view.controls.mode.value == "paint", what="paint mode")
    # a tile of the cut: that voxel becomes an obstacle
    client.click_node(CUT, *down_on((1, 4, 1)))
    wait_until(lambda: not session.free[1, 4, 1], what="the painted voxel")
    # the pillar's top (cut at z = 1): nothing in front of it inside the shown part
    client.click_node(OBSTACLES, *down_on((1, 2, 3)))
    # a side face: the free voxel in front of the pillar, at z = 0
    x, y, _ = layout.xyz((0, 2, 3))[0]
    client.click_node(OBSTACLES, (float(x) - 10.0, float(y), 0.5), (1.0, 0.0, 0.0))
    wait_until(lambda: not session.free[0, 2, 2], what="the voxel on the face")
    expected = free.copy()
    expected[1, 4, 1] = expected[0, 2, 2] = False
    np.testing.assert_array_equal(session.free, expected)

    client.set_gui("mode", "erase")
    wait_until(lambda: view.controls.mode.value == "erase", what="erase mode")
    client.click_node(OBSTACLES, *down_on((1, 4, 1)))
    wait_until(lambda: session.free[1, 4, 1], what="the erased voxel")

    client.set_gui("mode", "set goal")
    wait_until(lambda: view.controls.mode.value == "set goal", what="goal mode")
    client.click_node(CUT, *down_on((1, 5, 0)))
    wait_until(lambda: session.goal == (1, 5, 0), what="the goal on the cut")


def test_the_panel_opens_a_3d_building_session(scene):
    manager, _, connect = scene
    flat = paper_session(manager)
    client, view = connect(flat.id)
    client.click_button("new 3-D building session")
    wait_until(
        lambda: view.session is not None and view.session.shape == (12, 32, 40),
        timeout=30,
        what="the building session",
    )
    free = core.random_building((12, 32, 40), seed=1)
    np.testing.assert_array_equal(view.session.free, free)
    assert view.session.start == core.far_apart_pair(free)[0]
    client.wait_for(lambda c: OBSTACLES in c.nodes, timeout=30, what="the voxels")
    wait_until(lambda: view.controls.volume.visible, what="the slice control")
