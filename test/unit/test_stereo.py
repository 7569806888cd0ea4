"""Stereo matching on synthetic boxes, sub-pixel disparity on renders, triangulation, ground plane."""
import cv2
import numpy as np
import pytest

from safety_pipeline.core.detection import Boxes
from safety_pipeline.core.geometry import transform
from safety_pipeline.core.stereo import (GeometryError, StereoGeometry, StereoMatcher, centres, frame_from_optical,
                                         intersect_plane, match_boxes, mean_colours, refine_disparity, triangulate)
from safety_pipeline.core.stereo import _subpixel_shift
from safety_pipeline.sim.camera import BASE_TO_CAMERA, StereoCamera, optical_pose, vehicle_pose
from safety_pipeline.sim.renderer import StereoRenderer

CAMERA = StereoCamera(baseline=0.12)
GEOMETRY = StereoGeometry.from_P(CAMERA.P(), CAMERA.P(right=True))
FB = GEOMETRY.fx_baseline  # px m


def box(u, v, w=12.0, h=18.0):
    return [u - w / 2, v - h / 2, u + w / 2, v + h / 2]


def right_of(b, depth):
    d = FB / depth
    return [b[0] - d, b[1], b[2] - d, b[3]]


def match(left, right, **kw):
    return match_boxes(GEOMETRY, np.array(left).reshape(-1, 4), np.array(right).reshape(-1, 4),
                       kw.pop("row_tolerance", 3.0), kw.pop("min_range", 2.0), kw.pop("max_range", 40.0), **kw)


def as_set(pairs):
    return {tuple(p) for p in pairs.tolist()}


def test_geometry_from_camera_info_P():
    assert FB == pytest.approx(CAMERA.fx * 0.12)
    assert GEOMETRY.depth(np.array([FB / 10.0]))[0] == pytest.approx(10.0)
    with pytest.raises(GeometryError, match="12 finite"):
        StereoGeometry.from_P(np.zeros(11), CAMERA.P(True))
    with pytest.raises(GeometryError, match="not a rectified projection"):
        StereoGeometry.from_P(np.zeros(12), CAMERA.P(True))
    bad = CAMERA.P(True).copy()
    bad[1, 2] += 5  # another principal row: not rectified
    with pytest.raises(GeometryError, match="cy"):
        StereoGeometry.from_P(CAMERA.P(), bad)


def test_empty_images():
    for left, right in (([], []), ([box(100, 100)], []), ([], [box(100, 100)])):
        pairs, lone_l, lone_r = match(left, right)
        assert len(pairs) == 0 and len(lone_l) == len(left) and len(lone_r) == len(right)


def test_one_to_one_with_unequal_counts_and_occlusion():
    left = [box(100, 100), box(300, 200), box(500, 300), box(320, 400)]
    right = [right_of(left[2], 10.0), right_of(left[0], 10.0), right_of(left[3], 8.0)]  # left[1] occluded on the right
    pairs, lone_l, lone_r = match(left, right)
    assert as_set(pairs) == {(2, 0), (0, 1), (3, 2)}
    assert lone_l.tolist() == [1] and lone_r.tolist() == []
    # more on the right than on the left: the extra one stays unmatched (never truncated to the left count)
    pairs, lone_l, lone_r = match(left[:1], right)
    assert as_set(pairs) == {(0, 1)} and lone_r.tolist() == [0, 2]


def test_crossing_people_on_one_row_resolved_by_size_and_colour():
    """Two people a few pixels apart on the same row: either right box satisfies the epipolar and
    disparity constraints for either left box; the globally cheapest assignment uses size and colour."""
    a, b = box(200, 150, 10, 16), box(206, 151, 16, 24)
    ra, rb = right_of(a, 6.0), right_of(b, 6.0)
    colours_l, colours_r = np.array([[200, 0, 0], [0, 200, 0]]), np.array([[0, 200, 0], [200, 0, 0]])
    pairs, _, _ = match([a, b], [rb, ra], colours_left=colours_l, colours_right=colours_r)
    assert as_set(pairs) == {(0, 1), (1, 0)}
    # a greedy nearest-centre choice would take the wrong one for `a` here; the assignment does not
    rb_near = [rb[0] - 1.5, rb[1], rb[2] - 1.5, rb[3]]
    pairs, _, _ = match([a, b], [rb_near, ra], colours_left=colours_l, colours_right=colours_r)
    assert as_set(pairs) == {(0, 1), (1, 0)}


