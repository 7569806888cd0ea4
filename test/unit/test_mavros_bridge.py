"""The bridge's pure parts (fcu_url, NED<->ENU) and the bridge against the vehicle emulator over
real MAVLink 2 on loopback UDP (and a pseudo-terminal for serial): mode refusals and acceptance,
stream loss, landing, foreign and garbage traffic, link loss and a vehicle restart."""
import math
import os
import socket
import struct
import threading
import time
import tty

import numpy as np
import pytest
from pymavlink.dialects.v20 import common as mavlink
from scipy.spatial.transform import Rotation

from safety_pipeline.sim.mavlink_bridge import (Bridge, SetpointError, attitude_from_quaternion, enu_to_ned,
                                                ned_to_enu)
from safety_pipeline.sim.mavlink_link import (FcuUrl, FcuUrlError, MavlinkEndpoint, SerialTransport,
                                              UdpTransport, parse_fcu_url, signing_key)
from safety_pipeline.sim.vehicle import ACCEPTED, ON_GROUND, TEMPORARILY_REJECTED, Vehicle, VehicleConfig
from safety_pipeline.sim.vehicle_mavlink import DATUM, VehicleEmulator


# ---- fcu_url --------------------------------------------------------------------------------

@pytest.mark.parametrize("url, expected", [
    ("udp://:14540@127.0.0.1:14557", FcuUrl("udp", bind=("0.0.0.0", 14540), remote=("127.0.0.1", 14557))),
    ("udp://@192.168.1.5:14550", FcuUrl("udp", bind=("0.0.0.0", 14555), remote=("192.168.1.5", 14550))),
    ("udp://127.0.0.1:14600@", FcuUrl("udp", bind=("127.0.0.1", 14600), remote=None)),
    ("udp://@10.0.0.2", FcuUrl("udp", bind=("0.0.0.0", 14555), remote=("10.0.0.2", 14550))),
    ("udp://:14540@127.0.0.1:14557/?ids=2,191", FcuUrl("udp", bind=("0.0.0.0", 14540),
                                                        remote=("127.0.0.1", 14557), ids=(2, 191))),
    ("serial:///dev/ttyACM0:57600", FcuUrl("serial", device="/dev/ttyACM0", baud=57600)),
    ("serial:///dev/ttyUSB0", FcuUrl("serial", device="/dev/ttyUSB0", baud=57600)),
    ("serial-hwfc:///dev/ttyS1:921600", FcuUrl("serial", device="/dev/ttyS1", baud=921600, flow_control=True)),
    ("/dev/ttyACM0:115200", FcuUrl("serial", device="/dev/ttyACM0", baud=115200)),
])
def test_fcu_url_parsed_as_mavros_writes_it(url, expected):
    assert parse_fcu_url(url) == expected


@pytest.mark.parametrize("url, message", [
    ("", "fcu_url is empty"),
    ("localhost:14540", "has no scheme"),
    ("udp://:14540", "needs '@'"),
    ("udp://:99999@127.0.0.1:14557", "bind port '99999' is not a number in 1..65535"),
    ("udp://:14540@127.0.0.1:port", "remote port 'port'"),
    ("tcp://127.0.0.1:5760", "scheme 'tcp' is not supported"),
    ("serial://ttyACM0:57600", "expected serial:///path/to/device"),
    ("serial:///dev/ttyACM0:fast", "baud rate 'fast'"),
    ("udp://:14540@127.0.0.1:14557?ids=1", "?ids=SYSID,COMPID"),
])
def test_unusable_fcu_url_refused_naming_the_problem(url, message):
    with pytest.raises(FcuUrlError, match=message.replace("?", r"\?").replace("(", r"\(")):
        parse_fcu_url(url)


def test_port_in_use_and_missing_serial_device_are_clear_errors():
    with UdpTransport(("127.0.0.1", 0)).socket as taken:
        port = taken.getsockname()[1]
        with pytest.raises(FcuUrlError, match=f"cannot bind UDP 127.0.0.1:{port}"):
            UdpTransport(("127.0.0.1", port))
    with pytest.raises(FcuUrlError, match="cannot open serial device /dev/does-not-exist"):
        SerialTransport("/dev/does-not-exist", 57600)


# ---- NED <-> ENU ----------------------------------------------------------------------------

