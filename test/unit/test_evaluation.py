"""core/evaluation.py: IoU, alignment, the people raster, valid landing points, distances and the
success rule on hand-made grids; the recorded IoU and valid points of the shared bags recomputed;
the mission bookkeeping (descent, touchdown, summary); hostile grid headers refused; Gazebo
model states; the published ground-truth grid read back as the authors'."""
import json
import math

import numpy as np
import pytest

from safety_pipeline.conversions import GridMeta
from safety_pipeline.core import evaluation
from safety_pipeline.core.evaluation import IN_AIR, LANDING, ON_GROUND, MissionEvaluator
from safety_pipeline.core.landing import OUTPUT_PREDICTED, safety_element
from safety_pipeline.tools import bags

ACTIVE = 106   # -150 wrapped into int8, the authors' active target


# ------------------------------------------------------------------ IoU and alignment
def test_iou_is_intersection_over_union():
    a = np.zeros((4, 5), bool)
    b = np.zeros((4, 5), bool)
    a[0:2, 0:2] = True            # 4 cells
    b[1:3, 1:3] = True            # 4 cells, 1 shared
    assert evaluation.iou(a, b) == pytest.approx(1 / 7)
    assert evaluation.iou(a, a) == 1.0
    assert evaluation.iou(a, ~a) == 0.0
    assert evaluation.iou(np.zeros((3, 3)), np.zeros((3, 3))) is None
    with pytest.raises(ValueError, match="different shapes"):
        evaluation.iou(a, b.T)


def test_occupied_and_candidates_follow_the_authors_convention():
    grid = np.array([[100, -120, ACTIVE, 0, -1, 50, -128, -7]], np.int8)
    assert evaluation.occupied(grid).tolist() == [[True, False, False, False, False, False, False, False]]
    assert evaluation.candidates(grid).tolist() == [[False, True, True, False, False, False, False, False]]
    assert evaluation.ground_truth_occupied(grid).tolist() == [[True, False, False, False, False, False, True, False]]


def test_aligned_places_the_ground_truth_by_the_origins():
    gt_meta = GridMeta(1.0, -5.0, -3.0)
    gt = np.zeros((10, 10), bool)
    gt[gt_meta.world_to_cell(1.5, 2.5)] = True       # the cell of map point (1.5, 2.5)
    gt[0, 0] = True                                   # map (-4.5, -2.5): outside the target grid
    meta = GridMeta(1.0, 0.0, 0.0)
    out = evaluation.aligned(gt, gt_meta, meta, (4, 6))
    assert out.shape == (4, 6)
    assert np.argwhere(out).tolist() == [list(meta.world_to_cell(1.5, 2.5))] == [[2, 1]]
    # a target grid reaching beyond the ground truth: outside is free
    wide = evaluation.aligned(gt, gt_meta, GridMeta(1.0, 3.0, 5.0), (20, 20))
    assert not wide.any()
    far = evaluation.aligned(gt, gt_meta, GridMeta(1.0, 100.0, 100.0), (5, 5))
    assert far.shape == (5, 5) and not far.any()
    # origins that differ by a fraction of a cell are matched to the nearest cell
    near = evaluation.aligned(gt, gt_meta, GridMeta(1.0, 0.3, -0.4), (4, 6))
    assert np.argwhere(near).tolist() == [[2, 1]]
    with pytest.raises(ValueError, match="resolution"):
        evaluation.aligned(gt, gt_meta, GridMeta(0.5, 0.0, 0.0), (4, 6))


def test_aligned_at_a_finer_resolution_with_negative_origins():
    gt_meta = GridMeta(0.25, -2.0, -2.0)
    gt = np.zeros((16, 16), bool)
    gt[8:10, 4:6] = True                   # x in [-1, -0.5), y in [0, 0.5)
    meta = GridMeta(0.25, -1.5, -0.5)
    out = evaluation.aligned(gt, gt_meta, meta, (8, 8))
    x, y = meta.cell_centers(*np.nonzero(out))
    assert len(x) == 4 and np.all((x > -1.0) & (x < -0.5)) and np.all((y > 0.0) & (y < 0.5))