def test_epipolar_and_disparity_range_reject():
    left = [box(300, 200)]
    off_row = [np.add(right_of(left[0], 10.0), [0, 5, 0, 5])]
    assert len(match(left, off_row)[0]) == 0
    assert len(match(left, off_row, row_tolerance=6.0)[0]) == 1
    too_near = [right_of(left[0], 0.5)]            # disparity of 0.5 m, below min_range
    negative = [np.add(left[0], [8, 0, 8, 0])]       # right box to the right: behind the camera
    assert len(match(left, too_near)[0]) == 0 and len(match(left, negative)[0]) == 0


def test_triangulation_of_exact_projections():
    rng = np.random.default_rng(3)
    points = np.column_stack([rng.uniform(-8, 8, 50), rng.uniform(-6, 6, 50), rng.uniform(3, 35, 50)])
    def project(P):
        h = np.column_stack([points, np.ones(len(points))]) @ P.T
        return h[:, :2] / h[:, 2:]
    estimate = triangulate(GEOMETRY, project(GEOMETRY.P_left), project(GEOMETRY.P_right))
    np.testing.assert_allclose(estimate, points, atol=1e-6 * 35)


def test_ground_plane_intersection():
    T = optical_pose(vehicle_pose(2.0, -1.0, 10.0, 0.4), (0.0, 0.0, 0.0))
    target = np.array([3.0, 1.5, 0.85])  # a person's mid-height in map
    local = np.linalg.solve(T, np.append(target, 1.0))[:3]
    pixel = (CAMERA.K @ local)[:2] / local[2]
    p = intersect_plane(GEOMETRY.P_left, [pixel], T, 0.85)[0]
    np.testing.assert_allclose(p, local, atol=1e-9)
    low = T.copy()
    low[2, 3] = 0.5  # a camera below the plane, looking down, never meets it
    assert np.all(np.isnan(intersect_plane(GEOMETRY.P_left, [pixel], low, 0.85)))


def _scene(seed=5, depth_m=10.0):
    renderer = StereoRenderer(CAMERA, seed)
    T = optical_pose(vehicle_pose(0.0, 0.0, depth_m, 0.0), (0.0, 0.0, 0.0))
    positions = np.array([[2.0, 1.0], [-1.5, 2.5], [0.5, -3.0]])
    left, right = renderer.render(T, positions, np.array([0.3, 1.2, -2.0]), np.array([7, 8, 9]))
    return T, positions, left, right


def test_subpixel_disparity_and_stereo_points_on_a_render():
    """Rendered people at 10 m: the correlation-refined disparity puts each person within 0.3 m."""
    T, positions, left_image, right_image = _scene()
    R_cw = T[:3, :3].T
    truth = np.column_stack([positions, np.full(3, 0.85)])
    local = (truth - T[:3, 3]) @ R_cw.T
    pl = (CAMERA.K @ local.T).T
    uv = pl[:, :2] / pl[:, 2:]
    boxes = Boxes(np.array([box(u, v, 14, 14) for u, v in uv], np.float32), np.full(3, 0.9, np.float32), np.zeros(3, int))
    right = Boxes(np.array([right_of(b, 10.0) for b in boxes.xyxy], np.float32), boxes.scores, boxes.classes)
    matcher = StereoMatcher(min_range=2.0, max_range=40.0)
    pairs, lone_l, lone_r, disparities = matcher.match(GEOMETRY, left_image, right_image, boxes, right)
    assert as_set(pairs) == {(0, 0), (1, 1), (2, 2)}
    truth_disparity = FB / local[pairs[:, 0], 2]
    assert np.max(np.abs(disparities - truth_disparity)) < 0.35  # the box-centre guess was 10 m (0.3-0.4 px off)
    result = matcher.points(GEOMETRY, boxes, right, pairs, lone_l, lone_r, disparities)
    world = result.points @ T[:3, :3].T + T[:3, 3]
    assert result.matched == 3 and result.fallback == 0
    assert np.max(np.linalg.norm(world[:, :2] - positions[pairs[:, 0]], axis=1)) < 0.3
    np.testing.assert_allclose(result.confidence, 0.9)