def test_ned_enu_positions_and_headings():
    position, _ = ned_to_enu((1.0, 2.0, -3.0))
    np.testing.assert_allclose(position, (2.0, 1.0, 3.0))
    north = Rotation.from_euler("ZYX", (0.0, 0.0, 0.0))            # NED yaw 0: facing north
    _, enu = ned_to_enu((0, 0, 0), north)
    np.testing.assert_allclose(enu.apply((1.0, 0.0, 0.0)), (0.0, 1.0, 0.0), atol=1e-12)  # forward = +y (north)
    _, enu = ned_to_enu((0, 0, 0), Rotation.from_euler("ZYX", (math.pi / 2, 0.0, 0.0)))  # facing east
    np.testing.assert_allclose(enu.as_euler("ZYX"), (0.0, 0.0, 0.0), atol=1e-12)
    # nose up (FRD pitch +) is FLU pitch -, right wing down (roll +) stays roll +
    _, enu = ned_to_enu((0, 0, 0), Rotation.from_euler("ZYX", (0.0, 0.1, 0.2)))
    np.testing.assert_allclose(enu.as_euler("ZYX"), (math.pi / 2, -0.1, 0.2), atol=1e-12)


def test_ned_enu_round_trip():
    rng = np.random.default_rng(3)
    for _ in range(50):
        position, attitude = rng.normal(size=3) * 10, Rotation.random(random_state=rng)
        back, back_attitude = enu_to_ned(*ned_to_enu(position, attitude))
        np.testing.assert_allclose(back, position, atol=1e-12)
        assert (back_attitude * attitude.inv()).magnitude() < 1e-9


# ---- bridge against the emulator over loopback UDP ---------------------------------------------

SPEED = 2.0  # the emulator's clock runs this many times faster than the wall (sim time)


class RunningEmulator:
    """The emulator stepped at 100 Hz (wall) in a thread on a clock SPEED times the wall's."""

    def __init__(self, port=0, config=None, remote=None, signing_key=None):
        self.endpoint = MavlinkEndpoint(UdpTransport(("127.0.0.1", port), remote), 1, 1, signing_key=signing_key)
        self.port = self.endpoint.transport.socket.getsockname()[1]
        self.emulator = VehicleEmulator(Vehicle(config=config or VehicleConfig()), self.endpoint, log=lambda text: None)
        self.vehicle = self.emulator.vehicle
        self.stop = threading.Event()
        self.start = time.monotonic()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def now(self):
        return SPEED * (time.monotonic() - self.start)

    def _run(self):
        while not self.stop.is_set():
            self.emulator.step(self.now())
            time.sleep(0.01)

    def close(self):
        self.stop.set()
        self.thread.join()
        self.endpoint.close()


class Recorder:
    def __init__(self):
        self.states, self.landed, self.poses, self.texts = [], [], [], []

    def kwargs(self):
        return dict(on_state=lambda s: self.states.append((s.connected, s.armed, s.mode)),
                    on_extended_state=lambda vtol, landed: self.landed.append(landed),
                    on_pose=lambda p, a, v: self.poses.append(p), on_text=lambda sev, t: self.texts.append(t))


def wait_for(condition, timeout, what):
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.01)


@pytest.fixture
def link():
    vehicle = RunningEmulator()
    record = Recorder()
    bridge = Bridge(MavlinkEndpoint(UdpTransport(("127.0.0.1", 0), ("127.0.0.1", vehicle.port)), 1, 240,
                                    peer_system=1), conn_timeout=1.0, **record.kwargs()).start()
    wait_for(lambda: bridge.state.connected and record.poses, 3.0, "the bridge to connect")
    yield vehicle, bridge, record
    bridge.close()
    vehicle.close()


def stream(bridge, position, seconds, rate=20.0):
    for _ in range(int(seconds * rate)):
        bridge.send_setpoint(position)
        time.sleep(1.0 / rate)


def take_off(bridge, record, altitude):
    stream(bridge, (0.0, 0.0, altitude), 0.75)  # 1.5 s of emulator time
    assert bridge.set_mode("OFFBOARD") == ACCEPTED
    assert bridge.arm(True) == ACCEPTED
    deadline = time.monotonic() + 5.0
    while abs(record.poses[-1][2] - altitude) > 0.1:
        assert time.monotonic() < deadline, f"no take-off: {record.poses[-1]}"
        stream(bridge, (0.0, 0.0, altitude), 0.1)


def test_offboard_refused_without_the_stream_and_accepted_with_it(link):
    vehicle, bridge, record = link
    assert record.states[-1] == (True, False, "POSCTL")
    assert bridge.set_mode("OFFBOARD") == TEMPORARILY_REJECTED
    wait_for(lambda: any("OFFBOARD refused" in t for t in record.texts), 1.0, "the refusal text")
    assert vehicle.vehicle.mode == "POSCTL"
    stream(bridge, (0.0, 0.0, 2.0), 0.75)
    assert bridge.set_mode("OFFBOARD") == ACCEPTED
    wait_for(lambda: record.states[-1][2] == "OFFBOARD", 1.0, "OFFBOARD in the heartbeat")