# ------------------------------------------------------------------ people raster
def brute_force_raster(people, meta, shape, radius, mode):
    """Every cell whose offset from a person's cell lies in the commander's safety element."""
    element = safety_element(radius, meta.resolution, mode)
    k = element.shape[0] // 2
    out = np.zeros(shape, bool)
    for px, py in people:
        pr, pc = meta.world_to_cell(px, py)
        for r in range(shape[0]):
            for c in range(shape[1]):
                dr, dc = r - pr, c - pc
                out[r, c] |= abs(dr) <= k and abs(dc) <= k and bool(element[dr + k, dc + k])
    return out


def test_raster_of_one_person_is_the_commanders_element_around_its_cell():
    meta = GridMeta(1.0, 0.0, 0.0)
    square = evaluation.people_raster([(3.5, 3.5)], meta, (8, 8), 2.0)            # kernel: 5x5
    assert np.argwhere(square).tolist() == [[r, c] for r in range(1, 6) for c in range(1, 6)]
    disc = evaluation.people_raster([(3.5, 3.5)], meta, (8, 8), 2.0, "clearance")  # 13 cells, dr^2 + dc^2 <= 4
    assert np.count_nonzero(disc) == 13 and disc[3, 1] and not disc[1, 1] and disc[2, 2]
    assert not evaluation.people_raster(np.zeros((0, 2)), meta, (6, 6), 2.0).any()
    with pytest.raises(ValueError, match="safety mode"):
        evaluation.people_raster([(3.5, 3.5)], meta, (8, 8), 2.0, "round")


@pytest.mark.parametrize("mode", ["kernel", "clearance"])
def test_raster_equals_brute_force_with_offset_origins_and_people_beyond_the_border(mode):
    rng = np.random.default_rng(3)
    for resolution, radius in ((1.0, 2.0), (0.25, 2.0), (0.5, 1.3), (5.0, 2.0)):
        meta = GridMeta(resolution, -7.3, 4.1)
        shape = (23, 17)
        extent = np.array([17, 23]) * resolution
        people = rng.uniform([-7.3 - 3, 4.1 - 3], [-7.3 + extent[0] + 3, 4.1 + extent[1] + 3], (30, 2))
        np.testing.assert_array_equal(evaluation.people_raster(people, meta, shape, radius, mode),
                                      brute_force_raster(people, meta, shape, radius, mode), err_msg=f"{resolution}")


def test_observed_iou_leaves_out_the_cells_the_map_has_not_observed():
    meta = GridMeta(1.0, 0.0, 0.0)
    grid = np.full((10, 10), -1, np.int8)
    grid[0:5, 0:5] = 0
    grid[1:4, 1:4] = 100                             # a person at cell (2, 2) seen exactly (kernel r = 1 m)
    result = evaluation.evaluate_grid(grid, meta, [(2.5, 2.5), (7.5, 7.5)], 1.0)   # the second never seen
    assert result.iou == pytest.approx(9 / 18)
    assert result.iou_observed == pytest.approx(1.0)
    grid[6, 6] = 100                                  # part of the unseen one's square, now claimed
    assert evaluation.evaluate_grid(grid, meta, [(2.5, 2.5), (7.5, 7.5)], 1.0).iou_observed == pytest.approx(10 / 10)
    assert evaluation.evaluate_grid(np.full((4, 4), -1, np.int8), meta, [(1.5, 1.5)], 1.0).iou_observed is None


