"""core/tracking.py: the Kalman tracker (association, birth, death, bad input); core/prediction.py:
predicted cells; core/geometry.py: in_image."""
import math
import time

import numpy as np
import pytest
from std_msgs.msg import Header

from safety_pipeline import conversions
from safety_pipeline.core.geometry import in_image
from safety_pipeline.core.prediction import Sightings, WalkingRule, moving, path_cells, paths_reach, paths_reaching, predicted_cells, trail_cells
from safety_pipeline.core.tracking import Tracker, TrackerConfig, clean_points
from safety_pipeline.sim.camera import StereoCamera, optical_pose, vehicle_pose
from safety_pipeline.sim.scenario import load_scenario
from safety_pipeline.sim.world import World
from safety_pipeline.tools import bench_tracking
from safety_pipeline.tools import run_scenarios as rs

RATE = 10.0


def walkers(t, count=3):
    """Positions (count, 2) at time t and the velocities of people walking straight, 4 m apart."""
    start = np.column_stack([np.zeros(count), 4.0 * np.arange(count)])
    velocity = np.tile([0.9, 0.0], (count, 1))
    return start + velocity * t, velocity


def run(tracker, frames, rng, noise=0.1, t0=0.0, count=3, extra=None):
    """Feed ``frames`` clouds of ``count`` walkers; ``extra(k, t)`` adds points. Returns the last tracks."""
    tracks = None
    for k in range(frames):
        t = t0 + k / RATE
        points = walkers(t, count)[0] + rng.normal(0.0, noise, (count, 2))
        if extra is not None:
            points = np.concatenate([points, extra(k, t)])
        tracks = tracker.step(points, t)
    return tracks


def test_confirmed_after_min_hits_and_velocity_converges():
    rng = np.random.default_rng(0)
    tracker = Tracker(TrackerConfig(min_hits=3))
    assert len(run(tracker, 2, rng)) == 0            # two hits: tentative
    assert len(tracker.tracks(confirmed_only=False)) == 3
    tracks = run(tracker, 1, rng, t0=0.2)            # the third: confirmed
    assert len(tracks) == 3
    tracks = run(tracker, 60, rng, t0=0.3)
    assert sorted(tracks.ids) == [1, 2, 3]            # same ids all along
    truth, velocity = walkers(tracks.time)
    order = np.argsort(tracks.state[:, 1])
    assert np.abs(tracks.state[order, :2] - truth).max() < 0.3
    assert np.abs(tracks.state[order, 2:] - velocity).max() < 0.2


def test_death_after_max_age():
    rng = np.random.default_rng(1)
    tracker = Tracker(TrackerConfig(max_age=1.0))
    run(tracker, 10, rng)
    assert len(tracker.step(np.zeros((0, 3)), 1.5)) == 3    # 0.6 s unseen: kept (predicted)
    assert len(tracker.step(np.zeros((0, 3)), 1.85)) == 3
    assert len(tracker.step(np.zeros((0, 3)), 1.95)) == 0   # 1.05 s unseen: deleted
    assert len(tracker.tracks(confirmed_only=False)) == 0


def test_out_of_view_tracks_coast_until_max_coast():
    rng = np.random.default_rng(2)
    tracker = Tracker(TrackerConfig(max_age=1.0, max_coast=5.0))
    run(tracker, 30, rng)                                   # walkers at y = 0, 4, 8 heading +x, until 2.9 s
    beyond_2m = lambda xy: xy[:, 1] < 2.0                   # only the first walker is in view
    assert len(tracker.step(np.zeros((0, 3)), 4.0, beyond_2m)) == 2    # the one in view dies at max_age
    tracks = tracker.step(np.zeros((0, 3)), 7.8, beyond_2m)           # 4.9 s unseen
    assert len(tracks) == 2 and np.allclose(tracks.state[:, 0], 0.9 * 7.8, atol=1.0)   # coasting on
    assert len(tracker.step(np.zeros((0, 3)), 8.0, beyond_2m)) == 0    # 5.1 s unseen: gone
    # A tentative track out of view dies at its first miss, as in view.
    tracker.step(np.array([[50.0, 50.0]]), 8.1)
    assert len(tracker.step(np.zeros((0, 3)), 8.2, lambda xy: np.zeros(len(xy), bool)).ids) == 0
    assert len(tracker.tracks(confirmed_only=False)) == 0