def test_stream_loss_switches_to_loiter_in_flight(link):
    vehicle, bridge, record = link
    take_off(bridge, record, 3.0)
    stream(bridge, (4.0, -2.0, 3.0), 0.5)
    assert record.states[-1] == (True, True, "OFFBOARD")
    time.sleep(0.5)  # 1 s of emulator time without setpoints
    wait_for(lambda: record.states[-1][2] == "AUTO.LOITER", 1.0, "AUTO.LOITER")
    assert any("stream lost" in t for t in record.texts)
    assert record.states[-1][1] and record.poses[-1][2] > 2.5  # still armed, still flying


def test_auto_land_lands_and_disarms_where_it_was(link):
    vehicle, bridge, record = link
    take_off(bridge, record, 3.0)
    stream(bridge, (3.0, 4.0, 3.0), 1.5)  # ENU: 3 m east, 4 m north
    assert bridge.set_mode("AUTO.LAND") == ACCEPTED
    wait_for(lambda: record.states[-1][1] is False, 6.0, "auto-disarm")
    assert record.landed[-1] == ON_GROUND
    x, y, z = record.poses[-1]
    assert z == pytest.approx(0.0, abs=0.01)
    assert math.hypot(x - 3.0, y - 4.0) < 0.5
    np.testing.assert_allclose(vehicle.vehicle.position[:2], (y, x), atol=1e-3)  # NED on the vehicle


def test_home_is_where_the_vehicle_armed(link):
    vehicle, bridge, record = link
    homes = []
    bridge.on_home = lambda position, geo: homes.append((position, geo))
    wait_for(lambda: homes, 2.0, "HOME_POSITION")
    np.testing.assert_allclose(homes[-1][0], (0.0, 0.0, 0.0), atol=1e-6)
    np.testing.assert_allclose(homes[-1][1], DATUM, atol=1e-6)
    take_off(bridge, record, 3.0)
    stream(bridge, (3.0, 4.0, 3.0), 1.5)  # ENU: 3 m east, 4 m north
    assert bridge.set_mode("AUTO.LAND") == ACCEPTED
    wait_for(lambda: record.states[-1][1] is False, 6.0, "auto-disarm")
    np.testing.assert_allclose(homes[-1][0], (0.0, 0.0, 0.0), atol=0.01)   # home stays until the next arming
    take_off(bridge, record, 3.0)   # from where it landed
    wait_for(lambda: math.hypot(homes[-1][0][0] - 3.0, homes[-1][0][1] - 4.0) < 0.5, 2.0, "home at the new take-off")
    latitude, longitude, _altitude = homes[-1][1]
    assert latitude - DATUM[0] == pytest.approx(math.degrees(4.0 / 6378137.0), rel=0.15)   # 4 m north
    assert longitude > DATUM[1]                                                          # 3 m east


def armed_offboard_heartbeat(mav):
    return mav.heartbeat_encode(mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_PX4,
                                mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | mavlink.MAV_MODE_FLAG_SAFETY_ARMED,
                                6 << 16, 4)


def test_foreign_system_and_garbage_are_ignored_and_counted(link):
    """Another system and noise on the vehicle's own address (a shared radio link)."""
    vehicle, bridge, record = link
    intruder = mavlink.MAVLink(None, srcSystem=7, srcComponent=1)
    sender = vehicle.endpoint.transport.socket
    bridge_port = bridge.endpoint.transport.socket.getsockname()[1]
    for _ in range(5):
        sender.sendto(armed_offboard_heartbeat(intruder).pack(intruder), ("127.0.0.1", bridge_port))
        sender.sendto(os.urandom(64).replace(b"\xfd", b"\x00").replace(b"\xfe", b"\x00"),
                      ("127.0.0.1", bridge_port))
    wait_for(lambda: bridge.endpoint.foreign >= 5 and bridge.endpoint.garbage >= 5, 2.0, "the counters")
    time.sleep(0.2)
    assert record.states[-1] == (True, False, "POSCTL")  # the intruder's armed OFFBOARD ignored
    assert bridge.endpoint.transport.remote == ("127.0.0.1", vehicle.port)  # the peer was not hijacked
    stream(bridge, (0.0, 0.0, 2.0), 0.75)
    assert bridge.set_mode("OFFBOARD") == ACCEPTED  # and the link still works


