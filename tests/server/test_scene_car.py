"""The car's configuration space in 3-D (server.scene.car): the voxels are the blocked
states' surface, written out here independently; the path runs through the lattice's
layers; a real viser server serves it on 127.0.0.1 with the API's Host rule."""

from __future__ import annotations

import http.client
import math

import numpy as np
import pytest
from neurofield.core.vehicle import Vehicle
from neurofield.server.scene import car as car_scene

H, W = 40, 60


def wall_space(headings=16):
    free = np.ones((H, W), bool)
    free[14:, 29] = False
    car = Vehicle(0.5, 0.3, 0.5, reverse=True, headings=headings)
    return car.cspace(free, resolution=0.05)


def shell_by_hand(blocked):
    h, w, b = blocked.shape
    out = set()
    for r, c, k in zip(*np.nonzero(blocked), strict=True):
        for dr, dc, dk in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)):
            rr, cc, kk = r + dr, c + dc, (k + dk) % b
            if 0 <= rr < h and 0 <= cc < w and not blocked[rr, cc, kk]:
                out.add((int(r), int(c), int(k)))
                break
    return out


def test_the_voxels_are_the_blocked_states_with_a_free_neighbour():
    space = wall_space()
    vox = car_scene.car_voxels(space.free)
    assert vox.factor == 1
    h, _, b = space.free.shape
    dz = 0.5 * W / b
    assert vox.dz == dz
    got = {
        (round(h - y - 0.5), round(x - 0.5), round(z / dz - 0.5))
        for x, y, z in vox.centres.tolist()
    }
    assert got == shell_by_hand(~space.free)
    assert len(got) == len(vox.centres)
    assert vox.size.tolist() == [1.0, 1.0, dz]


def test_big_spaces_are_drawn_in_blocks_under_the_limit():
    space = wall_space()
    full = len(car_scene.car_voxels(space.free).centres)
    vox = car_scene.car_voxels(space.free, max_voxels=full // 3)
    assert vox.factor >= 2 and 0 < len(vox.centres) <= full // 3
    f = vox.factor
    blocked = ~space.free
    # every block drawn holds a blocked state
    for x, y, z in vox.centres.tolist():
        r0 = round((H - y) / f - 0.5) * f
        c0 = round(x / f - 0.5) * f
        k0 = round(z / (f * vox.dz) - 0.5) * f
        assert blocked[r0 : r0 + f, c0 : c0 + f, k0 : k0 + f].any()


def test_the_path_climbs_the_layers_of_its_headings_and_wraps_at_the_top():
    """Over the wall and down to a goal facing south: the heading passes 0 (a turn right
    from north-east), so the line leaves the top layer and comes back at the bottom."""
    space = wall_space()
    r = space.plan((0.5, 0.5, 0.0), (2.5, 1.0, -math.pi / 2), engine="astar")
    assert r.reached
    dz = car_scene.layer_height(space.free.shape)
    seg, gears = car_scene.path_segments(space, r.poses, r.reverse, dz)
    expected, gear = [], []
    for i in range(len(r.poses) - 1):
        a, b = r.poses[i], r.poses[i + 1]
        za = (a[2] % (2 * math.pi)) / (2 * math.pi) * 16 * dz + dz / 2
        zb = (b[2] % (2 * math.pi)) / (2 * math.pi) * 16 * dz + dz / 2
        if abs(za - zb) < 8 * dz:  # not across the seam
            expected.append([[a[0] / 0.05, a[1] / 0.05, za], [b[0] / 0.05, b[1] / 0.05, zb]])
            gear.append(bool(r.reverse[i + 1]))
    assert len(expected) < len(r.poses) - 1  # the seam was crossed
    np.testing.assert_allclose(seg, np.array(expected), rtol=0, atol=1e-4)
    assert gears.tolist() == gear
    row, col, b = r.states[0]
    assert car_scene.state_xyz(space, r.states[0], dz) == (col + 0.5, H - row - 0.5, (b + 0.5) * dz)


def get(port, host):
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    try:
        conn.request("GET", "/", headers={"Host": host})
        resp = conn.getresponse()
        return resp.status, resp.read()
    finally:
        conn.close()


def test_a_real_viser_server_serves_the_scene_on_localhost():
    from neurofield.server.settings import Settings

    space = wall_space()
    r = space.plan((0.3, 0.3, 0.0), (1.2, 0.3, 0.0), engine="astar")
    handle = car_scene.start_car_scene(space, r, port=0, settings=Settings(warm_up=False))
    try:
        assert handle.port
        status, body = get(handle.port, f"127.0.0.1:{handle.port}")
        assert status == 200 and b"<html" in body.lower()
        status, body = get(handle.port, "evil.example")
        assert status == 400 and b"evil.example" in body
        assert {"voxels", "ground", "start", "goal"} <= set(handle.nodes)
        assert ("forward" in handle.nodes) == bool((~r.reverse[1:]).any())
        assert ("reverse" in handle.nodes) == bool(r.reverse[1:].any())
    finally:
        handle.stop()
        handle.stop()  # twice is fine
    with pytest.raises(OSError):
        get(handle.port, f"127.0.0.1:{handle.port}")
