"""The car driving in 3-D: the session scene draws a session's car (its footprint a prism at
its pose on the surface, its path a line, gears in the page's colours) from its events and
moves it as it drives; the standalone C-space scene drives the car along its plan at the
pose its slider names, and ``drive`` plays it; the footprint prism is the polygon exactly."""

from __future__ import annotations

import math

import numpy as np
import pytest
from neurofield.core.vehicle import Vehicle
from neurofield.server.scene import _car_display
from neurofield.server.scene import car as car_scene
from neurofield.server.scene._live_display import (
    CAR_BODY,
    CAR_FORWARD_RGB,
    CAR_PATH,
    CAR_REVERSE_RGB,
    CAR_STATE_RGB,
)
from neurofield.server.settings import Settings

from tests.scenesupport import ViserProtocolClient, running_scene, wait_until

RES = 0.1
FORKLIFT = [(-0.12, -0.07), (0.12, -0.07), (0.12, 0.07), (-0.12, 0.07), (-0.14, 0.0)]
NOTCHED = [(0, 0), (4, 0), (4, 3), (2, 1), (0, 3)]  # non-convex: a notch from the top


def polygon_area(poly) -> float:
    p = np.asarray(poly, dtype=float)
    return 0.5 * float(
        np.dot(p[:, 0], np.roll(p[:, 1], -1)) - np.dot(p[:, 1], np.roll(p[:, 0], -1))
    )


def inside(point, poly) -> bool:
    x, y = point
    hit = False
    for (ax, ay), (bx, by) in zip(poly, [*poly[1:], poly[0]], strict=True):
        if (ay > y) != (by > y) and x < ax + (y - ay) * (bx - ax) / (by - ay):
            hit = not hit
    return hit


@pytest.mark.parametrize(
    "poly", [NOTCHED, NOTCHED[::-1], FORKLIFT, [(0, 0), (1, 0), (2, 0), (1, 1)]]
)
def test_the_prism_covers_the_polygon_with_triangles_inside_it(poly):
    ccw = _car_display.ccw(np.asarray(poly, dtype=float))
    assert polygon_area(ccw) > 0
    tris = _car_display.triangulate(ccw)
    assert len(tris) == len(poly) - 2
    areas = [polygon_area(ccw[list(t)]) for t in tris]
    assert all(a >= 0 for a in areas)  # counter-clockwise (a flat one is area 0)
    assert sum(areas) == pytest.approx(polygon_area(ccw), abs=1e-12)
    for t in tris:
        if polygon_area(ccw[list(t)]) > 1e-12:
            assert inside(ccw[list(t)].mean(axis=0), [tuple(v) for v in ccw])
    vertices, faces = _car_display.prism(ccw, 2.0)
    k = len(poly)
    assert vertices.shape == (2 * k, 3) and faces.shape == (2 * (k - 2) + 2 * k, 3)
    assert vertices[:k, 2].tolist() == [0.0] * k and vertices[k:, 2].tolist() == [2.0] * k
    # closed: every edge of the mesh is shared by exactly two faces, in opposite directions
    edges = {}
    for a, b, c in faces.tolist():
        for e in ((a, b), (b, c), (c, a)):
            edges[e] = edges.get(e, 0) + 1
    assert all(n == 1 for n in edges.values())
    assert all((b, a) in edges for a, b in edges)


def test_a_heading_is_a_turn_about_z():
    w, x, y, z = _car_display.heading_wxyz(math.pi / 2)
    assert (
        (x, y) == (0.0, 0.0)
        and w == pytest.approx(math.sqrt(0.5))
        and z == pytest.approx(math.sqrt(0.5))
    )
    outline = _car_display.outline_of({"length": 0.4, "width": 0.2, "footprint": None})
    assert outline.tolist() == [[-0.2, -0.1], [0.2, -0.1], [0.2, 0.1], [-0.2, 0.1]]
    clockwise = _car_display.outline_of({"footprint": FORKLIFT[::-1]})
    assert polygon_area(clockwise) > 0


