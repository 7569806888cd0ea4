"""Stereo renderer geometry: frames, projection matrices, true disparity, triangulation."""
import cv2
import numpy as np
import pytest

from safety_pipeline.core.geometry import transform
from safety_pipeline.sim.camera import StereoCamera, optical_pose, vehicle_pose
from safety_pipeline.sim.renderer import HAIR_CENTRE, MIN_HEIGHT, SKY, appearance
from safety_pipeline.sim.spec import PersonSpec, Scenario
from safety_pipeline.sim.world import World

MOUNT = (0.01, 0.025, -0.035)


def test_the_camera_looks_down_with_image_up_forward():
    T = optical_pose(np.eye(4), MOUNT)
    R = T[:3, :3]  # optical axes in base_link
    np.testing.assert_allclose(R[:, 2], [0, 0, -1], atol=1e-12)  # z: the view, down
    np.testing.assert_allclose(R[:, 0], [0, -1, 0], atol=1e-12)  # x: image right = vehicle right
    np.testing.assert_allclose(R[:, 1], [-1, 0, 0], atol=1e-12)  # y: image down = vehicle back
    np.testing.assert_allclose(T[:3, 3], MOUNT)


def test_projection_matrices_follow_camera_info_conventions():
    camera = StereoCamera(640, 480, 1.65, 0.08)
    assert camera.fx == pytest.approx(320 / np.tan(0.825))
    np.testing.assert_allclose(camera.P()[:, :3], camera.K)
    assert camera.P()[0, 3] == 0.0
    assert camera.P(right=True)[0, 3] == pytest.approx(-camera.fx * 0.08)
    np.testing.assert_allclose(camera.K[:2, 2], [319.5, 239.5])


def hair_centroid(image, colour, near):
    """Centroid of the pixels of exactly ``colour`` within 30 px of ``near``."""
    mask = np.all(image == colour, axis=2)
    v, u = np.nonzero(mask)
    close = np.hypot(u - near[0], v - near[1]) < 30
    assert close.sum() > 20, "the hair of the person is not where it should be"
    return np.array([u[close].mean(), v[close].mean()])


def test_a_known_point_lands_on_its_pixel_in_both_images_and_triangulates_back():
    camera = StereoCamera(640, 480, 1.65, 0.3)
    scenario = Scenario(source=None, people=[PersonSpec("p", (2.0, 1.3), yaw=0.4)], ground_seed=5)
    world = World(scenario, camera, MOUNT)
    base = vehicle_pose(1.0, 0.5, 5.0, 0.7)
    left, right = world.render(base)
    scale, _skin, hair, _shirt, _trousers = appearance(5, 0)
    point = np.array([2.0, 1.3, HAIR_CENTRE * scale, 1.0])  # the centre of the hair cap
    in_left = np.linalg.inv(optical_pose(base, MOUNT)) @ point
    expected = [camera.P(right) @ in_left for right in (False, True)]
    expected = [p[:2] / p[2] for p in expected]
    assert expected[0][0] - expected[1][0] == pytest.approx(camera.fx * 0.3 / in_left[2])  # true disparity
    found = [hair_centroid(image, hair, e) for image, e in zip((left, right), expected)]
    for f, e in zip(found, expected):
        np.testing.assert_allclose(f, e, atol=0.3)
    X = cv2.triangulatePoints(camera.P(), camera.P(right=True), found[0].reshape(2, 1), found[1].reshape(2, 1))
    X = optical_pose(base, MOUNT) @ (X[:, 0] / X[3, 0])
    assert np.linalg.norm(X[:3] - point[:3]) < 0.05