def test_a_track_matched_again_after_coasting_out_of_view_restarts_its_velocity():
    # A person standing at (16, 13) out of view for 4.6 s; then a detection 4.5 m away, in a group
    # (the camera sees a second box of a group member), lies within its widened gate.
    rng = np.random.default_rng(3)
    tracker = Tracker(TrackerConfig())
    standing = np.array([[16.0, 13.0], [11.0, 10.6]])
    for k in range(30):
        tracker.step(standing + rng.normal(0.0, 0.05, standing.shape), k / RATE)
    only_group = lambda xy: xy[:, 0] < 14.0
    for k in range(30, 76):
        tracker.step(standing[1:] + rng.normal(0.0, 0.05, (1, 2)), k / RATE, only_group)
    regained = [[11.9, 11.1], [11.0, 10.6]]
    for k in range(76, 82):
        tracks = tracker.step(np.array(regained) + rng.normal(0.0, 0.05, (2, 2)), k / RATE, only_group)
    speeds = np.hypot(tracks.state[:, 2], tracks.state[:, 3])
    assert len(tracks) >= 1 and speeds.max() < 0.5, tracks.state


def test_in_image_of_a_downward_camera():
    camera = StereoCamera()
    T = optical_pose(vehicle_pose(0.0, 0.0, 10.0, 0.0), (0.0, 0.0, 0.0))
    # at 10 m the 640 px width (tan 0.825 = 1.09) spans 10.9 m either side of the ground point
    # below, the 480 px height 8.2 m; a 2 m band inside the border leaves 8.9 m and 6.2 m
    points = [(0.0, 0.0, 0.0), (0.0, 8.5, 0.0), (0.0, 9.5, 0.0), (5.9, 0.0, 0.0), (6.5, 0.0, 0.0),
              (-5.9, -8.5, 0.0), (0.0, 9.5, 5.0)]
    inside = in_image(points, T, camera.P(), camera.width, camera.height, margin=2.0)
    # the last: at 5 m of height (5 m deep) the band is 2 m at that depth, the view 5.45 m wide
    assert inside.tolist() == [True, True, False, True, False, True, False]
    assert in_image([(0.0, 10.5, 0.0)], T, camera.P(), camera.width, camera.height, 0.0).all()
    ground = [p[:2] for p in points[:6]]                # (n, 2): ground points at z = 0, the same answers
    assert in_image(ground, T, camera.P(), camera.width, camera.height, 2.0).tolist() == inside.tolist()[:6]
    assert in_image(np.zeros((0, 2)), T, camera.P(), camera.width, camera.height, 2.0).shape == (0,)
    below = optical_pose(vehicle_pose(0.0, 0.0, -1.0, 0.0), (0.0, 0.0, 0.0))   # the ground behind the camera
    assert not in_image([(0.0, 0.0, 0.0)], below, camera.P(), camera.width, camera.height, 2.0).any()


def test_nan_points_are_ignored():
    rng = np.random.default_rng(2)
    tracker = Tracker()
    nan_rows = lambda k, t: np.array([[np.nan, np.nan], [np.inf, 1.0], [2.0, np.nan]])
    tracks = run(tracker, 30, rng, extra=nan_rows)
    assert sorted(tracks.ids) == [1, 2, 3]
    assert np.isfinite(tracks.state).all() and np.isfinite(tracks.covariance).all()
    # A cloud of nothing but NaN is an empty cloud.
    assert len(tracker.step(np.full((5, 3), np.nan), 3.0)) == 3
    assert len(tracker.tracks(confirmed_only=False)) == 3


def test_duplicate_detections_make_one_track():
    rng = np.random.default_rng(3)
    tracker = Tracker(TrackerConfig(merge_radius=0.5))
    # Every person seen two or three times, the copies up to 0.3 m apart.
    copies = lambda k, t: np.concatenate([walkers(t)[0] + rng.uniform(-0.15, 0.15, (3, 2)) for _ in range(1 + k % 2)])
    tracks = run(tracker, 40, rng, noise=0.05, extra=copies)
    assert sorted(tracks.ids) == [1, 2, 3]
    assert len(tracker.tracks(confirmed_only=False)) == 3
    merged = clean_points(np.array([[0.0, 0.0], [0.3, 0.0], [0.6, 0.0], [5.0, 5.0]]), 0.35)[0]
    assert sorted(map(tuple, np.round(merged, 6))) == [(0.3, 0.0), (5.0, 5.0)]   # a chain is one person


