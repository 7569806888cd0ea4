"""Every transition of the landing state machine, with a fake clock."""
import pytest

from safety_pipeline.core.landing_fsm import (ABORT, APPROACH, DESCEND, HOLD, IDLE, LANDED, PREDICTED_INTRUSION,
                                              WAITING_FOR_A_FRESH_VIEW, Command, FcuStatus, FsmConfig,
                                              LandingStateMachine, descent_map_age)
from safety_pipeline.core.mavros import AUTO_LAND, OFFBOARD
from safety_pipeline.core.prediction import paths_reach

AIR = FcuStatus(connected=True, armed=True, mode="POSCTL", landed_state=2)


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


class Harness:
    """A machine, its clock and a free-space model the test edits (cells blocked by hand)."""

    def __init__(self, **config):
        self.clock = Clock()
        # The geometry of these tests was drawn with 1 m arrival tolerance; the descent pauses on an
        # old map only in the tests of that pause (elsewhere a descent runs on its last map until
        # map_timeout).
        config = {"arrival_tolerance": 1.0, **config}
        config.setdefault("max_descent_map_age", config.get("map_timeout", FsmConfig.map_timeout))
        self.fsm = LandingStateMachine(FsmConfig(**config), self.clock)
        self.blocked = set()          # cells with an observed obstacle nearby
        self.unseen = set()           # cells not observed free within the radius (unknown nearby)
        self.fcu = AIR
        self.pose = (0.0, 0.0, 10.0)

    def is_free(self, x, y):
        return (round(x), round(y)) not in self.blocked | self.unseen

    def unobstructed(self, x, y):
        return (round(x), round(y)) not in self.blocked

    def map(self, targets=((5.0, 0.0), (0.0, 6.0), (-8.0, 0.0)), observed_at=None):
        self.fsm.on_map(targets, self.is_free, self.unobstructed, observed_at)

    def tick(self, dt=0.05, **fcu):
        self.clock.now += dt
        if fcu:
            self.fcu = FcuStatus(**{**self.fcu.__dict__, **fcu})
        return self.fsm.step(self.fcu, self.pose)

    def run(self, seconds, dt=0.05, **fcu):
        commands = [self.tick(dt, **fcu)]
        commands += [self.tick(dt) for _ in range(int(round(seconds / dt)) - 1)]
        return commands

    def engaged_in_offboard(self):
        """Engage, stream until OFFBOARD is requested, then report OFFBOARD."""
        self.map()
        self.tick()
        assert self.fsm.engage() == (True, "engaged")
        commands = self.run(1.2)
        assert any(c.mode == OFFBOARD for c in commands)
        self.tick(mode=OFFBOARD)
        return commands


def test_idle_streams_a_hold_at_the_vehicle_only_when_connected_and_armed():
    h = Harness()
    assert h.tick() == Command(setpoint=(0.0, 0.0, 10.0))
    assert h.tick(armed=False) == Command()
    assert h.tick(armed=True, connected=False) == Command()
    assert h.fsm.state == IDLE


def test_engage_refused_when_disarmed_on_ground_or_disconnected():
    h = Harness()
    h.tick(armed=False)
    assert h.fsm.engage()[0] is False and "not armed" in h.fsm.engage()[1]
    h.tick(armed=True, landed_state=1)
    assert "never takes off" in h.fsm.engage()[1]
    h.tick(landed_state=2, connected=False)
    assert "not connected" in h.fsm.engage()[1]
    assert h.fsm.state == IDLE


def test_unknown_landed_state_engages_only_on_the_pilots_offboard():
    for config in ({}, {"auto_engage": True}):
        h = Harness(**config)
        h.map()
        h.tick(landed_state=0)                      # no extended_state: ground or air unknown
        assert h.fsm.state == IDLE
        assert h.fsm.engage() == (False, "landed state unknown (no extended_state): "
                                         "only the pilot's switch to OFFBOARD engages")
    h.tick(mode=OFFBOARD)                           # the pilot's own decision engages
    assert h.fsm.state == APPROACH