def test_unmeasurable_disparity_is_nan():
    _, _, left_image, right_image = _scene()
    gray_l, gray_r = left_image[..., 1], right_image[..., 1]
    d, score = refine_disparity(GEOMETRY, gray_l, gray_r, np.array([0.0, 10.0, 8.0, 30.0]), 3.0, 2.0)
    assert np.isnan(d) and score == 0.0  # the search window leaves the image
    flat = np.full_like(gray_l, 90)
    assert np.isnan(refine_disparity(GEOMETRY, flat, flat, np.array([300.0, 200.0, 312.0, 218.0]), 3.0, 2.0)[0])
    noise = np.random.default_rng(0).integers(0, 255, gray_l.shape, dtype=np.uint8)
    d, score = refine_disparity(GEOMETRY, gray_l, noise, np.array([300.0, 200.0, 312.0, 218.0]), 3.0, 2.0)
    assert np.isnan(d) and score < 0.5  # no counterpart on the right: nothing correlates


def test_ground_fallback_for_lone_and_implausible_detections():
    T = optical_pose(vehicle_pose(0.0, 0.0, 10.0, 0.0), (0.0, 0.0, 0.0))
    left = Boxes(np.array([box(200, 150), box(400, 300)], np.float32), np.array([0.8, 0.7], np.float32), np.zeros(2, int))
    right = Boxes(np.array([right_of(left.xyxy[0], 9.0), box(100, 100)], np.float32), np.array([0.6, 0.9], np.float32),
                  np.zeros(2, int))
    matcher = StereoMatcher(min_range=2.0, max_range=40.0, fallback_height=0.85)
    pairs = np.array([[0, 0]])
    # an implausible refined disparity (depth 100 m) or none measured sends left[0] to the fallback too
    for disparity in (FB / 100.0, np.nan):
        result = matcher.points(GEOMETRY, left, right, pairs, np.array([1]), np.array([1]), np.array([disparity]), T)
        assert result.matched == 0 and result.fallback == 3
    world = result.points @ T[:3, :3].T + T[:3, 3]
    np.testing.assert_allclose(world[:, 2], 0.85, atol=1e-9)
    assert sorted(result.left_index.tolist()) == [-1, 0, 1]
    # without a pose (no tf) or with the fallback off, they are left out
    assert len(matcher.points(GEOMETRY, left, right, pairs, np.array([1]), np.array([1]), np.array([FB / 100.0])).points) == 0
    plausible = matcher.points(GEOMETRY, left, right, pairs, np.array([1]), np.array([1]), np.array([FB / 9.0]), T)
    assert plausible.matched == 1 and plausible.fallback == 2
    assert plausible.points[0, 2] == pytest.approx(9.0)
    np.testing.assert_allclose(centres(left.xyxy[:1]), [[200, 150]])


def test_a_triangulated_point_off_the_ground_heights_is_implausible():
    # camera 10 m up looking down: depth 9 m is 1 m above the ground; depth 5 m would put a person
    # 5 m up in the air (a wrong disparity): the ground fallback takes that detection instead
    T = optical_pose(vehicle_pose(0.0, 0.0, 10.0, 0.0), (0.0, 0.0, 0.0))
    left = Boxes(np.array([box(320, 240)], np.float32), np.array([0.8], np.float32), np.zeros(1, int))
    right = Boxes(np.array([right_of(left.xyxy[0], 9.0)], np.float32), np.array([0.8], np.float32), np.zeros(1, int))
    matcher = StereoMatcher(min_range=2.0, max_range=40.0, fallback_height=0.85, point_heights=(-1.0, 3.0))
    none = np.zeros(0, int)
    on_ground = matcher.points(GEOMETRY, left, right, np.array([[0, 0]]), none, none, np.array([FB / 9.0]), T)
    assert on_ground.matched == 1 and on_ground.fallback == 0
    in_the_air = matcher.points(GEOMETRY, left, right, np.array([[0, 0]]), none, none, np.array([FB / 5.0]), T)
    assert in_the_air.matched == 0 and in_the_air.fallback == 1
    assert (in_the_air.points @ T[:3, :3].T + T[:3, 3])[0, 2] == pytest.approx(0.85)
    # without a pose there is no height to check: the point stays
    assert matcher.points(GEOMETRY, left, right, np.array([[0, 0]]), none, none, np.array([FB / 5.0])).matched == 1


def test_subpixel_disparity_of_a_known_fractional_shift():
    """A smooth colour texture shifted by a known fraction of a pixel, the guess off by up to half a
    pixel: the refined disparity is within a few hundredths of a pixel."""
    rng = np.random.default_rng(1)
    texture = cv2.GaussianBlur(rng.uniform(0, 255, (120, 200, 3)).astype(np.float32), (0, 0), 2.0)
    texture = cv2.normalize(texture, None, 0, 255, cv2.NORM_MINMAX)
    for true_shift in (2.37, 3.5, 4.81):
        moved = cv2.warpAffine(texture, np.float32([[1, 0, -true_shift], [0, 1, 0]]), (200, 120),
                               flags=cv2.INTER_CUBIC, borderMode=cv2.BORDER_REFLECT)
        left, right = texture.astype(np.uint8), moved.astype(np.uint8)
        d, score = refine_disparity(GEOMETRY, left, right, np.array([90.0, 50.0, 106.0, 70.0]), round(true_shift), 2.0)
        assert score > 0.9
        assert d == pytest.approx(true_shift, abs=0.05)


