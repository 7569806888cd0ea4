"""run_scenarios' ports: each mission's master and UDP ports lie below the kernel's ephemeral range
(where the nodes' XML-RPC servers bind, so no node of another mission can take one before its
master binds it), are free, and are never handed out twice."""
import socket

import pytest

from safety_pipeline.tools import run_scenarios as rs


@pytest.mark.parametrize("kind", [socket.SOCK_STREAM, socket.SOCK_DGRAM])
def test_ports_are_free_distinct_and_below_the_ephemeral_range(kind):
    low = rs.ephemeral_low()
    ports = [rs.free_port(kind) for _ in range(200)]
    assert len(set(ports)) == len(ports)
    assert all(port < low for port in ports)
    for port in ports[:20]:
        with socket.socket(socket.AF_INET, kind) as s:
            s.bind(("127.0.0.1", port))


def test_a_taken_port_is_not_handed_out():
    low = rs.ephemeral_low()
    held = []
    try:
        for port in range(min(10000, low // 2), min(10000, low // 2) + 2000):
            s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
            try:
                s.bind(("127.0.0.1", port))
                s.listen()
                held.append(s)
            except OSError:
                s.close()
        taken = {s.getsockname()[1] for s in held}
        assert not taken & {rs.free_port() for _ in range(300)}
    finally:
        for s in held:
            s.close()
