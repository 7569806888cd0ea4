"""MAVLink 2 links for the vehicle emulator and the bridge: fcu_url parsing, UDP and serial
transports, and an endpoint that frames, filters and counts messages (ROS-free).

``parse_fcu_url`` reads the URLs MAVROS takes: ``udp://[bind_host][:port]@[remote_host][:port]``
(bind defaults to 0.0.0.0:14555, the remote port to 14550; without a remote host the peer is
learnt from its first HEARTBEAT), ``serial://DEVICE[:BAUD]`` and ``serial-hwfc://`` (RTS/CTS),
a bare device path, each optionally with ``?ids=SYSID,COMPID``. Anything else raises
``FcuUrlError`` saying what is wrong. ``signing_key`` turns the text of a key into the 32 bytes
of MAVLink 2 signing.
"""
import contextlib
import hashlib
import re
import select
import socket
import threading
import time
from dataclasses import dataclass
from urllib.parse import parse_qs

from pymavlink.dialects.v20 import common as mavlink

DEFAULT_BIND = ("0.0.0.0", 14555)
DEFAULT_REMOTE_PORT = 14550
DEFAULT_BAUD = 57600


class FcuUrlError(ValueError):
    """An fcu_url that cannot be used, with the reason."""


@dataclass(frozen=True)
class FcuUrl:
    scheme: str                 # "udp" or "serial"
    bind: tuple = None          # (host, port) for udp
    remote: tuple = None        # (host, port) for udp; None: learnt from the first packet
    device: str = None          # serial device path
    baud: int = None
    flow_control: bool = False  # serial-hwfc
    ids: tuple = None           # (system id, component id) from ?ids=, overriding the parameters


def _port(text, url, what):
    if not re.fullmatch(r"\d{1,5}", text) or not 0 < int(text) < 65536:
        raise FcuUrlError(f"fcu_url {url!r}: {what} port {text!r} is not a number in 1..65535")
    return int(text)


def _host_port(text, url, what, default_host, default_port):
    host, sep, port = text.rpartition(":")
    if not sep:
        host, port = text, ""
    return host or default_host, _port(port, url, what) if port else default_port


def parse_fcu_url(url):
    """Parse a MAVROS fcu_url into an ``FcuUrl``; raises ``FcuUrlError`` naming the problem."""
    if not isinstance(url, str) or not url.strip():
        raise FcuUrlError("fcu_url is empty: expected e.g. udp://:14540@127.0.0.1:14557 "
                          "or serial:///dev/ttyACM0:57600")
    url = url.strip()
    body, _, query = url.partition("?")
    ids = None
    if query:
        values = parse_qs(query).get("ids")
        match = re.fullmatch(r"(\d{1,3}),(\d{1,3})", values[0]) if values else None
        if not match or not all(0 < int(v) < 256 for v in match.groups()):
            raise FcuUrlError(f"fcu_url {url!r}: query must be ?ids=SYSID,COMPID with ids in 1..255")
        ids = (int(match.group(1)), int(match.group(2)))
    scheme, sep, rest = body.partition("://")
    if not sep:
        if body.startswith("/"):
            scheme, rest = "serial", body
        else:
            raise FcuUrlError(f"fcu_url {url!r} has no scheme: expected udp://, serial://, "
                              "serial-hwfc:// or a device path")
    rest = rest.rstrip("/")
    if scheme == "udp":
        bind_text, at, remote_text = rest.partition("@")
        if not at:
            raise FcuUrlError(f"fcu_url {url!r}: udp:// needs '@' between the bind and remote "
                              "address, e.g. udp://:14540@127.0.0.1:14557")
        bind = _host_port(bind_text, url, "bind", *DEFAULT_BIND)
        remote = None
        if remote_text:
            remote = _host_port(remote_text, url, "remote", "", DEFAULT_REMOTE_PORT)
            if not remote[0]:
                remote = None
        return FcuUrl("udp", bind=bind, remote=remote, ids=ids)
    if scheme in ("serial", "serial-hwfc"):
        match = re.fullmatch(r"(/[^:]*)(?::(\w+))?", rest)
        if not match or match.group(1) == "/":
            raise FcuUrlError(f"fcu_url {url!r}: expected {scheme}:///path/to/device[:baudrate]")
        baud = match.group(2)
        if baud is not None and (not baud.isdigit() or int(baud) == 0):
            raise FcuUrlError(f"fcu_url {url!r}: baud rate {baud!r} is not a positive number")
        return FcuUrl("serial", device=match.group(1), baud=int(baud) if baud else DEFAULT_BAUD,
                      flow_control=scheme == "serial-hwfc", ids=ids)
    raise FcuUrlError(f"fcu_url {url!r}: scheme {scheme!r} is not supported by this bridge "
                      "(use udp:// or serial://; run real MAVROS for tcp:// and broadcast links)")