def test_link_loss_reported_within_two_seconds_and_vehicle_restart_recovers(link):
    vehicle, bridge, record = link
    port = vehicle.port
    vehicle.close()
    lost = time.monotonic()
    wait_for(lambda: not bridge.state.connected, 2.0, "connected to go false")
    assert time.monotonic() - lost < 2.0
    assert record.states[-1][0] is False
    assert bridge.set_mode("AUTO.LAND") is None  # nothing to command
    restarted = RunningEmulator(port)
    try:
        wait_for(lambda: bridge.state.connected, 3.0, "the bridge to reconnect")
        stream(bridge, (0.0, 0.0, 2.0), 0.75)
        assert bridge.set_mode("OFFBOARD") == ACCEPTED
    finally:
        restarted.close()


class PtyVehicle:
    """The emulator behind a pseudo-terminal (on the master side, as a flight controller's UART);
    ``device`` is the slave's path for the bridge."""

    def __init__(self):
        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)  # a UART does not echo (a fresh pseudo-terminal would, until opened)
        self.device = os.ttyname(self.slave)
        self.emulator = VehicleEmulator(Vehicle(), MavlinkEndpoint(_FdTransport(self.master), 1, 1),
                                        log=lambda text: None)
        self.stop = threading.Event()
        self.start = time.monotonic()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        while not self.stop.is_set():
            self.emulator.step(time.monotonic() - self.start)
            time.sleep(0.01)

    def close(self):  # unplugged: the pseudo-terminal goes away
        self.stop.set()
        self.thread.join()
        os.close(self.slave)
        os.close(self.master)


def test_bridge_over_a_serial_line():
    """serial:// against the emulator on a pseudo-terminal."""
    vehicle = PtyVehicle()
    record = Recorder()
    url = parse_fcu_url(f"serial://{vehicle.device}:115200")
    bridge = Bridge(MavlinkEndpoint(SerialTransport(url.device, url.baud), 1, 240, peer_system=1),
                    **record.kwargs()).start()
    try:
        wait_for(lambda: bridge.state.connected and record.poses, 3.0, "a serial connection")
        assert record.states[-1] == (True, False, "POSCTL")
        assert bridge.set_mode("AUTO.LOITER") == ACCEPTED
    finally:
        bridge.close()
        vehicle.close()


def test_serial_device_unplugged_and_back_reconnects(tmp_path):
    """A flight controller rebooting over USB: its device node goes away and comes back (here a
    symlink, as /dev/serial/by-id/ holds, moved to a new pseudo-terminal). The bridge reports the
    loss within 2 s, keeps running and reconnects when the device is back."""
    device = tmp_path / "ttyFC"
    vehicle = PtyVehicle()
    device.symlink_to(vehicle.device)
    record = Recorder()
    transport = SerialTransport(str(device), 57600, reopen_period=0.5)
    bridge = Bridge(MavlinkEndpoint(transport, 1, 240, peer_system=1), conn_timeout=1.0,
                    **record.kwargs()).start()
    try:
        wait_for(lambda: bridge.state.connected, 3.0, "a serial connection")
        vehicle.close()
        device.unlink()
        wait_for(lambda: not bridge.state.connected, 2.0, "connected to go false")
        assert transport.losses >= 1
        time.sleep(1.0)  # reopening fails while the device is missing, and the bridge goes on
        vehicle = PtyVehicle()
        device.symlink_to(vehicle.device)
        wait_for(lambda: bridge.state.connected, 3.0, "the bridge to reconnect")
        assert bridge.set_mode("AUTO.LOITER") == ACCEPTED
    finally:
        bridge.close()
        vehicle.close()


class _FdTransport:
    """The master end of a pseudo-terminal as a transport (what a flight controller's UART is)."""

    def __init__(self, fd):
        self.fd = fd
        os.set_blocking(fd, False)

    def write(self, data):
        os.write(self.fd, data)

    def read(self, timeout):
        try:
            return os.read(self.fd, 4096), None
        except BlockingIOError:
            return b"", None

    def close(self):
        pass


def test_velocity_setpoints_are_not_flown_and_do_not_feed_the_stream(link):
    vehicle, bridge, record = link
    mav = bridge.endpoint.mav
    for _ in range(15):  # 1.5 s of emulator time of velocity-only setpoints
        bridge.endpoint.send(mav.set_position_target_local_ned_encode(
            0, 1, 1, mavlink.MAV_FRAME_LOCAL_NED, 0b110111000111, 0, 0, 0, 1.0, 0, 0, 0, 0, 0, 0, 0))
        time.sleep(0.05)
    wait_for(lambda: vehicle.emulator.unsupported_setpoints >= 15, 1.0, "the count")
    assert bridge.set_mode("OFFBOARD") == TEMPORARILY_REJECTED


