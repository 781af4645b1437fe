"""The arm in the 3-D scene: placement and transforms (server/scene/_arm_geometry.py), and
a real viser server showing an arm session: posts, links, joints, and the walk of a plan
(server/scene/_arm_display.py) driven over viser's websocket."""

from __future__ import annotations

import doctest
import itertools
import math

import neurofield.server.scene._arm_geometry as geometry
import neurofield.server.scene._arm_torus as torus
import numpy as np
from neurofield.core.cspace import PlanarArm
from neurofield.server import arms
from neurofield.server.scene._arm_geometry import ArmFrame, ArmWalk, link_pose, rotate
from neurofield.server.sessions import arm_state
from neurofield.server.settings import Settings

from tests.scenesupport import running_scene, wait_until

CIRCLES = ((0.0, 1.35, 0.28), (1.25, -0.75, 0.22), (-1.2, 0.3, 0.25))


def test_the_docstring_examples_hold():
    for module in (geometry, torus):
        result = doctest.testmod(module)
        assert result.attempted > 0 and result.failed == 0


def test_a_link_cylinder_runs_from_joint_to_joint():
    rng = np.random.default_rng(0)
    for _ in range(20):
        a = np.r_[rng.uniform(-5, 5, 2), 1.5]
        b = np.r_[rng.uniform(-5, 5, 2), 1.5]
        position, wxyz, length = link_pose(a, b)
        axis = rotate(wxyz, (0.0, 0.0, 1.0))
        np.testing.assert_allclose(np.asarray(position) + axis * length / 2, b, atol=1e-12)
        np.testing.assert_allclose(np.asarray(position) - axis * length / 2, a, atol=1e-12)
        assert math.isclose(np.linalg.norm(wxyz), 1.0)


def test_the_table_stands_east_of_the_c_space_field():
    frame = ArmFrame.beside(90, 90, reach=1.8)
    assert frame.side == 90 and frame.centre == (90 + 9 + 45, 45)
    x, y, z = frame.xyz((1.8, 0.0))
    assert math.isclose(x - frame.centre[0], 0.42 * 90) and y == 45 and z == frame.arm_z
    assert frame.arm_z == frame.post_height / 2


def test_the_walk_moves_linearly_between_poses():
    walk = ArmWalk([[0.0, 0.0], [0.5, -0.5], [0.5, -1.0]])
    np.testing.assert_allclose(walk.advance(0.25, speed=2.0), [0.25, -0.25])
    np.testing.assert_allclose(walk.advance(0.5, speed=2.0), [0.5, -0.75])
    assert not walk.done
    np.testing.assert_allclose(walk.advance(9.0, speed=2.0), [0.5, -1.0])
    assert walk.done


def hits(links, q, circles) -> bool:
    """Independent check: dense samples along each link against every circle."""
    pts = PlanarArm(links).points(q)
    t = np.linspace(0, 1, 300)[:, None]
    for a, b in itertools.pairwise(pts):
        along = a + t * (b - a)
        if any(np.hypot(*(along - (x, y)).T).min() < r for x, y, r in circles):
            return True
    return False


def test_an_arm_session_shows_posts_links_joints_and_walks_its_plan(tmp_path):
    settings = Settings(data_dir=tmp_path)
    spec = arms.ArmSpec(links=(1.0, 0.8), resolution=60, circles=CIRCLES)
    start, goal = (1.0, -1.0), (4.9, 1.2)
    with running_scene() as (manager, _, connect):
        session = manager.create_arm(arm_state(spec, start, goal, settings))
        client, view = connect(session.id)
        frame = ArmFrame.beside(60, 60, reach=1.8)
        arm = PlanarArm([1.0, 0.8])

        def position(name):
            node = client.node(f"/neurofield/arm/{name}")
            return None if node is None or "position" not in node else node["position"]

        def at(pose):
            want = [frame.xyz(p) for p in arm.points(pose)]
            got = [position(f"joint{j}") for j in range(3)]
            pairs = zip(got, want, strict=True)
            return all(g is not None and np.allclose(g, w, atol=1e-4) for g, w in pairs)

        wait_until(lambda: at(start), what="the arm at its start pose")
        for k, (x, y, r) in enumerate(CIRCLES):
            post = client.node(f"/neurofield/arm/post{k}")
            assert math.isclose(post["props"]["radius"], r * frame.scale, rel_tol=1e-6)
            assert np.allclose(post["position"], frame.xyz((x, y), z=frame.post_height / 2))
        assert client.node("/neurofield/arm/link0")["props"]["height"] == frame.scale * 1.0

        cloud = client.node("/neurofield/arm/torus/cells")["props"]
        assert np.asarray(cloud["points"]).size == 60 * 60 * 3  # one point per cell
        before = np.array(cloud["colors"]).copy()
        session.run()  # the wave reaches the start: the LTA colours the torus
        client.wait_for(
            lambda c: (
                not np.array_equal(c.node("/neurofield/arm/torus/cells")["props"]["colors"], before)
            ),
            what="the torus coloured by the LTA",
        )

        client.set_gui("walk speed [cells/s]", 30.0)
        plan = session.plan()
        assert plan.reached
        seen = []

        def walked():
            tip = position("joint2")
            elbow = position("joint1")
            if tip is not None and elbow is not None:
                seen.append((elbow, tip))
            return view.arm.walk is not None and view.arm.walk.done and at(view.arm.walk.angles[-1])

        wait_until(walked, timeout=20, what="the arm walked to the goal", poll=0.02)
        end = view.arm.walk.angles[-1]
        np.testing.assert_allclose(np.mod(end, 2 * math.pi), np.mod(goal, 2 * math.pi))
        t = view.arm.torus  # the robot's point on the torus is at the goal pose
        want = torus.torus_points(goal[0], goal[1], t.major, t.minor) + np.array(t.centre)
        wait_until(lambda: np.allclose(position("torus/pose"), want, atol=1e-3), what="marker")
        assert len({tip for _, tip in seen}) > 5  # it moved through many poses
        # a view opened later shows the plan walked: the arm at its end
        late, _ = connect(session.id)
        want = [frame.xyz(p) for p in arm.points(end)]
        late.wait_for(
            lambda c: all(
                c.node(f"/neurofield/arm/joint{j}") is not None
                # the node comes before its position (separate messages)
                and c.node(f"/neurofield/arm/joint{j}").get("position") is not None
                and np.allclose(c.node(f"/neurofield/arm/joint{j}")["position"], w, atol=1e-4)
                for j, w in enumerate(want)
            ),
            what="the late view's arm at the end of the walk",
        )
        for elbow, tip in seen:  # every pose shown, read back from the joints, is free
            e = (np.asarray(elbow[:2]) - frame.centre) / frame.scale
            t = (np.asarray(tip[:2]) - frame.centre) / frame.scale
            q0 = math.atan2(e[1], e[0])
            q1 = math.atan2(t[1] - e[1], t[0] - e[0]) - q0
            assert not hits([1.0, 0.8], [q0, q1], CIRCLES), (elbow, tip)