def test_predicted_cells_are_no_map_cells_for_the_iou():
    """Eq. 5 measures the map: the commander's prediction overlay (99) is neither occupied nor a miss."""
    meta = GridMeta(1.0, 0.0, 0.0)
    grid = np.zeros((10, 10), np.int8)
    grid[1:4, 1:4] = 100                              # the person at (2.5, 2.5), kernel r = 1 m
    grid[1:4, 4:10] = OUTPUT_PREDICTED                # the path it may walk
    result = evaluation.evaluate_grid(grid, meta, [(2.5, 2.5)], 1.0)
    assert result.iou == pytest.approx(1.0) and result.iou_observed == pytest.approx(1.0)


# ------------------------------------------------------------------ valid points, distances, success
def test_evaluate_grid_on_a_hand_made_occupancy_output():
    meta = GridMeta(1.0, -5.0, -5.0)
    grid = np.zeros((10, 10), np.int8)
    person = (-2.5, -2.5)                       # centre of cell (2, 2)
    grid[1:4, 1:4] = 100                        # the truth: rows/cols 0..4 (the kernel's 5x5 at 2 m)
    grid[3, 3] = -120                           # a candidate on a truly occupied cell
    grid[8, 8] = grid[8, 9] = 100               # inflation where nobody is
    grid[6, 0] = grid[6, 1] = grid[7, 0] = -120
    grid[7, 1] = ACTIVE
    result = evaluation.evaluate_grid(grid, meta, [person], 2.0)
    assert result.iou == pytest.approx(8 / 27)   # 8 shared of 25 truth + 2 extra
    assert result.land_points == 5
    assert result.valid_percentage == pytest.approx(80.0)
    nobody = evaluation.evaluate_grid(grid, meta, np.zeros((0, 2)), 2.0)
    assert nobody.iou == 0.0 and nobody.valid_percentage == 100.0
    empty = evaluation.evaluate_grid(np.zeros((4, 4), np.int8), meta, np.zeros((0, 2)), 2.0)
    assert empty.iou is None and empty.valid_percentage is None and empty.land_points == 0


def test_nearest_distances_are_continuous():
    people = [(0.0, 0.0), (10.0, 0.0)]
    d = evaluation.nearest_distances([(3.0, 4.0), (9.7, 0.4), (5.0, 0.0)], people)
    np.testing.assert_allclose(d, [5.0, 0.5, 5.0])
    assert evaluation.nearest_distances((1.0, 1.0), np.zeros((0, 2))).tolist() == [math.inf]
    assert evaluation.valid_percentage(evaluation.nearest_distances([(2.0, 0.0), (1.9, 0.0), (0, 7)], people) >= 2.0) \
        == pytest.approx(200 / 3)
    assert evaluation.valid_percentage([]) is None


def test_success_needs_landing_at_least_the_safety_radius_away():
    assert evaluation.is_success(True, 2.0, 2.0)
    assert evaluation.is_success(True, math.inf, 2.0)      # nobody around
    assert not evaluation.is_success(True, 1.999, 2.0)
    assert not evaluation.is_success(False, 10.0, 2.0)
    assert not evaluation.is_success(True, math.nan, 2.0)  # no ground truth: not a success


# ------------------------------------------------------------------ the shared bags' recorded figures
@pytest.mark.parametrize("name", ["Test1.bag", "Test4.bag", "Test9.bag"])
def test_recorded_iou_and_valid_points_are_recomputed_from_a_shared_bag(shared_bags, name):
    topics = ("/Ground_Truth_Debug", "/Ground_Truth_Occupancy_Grid", "/occupancy_output", "/Debug_Landing_Targets")
    data = bags.read_topics(shared_bags / name, topics)
    recorded = data["/Ground_Truth_Debug"][-1][1]
    grid, meta = bags.grid(data["/occupancy_output"][-1][1])
    gt_grid, gt_meta = bags.grid(data["/Ground_Truth_Occupancy_Grid"][-1][1])
    assert (gt_grid.shape, gt_meta.origin_x, gt_meta.origin_y) == ((300, 300), -150.0, -150.0)
    assert (meta.origin_x, meta.origin_y) != (gt_meta.origin_x, gt_meta.origin_y)
    truth = evaluation.aligned(evaluation.ground_truth_occupied(gt_grid), gt_meta, meta, grid.shape)
    assert evaluation.iou(evaluation.occupied(grid), truth) == pytest.approx(recorded.iou, abs=1e-9)
    cand = evaluation.candidates(grid)
    assert np.count_nonzero(cand) == recorded.land_points_sum
    assert evaluation.valid_percentage(~truth[cand]) == pytest.approx(recorded.valid_percantage, abs=1e-9)
    # the targets (the authors' integer cell indices) looked up in the same ground truth agree
    targets = data["/Debug_Landing_Targets"][-1][1].landing_targets
    rows, cols = meta.world_to_cell(*meta.cell_centers([t.y for t in targets], [t.x for t in targets]))
    assert evaluation.valid_percentage(~truth[rows, cols]) == pytest.approx(recorded.valid_percantage, abs=1e-9)