def brute_force_merge(xy, radius):
    """clean_points by definition: components of the pairs within radius (union-find over all
    pairs), in the order of their first point, replaced by their mean."""
    parent = list(range(len(xy)))

    def root(i):
        while parent[i] != i:
            i = parent[i]
        return i

    for i in range(len(xy)):
        for j in range(i + 1, len(xy)):
            if np.hypot(*(xy[i] - xy[j])) <= radius:
                a, b = sorted((root(i), root(j)))
                parent[b] = a
    groups = {}
    for i in range(len(xy)):
        groups.setdefault(root(i), []).append(i)
    return np.array([xy[members].mean(axis=0) for _, members in sorted(groups.items())]).reshape(-1, 2)


@pytest.mark.parametrize("layout", ["scattered", "chain", "lattice with duplicates", "crowd"])
def test_merging_equals_the_components_of_the_close_pairs(layout):
    # Few and many points (beyond 64 the Delaunay edges stand for the pairs), with collinear
    # chains and coincident points, which a triangulation finds degenerate.
    rng = np.random.default_rng(11)
    for n in (0, 1, 2, 5, 30, 64, 65, 150, 400):
        if layout == "scattered":
            xy = rng.uniform(0.0, 12.0, (n, 2))
        elif layout == "chain":
            xy = np.column_stack([0.45 * np.arange(n), np.zeros(n)])
        elif layout == "lattice with duplicates":
            xy = np.round(rng.uniform(0.0, 4.0, (n, 2)), 1)
        else:
            xy = rng.normal(0.0, 1.5, (n, 2))
        for radius in (0.35, 0.5):
            merged = clean_points(xy, radius)[0]
            np.testing.assert_allclose(merged, brute_force_merge(xy, radius), atol=1e-9, err_msg=f"{n} {radius}")


def test_hostile_clouds_merge_in_sub_quadratic_time():
    # 16,000 points on one spot (1.3e8 close pairs: query_pairs raised MemoryError), in a 0.2 m
    # disc (no two equal) and in a 0.4 m chain (one component across 6.4 km).
    rng = np.random.default_rng(12)
    chain = np.column_stack([0.4 * np.arange(16000), np.zeros(16000)])
    for xy, expected in ((np.full((16000, 3), 2.5), [[2.5, 2.5]]), (rng.uniform(0.0, 0.2, (16000, 2)), None),
                         (chain, [[0.2 * 15999, 0.0]])):
        start = time.process_time()
        merged = clean_points(xy, 0.5)[0]
        assert time.process_time() - start < 2.0
        assert merged.shape == (1, 2)
        if expected is not None:
            np.testing.assert_allclose(merged, expected)
    tracker = Tracker()
    assert len(tracker.step(np.full((16000, 3), 1.0), 0.0)) == 0   # one tentative track
    assert len(tracker.tracks(confirmed_only=False)) == 1


def test_false_positive_burst_does_not_multiply_tracks():
    rng = np.random.default_rng(4)
    tracker = Tracker(TrackerConfig(min_hits=4))
    run(tracker, 20, rng)
    # Five clouds with 40 false positives each, spread over the whole area, new places each time.
    burst = lambda k, t: rng.uniform((-20.0, -20.0), (30.0, 30.0), (40, 2))
    for k in range(5):
        tracks = run(tracker, 1, rng, t0=2.0 + k / RATE, extra=burst)
        assert len(tracks) == 3 and sorted(tracks.ids) == [1, 2, 3]
    tracks = run(tracker, 10, rng, t0=2.5)
    assert sorted(tracks.ids) == [1, 2, 3]
    assert len(tracker.tracks(confirmed_only=False)) == 3   # the tentative ghosts died at once


def test_dense_false_positive_burst_leaves_no_tracks_behind():
    """A second of 200 ghosts per cloud chains into some confirmed ghosts; the people keep their
    tracks (not pulled away by the ghosts) and every ghost is gone max_age after the burst."""
    rng = np.random.default_rng(5)
    tracker = Tracker(TrackerConfig(min_hits=4, max_age=1.0))
    run(tracker, 20, rng)
    burst = lambda k, t: rng.uniform((-20.0, -20.0), (30.0, 30.0), (200, 2))
    tracks = run(tracker, 10, rng, t0=2.0, extra=burst)
    real = np.isin(tracks.ids, [1, 2, 3])
    assert real.sum() == 3
    order = np.argsort(tracks.state[real, 1])
    assert np.abs(tracks.state[real][order, :2] - walkers(tracks.time)[0]).max() < 0.5
    tracks = run(tracker, 12, rng, t0=3.0)
    assert sorted(tracks.ids) == [1, 2, 3]
    assert len(tracker.tracks(confirmed_only=False)) == 3


