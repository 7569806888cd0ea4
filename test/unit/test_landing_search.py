"""Landing-zone search core against brute-force references (hypothesis), stride formula, k-d tree."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy import ndimage

from safety_pipeline.core import landing

GRIDS = arrays(np.int8, st.tuples(st.integers(1, 14), st.integers(1, 14)),
               elements=st.sampled_from([-1, 0, 0, 0, 0, 20, 50, 100]))
RESOLUTIONS = st.sampled_from([0.25, 0.5, 1.0, 0.7])
SAFETY = st.sampled_from([0.0, 0.3, 0.5, 1.0, 1.2, 2.0])


def brute_obstacles(grid, threshold, unknown_is_free):
    return [[grid[r, c] >= threshold or (not unknown_is_free and grid[r, c] < 0)
             for c in range(grid.shape[1])] for r in range(grid.shape[0])]


def brute_free(grid, resolution, safety, mode, threshold, unknown_is_free):
    """Loop over every cell and every cell of its neighbourhood; beyond the border is unseen."""
    obstacles = brute_obstacles(grid, threshold, unknown_is_free)
    k = math.ceil(safety / resolution - 1e-9)
    radius2 = (safety / resolution) ** 2
    height, width = grid.shape
    free = np.zeros(grid.shape, bool)
    for r in range(height):
        for c in range(width):
            blocked = False
            for dr in range(-k, k + 1):
                for dc in range(-k, k + 1):
                    if mode == "clearance" and dr * dr + dc * dc > radius2 + 1e-9:
                        continue
                    rr, cc = r + dr, c + dc
                    if 0 <= rr < height and 0 <= cc < width:
                        blocked |= obstacles[rr][cc]
                    else:
                        blocked = True
            free[r, c] = not blocked
    return free


def mean_kernel_g(grid, resolution, safety, threshold, unknown_is_free):
    """Eq. 1-2 literally: g = mean of the obstacle indicator over the (2k+1)^2 window."""
    k = math.ceil(safety / resolution - 1e-9)
    f = np.array(brute_obstacles(grid, threshold, unknown_is_free), float)
    padded = np.pad(f, k, constant_values=1.0)   # beyond the border is unseen
    side = 2 * k + 1
    g = np.zeros(grid.shape)
    for r in range(grid.shape[0]):
        for c in range(grid.shape[1]):
            g[r, c] = padded[r:r + side, c:c + side].sum() / side ** 2
    return g


@settings(max_examples=150, deadline=None)
@given(GRIDS, RESOLUTIONS, SAFETY, st.sampled_from(["kernel", "clearance"]), st.sampled_from([50, 100]),
       st.booleans())
def test_free_mask_equals_brute_force(grid, resolution, safety, mode, threshold, unknown_is_free):
    expected = brute_free(grid, resolution, safety, mode, threshold, unknown_is_free)
    got = landing.free_mask(grid, resolution, safety, mode, threshold, unknown_is_free)
    np.testing.assert_array_equal(got, expected)


@settings(max_examples=80, deadline=None)
@given(GRIDS, RESOLUTIONS, SAFETY, st.booleans())
def test_kernel_mode_is_the_mean_kernel_g_equal_zero(grid, resolution, safety, unknown_is_free):
    g = mean_kernel_g(grid, resolution, safety, 50, unknown_is_free)
    got = landing.free_mask(grid, resolution, safety, "kernel", 50, unknown_is_free)
    np.testing.assert_array_equal(got, g == 0.0)


@settings(max_examples=80, deadline=None)
@given(GRIDS, RESOLUTIONS, SAFETY)
def test_clearance_mode_is_the_thresholded_distance_transform(grid, resolution, safety):
    k = math.ceil(safety / resolution - 1e-9) + 1
    obstacles = np.pad(np.array(brute_obstacles(grid, 50, False)), k, constant_values=True)
    edt = ndimage.distance_transform_edt(~obstacles)[k:-k, k:-k] * resolution
    got = landing.free_mask(grid, resolution, safety, "clearance", 50, False)
    np.testing.assert_array_equal(got, edt > safety + 1e-9)


def test_unknown_cells_and_border_band_are_never_candidates():
    grid = np.zeros((12, 12), np.int8)
    grid[6, 6] = -1
    free = landing.free_mask(grid, 1.0, 2.0)
    assert not free[:2].any() and not free[-2:].any() and not free[:, :2].any() and not free[:, -2:].any()
    assert not free[4:9, 4:9].any()
    assert free[2, 2] and free[9, 9] and free[3, 6]
    lenient = landing.free_mask(grid, 1.0, 2.0, unknown_is_free=True)
    assert lenient[2:-2, 2:-2].all()                # the unknown cell no longer blocks ...
    assert np.count_nonzero(lenient) == 8 * 8       # ... but the border band still does


def test_kernel_radius_is_the_ceiling_of_safety_over_resolution():
    assert landing.kernel_radius(2.0, 0.25) == 8
    assert landing.kernel_radius(2.0, 1.0) == 2
    assert landing.kernel_radius(2.1, 1.0) == 3
    assert landing.kernel_radius(0.3, 1.0) == 1
    assert landing.safety_element(2.0, 1.0).shape == (5, 5)
    with pytest.raises(ValueError, match="safety mode"):
        landing.safety_element(2.0, 1.0, "circle")


@settings(max_examples=100, deadline=None)
@given(arrays(bool, st.tuples(st.integers(1, 20), st.integers(1, 20))), st.integers(1, 6), st.integers(0, 8))
def test_candidates_are_the_free_cells_of_the_lattice(free, stride, offset):
    flat = landing.sample_candidates(free, stride, offset)
    rows, cols = np.divmod(flat, free.shape[1])
    o = offset % stride
    expected = [(r, c) for r in range(free.shape[0]) for c in range(free.shape[1])
                if free[r, c] and (r - o) % stride == 0 and (c - o) % stride == 0]
    assert sorted(zip(rows.tolist(), cols.tolist())) == expected


def test_stride_is_at_least_one():
    with pytest.raises(ValueError, match="stride"):
        landing.sample_candidates(np.ones((3, 3), bool), 0)


# ---------------------------------------------------------------- dynamic stride (Eq. 3-4)

def test_stride_formula_is_eq4_as_printed():
    a, b, h, w, r, t = 0.5, 5, 40, 60, 0.1, 20.0
    expected = a * math.sqrt((b * b * h * w - h * w * r) / t)
    assert landing.stride_eq4(a, b, h, w, r, t) == pytest.approx(expected)
    eq3 = a * math.sqrt(b * b * h * w * (1 - r) / t)
    assert landing.stride_eq4(a, b, h, w, r, t) != pytest.approx(eq3)  # docs/nodes/landing_commander.md notes it
    assert landing.stride_eq4(a, b, h, w, 0.0, t) == pytest.approx(a * math.sqrt(b * b * h * w / t))  # r = 0: they agree


def test_stride_controller_rounds_up_respects_minimum_and_follows_measured_time():
    controller = landing.StrideController(stride_coef=0.05, target_ms=20.0, minimum_stride=2)
    scale = landing.stride_eq4(1.0, 5, 100, 100, 0.0, 20.0)
    assert controller.stride(5, 100, 100, 0.0) == math.ceil(0.05 * scale) == 6
    controller.record(40.0)                      # 2x over: s* = 6 * sqrt(2)
    assert controller.coef * scale == pytest.approx(6.0 * math.sqrt(2.0))
    assert controller.stride(5, 100, 100, 0.0) == 9
    controller.record(0.001)                     # an outlier: the coefficient at most halves
    assert controller.coef * scale == pytest.approx(3.0 * math.sqrt(2.0))
    assert controller.stride(5, 100, 100, 0.0) == 5
    controller.record(0.0001)
    controller.stride(5, 100, 100, 0.0)
    controller.record(0.0001)
    assert controller.stride(5, 100, 100, 0.0) == 2  # never below the minimum
    with pytest.raises(ValueError):
        landing.StrideController(0.0, 20.0)


@pytest.mark.parametrize("size", [300, 1000, 3000])
def test_stride_controller_settles_within_the_target_for_a_fixed_plus_1_over_s2_cost(size):
    controller = landing.StrideController(stride_coef=0.001, target_ms=20.0)
    kernel = 5
    times, strides = [], []
    for _ in range(30):
        stride = controller.stride(kernel, size, size, 0.02)
        measured = 3.0 + 4e-6 * kernel * kernel * size * size / stride ** 2
        controller.record(measured)
        times.append(measured)
        strides.append(stride)
    assert len(set(strides[-10:])) == 1, strides              # settled, no oscillation
    assert all(t <= 20.0 for t in times[-10:]), times
    if strides[-1] > 1:                                        # and not sparser than needed
        assert 3.0 + 4e-6 * kernel * kernel * size * size / (strides[-1] - 1) ** 2 > 20.0


# ---------------------------------------------------------------- k-d tree, clearance, ranking

@settings(max_examples=60, deadline=None)
@given(arrays(bool, st.tuples(st.integers(1, 15), st.integers(1, 15))), st.floats(-5, 20), st.floats(-5, 20))
def test_kdtree_nearest_first_order_matches_sorting(free, x, y):
    flat = landing.sample_candidates(free)
    index = landing.CandidateIndex(flat, free.shape, 0.5, -1.0, 2.0)
    idx, dist = index.nearest(x, y, 5)
    rows, cols = np.divmod(flat, free.shape[1])
    centres = np.column_stack([-1.0 + (cols + 0.5) * 0.5, 2.0 + (rows + 0.5) * 0.5])
    brute = np.sort(np.hypot(centres[:, 0] - x, centres[:, 1] - y))[:5]
    np.testing.assert_allclose(dist, brute)
    np.testing.assert_allclose(np.hypot(*(index.points[idx] - [x, y]).T), dist)
    assert list(dist) == sorted(dist)


def test_kdtree_on_no_candidates_is_empty():
    index = landing.CandidateIndex(np.empty(0, np.int64), (4, 4), 1.0, 0.0, 0.0)
    assert len(index) == 0
    assert index.nearest(0.0, 0.0, 3)[0].size == 0


@settings(max_examples=60, deadline=None)
@given(GRIDS, st.floats(0.5, 5.0))
def test_clearance_equals_brute_force_distance(grid, cap):
    passable = landing.passable_mask(grid)
    rows, cols = np.nonzero(passable)
    got = landing.clearance(passable, rows, cols, 0.5, cap)
    obstacles = [(r, c) for r in range(-1, grid.shape[0] + 1) for c in range(-1, grid.shape[1] + 1)
                 if not (0 <= r < grid.shape[0] and 0 <= c < grid.shape[1]) or not passable[r, c]]
    for value, r, c in zip(got, rows, cols):
        nearest = min(math.hypot(r - orow, c - ocol) * 0.5 for orow, ocol in obstacles)
        assert value == pytest.approx(min(nearest, cap))


def test_score_prefers_a_roomy_spot_that_costs_little_extra_flight():
    grid = np.zeros((40, 40), np.int8)
    grid[:, 17] = 100          # a wall of people left of the vehicle: nearby cells are cramped
    search_config = dict(safety_dist=2.0, max_targets=3, score_clearance_goal=6.0)
    nearest = landing.LandingSearch(landing.SearchConfig(selection="nearest", **search_config))
    score = landing.LandingSearch(landing.SearchConfig(selection="score", score_clearance_weight=2.0,
                                                       **search_config))
    near = nearest.update(grid, 1.0, 0.0, 0.0, 20.5, 20.5)
    roomy = score.update(grid, 1.0, 0.0, 0.0, 20.5, 20.5)
    assert near.clearances[0] < 6.0
    assert roomy.clearances[0] == pytest.approx(6.0)
    assert roomy.distances[0] > near.distances[0]
    assert roomy.distances[0] - near.distances[0] <= 2.0 * (6.0 - near.clearances[0])
    zero = landing.LandingSearch(landing.SearchConfig(selection="score", score_clearance_weight=0.0, **search_config))
    np.testing.assert_allclose(zero.update(grid, 1.0, 0.0, 0.0, 20.5, 20.5).distances, near.distances)


def test_search_result_validity_and_retarget_to_next_nearest():
    grid = np.zeros((30, 30), np.int8)
    search = landing.LandingSearch(landing.SearchConfig(safety_dist=1.0, max_targets=5))
    first = search.update(grid, 1.0, 10.0, -5.0, 20.0, 5.0)
    target = first.targets[0]
    assert first.is_free(*target)
    assert not first.is_free(9.0, 0.0) and not first.is_free(100.0, 0.0)
    row, col = int((target[1] + 5.0) // 1.0), int((target[0] - 10.0) // 1.0)
    grid[row, col] = 100       # a person walks onto the target
    second = search.update(grid, 1.0, 10.0, -5.0, 20.0, 5.0)
    assert not second.is_free(*target)
    assert second.is_free(*second.targets[0])
    assert math.dist(second.targets[0], target) > 1.0
    assert list(second.distances) == sorted(second.distances)
    assert second.timings.keys() == {"safety_map_ms", "candidates_ms", "kdtree_ms", "query_ms", "total_ms"}


@pytest.mark.parametrize("mode", ["kernel", "clearance"])
def test_selection_margin_picks_targets_farther_out_and_keeps_them_within_the_radius(mode):
    grid = np.zeros((60, 60), np.int8)
    grid[30, 30] = 100                          # a person at cell (30, 30), 0.25 m cells
    plain = landing.LandingSearch(landing.SearchConfig(safety_dist=2.0, safety_mode=mode))
    margin = landing.LandingSearch(landing.SearchConfig(safety_dist=2.0, safety_mode=mode, selection_margin=0.5))
    ref = (7.625, 7.625)                         # the person's cell centre: the nearest target is nearest it
    person = np.array(ref)
    near = plain.update(grid, 0.25, 0.0, 0.0, *ref)
    far = margin.update(grid, 0.25, 0.0, 0.0, *ref)
    gap = lambda result: np.min(np.abs(result.targets - person).max(axis=1) if mode == "kernel"
                                else np.linalg.norm(result.targets - person, axis=1))
    assert 2.0 < gap(near) <= 2.25              # just outside the radius ...
    assert 2.5 < gap(far) <= 2.75               # ... and outside radius + margin
    assert far.candidates < near.candidates
    np.testing.assert_array_equal(far.free, near.free)   # validity still within safety_dist
    closer = near.targets[0]                   # a target 2.25 m out stays valid, and unobstructed
    assert far.is_free(*closer) and far.unobstructed(*closer)
    assert not any(np.allclose(t, closer) for t in far.targets)


def test_predicted_cells_block_the_choice_but_not_the_descents_recheck():
    grid = np.zeros((60, 60), np.int8)
    predicted = np.zeros_like(grid, bool)
    predicted[28:33, 10:50] = True               # a walker's predicted path along x, 1.25 m wide
    search = landing.LandingSearch(landing.SearchConfig(safety_dist=2.0))
    result = search.update(grid, 0.25, 0.0, 0.0, 7.625, 7.625, predicted=predicted)
    plain = search.update(grid, 0.25, 0.0, 0.0, 7.625, 7.625)
    on_path = (7.625, 7.625)
    assert plain.is_free(*on_path) and not result.is_free(*on_path)
    assert np.min(np.abs(result.targets[:, 1] - 7.625)) > 2.0   # no target within 2 m of the path
    assert result.candidates < plain.candidates
    assert result.unobstructed(*on_path)          # nobody observed there: a descent goes on
    np.testing.assert_array_equal(result.obstacles, plain.obstacles)


def test_avoided_cells_are_kept_out_while_a_candidate_is_left_off_them_and_ignored_after():
    grid = np.zeros((60, 60), np.int8)
    trail = np.zeros_like(grid, bool)
    trail[28:33, :] = True                       # a walker's trail across the whole map, along x
    search = landing.LandingSearch(landing.SearchConfig(safety_dist=2.0))
    on_trail = (7.625, 7.625)
    result = search.update(grid, 0.25, 0.0, 0.0, *on_trail, avoided=trail)
    assert result.avoided and not result.is_free(*on_trail)
    assert np.min(np.abs(result.targets[:, 1] - 7.625)) > 2.0   # no target within 2 m of the trail
    # trails everywhere but on the cells a predicted path blocks: no candidate off both, so the
    # trails are ignored and the predicted cells still hold
    everywhere = np.ones_like(grid, bool)
    predicted = np.zeros_like(grid, bool)
    predicted[:, 45:50] = True                   # x 11.25-12.5 m
    fallback = search.update(grid, 0.25, 0.0, 0.0, *on_trail, predicted=predicted, avoided=everywhere)
    assert not fallback.avoided and fallback.is_free(*on_trail)
    assert np.min(np.abs(fallback.targets[:, 0] - 11.875)) > 2.0
    assert set(fallback.timings) == set(result.timings)


def test_dynamic_stride_search_samples_a_lattice():
    grid = np.zeros((200, 200), np.int8)
    search = landing.LandingSearch(landing.SearchConfig(dynamic_stride=True, stride_coef=0.05, target_proc_time=20.0))
    result = search.update(grid, 1.0, 0.0, 0.0, 50.0, 50.0)
    assert result.stride > 1
    assert result.candidates < np.count_nonzero(result.free)
    assert np.all((result.index.rows - 2) % result.stride == 0)


@settings(max_examples=100, deadline=None)
@given(GRIDS, RESOLUTIONS, SAFETY, st.sampled_from(["kernel", "clearance"]))
def test_unobstructed_ignores_unknown_cells_and_the_border(grid, resolution, safety, mode):
    """The descent's re-check: only observed obstacles within the safety element count."""
    search = landing.LandingSearch(landing.SearchConfig(safety_dist=safety, safety_mode=mode))
    result = search.update(grid, resolution, -3.0, 2.0, 0.0, 0.0)
    k = math.ceil(safety / resolution - 1e-9)
    # Free margin around the grid: the brute force's "beyond the border is unseen" no longer bites.
    expected = brute_free(np.pad(grid, k, constant_values=0), resolution, safety, mode, 50, True)[
        k:k + grid.shape[0], k:k + grid.shape[1]]
    for r in range(grid.shape[0]):
        for c in range(grid.shape[1]):
            x, y = -3.0 + (c + 0.5) * resolution, 2.0 + (r + 0.5) * resolution
            assert result.unobstructed(x, y) == expected[r, c], (r, c)