# ------------------------------------------------------------------ mission bookkeeping
def flown_mission(radius=2.0):
    m = MissionEvaluator(radius)
    m.update_state(0.0, landed_state=ON_GROUND, mode="POSCTL")     # on the ground before take-off
    assert m.touchdown is None
    m.update_people(0.1, [(0.0, 0.0), (20.0, 0.0)])
    m.update_pose(0.2, (6.0, 8.0, 0.0))
    assert m.stats()["nearest_person_distance"] == pytest.approx(10.0)
    assert not m.update_state(1.0, landed_state=IN_AIR)
    m.update_pose(2.0, (3.0, 0.0, 10.0))                          # 3 m away, not descending: not counted
    grid = np.zeros((10, 10), np.int8)
    grid[4:7, 4:7] = 100
    grid[0, 0] = -120
    m.update_grid(3.0, grid, GridMeta(1.0, -5.0, -5.0), [(-4.5, -4.5), (1.0, 0.0)])
    m.update_state(4.0, mode="AUTO.LAND")
    for t, x in ((5.0, 4.0), (6.0, 2.6), (7.0, 2.5)):
        m.update_pose(t, (x, 0.0, 10.0 - t))
    return m


def test_a_mission_latches_the_touchdown_and_its_success():
    m = flown_mission()
    stats = m.stats()
    assert stats["iou"] == pytest.approx(9 / 25)   # the 5x5 kernel around (5, 5), a 9-cell block inside
    assert stats["land_points"] == 1 and stats["valid_percentage"] == 100.0
    assert stats["targets_valid_percentage"] == 50.0
    assert stats["min_descent_distance"] == pytest.approx(2.5)
    assert not stats["landed"] and math.isnan(stats["touchdown_distance"])
    assert m.update_state(8.0, landed_state=ON_GROUND)
    assert not m.update_state(8.5, landed_state=ON_GROUND)
    m.update_pose(9.0, (0.5, 0.0, 0.0))                          # moved after touchdown: changes nothing
    stats = m.stats()
    assert stats["landed"] and stats["success"] and stats["touchdown_distance"] == pytest.approx(2.5)
    assert stats["min_descent_distance"] == pytest.approx(2.5)
    summary = m.summary(10.0)
    json.dumps(summary, allow_nan=False)
    assert summary["landed"] and summary["success"]
    assert summary["min_distance_m"] == pytest.approx(2.5) and summary["touchdown_position"] == [2.5, 0.0, 3.0]
    assert summary["iou_final"] == pytest.approx(9 / 25) and summary["valid_percentage"] == 100.0
    assert summary["land_points"] == 1 and summary["targets_valid_percentage"] == 50.0 and summary["people"] == 2
    assert summary["series"]["t"] == [3.0] and summary["start_time"] == 0.0 and summary["end_time"] == 10.0


