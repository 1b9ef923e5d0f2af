"""Collision queries on a known scene: the 3-DOF arm stretched along x beside a sphere and
through a box; the scenario's own world."""

import math

import numpy as np
import pytest

import manikin

R = 0.02  # the arm's capsule radius


@pytest.fixture
def world():
    arm = manikin.make_arm3dof(0.4, 0.3, R)
    scene = manikin.Scene()
    scene.add_sphere("ball", [0.35, 0.3, 0.0], 0.1)
    scene.add_box("wall", [0.0, -0.5, 0.0], [1.0, 0.1, 1.0])
    return manikin.World(arm, scene, resolution=0.002)


def test_in_collision_and_min_distance(world):
    assert world.scene.obstacle_names() == ["ball", "wall"]
    q = np.zeros(3)  # stretched along +x
    assert not world.in_collision(q)
    # The ball's centre is 0.3 m off the upper arm's axis: 0.3 - 0.1 - R of clearance.
    assert world.min_distance(q) == pytest.approx(0.3 - 0.1 - R, abs=1e-6)
    toward_ball = np.array([math.atan2(0.3, 0.35), 0.0, 0.0])
    assert world.in_collision(toward_ball)
    assert world.min_distance(toward_ball) == 0.0
    parts = world.colliding_parts(toward_ball)
    assert ("upper_arm", "ball", False) in parts or ("forearm", "ball", False) in parts
    into_wall = np.array([-math.pi / 2, 0.0, 0.0])  # along -y: into the wall 0.45 m away
    assert world.in_collision(into_wall)
    assert [p[1] for p in world.colliding_parts(into_wall)] == ["wall"] * len(world.colliding_parts(into_wall))


def test_motions_and_paths(world):
    up = np.array([0.0, math.pi / 2, 0.0])
    assert world.motion_is_free(np.zeros(3), up)
    assert world.path_is_free(np.array([np.zeros(3), up, [0.5, math.pi / 2, 0.3]]))
    # Swinging about the vertical from +x to +y passes through the ball.
    assert not world.motion_is_free(np.zeros(3), np.array([math.pi / 2, 0, 0]))
    assert not world.path_is_free([[0, 0, 0], [math.pi / 2, 0, 0]])
    with pytest.raises(ValueError, match="m x 3"):
        world.path_is_free(np.zeros((2, 4)))


def test_scene_checks():
    scene = manikin.Scene()
    scene.add_box("a", [0, 0, 0], [1, 1, 1])
    with pytest.raises(ValueError, match="already has"):
        scene.add_box("a", [1, 0, 0], [1, 1, 1])
    with pytest.raises(ValueError, match="positive"):
        scene.add_sphere("s", [0, 0, 0], -1.0)
    assert scene.obstacles[0].contains([0.2, 0.2, 0.2]) and not scene.obstacles[0].contains([0.6, 0, 0])
    scene.add_mesh("tri", [[0, 0, 2], [1, 0, 2], [0, 1, 2]], [[0, 1, 2]])
    assert scene.obstacles[1].kind == "mesh" and scene.obstacles[1].num_triangles == 1
    with pytest.raises(ValueError, match="names vertex"):
        scene.add_mesh("bad", [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 5]])


def test_the_scenarios_world(example):
    s = manikin.load_scenario(example("maintenance/housing-male-p50.yaml"))
    w = manikin.make_world(s)
    assert w.self_collision and w.resolution == pytest.approx(0.005)
    assert set(s.obstacle_names()) == set(w.scene.obstacle_names())
    assert "bracket" in s.obstacle_names()
    assert not w.in_collision(s.start)
    assert w.min_distance(s.start) > 0.0
    # The right arm raised forward and 20 deg down from the shoulder (1.44 m) meets the front wall.
    q = s.start.copy()
    q[s.robot.model.dof_index("r_shoulder_flexion")] = math.radians(70)
    q[s.robot.model.dof_index("r_elbow_flexion")] = 0.0
    assert w.in_collision(q)
    assert any(other.startswith("front") for _, other, _ in w.colliding_parts(q))