def test_gap_shorter_than_max_age_keeps_ids_and_caps_covariance():
    rng = np.random.default_rng(15)
    config = TrackerConfig(max_age=5.0, max_position_std=2.0, max_velocity_std=2.0)
    tracker = Tracker(config)
    run(tracker, 30, rng)
    run(tracker, 20, rng, t0=6.0)        # 3.1 s without clouds, then clouds again
    tracks = tracker.tracks()
    assert sorted(tracks.ids) == [1, 2, 3]
    assert len(tracker.tracks(confirmed_only=False)) == 3


def test_long_gap_neither_explodes_nor_multiplies():
    rng = np.random.default_rng(6)
    config = TrackerConfig(max_age=1000.0, max_coast=1000.0, max_position_std=2.0, max_velocity_std=1.5)
    tracker = Tracker(config)
    run(tracker, 30, rng)
    tracks = tracker.step(np.zeros((0, 2)), 600.0)       # ten minutes without a cloud
    std = np.sqrt(np.diagonal(tracks.covariance, axis1=1, axis2=2))
    assert (std[:, :2] <= 2.0 + 1e-9).all() and (std[:, 2:] <= 1.5 + 1e-9).all()
    assert all(np.linalg.eigvalsh(P).min() > -1e-9 for P in tracks.covariance)
    # The people come back somewhere else; the stale tracks far away do not grab them, and
    # once the new tracks are confirmed there are never more tracks than people around them.
    for k in range(30):
        t = 600.0 + (k + 1) / RATE
        tracks = tracker.step(walkers(t - 600.0)[0] + [100.0, 0.0] + rng.normal(0.0, 0.1, (3, 2)), t)
        assert np.isfinite(tracks.state).all()
        assert len(tracks) <= 6
    near = np.linalg.norm(tracks.state[:, :2] - [103.0, 4.0], axis=1) < 10.0
    assert near.sum() == 3


def test_gap_longer_than_max_age_replaces_tracks_once():
    rng = np.random.default_rng(7)
    tracker = Tracker(TrackerConfig(max_age=2.0, min_hits=3))
    run(tracker, 20, rng)
    counts = [len(run(tracker, 1, rng, t0=6.0 + k / RATE)) for k in range(20)]
    assert max(counts) == 3 and counts[-1] == 3
    assert sorted(tracker.tracks().ids) == [4, 5, 6]       # new ids, each person once


def test_time_going_backwards_is_refused_and_state_kept():
    tracker = Tracker()
    tracker.step(np.array([[0.0, 0.0]]), 1.0)
    before = tracker.tracks(confirmed_only=False)
    with pytest.raises(ValueError, match="before the previous"):
        tracker.step(np.array([[0.0, 0.0]]), 0.5)
    with pytest.raises(ValueError, match="not finite"):
        tracker.step(np.array([[0.0, 0.0]]), math.nan)
    with pytest.raises(ValueError, match="shape"):
        tracker.step(np.zeros(3), 2.0)
    after = tracker.tracks(confirmed_only=False)
    assert np.array_equal(before.ids, after.ids) and np.array_equal(before.state, after.state)


@pytest.mark.parametrize("field", ["min_hits", "max_age", "gate", "merge_radius", "process_noise",
                                   "measurement_noise", "max_position_std", "max_velocity_std"])
def test_bad_config_names_the_field(field):
    with pytest.raises(ValueError, match=field):
        Tracker(TrackerConfig(**{field: 0}))


def test_max_coast_shorter_than_max_age_is_refused():
    with pytest.raises(ValueError, match="max_coast = 1.0 is out of range: must be >= max_age"):
        Tracker(TrackerConfig(max_age=2.0, max_coast=1.0))


def test_identity_and_velocity_on_social_force_walkers():
    """The SP2 world's walkers (social force), noisy detections with misses, duplicates and ghosts."""
    rng = np.random.default_rng(8)
    scenario = load_scenario(bench_tracking.SP2)
    view = bench_tracking.view_of(20.0, bench_tracking.walkers_centre(scenario))
    figures = bench_tracking.track_world(World(scenario), view, 60.0, RATE, rng)
    seen = [w for w in figures["walkers"].values() if w["in_view_s"] > 10.0]
    assert len(seen) >= 3
    for w in seen:
        assert w["kept_share"] >= 0.95
        assert w["switches_per_min"] <= 1.0
    assert np.median(figures["velocity_errors"]) <= 0.2