def test_the_final_map_is_the_last_one_before_the_last_descent_began():
    m = flown_mission()                                            # map at 3 s, AUTO.LAND from 4 s
    descent_grid = np.full((10, 10), -1, np.int8)                  # the sinking camera's small footprint
    descent_grid[0:2, 0:2] = -120
    m.update_grid(7.5, descent_grid, GridMeta(1.0, -5.0, -5.0), [(-4.5, -4.5)])
    assert m.update_state(8.0, landed_state=ON_GROUND)
    summary = m.summary(9.0)
    assert summary["descent_start"] == 4.0 and summary["final_map_time"] == 3.0
    assert summary["iou_final"] == pytest.approx(9 / 25) and summary["iou_observed_final"] == pytest.approx(9 / 25)
    assert summary["land_points"] == 1
    assert summary["iou_touchdown"] == 0.0                          # the descent's map misses the person
    assert summary["iou_mean"] == pytest.approx(9 / 50)
    assert summary["series"]["iou_observed"] == [pytest.approx(9 / 25), None]


def test_an_aborted_descent_moves_the_final_map_to_the_next_descent():
    m = flown_mission()
    m.update_state(7.5, mode="OFFBOARD")                           # abort: climbs back
    grid = np.zeros((10, 10), np.int8)
    m.update_grid(8.0, grid, GridMeta(1.0, -5.0, -5.0), [(4.5, 4.5)])
    m.update_state(9.0, mode="AUTO.LAND")
    m.update_state(12.0, landed_state=ON_GROUND)
    summary = m.summary(12.0)
    assert summary["descent_start"] == 9.0 and summary["final_map_time"] == 8.0 and summary["iou_final"] == 0.0


def test_a_touchdown_too_close_is_a_failure_and_no_ground_truth_never_succeeds():
    m = flown_mission(radius=3.0)
    m.update_state(8.0, landed_state=ON_GROUND)
    assert m.stats()["landed"] and not m.stats()["success"]
    blind = MissionEvaluator(2.0)
    blind.update_state(0.0, landed_state=IN_AIR)
    blind.update_pose(1.0, (0.0, 0.0, 0.0))
    assert blind.update_grid(1.5, np.zeros((3, 3), np.int8), GridMeta(1.0, 0, 0)) is None
    blind.update_state(2.0, landed_state=ON_GROUND)
    summary = blind.summary(3.0)
    json.dumps(summary, allow_nan=False)
    assert summary["landed"] and not summary["success"] and summary["min_distance_m"] is None
    assert summary["people"] is None and summary["evaluations"] == 0


def test_samples_record_the_trajectory_and_distance():
    m = MissionEvaluator(2.0)
    m.update_people(0.0, np.zeros((0, 2)))
    m.sample(0.5)                                # no pose yet: nothing recorded
    m.update_pose(1.0, (1.0, 2.0, 3.0))
    assert math.isinf(m.sample(1.0)["nearest_person_distance"])
    traj = m.summary(2.0)["trajectory"]
    assert traj["t"] == [1.0] and traj["z"] == [3.0] and traj["nearest_person_distance"] == [None]


# ------------------------------------------------------------------ hostile input

def test_hostile_grid_headers_are_refused_naming_the_limit():
    ok = evaluation.grid_geometry_error(100, 100, 1.0, (-50.0, -50.0, 0.0), 10000, 2.0)
    assert ok is None
    huge = evaluation.grid_geometry_error(20000, 20000, 1.0, (0.0, 0.0, 0.0), 4000000, 2.0)
    assert "20000 x 20000 = 400000000 cells exceeds the cell budget max_cells = 4000000" in huge
    fine = evaluation.grid_geometry_error(60, 60, 0.001, (0.0, 0.0, 0.0), 4000000, 2.0)
    assert "grid resolution 0.001 m is outside [0.01, 100] m" in fine
    element = evaluation.grid_geometry_error(60, 60, 0.01, (0.0, 0.0, 0.0), 100000, 2.0)   # 401 x 401
    assert "safety element of 401 x 401 cells" in element and "max_cells = 100000" in element
    for resolution in (math.nan, math.inf, 0.0, -1.0, 1e3):
        assert "grid resolution" in evaluation.grid_geometry_error(10, 10, resolution, (0, 0, 0), 10000, 2.0)
    for origin in ((math.nan, 0.0, 0.0), (0.0, -math.inf, 0.0), (0.0, 0.0, 2e6), (1e6 - 5.0, 0.0, 0.0)):
        assert "beyond" in evaluation.grid_geometry_error(10, 10, 1.0, origin, 10000, 2.0), origin
    assert evaluation.grid_geometry_error(10, 10, 1.0, (1e6 - 10.0, 0.0, 0.0), 10000, 2.0) is None