def test_engage_approach_offboard_only_after_one_second_of_stream():
    h = Harness()
    h.map()
    h.tick()
    assert h.fsm.engage()[0]
    assert h.fsm.engage() == (False, "already engaged (state HOLD)")
    h.pose = (0.0, 0.0, 3.0)
    first = h.tick()
    assert h.fsm.state == APPROACH and first.setpoint == (5.0, 0.0, 10.0)
    stream_start = h.fsm.stream_since
    commands = [h.tick() for _ in range(30)]
    requests = [h.clock.now - 0.05 * (30 - i - 1) for i, c in enumerate(commands) if c.mode == OFFBOARD]
    assert requests and requests[0] - stream_start >= 1.0
    assert all(c.setpoint == (5.0, 0.0, 10.0) for c in commands)


def test_stream_restarts_after_disconnection_before_offboard():
    h = Harness()
    h.map()
    h.tick()
    h.fsm.engage()
    h.run(0.8)
    h.tick(connected=False)
    assert h.fsm.stream_since is None
    commands = h.run(0.9, connected=True)
    assert not any(c.mode for c in commands)       # the 1 s count started again
    assert any(c.mode == OFFBOARD for c in h.run(0.3))


def test_offboard_requests_are_rate_limited():
    h = Harness(request_interval=1.0)
    h.map()
    h.tick()
    h.fsm.engage()
    commands = h.run(2.9)
    assert sum(c.mode == OFFBOARD for c in commands) == 2


def test_pilot_switch_to_offboard_engages():
    h = Harness()
    h.map()
    h.tick()
    h.tick(mode=OFFBOARD)
    assert h.fsm.state == APPROACH and h.fsm.reason == "target selected"


def test_failsafe_loiter_after_a_link_loss_resumes_but_a_pilots_loiter_hands_over():
    h = Harness()
    h.engaged_in_offboard()
    h.pose = (2.0, 0.0, 10.0)
    assert h.fsm.state == APPROACH
    assert h.run(3.0, connected=False)[-1] == Command()   # link lost: command nothing
    h.map()
    h.tick(connected=True)                                 # back: a late pose before the new mode
    h.tick(mode="AUTO.LOITER")                             # PX4's stream-loss failsafe
    assert h.fsm.state == APPROACH                         # resumed (held, then the target again)
    commands = h.run(1.2)
    assert all(c.setpoint is not None for c in commands)
    assert any(c.mode == OFFBOARD for c in commands)       # OFFBOARD again after a second of stream
    h.tick(mode=OFFBOARD)
    assert h.fsm.state == APPROACH
    h.tick(mode="AUTO.LOITER")                             # the link was fine: the pilot's choice
    assert h.fsm.state == IDLE and h.fsm.reason == "pilot switched to AUTO.LOITER"


def test_offboard_flown_by_another_controller_is_not_a_switch():
    h = Harness()
    h.map()
    assert h.tick(mode=OFFBOARD) == Command()       # first status already OFFBOARD: a mission flies
    h.tick(mode=OFFBOARD)
    assert h.fsm.state == IDLE
    h.tick(mode="AUTO.LOITER")
    h.tick(mode=OFFBOARD)                           # now the pilot switches
    assert h.fsm.state == APPROACH


def test_pilot_switch_to_offboard_does_not_engage_when_disabled_and_idle_is_silent():
    h = Harness(engage_on_offboard=False)
    h.map()
    assert h.tick() == Command()                    # no pre-stream: nothing to switch for
    assert h.tick(mode=OFFBOARD) == Command()       # another controller flies in OFFBOARD
    assert h.fsm.state == IDLE
    assert h.fsm.engage()[0] and h.tick().setpoint == (5.0, 0.0, 10.0)


def test_idle_is_silent_in_offboard_when_engaging_is_refused():
    h = Harness()
    h.map()
    assert h.tick(mode=OFFBOARD, landed_state=1) == Command()   # on the ground: never takes off
    assert h.fsm.state == IDLE


def test_auto_engage():
    h = Harness(auto_engage=True)
    h.map()
    h.tick()
    assert h.fsm.state == APPROACH


def test_arrival_switches_to_auto_land_and_landed_on_ground():
    h = Harness()
    h.engaged_in_offboard()
    h.pose = (4.6, 0.3, 9.7)
    command = h.tick()
    assert h.fsm.state == DESCEND and command.mode == AUTO_LAND
    assert command.setpoint == (5.0, 0.0, 9.7)      # the stream goes on for a possible abort
    h.tick(mode=AUTO_LAND)
    h.map()
    h.pose = (5.0, 0.0, 0.2)
    assert h.tick(landed_state=1) == Command()
    assert h.fsm.state == LANDED
    assert h.tick() == Command()