def test_occupancy_output_in_the_authors_convention():
    grid = np.zeros((9, 9), np.int8)
    grid[4, 4] = 100
    grid[0, :] = -1
    result = landing.LandingSearch(landing.SearchConfig(safety_dist=1.0)).update(grid, 1.0, 0.0, 0.0, 0.0, 0.0)
    out = landing.occupancy_output(grid, result, 50, active_cell=(7, 7))
    assert out.dtype == np.int8
    assert (out[3:6, 3:6] == 100).all() and out[2, 2] != 100      # the obstacle and its 1 m inflation
    assert (out[0, :] == -1).all()                                 # unknown stays unknown
    assert out[7, 7] == np.int16(-150).astype(np.uint8).view(np.int8)  # -150 wrapped into int8
    candidates = out == -120
    assert candidates.sum() == result.candidates - 1 and not candidates[out == 100].any()


def test_predicted_cells_are_their_own_value_in_the_occupancy_output():
    """The cells people may reach and their inflation are 99, apart from the map's inflation (100):
    the evaluator's IoU measures the map, the overlay stays visible and is never a candidate."""
    grid = np.zeros((12, 12), np.int8)
    grid[3, 3] = 100
    predicted = np.zeros((12, 12), bool)
    predicted[8, 4:9] = True       # a walker's path
    predicted[4, 4] = True         # within the map's inflation: stays 100
    result = landing.LandingSearch(landing.SearchConfig(safety_dist=1.0)).update(
        grid, 1.0, 0.0, 0.0, 0.0, 0.0, predicted=predicted)
    out = landing.occupancy_output(grid, result, 50, predicted=predicted)
    assert (out[2:5, 2:5] == landing.OUTPUT_INFLATED).all()
    assert (out[7:10, 3:10] == landing.OUTPUT_PREDICTED).all() and out[6, 6] != landing.OUTPUT_PREDICTED
    assert out[4, 4] == landing.OUTPUT_INFLATED and out[5, 5] == landing.OUTPUT_PREDICTED   # the map's wins where both
    assert not np.isin(out[7:10, 3:10], (landing.OUTPUT_CANDIDATE, landing.OUTPUT_ACTIVE)).any()
    without = landing.occupancy_output(grid, result, 50)
    assert not (without == landing.OUTPUT_PREDICTED).any()