def test_non_finite_setpoints_are_ignored_counted_and_do_not_feed_the_stream(link):
    vehicle, bridge, record = link
    mav = bridge.endpoint.mav
    nan = float("nan")
    for x, yaw in ((nan, 0.0), (0.0, math.inf)) * 8:  # 1.6 s of emulator time of unusable setpoints
        bridge.endpoint.send(mav.set_position_target_local_ned_encode(
            0, 1, 1, mavlink.MAV_FRAME_LOCAL_NED, 0b100111111000, x, 0.0, -2.0, 0, 0, 0, 0, 0, 0, yaw, 0))
        time.sleep(0.05)
    wait_for(lambda: vehicle.emulator.invalid_setpoints >= 16, 1.0, "the count")
    assert bridge.set_mode("OFFBOARD") == TEMPORARILY_REJECTED
    assert np.isfinite(vehicle.vehicle.target).all() and np.isfinite(vehicle.vehicle.target_yaw)


def test_emulator_sends_one_pose_per_clock_advance():
    """On a clock coarser than its rate (sim time) a repeated time moves nothing and sends no pose."""
    receiver = MavlinkEndpoint(UdpTransport(("127.0.0.1", 16150), ("127.0.0.1", 16151)), 255, 1)
    endpoint = MavlinkEndpoint(UdpTransport(("127.0.0.1", 16151), ("127.0.0.1", 16150)), 1, 1)
    emulator = VehicleEmulator(Vehicle(), endpoint, log=lambda text: None)
    try:
        for now in (0.0, 0.05, 0.05, 0.05, 0.1, 0.1, 0.15):
            emulator.step(now)
        time.sleep(0.1)
        kinds = [m.get_type() for m in receiver.receive(timeout=0.5)]
        assert kinds.count("LOCAL_POSITION_NED") == 4 and kinds.count("ATTITUDE_QUATERNION") == 4
        assert kinds.count("HEARTBEAT") == 1 and kinds.count("SYS_STATUS") == 1
        assert kinds.count("EXTENDED_SYS_STATE") == 1
    finally:
        receiver.close()
        endpoint.close()


def test_gcs_heartbeat_and_only_the_command_ack_addressed_to_the_bridge():
    """A scripted autopilot: the bridge's heartbeat arrives at its rate; an ACK for another system
    (another GCS on the link) does not answer the bridge's command, one for the bridge does."""
    autopilot = MavlinkEndpoint(UdpTransport(("127.0.0.1", 0)), 1, 1, peer_system=1)
    port = autopilot.transport.socket.getsockname()[1]
    bridge = Bridge(MavlinkEndpoint(UdpTransport(("127.0.0.1", 0), ("127.0.0.1", port)), 1, 240),
                    command_timeout=0.5, heartbeat_period=0.2).start()
    heartbeats, commands, ack_to = [], [], [9]
    stop = threading.Event()

    def run():
        while not stop.is_set():
            autopilot.send(autopilot.mav.heartbeat_encode(
                mavlink.MAV_TYPE_QUADROTOR, mavlink.MAV_AUTOPILOT_PX4, mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
                3 << 16, mavlink.MAV_STATE_STANDBY))
            for message in autopilot.receive(timeout=0.05):
                if message.get_type() == "HEARTBEAT":
                    heartbeats.append((time.monotonic(), message.get_srcComponent(), message.type))
                elif message.get_type() == "COMMAND_LONG":
                    commands.append(message.command)
                    autopilot.send(autopilot.mav.command_ack_encode(
                        message.command, mavlink.MAV_RESULT_ACCEPTED, target_system=ack_to[0],
                        target_component=message.get_srcComponent()))
    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    try:
        wait_for(lambda: bridge.state.connected and len(heartbeats) >= 6, 3.0, "the bridge's heartbeats")
        times = [t for t, _, _ in heartbeats]
        assert np.median(np.diff(times)) == pytest.approx(0.2, abs=0.05)
        assert {(comp, kind) for _, comp, kind in heartbeats} == {(240, mavlink.MAV_TYPE_ONBOARD_CONTROLLER)}
        assert bridge.set_mode("AUTO.LOITER") is None  # acked to system 9 only: no answer
        ack_to[0] = 1
        assert bridge.set_mode("AUTO.LOITER") == ACCEPTED
        assert commands == [mavlink.MAV_CMD_DO_SET_MODE] * 2
    finally:
        stop.set()
        thread.join()
        bridge.close()
        autopilot.close()


# ---- hostile links (fixed UDP ports 16100..16199) ----------------------------------------------

LOCAL = "127.0.0.1"