def test_arrival_over_a_target_only_remembered_free_waits_to_see_it_afresh():
    h = Harness()
    h.engaged_in_offboard()
    remembered = {(5, 0)}
    h.fsm.on_map([(5.0, 0.0)], h.is_free, h.unobstructed,
                 seen_afresh=lambda x, y: (round(x), round(y)) not in remembered)
    h.pose = (5.0, 0.0, 10.0)
    commands = h.run(1.0)
    assert h.fsm.state == APPROACH and h.fsm.reason == WAITING_FOR_A_FRESH_VIEW
    assert all(c.setpoint == (5.0, 0.0, 10.0) and c.mode is None for c in commands)   # hovers over it
    remembered.clear()                                  # the camera over the target sees it free
    h.fsm.on_map([(5.0, 0.0)], h.is_free, h.unobstructed, seen_afresh=lambda x, y: True)
    assert h.tick().mode == AUTO_LAND and h.fsm.state == DESCEND


def test_no_arrival_outside_tolerance_or_before_offboard():
    h = Harness(arrival_tolerance=0.5)
    h.map()
    h.tick()
    h.fsm.engage()
    h.pose = (5.0, 0.0, 10.0)
    h.tick()
    assert h.fsm.state == APPROACH                  # at the target but not in OFFBOARD yet
    h.pose = (5.0, 0.7, 10.0)
    h.tick(mode=OFFBOARD)
    assert h.fsm.state == APPROACH


def test_retarget_at_once_when_the_target_turns_unsafe_during_approach():
    h = Harness()
    h.engaged_in_offboard()
    h.blocked.add((5, 0))
    h.map()
    command = h.tick()
    assert h.fsm.state == APPROACH and h.fsm.reason == "retarget"
    assert command.setpoint == (0.0, 6.0, 10.0)


def test_no_candidate_holds_position_and_keeps_searching():
    h = Harness()
    h.engaged_in_offboard()
    h.blocked |= {(5, 0), (0, 6), (-8, 0)}
    h.map()
    h.pose = (1.0, 1.0, 10.0)
    command = h.tick()
    assert h.fsm.state == HOLD and command.setpoint == (1.0, 1.0, 10.0)
    h.blocked.clear()
    h.map()
    assert h.tick().setpoint == (5.0, 0.0, 10.0) and h.fsm.state == APPROACH


def test_stale_map_holds_and_never_begins_a_descent():
    h = Harness(map_timeout=2.0)
    h.engaged_in_offboard()
    h.pose = (2.0, 0.0, 10.0)
    h.run(2.1)
    assert h.fsm.state == HOLD and h.fsm.reason == "map stale"
    h.pose = (5.0, 0.0, 10.0)                        # over the target, but the map is stale
    commands = h.run(1.0)
    assert h.fsm.state == HOLD
    assert all(c.setpoint == (2.0, 0.0, 10.0) and c.mode is None for c in commands)
    h.map()
    h.tick()
    assert h.fsm.state == DESCEND


def test_stale_map_during_descent_aborts_and_climbs_back():
    h = Harness(map_timeout=2.0)
    h.engaged_in_offboard()
    h.pose = (5.0, 0.0, 10.0)
    h.tick()
    h.tick(mode=AUTO_LAND)
    h.pose = (5.0, 0.0, 6.0)
    h.run(2.1)
    assert h.fsm.state == ABORT and h.fsm.reason == "map stale during descent"
    command = h.tick()
    assert command.setpoint == (5.0, 0.0, 10.0)


def test_maps_without_new_observations_go_stale_hold_then_abort_the_descent():
    # The map keeps arriving (the octomap's timer) but its newest observation stops advancing
    # (the detector died): the commander holds, and aborts a descent, as on a missing map.
    h = Harness(map_timeout=2.0)
    h.engaged_in_offboard()
    observed = h.clock.now
    h.pose = (2.0, 0.0, 10.0)
    for _ in range(21):
        h.run(0.1)
        h.map(observed_at=observed)
    assert h.fsm.state == HOLD and h.fsm.reason == "map stale"
    h.map(observed_at=h.clock.now)                   # the detector is back
    h.pose = (5.0, 0.0, 10.0)
    h.tick()
    assert h.fsm.state == DESCEND
    h.tick(mode=AUTO_LAND)
    observed = h.clock.now
    for _ in range(21):
        h.run(0.1)
        h.map(observed_at=observed)
    assert h.fsm.state == ABORT and h.fsm.reason == "map stale during descent"