# -- the session scene ----------------------------------------------------------------------
@pytest.fixture
def scene():
    with running_scene() as rig:
        yield rig


def points(client, name, width):
    node = client.nodes.get(name)
    if node is None or "points" not in node["props"]:
        return None
    return np.asarray(node["props"]["points"], dtype=np.float64).reshape(-1, width)


def spec(start, goal, vehicle):
    return {
        "vehicle": vehicle,
        "start": {"x": start[0], "y": start[1], "theta": start[2]},
        "goal": {"x": goal[0], "y": goal[1], "theta": goal[2]},
        "engine": "astar",
        "position_tolerance": 0.0,
        "heading_tolerance": 0.0,
    }


def test_the_session_scene_draws_the_car_driving_on_the_surface_and_its_replanned_path(scene):
    manager, _, connect = scene
    free = np.ones((20, 40), dtype=bool)  # 2 x 4 m at 0.1 m
    session = manager.create(free)
    vehicle = {"length": 0.4, "width": 0.2, "footprint": None, "turning_radius": 0.5}
    car = Vehicle(0.4, 0.2, 0.5, headings=16)
    session.set_car(car, spec((0.55, 1.05, 0.0), (3.55, 1.05, 0.0), vehicle), resolution=RES)
    plan = session.car.json()["path"]
    client, view = connect(session.id)
    poses = np.asarray(plan["poses"])
    client.wait_for(
        lambda c: (p := points(c, CAR_PATH, 6)) is not None and len(p) == len(poses) - 1,
        what="the car's path",
    )
    seg = points(client, CAR_PATH, 6).reshape(-1, 2, 3)
    np.testing.assert_allclose(seg[:, 0, :2], poses[:-1, :2] / RES, atol=1e-4)
    np.testing.assert_allclose(seg[:, 1, :2], poses[1:, :2] / RES, atol=1e-4)
    colours = np.asarray(client.nodes[CAR_PATH]["props"]["colors"]).reshape(-1, 2, 3)
    assert {tuple(c) for c in colours[:, 0].tolist()} == {CAR_FORWARD_RGB}
    body = client.wait_for(lambda c: c.nodes.get(CAR_BODY), what="the car's body")
    k = len(car.outline)
    vertices = np.asarray(body["props"]["vertices"]).reshape(-1, 3)
    np.testing.assert_allclose(vertices[:k, :2], car.outline / RES, atol=1e-5)
    assert tuple(body["props"]["color"]) == CAR_STATE_RGB["driving"]
    client.wait_for(
        lambda c: np.allclose(c.nodes[CAR_BODY]["position"][:2], poses[0, :2] / RES, atol=1e-4),
        what="the car at its start",
    )
    session.play(30)
    goal_xy = poses[-1, :2] / RES
    client.wait_for(
        lambda c: (
            np.allclose(c.nodes[CAR_BODY]["position"][:2], goal_xy, atol=1e-4)
            and tuple(c.nodes[CAR_BODY]["props"]["color"]) == CAR_STATE_RGB["reached"]
        ),
        what="the car at its goal, reached",
        timeout=60,
    )
    node = view.live._car_nodes["body"]
    assert np.allclose(node.wxyz, _car_display.heading_wxyz(float(poses[-1, 2])), atol=1e-6)
    # a wall painted ahead of nothing (the car reached): the lattice is rebuilt, the car
    # replans from where it stands (a path of one pose: no line)
    session.paint([[2, 2]])
    client.wait_for(
        lambda c: (
            session.car.json()["replans"] == 1 and CAR_PATH not in c.nodes and CAR_BODY in c.nodes
        ),
        what="the replanned car",
        timeout=60,
    )
    session.clear_car()
    client.wait_for(lambda c: CAR_BODY not in c.nodes and CAR_PATH not in c.nodes, what="no car")