class Spoofer:
    """Another local port sending packets of system 1 (``component``) at ``rate`` Hz from a thread;
    ``received`` counts what came back to it."""

    def __init__(self, port, target_port, packets, rate=100.0, component=1):
        self.socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.socket.bind((LOCAL, port))
        self.socket.settimeout(0.0)
        self.mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=component)
        self.target, self.packets, self.period = (LOCAL, target_port), packets, 1.0 / rate
        self.sent = self.received = 0
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        while not self.stop.is_set():
            for message in self.packets(self.mav):
                self.socket.sendto(message.pack(self.mav), self.target)
            self.sent += 1
            try:
                while self.socket.recv(65535):
                    self.received += 1
            except (BlockingIOError, ConnectionRefusedError):
                pass
            self.stop.wait(self.period)

    def close(self):
        self.stop.set()
        self.thread.join()
        self.socket.close()


def nan_pose_and_armed_heartbeat(mav):
    nan = float("nan")
    return [mav.system_time_encode(0, 0), armed_offboard_heartbeat(mav),
            mav.local_position_ned_encode(0, nan, nan, nan, nan, nan, nan)]


def test_spoofer_on_another_port_cannot_take_a_fixed_link():
    """fcu_url with a remote: only the remote's datagrams are read and everything goes to it, so a
    spoofer sending system 1/1 (heartbeats of an armed vehicle, NaN positions) at 100 Hz from
    another local port gets nothing, changes nothing and is counted; set_mode still works."""
    vehicle = RunningEmulator(16100, remote=(LOCAL, 16101))
    record = Recorder()
    bridge = Bridge(MavlinkEndpoint(UdpTransport((LOCAL, 16101), (LOCAL, 16100)), 1, 240, peer_system=1,
                                    peer_component=1), conn_timeout=1.0, **record.kwargs()).start()
    spoofer = Spoofer(16102, 16101, nan_pose_and_armed_heartbeat)
    try:
        wait_for(lambda: bridge.state.connected and record.poses, 3.0, "the bridge to connect")
        stream(bridge, (0.0, 0.0, 2.0), 1.0, rate=30.0)
        assert bridge.set_mode("OFFBOARD") == ACCEPTED
        assert bridge.arm(True) == ACCEPTED
        assert spoofer.sent > 50
    finally:
        spoofer.close()
        bridge.close()
        vehicle.close()
    assert spoofer.received == 0  # no setpoint, heartbeat or command went to the spoofer
    assert bridge.endpoint.transport.remote == (LOCAL, 16100)
    assert bridge.endpoint.strangers >= spoofer.sent  # every datagram of it dropped and counted
    assert bridge.endpoint.last_stranger == (LOCAL, 16102)
    assert np.isfinite(record.poses).all() and bridge.rejected_telemetry == 0  # never even parsed
    before = record.states[:record.states.index((True, False, "OFFBOARD"))]  # before our set_mode
    assert before and set(before) == {(True, False, "POSCTL")}  # the spoofer's armed OFFBOARD never seen


def test_listen_only_learns_the_peer_once_and_changes_it_only_after_silence():
    """udp://:port@ (no remote): the peer is the sender of the first heartbeat of the target system
    and component; others are dropped while it talks; after conn_timeout of silence a new
    vehicle's heartbeat takes over (a restart on a new port), and only then."""
    peers = []
    record = Recorder()
    endpoint = MavlinkEndpoint(UdpTransport((LOCAL, 16110)), 1, 240, peer_system=1, peer_component=1,
                               peer_timeout=1.0, on_peer=lambda old, new: peers.append((old, new, time.monotonic())))
    bridge = Bridge(endpoint, conn_timeout=1.0, **record.kwargs()).start()
    vehicles = []
    try:
        wrong = Spoofer(16111, 16110, nan_pose_and_armed_heartbeat, component=2)  # 1/2: nothing learnt
        wait_for(lambda: wrong.sent >= 20, 2.0, "the first sender")
        wrong.close()
        assert endpoint.transport.remote is None and not bridge.state.connected and peers == []
        assert endpoint.strangers >= 20

        vehicles.append(RunningEmulator(16112, remote=(LOCAL, 16110)))
        wait_for(lambda: bridge.state.connected, 3.0, "the first vehicle")
        assert [peer[:2] for peer in peers] == [(None, (LOCAL, 16112))]
        spoofer = Spoofer(16113, 16110, nan_pose_and_armed_heartbeat)
        time.sleep(1.5)  # longer than conn_timeout, but the vehicle talks all along
        spoofer.close()
        assert endpoint.transport.remote == (LOCAL, 16112) and spoofer.received == 0
        assert endpoint.last_stranger == (LOCAL, 16113) and np.isfinite(record.poses).all()

        vehicles[0].close()
        last_heard = endpoint.peer_heard
        vehicles.append(RunningEmulator(16114, remote=(LOCAL, 16110)))  # sends at once, dropped
        wait_for(lambda: len(peers) == 2, 3.0, "the peer change")
        old, new, changed = peers[1]
        assert (old, new) == ((LOCAL, 16112), (LOCAL, 16114)) and changed - last_heard >= 1.0
        assert bridge.set_mode("AUTO.LOITER") == ACCEPTED
        assert vehicles[1].vehicle.mode == "AUTO.LOITER"
    finally:
        bridge.close()
        for vehicle in vehicles[1:]:
            vehicle.close()