def test_a_future_observation_time_never_makes_a_map_fresher_than_its_arrival():
    # The replay of the last map, observation time set far ahead: it goes stale as the old map it is.
    h = Harness(map_timeout=2.0)
    h.engaged_in_offboard()
    h.pose = (5.0, 0.0, 10.0)
    h.tick()
    h.tick(mode=AUTO_LAND)
    assert h.fsm.state == DESCEND
    h.run(2.1)
    h.map(observed_at=h.clock.now + 1e6)
    h.tick()
    assert h.fsm.state == ABORT and h.fsm.reason == "map stale during descent"


def test_targets_beyond_max_target_distance_are_never_selected_nor_flown_to():
    h = Harness(max_target_distance=6.0)
    h.map(targets=((50.0, 0.0), (0.0, 6.0), (5.0, 0.0)))   # the best one lies 50 m away
    h.tick()
    h.fsm.engage()
    assert h.tick().setpoint == (0.0, 6.0, 10.0)
    assert h.fsm.within_reach((0.0, 6.0), h.pose) and not h.fsm.within_reach((50.0, 0.0), h.pose)
    h.map(targets=((50.0, 0.0),))                          # only far targets: hold, never fly there
    h.blocked.add((0, 6))
    commands = h.run(0.5)
    assert h.fsm.state == HOLD and h.fsm.reason == "target lost, no candidate"
    assert all(c.setpoint[:2] == (0.0, 0.0) for c in commands)


def test_target_unsafe_during_descent_aborts_then_retargets():
    h = Harness()
    h.engaged_in_offboard()
    h.pose = (5.0, 0.0, 10.0)
    h.tick()
    h.tick(mode=AUTO_LAND)
    h.pose = (5.0, 0.0, 5.0)
    h.blocked.add((5, 0))
    h.map()
    command = h.tick()
    assert h.fsm.state == ABORT and h.fsm.reason == "target unsafe during descent"
    assert command.setpoint == (5.0, 0.0, 10.0) and command.mode == OFFBOARD
    h.tick(mode=OFFBOARD)
    h.pose = (5.0, 0.0, 9.5)
    command = h.tick()
    assert h.fsm.state == APPROACH and command.setpoint == (0.0, 6.0, 10.0)


def test_descent_goes_on_when_the_radius_turns_unknown_but_not_occupied():
    h = Harness()
    h.engaged_in_offboard()
    h.pose = (5.0, 0.0, 10.0)
    h.tick()
    h.tick(mode=AUTO_LAND)
    h.pose = (5.0, 0.0, 0.5)
    h.unseen.add((5, 0))                            # the shrinking footprint left the radius unknown
    h.map()
    h.tick()
    assert h.fsm.state == DESCEND
    h.tick(landed_state=1)
    assert h.fsm.state == LANDED


class Walker:
    """One tracked person walking in a straight line, as the commander's ``paths_reach`` sees it."""

    def __init__(self, clock, start, velocity, radius=2.0):
        self.clock, self.start, self.velocity, self.radius, self.t0 = clock, start, velocity, radius, clock()
        self.calls = []

    def __call__(self, point, start, end):
        self.calls.append((start - self.clock(), end - self.clock()))
        state = [[*self.start, *self.velocity]]
        return paths_reach(state, point, self.radius, start - self.t0, end - self.t0)


def descending(**config):
    h = Harness(**config)
    h.engaged_in_offboard()
    h.pose = (5.0, 0.0, 10.0)
    h.map()
    h.tick()
    h.tick(mode=AUTO_LAND if h.fsm.config.descent == "auto_land" else OFFBOARD)
    assert h.fsm.state == DESCEND
    return h