def brute_force_distance(state, covariance, horizon, shape, resolution, origin, sigma, radius):
    """Per cell, how far its centre lies outside the nearest disc of the sampled path (<= 0: inside)."""
    rows, cols = np.mgrid[:shape[0], :shape[1]]
    cx = origin[0] + (cols + 0.5) * resolution
    cy = origin[1] + (rows + 0.5) * resolution
    best = np.full(shape, np.inf)
    for (x, y, vx, vy), P in zip(state, covariance):
        for tau in np.linspace(0.0, horizon, 200):
            cov = P[:2, :2] + tau * (P[:2, 2:] + P[2:, :2]) + tau * tau * P[2:, 2:]
            r = radius + sigma * math.sqrt(np.linalg.eigvalsh(cov)[-1])
            best = np.minimum(best, np.hypot(cx - x - vx * tau, cy - y - vy * tau) - r)
    return best


def test_predicted_cells_cover_the_widened_path():
    state = np.array([[2.0, 3.0, 1.0, 0.5], [15.0, 15.0, 0.0, 0.0]])
    P = np.diag([0.04, 0.04, 0.01, 0.01])
    covariance = np.stack([P, P])
    shape, resolution, origin = (40, 50), 0.5, (-2.0, -1.0)
    mask = predicted_cells(state, covariance, 3.0, shape, resolution, *origin, person_radius=0.4, sigma=2.0)
    outside = brute_force_distance(state, covariance, 3.0, shape, resolution, origin, 2.0, 0.4)
    assert mask[outside <= -0.5 * resolution].all()         # well inside: marked
    assert not mask[outside > 0.75 * resolution].any()      # clearly outside: not marked
    # The walker's endpoint (5, 4.5) is covered; the standing person only around (15, 15).
    row, col = int((4.5 - origin[1]) / resolution), int((5.0 - origin[0]) / resolution)
    assert mask[row, col]
    assert not mask[int((15.0 - origin[1]) / resolution), int((18.0 - origin[0]) / resolution)]


def test_predicted_cells_lead_extends_the_path_and_uncertainty_widens_it():
    state = np.array([[0.0, 0.0, 1.0, 0.0]])
    tight = np.diag([0.01, 0.01, 0.0, 0.0])[None]
    loose = np.diag([0.01, 0.01, 0.25, 0.25])[None]
    args = ((20, 40), 0.5, -2.0, -5.0)
    base = predicted_cells(state, tight, 2.0, *args)
    later = predicted_cells(state, tight, 2.0, *args, lead=2.0)
    wide = predicted_cells(state, loose, 2.0, *args)
    assert base.sum() < later.sum() and (later | base).sum() == later.sum()
    assert base.sum() < wide.sum() and (wide | base).sum() == wide.sum()
    assert not predicted_cells(np.zeros((0, 4)), np.zeros((0, 4, 4)), 2.0, *args).any()
    # A track far outside the grid marks nothing and does not fail.
    assert not predicted_cells(np.array([[1e9, 1e9, 1.0, 0.0]]), tight, 2.0, *args).any()


def test_predicted_cells_widening_is_capped_at_max_std():
    state = np.array([[0.0, 0.0, 0.0, 0.0]])              # standing, velocity std 2 m/s: unseen for a while
    coasting = np.diag([0.25, 0.25, 4.0, 4.0])[None]
    args = ((80, 80), 0.25, -10.0, -10.0)
    free = predicted_cells(state, coasting, 3.0, *args, person_radius=0.4, sigma=2.0)
    capped = predicted_cells(state, coasting, 3.0, *args, person_radius=0.4, sigma=2.0, max_std=0.5)
    cx = -10.0 + (np.arange(80) + 0.5) * 0.25
    distance = np.hypot(cx[:, None], cx[None, :])
    assert free[distance <= 9.5].all()                    # 0.4 + 2 x ~6.1 m: over 9.5 m
    assert capped[distance <= 1.4 - 0.25].all() and not capped[distance > 1.4 + 0.25].any()


