"""The vehicle emulator's core on a controlled clock: PX4 mode encoding, the OFFBOARD stream
check, stream loss -> AUTO.LOITER, kinematic limits, AUTO.TAKEOFF, AUTO.LAND, land detector and
auto-disarm."""
import dataclasses
import math

import numpy as np
import pytest

from safety_pipeline.sim.vehicle import (ACCEPTED, DENIED, IN_AIR, LANDING, ON_GROUND, PX4_MODES,
                                         TEMPORARILY_REJECTED, UNSUPPORTED, Vehicle, VehicleConfig,
                                         px4_custom_mode, px4_mode_name)

DT = 0.02


class Clock:
    def __init__(self):
        self.now = 0.0


def run(vehicle, clock, seconds, setpoint=None, yaw=None):
    """Step ``seconds`` at 50 Hz, streaming ``setpoint`` (NED) every step when given."""
    for _ in range(int(round(seconds / DT))):
        clock.now += DT
        if setpoint is not None:
            vehicle.set_position_target(clock.now, setpoint, yaw)
        vehicle.step(clock.now)


def airborne(altitude=5.0):
    """A vehicle flying OFFBOARD at ``altitude`` m, and its clock."""
    vehicle, clock = Vehicle(), Clock()
    vehicle.step(0.0)
    target = (0.0, 0.0, -altitude)
    run(vehicle, clock, 1.2, target)
    assert vehicle.request_mode(clock.now, "OFFBOARD")[0] == ACCEPTED
    assert vehicle.request_arming(clock.now, True)[0] == ACCEPTED
    run(vehicle, clock, 10.0, target)
    assert vehicle.position[2] == pytest.approx(-altitude, abs=0.05)
    return vehicle, clock


# ---- PX4 custom modes ----------------------------------------------------------------------

@pytest.mark.parametrize("name, main, sub", [
    ("MANUAL", 1, 0), ("ALTCTL", 2, 0), ("POSCTL", 3, 0), ("OFFBOARD", 6, 0), ("STABILIZED", 7, 0),
    ("AUTO.READY", 4, 1), ("AUTO.TAKEOFF", 4, 2), ("AUTO.LOITER", 4, 3), ("AUTO.MISSION", 4, 4),
    ("AUTO.RTL", 4, 5), ("AUTO.LAND", 4, 6), ("AUTO.PRECLAND", 4, 9)])
def test_px4_mode_encoding_matches_px4_custom_mode_layout(name, main, sub):
    custom = px4_custom_mode(name)
    assert custom == (main << 16) | (sub << 24)
    assert px4_mode_name(custom) == name


def test_every_mode_round_trips_and_unknown_values_read_as_cmode():
    assert {px4_mode_name(px4_custom_mode(name)) for name in PX4_MODES} == set(PX4_MODES)
    assert len({px4_custom_mode(name) for name in PX4_MODES}) == len(PX4_MODES)
    assert px4_mode_name(4 << 16) == f"CMODE({4 << 16})"            # AUTO without a sub mode
    assert px4_mode_name((3 << 16) | (1 << 24)) == f"CMODE({(3 << 16) | (1 << 24)})"  # POSCTL.ORBIT
    assert px4_mode_name(42 << 16) == f"CMODE({42 << 16})"
    with pytest.raises(ValueError, match="unknown PX4 mode 'AUTO.FLY'"):
        px4_custom_mode("AUTO.FLY")


# ---- OFFBOARD stream check -----------------------------------------------------------------

def test_offboard_refused_without_stream_and_after_too_short_a_stream():
    vehicle, clock = Vehicle(), Clock()
    vehicle.step(0.0)
    result, reason = vehicle.request_mode(0.0, "OFFBOARD")
    assert result == TEMPORARILY_REJECTED and "2 Hz" in reason
    run(vehicle, clock, 0.8, (0.0, 0.0, -3.0))
    assert vehicle.request_mode(clock.now, "OFFBOARD")[0] == TEMPORARILY_REJECTED
    run(vehicle, clock, 0.3, (0.0, 0.0, -3.0))
    assert vehicle.request_mode(clock.now, "OFFBOARD")[0] == ACCEPTED
    assert vehicle.mode == "OFFBOARD"