def test_walker_predicted_at_the_target_aborts_the_descent():
    h = descending()
    h.pose = (5.0, 0.0, 4.2)                         # 6 s left, 8 s with the margin
    h.fsm.on_tracks(Walker(h.clock, (14.0, 0.0), (-1.0, 0.0)))   # in the radius after 7 s: aborts
    command = h.tick()
    assert h.fsm.state == ABORT and h.fsm.reason == PREDICTED_INTRUSION and command.mode == OFFBOARD
    assert h.fsm.paths_reach.calls[-1] == pytest.approx((0.0, 4.2 / 0.7 + 2.0))


def test_walker_beyond_touchdown_and_margin_lets_the_descent_go_on():
    h = descending()
    h.pose = (5.0, 0.0, 2.1)                         # 3 s left, 5 s with the margin
    h.fsm.on_tracks(Walker(h.clock, (14.0, 0.0), (-1.0, 0.0)))   # in the radius only after 7 s
    h.tick()
    assert h.fsm.state == DESCEND
    h.tick(landed_state=1)
    assert h.fsm.state == LANDED


def test_the_choice_and_the_approach_leave_predicted_paths_to_the_map():
    h = Harness()
    walker = Walker(h.clock, (17.0, 0.0), (-1.0, 0.0))
    h.fsm.on_tracks(walker)
    h.engaged_in_offboard()
    assert h.fsm.target == (5.0, 0.0) and walker.calls == []


def test_offboard_descent_times_touchdown_by_descent_rate():
    h = descending(descent="offboard", descent_rate=2.0, touchdown_margin=1.0)
    walker = Walker(h.clock, (30.0, 30.0), (0.0, 0.0))
    h.fsm.on_tracks(walker)
    h.pose = (5.0, 0.0, 8.0)
    h.tick()
    assert h.fsm.state == DESCEND and walker.calls[-1] == pytest.approx((0.0, 8.0 / 2.0 + 1.0))
    assert h.fsm.touchdown_in(-0.5) == 1.0


def test_unseen_target_is_never_chosen_for_approach():
    h = Harness()
    h.unseen.add((5, 0))
    h.engaged_in_offboard()
    assert h.fsm.target == (0.0, 6.0)


def test_descent_map_age_is_the_time_an_unseen_walker_takes_from_the_safety_radius_to_the_target():
    assert descent_map_age(2.0, 1.5) == pytest.approx(1.333, abs=1e-3)
    assert FsmConfig().max_descent_map_age == pytest.approx(descent_map_age(2.0, 1.5))


def test_a_map_older_than_max_descent_map_age_pauses_the_last_part_of_the_descent_until_a_fresh_one():
    h = descending(max_descent_map_age=1.0, map_timeout=3.0)   # the last 0.7 m at 0.7 m/s
    h.pose = (5.0, 0.0, 6.0)
    h.map()
    commands = h.run(1.5)                            # higher up an older map does not pause it
    assert all(c.mode is None for c in commands) and h.fsm.state == DESCEND and h.fsm.reason == "arrived"
    h.map()
    h.pose = (5.0, 0.0, 0.6)
    commands = h.run(0.95)
    assert all(c.mode is None for c in commands) and h.fsm.state == DESCEND
    command = h.run(0.1)[-1]                         # 1.05 s old, 0.86 s from the ground: hold 0.6 m
    assert h.fsm.state == DESCEND and h.fsm.reason.startswith("descent paused: map 1.0")
    assert command.setpoint == (5.0, 0.0, 0.6) and command.mode == OFFBOARD
    h.pose = (5.0, 0.0, 0.5)                         # the vehicle still sinking as the switch takes effect
    commands = h.run(1.0, mode=OFFBOARD)
    assert all(c.setpoint == (5.0, 0.0, 0.6) and c.mode is None for c in commands)
    h.map()                                          # a fresh map: AUTO.LAND again at once
    command = h.tick()
    assert h.fsm.state == DESCEND and h.fsm.reason == "descent resumed" and command.mode == AUTO_LAND
    h.run(3.1)                                       # no map past map_timeout: the pause ends in an abort
    assert h.fsm.state == ABORT and h.fsm.reason == "map stale during descent"