def test_paths_reach_within_the_window_only():
    walker = [[0.0, 0.0, 1.0, 0.0]]                     # from the origin eastward at 1 m/s
    assert paths_reach(walker, (10.0, 1.5), 2.0, 0.0, 12.0)       # passes 1.5 m off at 10 s
    assert not paths_reach(walker, (10.0, 2.5), 2.0, 0.0, 12.0)   # never within 2 m
    assert not paths_reach(walker, (10.0, 0.0), 2.0, 0.0, 7.9)    # still 2.1 m short at the end
    assert paths_reach(walker, (10.0, 0.0), 2.0, 0.0, 8.0)
    assert not paths_reach(walker, (-3.0, 0.0), 2.0, 0.0, 10.0)   # behind it, moving away
    assert paths_reach(walker, (10.0, 0.0), 2.0, 9.0, 30.0)       # a window that starts later
    standing = [[4.0, 4.0, 0.0, 0.0], [1.0, 1.0, 0.0, 0.0]]
    assert paths_reach(standing, (1.0, 2.5), 2.0, 0.0, 5.0) and not paths_reach(standing[:1], (1.0, 2.5), 2.0, 0.0, 5.0)
    assert not paths_reach(np.zeros((0, 4)), (0.0, 0.0), 2.0, 0.0, 5.0)


def test_path_cells_cover_the_moving_paths_within_the_window():
    # 0.5 m cells over x, y in [0, 20); one walker eastward along y = 5.1 from x = 2 at 1 m/s, one standing
    tracks = [[2.0, 5.1, 1.0, 0.0], [15.0, 15.0, 0.1, 0.0]]
    tracks = moving(tracks, np.zeros((2, 4, 4)), min_speed=0.5, sigma=2.0)   # the slow one stands
    mask = path_cells(tracks, 2.0, 10.0, (40, 40), 0.5, 0.0, 0.0, radius=1.0)
    rows, cols = np.nonzero(mask)
    x, y = (cols + 0.5) * 0.5, (rows + 0.5) * 0.5
    distance = np.hypot(np.maximum(np.maximum(4.0 - x, x - 12.0), 0.0), y - 5.1)   # to the segment x 4..12
    assert (distance <= 1.0 + 1e-9).all()
    cx, cy = np.meshgrid((np.arange(40) + 0.5) * 0.5, (np.arange(40) + 0.5) * 0.5)
    every = np.hypot(np.maximum(np.maximum(4.0 - cx, cx - 12.0), 0.0), cy - 5.1) <= 1.0
    assert np.array_equal(mask, every)                 # exactly the cells near the path, none near the standing one
    assert not path_cells(tracks, 0.0, 5.0, (40, 40), 0.5, 30.0, 30.0, 1.0).any()   # off the grid
    assert paths_reach(tracks, (12.0, 6.0), 1.0, 2.0, 10.0) and not paths_reach(tracks, (13.5, 5.1), 1.0, 2.0, 10.0)
    assert paths_reaching(tracks, (12.0, 6.0), 1.0, 2.0, 10.0).tolist() == [True, False]   # which track
    assert paths_reaching(tracks, (15.0, 15.5), 1.0, 2.0, 10.0).tolist() == [False, True]  # standing there


def test_a_track_moves_only_at_a_walking_pace_and_beyond_sigma_of_its_velocity():
    state = np.array([[0.0, 0.0, 1.6, 0.0], [5.0, 5.0, 0.7, 0.0], [9.0, 9.0, 0.3, 0.3], [1.0, 1.0, 0.0, 1.6]])
    sure, vague = np.diag([0.04, 0.04, 0.2 ** 2, 0.2 ** 2]), np.diag([0.04, 0.04, 1.2 ** 2, 1.2 ** 2])
    kept = moving(state, np.stack([sure, sure, sure, vague]), min_speed=0.5, sigma=2.0)
    assert kept[:, 2:].tolist() == [[1.6, 0.0], [0.7, 0.0], [0.0, 0.0], [0.0, 0.0]]
    assert np.array_equal(kept[:, :2], state[:, :2])
    # Only the std along the heading counts: uncertain across it, sure along it
    across = np.diag([0.04, 0.04, 0.1 ** 2, 2.0 ** 2])
    assert moving(state[:1], across[None], 0.5, 2.0)[0, 2] == 1.6