def test_gazebo_people_are_the_prefixed_models_moved_by_the_world_offset():
    names = ["ground_plane", "Nurse_0", "iris", "actor1", "Nurse"]
    positions = [(0.0, 0.0), (12.5, -1.5), (10.0, -4.0), (3.0, 4.0), (-1.0, 2.0)]
    people = evaluation.gazebo_people(names, positions, ("actor", "Nurse"), (10.0, -4.0, 0.2))
    np.testing.assert_allclose(people, [(2.5, 2.5), (-7.0, 8.0), (-11.0, 6.0)])
    assert evaluation.gazebo_people(["iris"], [(1.0, 2.0)], ("actor",)).shape == (0, 2)


def test_large_or_fine_valid_grids_rasterise_in_memory_of_the_grid_alone():
    # 2000 x 2000 cells at 1 cm, element 401 x 401 (scipy's dilation of the padded grid ran out of memory here)
    meta = GridMeta(0.01, 0.0, 0.0)
    truth = evaluation.people_raster([(10.005, 10.005)], meta, (2000, 2000), 2.0)
    assert np.count_nonzero(truth) == 401 * 401 and truth[1000 - 200, 1000 + 200] and not truth[799, 1000]


# ------------------------------------------------------------------ the published ground truth

def test_ground_truth_square_is_the_authors_grid_on_the_evaluated_grids_cells():
    meta, shape = evaluation.ground_truth_square(GridMeta(1.0, -12.0, 7.0, "map"), 300.0)
    assert (meta.resolution, meta.origin_x, meta.origin_y, meta.frame_id, shape) == (1.0, -150.0, -150.0, "map",
                                                                                     (300, 300))
    meta, shape = evaluation.ground_truth_square(GridMeta(0.5, -12.3, 7.1), 20.0)   # cells kept: whole shifts
    assert shape == (40, 40)
    assert meta.origin_x == pytest.approx(-9.8) and meta.origin_y == pytest.approx(-9.9)   # nearest to -10


def test_ground_truth_grid_holds_the_authors_values_and_reads_back_as_the_evaluated_truth():
    meta = GridMeta(1.0, -5.0, -5.0, "map")
    people, radius = [(2.5, 2.5), (-4.5, 0.5)], 2.0
    targets = [(2.5, 4.5), (-2.5, -2.5), (400.0, 0.0)]   # on an occupied cell, on a free one, outside
    gt_meta, gt_shape = evaluation.ground_truth_square(meta, 300.0)
    gt = evaluation.ground_truth_grid(people, gt_meta, gt_shape, radius, targets=targets)
    assert gt.dtype == np.int8 and set(np.unique(gt)) == {-128, -7, 0, 100}
    r, c = gt_meta.world_to_cell(2.5, 4.5)
    assert gt[r, c] == -128 and gt[gt_meta.world_to_cell(-2.5, -2.5)] == -7
    assert np.count_nonzero(gt == 100) == 2 * 25 - 1                    # two 5x5 squares, one cell marked
    # read as evaluate_bag reads the authors' grid: the truth of the evaluated grid's cells
    truth = evaluation.aligned(evaluation.ground_truth_occupied(gt), gt_meta, meta, (10, 10))
    np.testing.assert_array_equal(truth, evaluation.people_raster(people, meta, (10, 10), radius))