def _first_order_condition(left, right, window, shift):
    """<gradient, residual> of the zero-mean colour patches at ``shift``, the right image sampled by
    cv2.remap (bilinear), and the gradient's energy: the Lucas-Kanade condition, computed directly."""
    x0, y0, x1, y1 = window
    patch = left[y0:y1, x0:x1].astype(np.float32)
    patch -= patch.mean(axis=(0, 1))
    source = right.astype(np.float32)
    gradient = cv2.Sobel(source, cv2.CV_32F, 1, 0, ksize=1, scale=0.5)
    ys, xs = np.mgrid[y0:y1, x0:x1].astype(np.float32)
    map_x = (xs - np.float32(shift)).astype(np.float32)
    moved = cv2.remap(source, map_x, ys, cv2.INTER_LINEAR)
    slope = cv2.remap(gradient, map_x, ys, cv2.INTER_LINEAR)
    residual = patch - (moved - moved.mean(axis=(0, 1)))
    return float((slope * residual).sum()), float((slope * slope).sum())


def test_the_closed_form_shift_meets_the_lucas_kanade_condition():
    """The refined shift is where the residual is orthogonal to the sampled gradient, and that
    condition changes sign across it (a root, not a flat spot)."""
    rng = np.random.default_rng(4)
    texture = cv2.GaussianBlur(rng.uniform(0, 255, (80, 160, 3)).astype(np.float32), (0, 0), 1.5)
    for true_shift, guess in ((3.3, 3.1), (5.72, 5.5), (2.05, 2.4)):
        moved = cv2.warpAffine(texture, np.float32([[1, 0, -true_shift], [0, 1, 0]]), (160, 80),
                               flags=cv2.INTER_CUBIC, borderMode=cv2.BORDER_REFLECT)
        window = (60, 20, 84, 50)
        shift = _subpixel_shift(texture.astype(np.uint8), moved.astype(np.uint8), window, guess)
        assert shift == pytest.approx(true_shift, abs=0.05)
        condition, energy = _first_order_condition(texture.astype(np.uint8), moved.astype(np.uint8), window, shift)
        assert abs(condition) < 1e-3 * energy
        before = _first_order_condition(texture.astype(np.uint8), moved.astype(np.uint8), window, shift - 0.05)[0]
        after = _first_order_condition(texture.astype(np.uint8), moved.astype(np.uint8), window, shift + 0.05)[0]
        assert before * after < 0


def test_mean_colours_of_the_inner_half_of_each_box():
    image = np.zeros((40, 60, 3), np.uint8)
    image[10:30, 20:40] = (10, 20, 30)
    boxes = np.array([[10.0, 0.0, 50.0, 40.0], [20.0, 10.0, 40.0, 30.0], [-30.0, -10.0, 2.0, 4.0]])
    colours = mean_colours(image, boxes)
    np.testing.assert_allclose(colours[0], (10, 20, 30))   # its inner half is the square
    np.testing.assert_allclose(colours[1], (10, 20, 30))
    np.testing.assert_allclose(colours[2], 0.0)            # cut by the border: the part inside
    np.testing.assert_allclose(mean_colours(image[..., 1], boxes[:2]), [[20.0], [20.0]])
    assert mean_colours(image, np.zeros((0, 4))).shape == (0, 3)


def test_a_person_unmatched_in_both_images_gets_one_fallback_point():
    T = optical_pose(vehicle_pose(0.0, 0.0, 10.0, 0.0), (0.0, 0.0, 0.0))
    left = Boxes(np.array([box(200, 150), box(203, 151)], np.float32), np.array([0.8, 0.5], np.float32), np.zeros(2, int))
    right = Boxes(np.array([right_of(left.xyxy[0], 9.0)], np.float32), np.array([0.9], np.float32), np.zeros(1, int))
    matcher = StereoMatcher(fallback_height=0.85)
    none = np.zeros((0, 2), np.int64)
    result = matcher.points(GEOMETRY, left, right, none, np.array([0, 1]), np.array([0]), np.zeros(0), T)
    assert result.fallback == 1 and result.left_index.tolist() == [0]  # the best left box; its twin and the right one dropped