def signing_key(text):
    """The 32-byte MAVLink 2 signing key of ``text``: 64 hex digits are the key itself, any other
    text is a passphrase whose SHA-256 is the key; an empty text is None (no signing)."""
    if not text:
        return None
    if re.fullmatch(r"[0-9a-fA-F]{64}", text):
        return bytes.fromhex(text)
    return hashlib.sha256(text.encode()).digest()


class UdpTransport:
    """A bound UDP socket talking to one peer, ``remote``. Given at the start (fcu_url names it),
    the remote is ``fixed``: the endpoint reads only its datagrams. Otherwise the endpoint learns
    it (``learn_peer``); nothing is sent until then."""

    def __init__(self, bind, remote=None):
        if remote is not None:
            try:  # datagrams come from an address, not a name: compare with the address
                remote = (socket.gethostbyname(remote[0]), remote[1])
            except OSError as error:
                raise FcuUrlError(f"cannot resolve UDP remote host {remote[0]!r}: {error}") from error
        self.socket = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            self.socket.bind(bind)
        except OSError as error:
            self.socket.close()
            raise FcuUrlError(f"cannot bind UDP {bind[0]}:{bind[1]}: {error.strerror}") from error
        self.socket.setblocking(False)
        self.remote = remote
        self.fixed = remote is not None

    def write(self, data):
        if self.remote is not None:
            try:
                self.socket.sendto(data, self.remote)
            except OSError:
                pass  # nobody listening yet: a datagram link just loses it, as a radio would

    def read(self, timeout):
        """Bytes of one datagram and its source, or (b"", None) after ``timeout`` seconds."""
        if timeout > 0 and not select.select([self.socket], [], [], timeout)[0]:
            return b"", None
        try:
            return self.socket.recvfrom(65535)
        except (BlockingIOError, ConnectionRefusedError):
            return b"", None

    def learn_peer(self, source):
        self.remote = source

    def close(self):
        self.socket.close()


class SerialTransport:
    """A serial port (pyserial), raw 8N1, optional RTS/CTS flow control.

    A port that fails after the start (a flight controller rebooting over USB, its device node gone)
    is closed and reopened every ``reopen_period`` s, so the link comes back with the device;
    ``losses`` counts the failures. Only the reading thread reopens it."""

    def __init__(self, device, baud, flow_control=False, reopen_period=1.0):
        import serial  # only serial links need pyserial
        self._serial = serial
        self.device, self.baud, self.flow_control = device, baud, flow_control
        self.reopen_period = reopen_period
        self.losses = 0
        self.lost_at = None
        self._lock = threading.Lock()
        self.port = self._open()

    def _open(self):
        try:
            return self._serial.Serial(self.device, self.baud, rtscts=self.flow_control, timeout=0)
        except (self._serial.SerialException, ValueError) as error:
            raise FcuUrlError(f"cannot open serial device {self.device} at {self.baud} baud: {error}") from error

    def _lost(self, port):
        with self._lock:
            if self.port is port:  # not already handled by the other thread
                self.port = None
                self.lost_at = time.monotonic()
                self.losses += 1
                try:
                    port.close()
                except OSError:
                    pass

    def write(self, data):
        port = self.port
        if port is None:
            return  # the device is gone: lost, as on a radio link
        try:
            port.write(data)
        except OSError:  # serial.SerialException is one
            self._lost(port)

    def read(self, timeout):
        port = self.port
        if port is None:
            if self.lost_at is not None and time.monotonic() - self.lost_at >= self.reopen_period:
                try:
                    port = self.port = self._open()
                except FcuUrlError:
                    self.lost_at = time.monotonic()
            if port is None:
                time.sleep(timeout)
                return b"", None
        try:
            if timeout > 0 and not select.select([port.fileno()], [], [], timeout)[0]:
                return b"", None
            return port.read(port.in_waiting or 1), None
        except (OSError, ValueError):  # ValueError: closed under us by the writing thread
            self._lost(port)
            return b"", None

    def close(self):
        port, self.port, self.lost_at = self.port, None, None  # closed for good: no reopening
        if port is not None:
            port.close()


def open_transport(fcu_url):
    """The transport of a parsed ``FcuUrl``."""
    if fcu_url.scheme == "udp":
        return UdpTransport(fcu_url.bind, fcu_url.remote)
    return SerialTransport(fcu_url.device, fcu_url.baud, fcu_url.flow_control)


