"""Social force model: people keep apart, reach their waypoints, cycle, stop, walk in groups."""
import numpy as np
import pytest

from safety_pipeline.sim.social_force import Crowd
from safety_pipeline.sim.spec import PersonSpec, Scenario
from safety_pipeline.sim.world import World

DT = 0.05


def walker(name, start, waypoints, cyclic=False, group="", velocity=0.9):
    return PersonSpec(name, start, radius=0.4, waypoints=waypoints, cyclic=cyclic, group=group, velocity=velocity)


def run(crowd, seconds):
    """Step ``crowd`` for ``seconds``; the smallest clearance between two bodies seen on the way."""
    smallest = np.inf
    for _ in range(int(round(seconds / DT))):
        crowd.step(DT)
        d = np.linalg.norm(crowd.position[:, None] - crowd.position[None], axis=2)
        clearance = d - crowd.radius[:, None] - crowd.radius[None]
        np.fill_diagonal(clearance, np.inf)
        smallest = min(smallest, clearance.min())
    return smallest


def test_walkers_meeting_head_on_pass_each_other_without_touching_and_arrive():
    crowd = Crowd([walker("east", (-6.0, 0.0), [(6.0, 0.0)]), walker("west", (6.0, 0.05), [(-6.0, 0.05)])])
    assert run(crowd, 25.0) > 0.0
    assert crowd.arrived.all()
    np.testing.assert_allclose(crowd.position, [[6.0, 0.0], [-6.0, 0.05]], atol=0.5)


def test_a_walker_goes_around_a_standing_person_in_its_way():
    crowd = Crowd([walker("w", (-6.0, 0.0), [(6.0, 0.0)]), PersonSpec("s", (0.0, 0.0))])
    assert run(crowd, 25.0) > 0.0
    assert crowd.arrived[0]
    np.testing.assert_array_equal(crowd.position[1], [0.0, 0.0])  # standing people never move
    np.testing.assert_array_equal(crowd.velocity[1], [0.0, 0.0])


def test_a_crowd_crossing_a_group_of_standing_people_keeps_bodies_apart():
    standing = [PersonSpec(f"s{i}", (x, y)) for i, (x, y) in enumerate([(0, 0), (0, 1.6), (1.5, -1.0), (-1.4, 1.0)])]
    walkers = [walker(f"w{i}", (-8.0, y), [(8.0, -y)]) for i, y in enumerate([-3.0, -1.8, -0.6, 0.6, 1.8, 3.0])]
    crowd = Crowd(standing + walkers)
    assert run(crowd, 40.0) > -0.05  # bodies may touch in the squeeze, never walk through each other
    assert crowd.arrived.all()


def test_cyclic_walkers_visit_their_waypoints_in_order_and_start_over():
    square = [(4.0, 0.0), (4.0, 4.0), (0.0, 4.0), (0.0, 0.0)]
    crowd = Crowd([walker("w", (0.0, 0.0), square, cyclic=True)])
    visited = []
    for _ in range(int(60.0 / DT)):
        crowd.step(DT)
        if not visited or visited[-1] != crowd.target[0]:
            visited.append(int(crowd.target[0]))
    assert visited[:9] == [0, 1, 2, 3, 0, 1, 2, 3, 0]
    assert crowd.laps[0] >= 2
    assert not crowd.arrived[0]


def test_a_walker_stops_at_its_last_waypoint_when_not_cyclic():
    crowd = Crowd([walker("w", (0.0, 0.0), [(3.0, 0.0), (3.0, 3.0)])])
    run(crowd, 20.0)
    assert crowd.arrived[0]
    assert np.linalg.norm(crowd.position[0] - [3.0, 3.0]) < 0.6
    assert np.linalg.norm(crowd.velocity[0]) < 0.05


def test_speed_stays_under_1_3_times_the_desired_speed():
    crowd = Crowd([walker("w", (0.0, 0.0), [(30.0, 0.0)], velocity=1.2), PersonSpec("s", (5.0, 0.3))])
    for _ in range(400):
        crowd.step(DT)
        assert np.linalg.norm(crowd.velocity[0]) <= 1.3 * 1.2 + 1e-9


@pytest.mark.parametrize("grouped", [True, False])
def test_group_members_walk_together(grouped):
    label = "pair" if grouped else ""
    crowd = Crowd([walker("a", (0.0, 0.0), [(30.0, 0.0)], group=label),
                   walker("b", (0.0, 4.0), [(30.0, 4.0)], group=label)])
    run(crowd, 15.0)
    separation = np.linalg.norm(crowd.position[0] - crowd.position[1])
    if grouped:
        assert 0.8 < separation < 2.5  # cohesion pulls them together, repulsion keeps them apart
    else:
        assert separation == pytest.approx(4.0, abs=0.2)
    assert crowd.position[:, 0].min() > 8.0  # and both still make progress to their goals


def test_the_world_steps_its_crowd_in_fixed_sim_time_steps():
    scenario = Scenario(source=None, people=[walker("w", (0.0, 0.0), [(10.0, 0.0)]), PersonSpec("s", (3.0, 3.0))])
    world = World(scenario, step=0.05)
    for _ in range(40):
        world.step()
    assert world.time == pytest.approx(2.0)
    walking, standing = world.people()
    assert (walking.id, walking.name, walking.walking, standing.walking) == (0, "w", True, False)
    assert 1.0 < walking.position[0] < 2.0 * 1.3 * 0.9 and walking.velocity[0] > 0.5
    assert standing.position == (3.0, 3.0) and standing.velocity == (0.0, 0.0) and standing.radius == 0.3


def test_a_walker_stands_until_its_start_time_then_walks():
    late = walker("late", (0.0, 0.0), [(10.0, 0.0)])
    late.start_time = 3.0
    crowd = Crowd([late, walker("now", (0.0, 5.0), [(10.0, 5.0)])])
    run(crowd, 2.9)
    assert tuple(crowd.position[0]) == (0.0, 0.0) and tuple(crowd.velocity[0]) == (0.0, 0.0)
    assert crowd.position[1, 0] > 1.5
    run(crowd, 3.0)
    assert crowd.position[0, 0] > 1.5                 # walking since 3 s
    assert crowd.position[0, 0] < crowd.position[1, 0]


def test_a_redirected_walker_walks_at_once_whatever_its_start_time():
    late = walker("late", (0.0, 0.0), [(0.0, 0.0)])
    late.start_time = 100.0
    crowd = Crowd([late])
    crowd.redirect("late", (4.0, 0.0))
    run(crowd, 8.0)
    assert np.linalg.norm(crowd.position[0] - (4.0, 0.0)) < 0.5