def test_non_finite_and_absurd_telemetry_is_dropped_and_counted(link):
    """From the vehicle's own address: NaN, inf, a position 1000 km out, a speed of 1 km/s and an
    attitude quaternion of norm 2 never reach on_pose; the next valid pose does."""
    vehicle, bridge, record = link
    mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    nan, inf = float("nan"), float("inf")
    bad = [mav.local_position_ned_encode(0, nan, 0, 0, 0, 0, 0), mav.local_position_ned_encode(0, 0, 0, -inf, 0, 0, 0),
           mav.local_position_ned_encode(0, 1e6, 0, 0, 0, 0, 0), mav.local_position_ned_encode(0, 0, 0, 0, 0, 1e3, 0),
           mav.attitude_quaternion_encode(0, 2.0, 0, 0, 0, 0, 0, 0),
           mav.attitude_quaternion_encode(0, nan, 0, 0, 0, 0, 0, 0)]
    bridge_port = bridge.endpoint.transport.socket.getsockname()[1]
    for message in bad:
        vehicle.endpoint.transport.socket.sendto(message.pack(mav), (LOCAL, bridge_port))
    wait_for(lambda: bridge.rejected_telemetry >= len(bad), 2.0, "the count")
    count = len(record.poses)
    wait_for(lambda: len(record.poses) > count + 5, 2.0, "more poses")
    assert bridge.rejected_telemetry == len(bad)
    assert np.isfinite(record.poses).all() and np.abs(record.poses).max() < 1.0
    assert bridge.position is not None and np.isfinite(bridge.position).all()


def test_absurd_setpoints_are_refused_and_a_valid_one_then_flown(link):
    vehicle, bridge, record = link
    for position, reason in (((1e39, 0.0, 2.0), "farther than max_setpoint_distance = 1000 m"),
                             ((0.0, float("nan"), 2.0), "is not finite"),
                             ((0.0, 0.0, float("inf")), "is not finite"),
                             ((800.0, 700.0, 2.0), "1063 m from the vehicle")):
        with pytest.raises(SetpointError, match=reason):
            bridge.send_setpoint(position)
    assert np.isfinite(vehicle.vehicle.target).all()
    with pytest.raises(SetpointError, match="not finite"):
        attitude_from_quaternion(0.0, 0.0, float("nan"), 1.0)
    assert attitude_from_quaternion(0.0, 0.0, 0.0, 0.0) is None  # unset: keep the heading
    huge = attitude_from_quaternion(0.0, 0.0, 1e200, 1e200)  # any scale: no overflow
    assert huge.as_euler("ZYX")[0] == pytest.approx(math.pi / 2)
    stream(bridge, (3.0, 4.0, 2.0), 0.75)
    assert bridge.set_mode("OFFBOARD") == ACCEPTED
    np.testing.assert_allclose(vehicle.vehicle.target, (4.0, 3.0, -2.0))  # NED on the vehicle


def test_setpoints_before_any_position_are_refused():
    bridge = Bridge(MavlinkEndpoint(UdpTransport((LOCAL, 16120), (LOCAL, 16121)), 1, 240))
    try:
        with pytest.raises(SetpointError, match="no local position from the FCU yet"):
            bridge.send_setpoint((0.0, 0.0, 2.0))
    finally:
        bridge.close()


def test_a_failing_callback_drops_one_message_and_the_receive_thread_goes_on(link):
    vehicle, bridge, record = link
    errors, fail = [], [True]

    def on_pose(position, attitude, velocity):
        if fail[0]:
            fail[0] = False
            raise RuntimeError("publisher gone")
        record.poses.append(position)
    bridge.on_pose, bridge.on_error = on_pose, lambda what, text: errors.append((what, text))
    wait_for(lambda: errors and len(record.poses) > 20, 2.0, "poses after the failure")
    assert bridge.malformed == 1
    assert errors == [("LOCAL_POSITION_NED", "LOCAL_POSITION_NED dropped: RuntimeError('publisher gone')")]
    assert bridge.set_mode("AUTO.LOITER") == ACCEPTED