def test_tracks_message_round_trip_and_bad_tracks():
    state = np.array([[1.0, 2.0, 0.5, -0.5], [3.0, 4.0, 0.0, 0.0]])
    covariance = np.stack([np.diag([0.1, 0.2, 0.3, 0.4]), np.eye(4)])
    msg = conversions.tracks_to_msg([5, 9], state, covariance, [4, 7], [0.0, 0.3], Header(frame_id="map"))
    assert [t.id for t in msg.tracks] == [5, 9] and msg.tracks[1].hits == 7 and msg.tracks[1].last_seen == 0.3
    ids, state_back, covariance_back = conversions.msg_to_tracks(msg)
    assert ids.tolist() == [5, 9]
    assert np.array_equal(state_back, state) and np.array_equal(covariance_back, covariance)
    empty = conversions.msg_to_tracks(conversions.tracks_to_msg([], np.zeros((0, 4)), np.zeros((0, 4, 4)), [], [],
                                                                Header()))
    assert empty[1].shape == (0, 4) and empty[2].shape == (0, 4, 4)
    msg.tracks[1].velocity.x = math.inf
    with pytest.raises(conversions.ConversionError, match="track 9: position, velocity or covariance is not finite"):
        conversions.msg_to_tracks(msg)
    msg.tracks[1].velocity.x = 0.0
    msg.tracks[0].covariance = [0.0] * 9
    with pytest.raises(conversions.ConversionError, match="track 5: covariance must have 16 values"):
        conversions.msg_to_tracks(msg)


def test_the_node_declares_the_core_defaults():
    from safety_pipeline.nodes.people_tracker import PARAMS
    config = TrackerConfig()
    declared = {param.name: param.default for param in PARAMS}
    for name in ("min_hits", "max_age", "gate", "merge_radius", "process_noise", "measurement_noise",
                 "initial_velocity_std", "max_position_std", "max_velocity_std"):
        assert declared[name] == getattr(config, name), name


def test_compare_paper_runs_both_commanders_and_reports_each():
    variants = rs.parse_args(["--compare", "paper"]).compare
    assert variants == [("predict", {"predict": "true"}), ("paper", {"predict": "false"})]
    rows = [{"variant": v, "success": ok, "min_distance_m": d, "iou_final": 0.5, "valid_percentage": p,
             "reaction_s": None} for v, ok, d, p in
            (("paper", False, 1.0, 90.0), ("paper", True, 3.0, 92.0), ("predict", True, 4.0, 91.5))]
    summary = rs.compare(rows, variants)
    assert summary["paper"]["runs"] == 2 and summary["paper"]["success_rate"] == 0.5
    assert summary["paper"]["min_distance_m_mean"] == 2.0 and summary["paper"]["valid_percentage_mean"] == 91.0
    assert summary["predict"]["success_rate"] == 1.0 and summary["predict"]["min_distance_m_mean"] == 4.0


def test_compare_any_mission_arg_over_its_values():
    assert rs.parse_args(["--compare", "selection=nearest,score"]).compare == [
        ("selection=nearest", {"selection": "nearest"}), ("selection=score", {"selection": "score"})]
    for bad in ("selection", "selection=nearest", "=a,b", "selection=a,a", "predict"):
        with pytest.raises(SystemExit):
            rs.parse_args(["--compare", bad])


def _border_speeds(border_noise, border):
    """Speeds of the track of a person standing at x = 10 m whose point swings +-0.5 m with a 2 s
    period (a body cut by the image border as the camera moves), clouds at 5 Hz, after 2 s."""
    tracker, rng, speeds = Tracker(TrackerConfig(border_noise=border_noise)), np.random.default_rng(0), []
    for k in range(100):
        t = 0.2 * k
        point = [[10.0 + 0.5 * np.sin(np.pi * t) + rng.normal(0.0, 0.1), 5.0]]
        tracks = tracker.step(np.array(point), t, border=np.array([border]))
        if t > 2.0 and len(tracks):
            speeds.append(float(np.hypot(*tracks.state[0, 2:])))
    return np.array(speeds)


def test_a_standing_person_cut_by_the_border_gets_no_walking_speed_in_the_band():
    path_min_speed = 0.5   # the landing commander's default: slower tracks count as standing
    assert _border_speeds(1.0, border=True).max() < path_min_speed
    # the same person with the interior's noise: a walker's speed out of the cut alone
    assert _border_speeds(1.0, border=False).max() > path_min_speed


def test_a_walker_entering_through_the_border_band_is_tracked_with_its_velocity():
    tracker, rng = Tracker(TrackerConfig()), np.random.default_rng(1)
    for k in range(10):                                  # 2 s in the band at 1.5 m/s, clouds at 5 Hz
        t = 0.2 * k
        tracks = tracker.step(np.array([[1.5 * t + rng.normal(0.0, 0.15), 0.0]]), t, border=np.array([True]))
    assert len(tracks) == 1 and tracks.confirmed[0]
    assert tracks.state[0, 2] == pytest.approx(1.5, abs=0.3)