def test_right_P03_of_either_sign_gives_the_same_geometry():
    """sensor_msgs/CameraInfo puts -fx * baseline in the right P[0,3]; some drivers write +fx * baseline."""
    flipped = CAMERA.P(True).copy()
    flipped[0, 3] = -flipped[0, 3]
    assert flipped[0, 3] > 0
    geometry = StereoGeometry.from_P(CAMERA.P(), flipped)
    assert geometry.fx_baseline == pytest.approx(FB)
    np.testing.assert_allclose(geometry.P_right, GEOMETRY.P_right)
    point = np.array([[0.7, -0.4, 9.0]])
    pixels = [(np.column_stack([point, [1.0]]) @ P.T)[:, :2] / point[:, 2:]
              for P in (GEOMETRY.P_left, GEOMETRY.P_right)]
    np.testing.assert_allclose(triangulate(geometry, *pixels), point, atol=1e-9)
    # a left camera with its own Tx: the baseline is the difference
    shifted = [CAMERA.P().copy(), CAMERA.P(True).copy()]
    for P in shifted:
        P[0, 3] += 30.0
    assert StereoGeometry.from_P(*shifted).fx_baseline == pytest.approx(FB)


def test_zero_right_P03_names_P03_and_gazebo_hackbaseline():
    with pytest.raises(GeometryError, match=r"right P\[0,3\] is 0.0 \(left 0.0\): no stereo baseline.*"
                                            r"<hackBaseline>BASELINE_M</hackBaseline>"):
        StereoGeometry.from_P(CAMERA.P(), CAMERA.P())


def test_body_convention_turns_optical_axes_into_x_forward_y_left_z_up():
    T = frame_from_optical("body")
    np.testing.assert_array_equal(frame_from_optical("optical"), np.eye(4))
    # optical z (forward) -> body x, optical x (right) -> body -y, optical y (down) -> body -z
    R = T[:3, :3]
    np.testing.assert_array_equal(R @ [0, 0, 1], [1, 0, 0])
    np.testing.assert_array_equal(R @ [1, 0, 0], [0, -1, 0])
    np.testing.assert_array_equal(R @ [0, 1, 0], [0, 0, -1])
    assert np.linalg.det(R) == pytest.approx(1.0)
    # the simulator's camera: base_link -> stereo_cam (body, the authors' q = (0, 0.707, 0, 0.707)) -> optical
    T_base_body = transform((0.1, 0.0, -0.05), BASE_TO_CAMERA)
    T_base_optical = optical_pose(np.eye(4), (0.1, 0.0, -0.05))
    np.testing.assert_allclose(T_base_body @ T, T_base_optical, atol=1e-12)
    with pytest.raises(ValueError, match="not one of optical, body"):
        frame_from_optical("ned")


def test_ground_fallback_through_a_body_frame_lands_on_the_ground():
    """The pose of the images' body frame in the ground frame, times frame_from_optical("body"), is the
    optical pose: fallback points land on the plane and map back the same in either convention."""
    T_map_base = vehicle_pose(1.0, 2.0, 10.0, 0.3)
    T_map_body = T_map_base @ transform((0.0, 0.0, 0.0), BASE_TO_CAMERA)
    T_map_optical = optical_pose(T_map_base, (0.0, 0.0, 0.0))
    left = Boxes(np.array([box(200, 150), box(400, 300)], np.float32), np.array([0.8, 0.7], np.float32),
                 np.zeros(2, int))
    matcher = StereoMatcher(min_range=2.0, max_range=40.0, fallback_height=0.85)
    none = np.zeros(0, np.int64)
    results = [matcher.points(GEOMETRY, left, Boxes.empty(), np.zeros((0, 2), np.int64), np.arange(2), none,
                              np.zeros(0), T) for T in (T_map_optical, T_map_body @ frame_from_optical("body"))]
    np.testing.assert_allclose(results[0].points, results[1].points, atol=1e-9)
    assert results[0].fallback == 2
    body = results[1].points @ frame_from_optical("body")[:3, :3].T  # what the node publishes in the body frame
    world = body @ T_map_body[:3, :3].T + T_map_body[:3, 3]
    np.testing.assert_allclose(world[:, 2], 0.85, atol=1e-9)
    assert np.all(body[:, 0] > 5.0)  # ahead of the camera: body x along the view