def test_a_paused_offboard_descent_resumes_from_the_altitude_it_held():
    h = descending(descent="offboard", descent_rate=2.0, max_descent_map_age=0.5)   # the last 1 m
    for _ in range(9):                               # 9 m down on fresh maps
        h.map()
        command = h.run(0.5)[-1]
    assert command.setpoint[2] == pytest.approx(1.0, abs=0.11)
    h.pose = (5.0, 0.0, 0.9)
    paused = h.run(1.0)
    assert {c.setpoint[2] for c in paused[1:]} == {0.9}   # holds where the vehicle was
    h.map()
    command = h.run(0.2)[-1]                         # down from 0.9 m, not from where the clock says
    assert command.setpoint[2] == pytest.approx(0.5, abs=0.11) and h.fsm.state == DESCEND


def test_offboard_descent_ramps_the_setpoint_down():
    h = Harness(descent="offboard", descent_rate=2.0)
    h.engaged_in_offboard()
    h.pose = (5.0, 0.0, 10.0)
    h.tick()
    assert h.fsm.state == DESCEND
    h.map()
    command = h.run(1.0)[-1]
    assert command.setpoint[2] == pytest.approx(8.0, abs=0.11) and command.mode is None
    for _ in range(5):
        h.map()
        command = h.run(1.0)[-1]
    assert command.setpoint[2] == 0.0 and h.fsm.state == DESCEND


def test_pilot_mode_change_disengages():
    h = Harness()
    h.engaged_in_offboard()
    h.tick(mode="POSCTL")
    assert h.fsm.state == IDLE and h.fsm.reason == "pilot switched to POSCTL"
    assert h.tick().mode is None


def test_own_late_mode_request_after_an_abort_is_not_a_pilot_switch():
    """DESCEND asks for AUTO.LAND, the next map aborts at once (still in OFFBOARD); the AUTO.LAND
    request, already on its way, takes effect afterwards: the machine asks for OFFBOARD again
    instead of disengaging (and landing by someone it saw). A later switch is the pilot's."""
    h = Harness()
    h.engaged_in_offboard()
    h.pose = (5.0, 0.0, 10.0)
    assert h.tick().mode == AUTO_LAND and h.fsm.state == DESCEND
    h.blocked.add((5, 0))
    h.map()
    h.tick()
    assert h.fsm.state == ABORT
    command = h.tick(mode=AUTO_LAND)
    assert h.fsm.state == ABORT and command.mode == OFFBOARD
    h.tick(mode=OFFBOARD)
    h.run(1.1)
    h.tick(mode=AUTO_LAND)
    assert h.fsm.state == IDLE and h.fsm.reason == "pilot switched to AUTO.LAND"


def test_disarm_during_approach_disengages_and_during_descent_lands():
    h = Harness()
    h.engaged_in_offboard()
    h.tick(armed=False)
    assert h.fsm.state == IDLE
    h = Harness()
    h.engaged_in_offboard()
    h.pose = (5.0, 0.0, 10.0)
    h.tick()
    h.tick(mode=AUTO_LAND)
    h.tick(armed=False)
    assert h.fsm.state == LANDED


def test_landed_stays_until_the_pilot_arms_again():
    h = Harness()
    h.engaged_in_offboard()
    h.pose = (5.0, 0.0, 10.0)
    h.tick()
    h.pose = (5.0, 0.0, 0.0)
    h.tick(mode=AUTO_LAND, landed_state=1)
    assert h.fsm.state == LANDED
    assert h.tick(armed=False) == Command() and h.fsm.state == LANDED   # PX4 disarms after touchdown
    assert h.fsm.engage() == (False, "already engaged (state LANDED)")
    assert h.tick(armed=True) == Command(setpoint=(5.0, 0.0, 0.0))      # a new flight: IDLE again
    assert h.fsm.state == IDLE and h.fsm.reason == "armed again after landing"
    assert "never takes off" in h.fsm.engage()[1]                       # still on the ground


def test_fcu_disconnected_commands_nothing_while_engaged():
    h = Harness()
    h.engaged_in_offboard()
    assert h.tick(connected=False) == Command()
    assert h.fsm.state == APPROACH
    assert h.tick(connected=True).setpoint == (5.0, 0.0, 10.0)


def test_no_pose_commands_nothing():
    h = Harness()
    h.pose = None
    assert h.tick() == Command()


def test_bad_descent_is_refused():
    with pytest.raises(ValueError, match="descent"):
        LandingStateMachine(FsmConfig(descent="parachute"), Clock())