def random_frames(mav, rng):
    """One MAVLink 2 frame of every message type of the dialect, payload random bytes, CRC valid."""
    frames = []
    for msgid, kind in mavlink.mavlink_map.items():
        payload = rng.bytes(kind.unpacker.size)
        header = struct.pack("<BBBBBBBHB", 0xFD, len(payload), 0, 0, 0, mav.srcSystem, mav.srcComponent,
                             msgid & 0xFFFF, msgid >> 16)
        crc = mavlink.x25crc(header[1:] + payload)
        crc.accumulate(bytes([kind.crc_extra]))
        frames.append(header + payload + struct.pack("<H", crc.crc))
    return frames


def test_random_payloads_of_every_message_type_do_not_stop_the_bridge(link):
    """From the vehicle's own address, every message type with random contents (NaN, huge values,
    bytes that are no text): the receive thread survives, no non-finite pose comes out, commands
    still work."""
    vehicle, bridge, record = link
    rng = np.random.default_rng(11)
    mav = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
    bridge_port = bridge.endpoint.transport.socket.getsockname()[1]
    sent = 0
    for _ in range(5):
        for frame in random_frames(mav, rng):
            vehicle.endpoint.transport.socket.sendto(frame, (LOCAL, bridge_port))
            sent += 1
        time.sleep(0.05)
    wait_for(lambda: bridge.endpoint.received > sent, 3.0, "the frames to be read")
    assert all(thread.is_alive() for thread in bridge._threads)
    assert bridge.rejected_telemetry > 0 and np.isfinite(record.poses).all()
    assert bridge.set_mode("AUTO.LOITER") == ACCEPTED


KEY = signing_key("correct horse battery staple")


def test_signing_key_text():
    assert signing_key("") is None
    assert signing_key("ab" * 32) == bytes([0xAB] * 32)
    assert len(KEY) == 32 and KEY == signing_key("correct horse battery staple") != signing_key("other")


def test_signed_link_works_and_unsigned_or_wrongly_signed_messages_are_ignored():
    """Both ends signed with one key. Messages from the vehicle's own address (as a spoofer that
    forges the source address would send them) unsigned or signed with another key are dropped
    and counted; a forged one with a far-future timestamp does not lock the genuine stream out."""
    vehicle = RunningEmulator(16130, remote=(LOCAL, 16131), signing_key=KEY)
    record = Recorder()
    bridge = Bridge(MavlinkEndpoint(UdpTransport((LOCAL, 16131), (LOCAL, 16130)), 1, 240, peer_system=1,
                                    signing_key=KEY), conn_timeout=1.0, **record.kwargs()).start()
    try:
        wait_for(lambda: bridge.state.connected and record.poses, 3.0, "a signed connection")
        unsigned = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
        forged = mavlink.MAVLink(None, srcSystem=1, srcComponent=1)
        forged.signing.secret_key, forged.signing.sign_outgoing = signing_key("guess"), True
        forged.signing.timestamp = 2 ** 47  # centuries ahead
        for mav in (unsigned, forged) * 5:
            vehicle.endpoint.transport.socket.sendto(armed_offboard_heartbeat(mav).pack(mav), (LOCAL, 16131))
        wait_for(lambda: bridge.endpoint.bad_signature >= 10, 2.0, "the count")
        count = len(record.poses)
        wait_for(lambda: len(record.poses) > count + 5, 2.0, "genuine poses after the forged ones")
        assert (True, True, "OFFBOARD") not in record.states
        stream(bridge, (0.0, 0.0, 2.0), 0.75)
        assert bridge.set_mode("OFFBOARD") == ACCEPTED  # our signed commands are taken
        assert vehicle.endpoint.bad_signature == 0 and vehicle.endpoint.received >= 15
    finally:
        bridge.close()
        vehicle.close()


def test_unsigned_bridge_gets_nothing_from_a_signed_vehicle():
    vehicle = RunningEmulator(16140, remote=(LOCAL, 16141), signing_key=KEY)
    bridge = Bridge(MavlinkEndpoint(UdpTransport((LOCAL, 16141), (LOCAL, 16140)), 1, 240, peer_system=1,
                                    signing_key=signing_key("wrong")), conn_timeout=1.0).start()
    try:
        wait_for(lambda: bridge.endpoint.bad_signature > 20 and vehicle.endpoint.bad_signature > 0, 3.0,
                 "both ends to refuse the other's messages")
        assert not bridge.state.connected and bridge.endpoint.received == 0
    finally:
        bridge.close()
        vehicle.close()