def test_grid_bounds_name_the_bound_and_its_parameter():
    limits = landing.GridLimits(min_resolution=0.05, max_resolution=10.0, max_extent=5000.0, max_cells=1_000_000)
    assert landing.grid_size_problem(1000, 1000, 0.05, limits) is None
    assert landing.grid_origin_problem(-25.0, -25.0, 1000, 1000, 0.05, limits) is None
    for args, named in (((20000, 20000, 1.0), "~max_cells = 1000000"),
                        ((80, 80, 1e30), "~min_resolution..~max_resolution"),
                        ((60, 60, 0.001), "~min_resolution..~max_resolution"),
                        ((60, 60, 1e-30), "~min_resolution..~max_resolution"),
                        ((60, 60, math.nan), "~min_resolution..~max_resolution"),
                        ((1000, 600, 10.0), "~max_extent = 5000.0")):
        assert named in landing.grid_size_problem(*args, limits), args
    for origin in ((-4e31, 0.0), (1e300, 1e300), (0.0, 4990.0), (math.nan, 0.0), (-math.inf, 0.0)):
        assert "~max_extent = 5000.0" in landing.grid_origin_problem(*origin, 80, 80, 1.0, limits), origin


def test_candidate_budget_thins_by_the_stride_and_leaves_maps_within_budget_unchanged():
    rng = np.random.default_rng(3)
    grid = np.where(rng.random((300, 300)) < 0.02, 100, 0).astype(np.int8)
    full = landing.LandingSearch(landing.SearchConfig(safety_dist=1.0)).update(grid, 1.0, 0.0, 0.0, 40.0, 50.0)
    same = landing.LandingSearch(landing.SearchConfig(safety_dist=1.0, max_candidates=full.candidates)).update(
        grid, 1.0, 0.0, 0.0, 40.0, 50.0)
    assert same.stride == 1 and same.candidates == full.candidates
    np.testing.assert_array_equal(same.targets, full.targets)
    budget = full.candidates // 10
    thinned = landing.LandingSearch(landing.SearchConfig(safety_dist=1.0, max_candidates=budget)).update(
        grid, 1.0, 0.0, 0.0, 40.0, 50.0)
    assert 1 < thinned.stride and 0 < thinned.candidates <= budget
    k = thinned.element.shape[0] // 2
    np.testing.assert_array_equal(thinned.index.flat, landing.sample_candidates(thinned.free, thinned.stride, offset=k))
    np.testing.assert_array_equal(thinned.free, full.free)     # the safety test stays exact
    assert all(thinned.is_free(x, y) for x, y in thinned.targets)


def test_budget_stride_on_an_all_free_map_is_the_smallest_that_fits():
    free = np.ones((2000, 2000), bool)
    stride = landing.budget_stride(free, 1, 0, 10_000)
    assert len(landing.sample_candidates(free, stride)) <= 10_000 < len(landing.sample_candidates(free, stride - 1))


def test_remembered_free_cells_are_candidates_but_not_seen_afresh():
    grid = np.zeros((40, 40), np.int8)
    grid[5:10, 5:10] = landing.REMEMBERED               # seen free before the octomap's lifetime
    search = landing.LandingSearch(landing.SearchConfig(safety_dist=2.0, selection_margin=0.0))
    result = search.update(grid, 0.5, 0.0, 0.0, 3.75, 3.75)
    assert result.is_free(3.75, 3.75)                   # the search lands there like on free ground
    assert tuple(result.targets[0]) == pytest.approx((3.75, 3.75))
    assert not result.seen_afresh(3.75, 3.75)           # inside the remembered patch
    assert not result.seen_afresh(6.25, 6.25)           # 1.25 m from it: within the 2 m radius
    assert result.seen_afresh(8.0, 8.0)                 # 3 m from it
    assert result.unobstructed(3.75, 3.75)              # remembered free is no obstacle