def test_offboard_needs_at_least_two_hertz():
    vehicle, clock = Vehicle(), Clock()
    for _ in range(6):  # 1.67 Hz for 3 s: every gap 0.6 s breaks the stream
        clock.now += 0.6
        vehicle.set_position_target(clock.now, (0.0, 0.0, -3.0))
        vehicle.step(clock.now)
    assert vehicle.request_mode(clock.now, "OFFBOARD")[0] == TEMPORARILY_REJECTED
    for _ in range(4):  # 2.5 Hz for 1.2 s
        clock.now += 0.4
        vehicle.set_position_target(clock.now, (0.0, 0.0, -3.0))
        vehicle.step(clock.now)
    assert vehicle.request_mode(clock.now, "OFFBOARD")[0] == ACCEPTED


def test_stream_loss_switches_to_loiter_and_holds_the_braking_point():
    vehicle, clock = airborne()
    run(vehicle, clock, 1.5, (20.0, 0.0, -5.0))  # flying north
    assert vehicle.velocity[0] > 1.0
    run(vehicle, clock, 0.48)
    assert vehicle.mode == "OFFBOARD"
    run(vehicle, clock, 0.06)
    assert vehicle.mode == "AUTO.LOITER"
    assert any("stream lost" in e for e in vehicle.events)
    run(vehicle, clock, 8.0)
    hold = vehicle.position.copy()
    run(vehicle, clock, 2.0)
    np.testing.assert_allclose(vehicle.position, hold, atol=0.02)
    assert np.linalg.norm(vehicle.velocity) < 0.05
    assert vehicle.armed and vehicle.landed_state == IN_AIR


def test_unmodelled_and_unknown_modes_are_unsupported():
    vehicle = Vehicle()
    assert vehicle.request_mode(0.0, "AUTO.MISSION") == (UNSUPPORTED, "mode AUTO.MISSION is not modelled by the emulator")
    assert vehicle.request_mode(0.0, "BOGUS")[0] == UNSUPPORTED
    assert vehicle.mode == "POSCTL"


# ---- arming --------------------------------------------------------------------------------

def test_arming_rules():
    vehicle, clock = Vehicle(), Clock()
    vehicle.step(0.0)
    assert vehicle.request_mode(0.0, "AUTO.LAND")[0] == ACCEPTED
    assert vehicle.request_arming(0.0, True)[0] == DENIED  # not in AUTO.LAND
    assert vehicle.request_mode(0.0, "POSCTL")[0] == ACCEPTED
    assert vehicle.request_arming(0.0, True)[0] == ACCEPTED
    assert vehicle.request_arming(0.0, False)[0] == ACCEPTED  # on the ground
    flying, clock = airborne()
    result, reason = flying.request_arming(clock.now, False)
    assert result == DENIED and "not landed" in reason and flying.armed


# ---- kinematics ----------------------------------------------------------------------------

def test_velocity_and_acceleration_limits_hold_and_the_target_is_reached_without_overshoot():
    vehicle, clock = airborne()
    config = vehicle.config
    previous = vehicle.velocity.copy()
    max_speed = max_accel = 0.0
    overshoot = 0.0
    for _ in range(int(20.0 / DT)):
        clock.now += DT
        vehicle.set_position_target(clock.now, (40.0, 0.0, -5.0))
        vehicle.step(clock.now)
        max_speed = max(max_speed, np.linalg.norm(vehicle.velocity[:2]))
        max_accel = max(max_accel, np.linalg.norm(vehicle.velocity[:2] - previous[:2]) / DT)
        overshoot = max(overshoot, vehicle.position[0] - 40.0)
        previous = vehicle.velocity.copy()
    assert max_speed == pytest.approx(config.max_speed_xy, rel=0.01)
    assert max_accel <= config.max_accel_xy * 1.001
    assert overshoot < 0.05
    assert vehicle.position[0] == pytest.approx(40.0, abs=0.05)


def test_climb_rate_limit_and_yaw_rate_limit():
    vehicle, clock = airborne(2.0)
    top = []
    for _ in range(int(3.0 / DT)):
        clock.now += DT
        vehicle.set_position_target(clock.now, (0.0, 0.0, -30.0), math.pi / 2)
        vehicle.step(clock.now)
        top.append(-vehicle.velocity[2])
    assert max(top) == pytest.approx(vehicle.config.max_speed_up, rel=0.01)
    assert vehicle.yaw == pytest.approx(min(math.pi / 2, vehicle.config.max_yaw_rate * 3.0), abs=0.03)