class _VerifyFirstMAVLink(mavlink.MAVLink):
    """pymavlink records a stream's signing timestamp before it checks the signature, so one
    badly signed message with a huge timestamp would make every genuine one after it "old":
    here the signature is checked first."""

    def check_signature(self, msgbuf, srcSystem, srcComponent):
        digest = hashlib.sha256(self.signing.secret_key + bytes(msgbuf[:-6])).digest()[:6]
        return digest == bytes(msgbuf[-6:]) and super().check_signature(msgbuf, srcSystem, srcComponent)


_SIGNING_EPOCH = 1420070400.0  # 2015-01-01 UTC; signing timestamps count 10 us from there


class MavlinkEndpoint:
    """MAVLink 2 framing over a transport, sending as (system_id, component_id).

    ``receive`` returns the messages from ``peer_system`` (any system when None); messages from
    other systems and bytes that are not MAVLink are dropped and counted in ``foreign`` and
    ``garbage``. On UDP only the peer's datagrams are read: with a fixed remote, that address;
    otherwise the peer is learnt from the first datagram holding a HEARTBEAT of ``peer_system``
    and ``peer_component`` (any when None) and kept; another address takes over only after the
    peer has been silent (no accepted message) for ``peer_timeout`` s, with ``on_peer(old, new)``.
    Datagrams from other addresses are dropped and counted in ``strangers`` (the latest address in
    ``last_stranger``). With ``signing_key`` (32 bytes) messages are MAVLink 2 signed and only
    correctly signed ones are accepted; the others are counted in ``bad_signature``.
    ``send`` may be called from several threads.
    """

    def __init__(self, transport, system_id, component_id, peer_system=None, peer_component=None,
                 peer_timeout=1.5, signing_key=None, on_peer=None):
        self.transport = transport
        self.peer_system, self.peer_component = peer_system, peer_component
        self.peer_timeout = peer_timeout
        self.on_peer = on_peer or (lambda old, new: None)
        self.mav = _VerifyFirstMAVLink(None, srcSystem=system_id, srcComponent=component_id)
        self.mav.robust_parsing = True
        self.signed = signing_key is not None
        if self.signed:
            if len(signing_key) != 32:
                raise ValueError(f"a MAVLink 2 signing key has 32 bytes, not {len(signing_key)}")
            self.mav.signing.secret_key = bytes(signing_key)
            self.mav.signing.sign_outgoing = True
            self.mav.signing.timestamp = int((time.time() - _SIGNING_EPOCH) * 1e5)
        self.received = self.foreign = self.garbage = self.bad_signature = self.strangers = 0
        self.last_stranger = None
        self.peer_heard = None
        self._send_lock = threading.Lock()

    def send(self, message):
        with self._send_lock:
            self.transport.write(message.pack(self.mav))

    def receive(self, timeout=0.0, max_reads=1000):
        """Messages waiting now, after waiting up to ``timeout`` s for the first bytes."""
        accepted = []
        data, source = self.transport.read(timeout)
        for _ in range(max_reads):
            if not data:
                break
            accepted += self._datagram(data, source)
            data, source = self.transport.read(0.0)
        self.received += len(accepted)
        return accepted

    def _datagram(self, data, source):
        if source is None or source == self.transport.remote:  # a serial line, or the peer
            return self._heard(self._parse(data))
        peer_alive = self.peer_heard is not None and time.monotonic() - self.peer_heard < self.peer_timeout
        if self.transport.fixed or peer_alive:
            return self._stranger(source)
        messages = self._parse(data)  # no peer yet, or a silent one: its heartbeat may take over
        if not any(self._peer_heartbeat(message) for message in messages):
            return self._stranger(source)
        old = self.transport.remote
        self.transport.learn_peer(source)
        self.on_peer(old, source)
        return self._heard(messages)

    def _heard(self, messages):
        if messages:
            self.peer_heard = time.monotonic()
        return messages

    def _parse(self, data):
        accepted = []
        # Signing shares its timestamp between both directions: a received one may raise it.
        with self._send_lock if self.signed else contextlib.nullcontext():
            parsed = self.mav.parse_buffer(data) or []
        for message in parsed:
            if message.get_type() == "BAD_DATA":
                if message.reason == "Invalid signature":
                    self.bad_signature += 1
                else:
                    self.garbage += 1
            elif self.peer_system is not None and message.get_srcSystem() != self.peer_system:
                self.foreign += 1
            else:
                accepted.append(message)
        return accepted

    def _peer_heartbeat(self, message):
        return message.get_type() == "HEARTBEAT" and \
            self.peer_system in (None, message.get_srcSystem()) and \
            self.peer_component in (None, message.get_srcComponent())

    def _stranger(self, source):
        self.strangers += 1
        self.last_stranger = source
        return []

    def close(self):
        self.transport.close()