def test_border_flags_must_match_the_points_and_merge_with_them():
    with pytest.raises(ValueError, match="border must have shape"):
        Tracker(TrackerConfig()).step(np.zeros((2, 2)), 0.0, border=np.array([True]))
    points = np.array([[0.0, 0.0], [0.2, 0.0], [5.0, 0.0], [5.2, 0.0], [9.0, 0.0]])
    merged, border = clean_points(points, 0.5, np.array([True, False, True, True, False]))
    assert merged.tolist() == [[0.1, 0.0], [5.1, 0.0], [9.0, 0.0]]
    assert border.tolist() == [False, True, False]      # a detection is in the band only when all of it is


def test_standing_spots_are_kept_for_their_memory_after_the_sighting():
    spots = Sightings(memory=60.0)
    spots.add(10.0, [[3.0, 4.0]])
    spots.add(40.0, [[-1.0, 2.0], [5.0, 5.0]])
    assert spots.at(5.0).shape == (0, 2)                       # none sighted yet
    np.testing.assert_allclose(spots.at(69.0), [[3.0, 4.0], [-1.0, 2.0], [5.0, 5.0]])
    np.testing.assert_allclose(spots.at(71.0), [[-1.0, 2.0], [5.0, 5.0]])   # the first is 61 s old
    assert spots.at(101.0).shape == (0, 2)
    forgetful = Sightings(memory=0.0)
    forgetful.add(10.0, [[3.0, 4.0]])
    assert forgetful.at(10.0).shape == (0, 2)


def test_trail_cells_widen_each_sampled_position_by_the_body_radius():
    points = np.array([[1.1, 1.1], [3.1, 1.1], [30.0, 30.0]])      # the last lies off the grid
    mask = trail_cells(points, 0.4, (20, 20), 0.2, 0.0, 0.0)
    rows, cols = np.nonzero(mask)
    centres = np.column_stack([(cols + 0.5) * 0.2, (rows + 0.5) * 0.2])
    held = np.floor(points[:2] / 0.2) * 0.2 + 0.1                   # centres of the cells holding the points
    nearest = np.min(np.hypot(*(centres[:, None] - held[None]).transpose(2, 0, 1)), axis=1)
    assert np.all(nearest <= 0.4 + 1e-9)                              # within the radius of a holding cell
    assert mask[5, 3] and mask[5, 17] and not mask[5, 10]             # two discs 2 m apart, a gap between
    assert mask.sum() == 2 * 13                                       # a disc of radius 2 cells: 13 cells
    assert not trail_cells(np.zeros((0, 2)), 0.4, (20, 20), 0.2, 0.0, 0.0).any()
    assert trail_cells(points, 0.4, (0, 0), 0.2, 0.0, 0.0).shape == (0, 0)    # an empty map (none observed yet)


def test_a_walker_coasting_out_of_view_keeps_walking_and_a_noisy_standing_track_keeps_standing():
    rule = WalkingRule(min_speed=0.5, sigma=2.0)
    sure, unsure = np.diag([0.01, 0.01, 0.04, 0.04]), np.diag([0.01, 0.01, 1.0, 1.0])   # velocity std 0.2, 1.0 m/s
    state = [[0.0, 0.0, 1.2, 0.0], [5.0, 5.0, 0.6, 0.0]]
    # seen: the walker walks, the border-noise velocity of the standing person does not
    out = rule([1, 2], state, [sure, unsure], [0.0, 0.0])
    np.testing.assert_allclose(out[:, 2:], [[1.2, 0.0], [0.0, 0.0]])
    # both coasting unseen, the walker's velocity std grown to 1 m/s: each keeps its decision
    out = rule([1, 2], state, [unsure, sure], [6.0, 6.0])
    np.testing.assert_allclose(out[:, 2:], [[1.2, 0.0], [0.0, 0.0]])
    # the same test on the coasting tracks alone would have it the other way round
    np.testing.assert_allclose(moving(state, [unsure, sure], 0.5, 2.0)[:, 2:], [[0.0, 0.0], [0.6, 0.0]])
    # a track first met coasting is standing until it is seen walking
    np.testing.assert_allclose(rule([3], [[0.0, 0.0, 1.2, 0.0]], [sure], [2.0])[:, 2:], [[0.0, 0.0]])