def test_tilt_follows_acceleration():
    vehicle, clock = airborne()
    run(vehicle, clock, 1.0, (30.0, 0.0, -5.0))  # accelerating north with yaw 0: nose down
    assert vehicle.pitch == pytest.approx(-math.atan(vehicle.config.max_accel_xy / 9.81), abs=0.02)
    assert abs(vehicle.roll) < 1e-6


def cruise_pitches(attitude_time_constant):
    """Pitch (deg) at every step of 8 s cruising north at 3 m/s behind a carrot setpoint that
    moves every third step (a 17 Hz stream on 50 Hz steps), after 5 s of settling."""
    vehicle, clock = airborne()
    vehicle.config = dataclasses.replace(vehicle.config, attitude_time_constant=attitude_time_constant)
    carrot, pitches = vehicle.position.copy(), []
    for i in range(int(13.0 / DT)):
        clock.now += DT
        if i % 3 == 0:
            carrot = carrot + np.array([3.0 * 3 * DT, 0.0, 0.0])
        vehicle.set_position_target(clock.now, carrot, 0.0)
        vehicle.step(clock.now)
        pitches.append(math.degrees(vehicle.pitch))
    assert vehicle.velocity[0] == pytest.approx(3.0, abs=0.1)
    return np.array(pitches[int(5.0 / DT):])


def test_attitude_lags_the_acceleration_bursts_of_a_stepping_setpoint():
    # The kinematics reach the carrot's speed in bursts at the acceleration limit; a tilt that
    # followed them at once would swing the camera by a whole limit tilt from one step to the next.
    assert np.abs(np.diff(cruise_pitches(0.0))).max() > 20.0
    pitches = cruise_pitches(VehicleConfig().attitude_time_constant)
    assert np.abs(np.diff(pitches)).max() < 3.0
    assert np.abs(pitches).max() < 3.0


# ---- take-off, landing ---------------------------------------------------------------------

def test_auto_takeoff_climbs_to_takeoff_altitude_then_loiters():
    vehicle, clock = Vehicle(config=VehicleConfig(takeoff_altitude=3.0)), Clock()
    vehicle.step(0.0)
    assert vehicle.request_mode(0.0, "AUTO.TAKEOFF")[0] == ACCEPTED
    assert vehicle.request_arming(0.0, True)[0] == ACCEPTED
    run(vehicle, clock, 8.0)
    assert vehicle.mode == "AUTO.LOITER"
    assert -vehicle.position[2] == pytest.approx(3.0, abs=0.1)


def test_auto_land_descends_at_land_speed_detects_landing_and_disarms():
    vehicle, clock = airborne(5.0)
    run(vehicle, clock, 0.2)  # stream stops: the vehicle is in AUTO.LOITER before the request anyway
    assert vehicle.request_mode(clock.now, "AUTO.LAND")[0] == ACCEPTED
    heights, states = [], []
    while clock.now < 30.0 and vehicle.armed:
        run(vehicle, clock, DT)
        heights.append(-vehicle.position[2])
        states.append(vehicle.landed_state)
    assert not vehicle.armed
    rates = -np.diff(heights) / DT
    assert rates.max() == pytest.approx(0.7, abs=0.01)
    assert LANDING in states and states[-1] == ON_GROUND
    touchdown = next(i for i, h in enumerate(heights) if h <= 0.0) * DT
    landed = states.index(ON_GROUND) * DT
    disarmed = len(heights) * DT
    assert touchdown == pytest.approx(5.0 / 0.7, abs=0.8)
    assert landed - touchdown == pytest.approx(vehicle.config.land_detect_time, abs=0.1)
    assert disarmed - landed == pytest.approx(vehicle.config.disarm_delay, abs=0.1)
    assert "Auto-disarmed after landing" in vehicle.events


def test_offboard_descent_to_the_ground_is_detected_too_but_arming_on_ground_is_no_landing():
    vehicle, clock = Vehicle(), Clock()
    vehicle.step(0.0)
    run(vehicle, clock, 1.2, (0.0, 0.0, 0.0))
    vehicle.request_mode(clock.now, "OFFBOARD")
    vehicle.request_arming(clock.now, True)
    run(vehicle, clock, 5.0, (0.0, 0.0, 0.0))  # armed, never took off: stays armed
    assert vehicle.armed and vehicle.landed_state == ON_GROUND
    run(vehicle, clock, 4.0, (0.0, 0.0, -2.0))
    assert vehicle.landed_state == IN_AIR
    run(vehicle, clock, 15.0, (0.0, 0.0, 0.0))
    assert vehicle.landed_state == ON_GROUND and not vehicle.armed