def test_the_ground_has_the_disparity_of_its_depth():
    camera = StereoCamera(640, 480, 1.65, 0.2)
    world = World(Scenario(source=None, people=[], ground_seed=3), camera, (0.0, 0.0, 0.0))
    left, right = (np.float32(cv2.cvtColor(i, cv2.COLOR_BGR2GRAY)) for i in world.render(vehicle_pose(3.0, -2.0, 4.0, 0.0)))
    u, v = np.meshgrid(np.arange(640, dtype=np.float32), np.arange(480, dtype=np.float32))

    def mismatch(d):  # left(u) against right(u - d): the right image shifted by a disparity d
        return np.mean((cv2.remap(right, u - np.float32(d), v, cv2.INTER_LINEAR) - left)[:, 40:-40] ** 2)

    candidates = np.arange(13.0, 16.5, 0.02)
    best = candidates[np.argmin([mismatch(d) for d in candidates])]
    assert best == pytest.approx(camera.fx * 0.2 / 4.0, abs=0.05)  # fx * baseline / depth, flat ground 4 m below
    assert mismatch(best) < 0.2 * mismatch(best + 1.0)


def test_renders_are_textured_and_change_with_the_pose():
    world = World(Scenario(source=None, people=[], ground_seed=1), StereoCamera(), MOUNT)
    first, _ = world.render(vehicle_pose(0.0, 0.0, 10.0, 0.0))
    moved, _ = world.render(vehicle_pose(3.0, 0.0, 10.0, 0.0))
    assert first.shape == (480, 640, 3) and first.dtype == np.uint8
    assert first.std() > 10  # texture for stereo matching, not a flat colour
    assert np.abs(first.astype(int) - moved).mean() > 10


def test_views_that_see_the_horizon_show_sky_above_it():
    world = World(Scenario(source=None, people=[PersonSpec("p", (0.0, 0.0))]), StereoCamera(), MOUNT)
    tilted = vehicle_pose(0.0, 0.0, 10.0, 0.0) @ transform((0, 0, 0), (0.0, np.sin(-0.6), 0.0, np.cos(-0.6)))
    left, _ = world.render(tilted)
    assert np.all(left[0] == SKY) and not np.any(np.all(left[-1] == SKY, axis=1))  # sky above, ground below


def test_a_landed_vehicle_sees_the_ground_from_just_above_it():
    world = World(Scenario(source=None, people=[], ground_seed=2), StereoCamera(), MOUNT)
    landed, _ = world.render(vehicle_pose(5.0, 5.0, 0.0, 0.0))  # the camera would be 3.5 cm under the ground
    lowest, _ = world.render(vehicle_pose(5.0, 5.0, MIN_HEIGHT + 0.08 - MOUNT[2], 0.0))
    np.testing.assert_array_equal(landed, lowest)
    assert not np.any(np.all(landed == SKY, axis=2))


def test_people_differ_in_clothing_and_height():
    looks = [appearance(0, i) for i in range(20)]
    assert len({look[3] for look in looks}) >= 5
    assert all(0.92 <= look[0] <= 1.08 for look in looks)
    assert appearance(0, 3) == appearance(0, 3) != appearance(1, 3)


def test_people_cast_their_shadow_away_from_the_sun():
    camera = StereoCamera()
    base = vehicle_pose(0.0, 0.0, 10.0, 0.0)
    ground, _ = World(Scenario(source=None, people=[], ground_seed=4), camera, MOUNT).render(base)
    person, _ = World(Scenario(source=None, people=[PersonSpec("p", (0.0, 0.0))], ground_seed=4),
                      camera, MOUNT).render(base)
    v, u = np.nonzero(np.all(ground.astype(int) - person == 45, axis=2))  # shaded, not covered
    assert len(v) > 50
    feet = camera.P() @ np.linalg.inv(optical_pose(base, MOUNT)) @ [0.0, 0.0, 0.0, 1.0]
    feet = feet[:2] / feet[2]
    # The sun shines along (-0.5, 0.1, -0.9): the shadow falls to -x (image down) and a little +y (image left).
    assert v.mean() > feet[1] + 10 and u.mean() < feet[0]