def test_the_session_scene_draws_a_reverse_run_in_the_reverse_colour(scene):
    manager, _, connect = scene
    free = np.ones((20, 40), dtype=bool)
    session = manager.create(free)
    vehicle = {
        "footprint": [list(p) for p in FORKLIFT],
        "length": None,
        "width": None,
        "turning_radius": 0.3,
        "reverse": True,
    }
    car = Vehicle(turning_radius=0.3, reverse=True, headings=16, footprint=FORKLIFT)
    # the goal straight behind the start, facing the same way: it backs up
    session.set_car(car, spec((2.55, 1.05, 0.0), (1.55, 1.05, 0.0), vehicle), resolution=RES)
    plan = session.car.json()["path"]
    assert any(plan["reverse"])
    client, _ = connect(session.id)
    client.wait_for(lambda c: points(c, CAR_PATH, 6) is not None, what="the car's path")
    colours = np.asarray(client.nodes[CAR_PATH]["props"]["colors"]).reshape(-1, 2, 3)
    expected = [CAR_REVERSE_RGB if g else CAR_FORWARD_RGB for g in plan["reverse"][1:]]
    assert [tuple(c) for c in colours[:, 0].tolist()] == expected
    body = client.wait_for(lambda c: c.nodes.get(CAR_BODY), what="the car's body")
    vertices = np.asarray(body["props"]["vertices"]).reshape(-1, 3)
    np.testing.assert_allclose(vertices[: len(car.outline), :2], car.outline / RES, atol=1e-5)


# -- the standalone C-space scene -----------------------------------------------------------
def test_the_cspace_scene_drives_the_car_at_the_sliders_pose_and_plays_it():
    free = np.ones((40, 60), bool)
    free[14:, 29] = False
    space = Vehicle(0.5, 0.3, 0.5, reverse=True, headings=16).cspace(free, resolution=0.05)
    r = space.plan((0.3, 0.3, 0.0), (1.2, 0.3, 0.0), engine="astar")
    assert r.reached and len(r.poses) > 12
    handle = car_scene.start_car_scene(space, r, port=0, settings=Settings(warm_up=False))
    client = ViserProtocolClient(handle.port)
    try:
        car = f"{car_scene.PREFIX}/car"
        marker = f"{car_scene.PREFIX}/car_state"
        dz = handle.voxels.dz

        def at(c, k):
            pose = r.poses[k]
            xy = (pose[0] / 0.05, pose[1] / 0.05)
            z = (pose[2] % (2 * math.pi)) / space.bin_width * dz + 0.5 * dz
            return np.allclose(c.nodes[car]["position"], (*xy, 0.0), atol=1e-4) and np.allclose(
                c.nodes[marker]["position"], (*xy, z), atol=1e-4
            )

        client.wait_for(lambda c: car in c.nodes and at(c, 0), what="the car at the start")
        vertices = np.asarray(client.nodes[car]["props"]["vertices"]).reshape(-1, 3)
        np.testing.assert_allclose(vertices[:4, :2], space.vehicle.outline / 0.05, atol=1e-5)
        slider = client.gui_by_label("pose")["props"]
        assert (slider["min"], slider["max"]) == (0, len(r.poses) - 1)
        client.set_gui("pose", 10)
        client.wait_for(lambda c: at(c, 10), what="the car at pose 10")
        assert np.allclose(handle.nodes["car"].wxyz, _car_display.heading_wxyz(r.poses[10][2]))
        client.set_gui("drive", True)
        client.wait_for(
            lambda c: at(c, len(r.poses) - 1), what="the car driven to the end", timeout=60
        )
        client.wait_for(lambda c: at(c, 0), what="and from the start again", timeout=60)
        client.set_gui("drive", False)
        wait_until(lambda: not handle.gui["drive"].value, what="drive off")
    finally:
        client.close()
        handle.stop()
    assert handle._driver is None
