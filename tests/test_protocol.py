"""The e-puck serial protocols against the byte strings of docs/offboard.md, and a link over a real
pseudo-terminal: banner flushed, replies checked, a silent robot is a clear error."""

import os
import struct
import threading
import time
import tty

import pytest

from hevo.robot.protocol import Epuck1Ascii, Epuck1Binary, Epuck2, Link, ProtocolError, neg


def test_binary_cycle_bytes_as_reference_md():
    ((req, n),) = Epuck1Binary().request(100, -100)
    assert req == bytes([0xBC, 0x64, 0x00, 0x9C, 0xFF, 0xB2, 0xB1, 0x00]) and n == 32
    assert (neg("D"), neg("N"), neg("O")) == (0xBC, 0xB2, 0xB1)
    prox, amb = list(range(8)), [4000 - k for k in range(8)]
    r = Epuck1Binary().parse([struct.pack("<16h", *prox, *amb)])
    assert r.prox == tuple(prox) and r.ambient == tuple(amb)
    with pytest.raises(ProtocolError, match="expected 32 bytes"):
        Epuck1Binary().parse([b"\x00" * 31])
    ((req, _),) = Epuck1Binary().request(5000, -5000)  # speeds are clamped to the motors' range
    assert struct.unpack("<hh", req[1:5]) == (1000, -1000)


def test_ascii_cycle_lines():
    reqs = Epuck1Ascii().request(250, 300)
    assert [r for r, _ in reqs] == [b"D,250,300\r", b"N\r", b"O\r"]
    r = Epuck1Ascii().parse([b"d\r\n", b"n,1,2,3,4,5,6,7,8\r\n", b"o,9,9,9,9,9,9,9,9\r\n"])
    assert r.prox == (1, 2, 3, 4, 5, 6, 7, 8) and r.ambient == (9,) * 8
    with pytest.raises(ProtocolError, match="expected 'n,v0"):
        Epuck1Ascii().parse([b"d\r\n", b"z,Command not found\r\n", b"o,1,1,1,1,1,1,1,1\r\n"])


def test_epuck2_packets():
    (act, n0), (get, n) = Epuck2().request(-10, 20)
    assert act[0] == 0xF7 and len(act) == 20 and struct.unpack("<hh", act[2:6]) == (-10, 20) and n0 == 0
    assert get == b"\xf8" and n == 103
    pkt = bytearray(103)
    struct.pack_into("<8h", pkt, 37, *range(10, 18))
    struct.pack_into("<8h", pkt, 53, *range(20, 28))
    r = Epuck2().parse([bytes(pkt)])
    assert r.prox == tuple(range(10, 18)) and r.ambient == tuple(range(20, 28))


def robot_on_pty(reply_bytes: bytes, banner: bytes = b"\r\nWELCOME to the e-puck\r\n", silent: bool = False):
    """A pseudo-terminal with a minimal binary-protocol robot on its other end."""
    master, slave = os.openpty()
    tty.setraw(slave)  # a serial line: no echo, no line discipline
    path = os.ttyname(slave)
    stop = threading.Event()

    def serve():
        os.write(master, banner)
        buf = b""
        while not stop.is_set():
            try:
                buf += os.read(master, 64)
            except OSError:
                return
            while len(buf) >= 8:  # one binary cycle: BC ll lh rl rh B2 B1 00
                buf = buf[8:]
                if not silent:
                    os.write(master, reply_bytes)

    th = threading.Thread(target=serve, daemon=True)
    th.start()
    time.sleep(0.05)
    return path, stop, master


def test_link_over_a_pty_flushes_the_banner_and_runs_cycles():
    reply = struct.pack("<16h", *range(16))
    path, stop, _ = robot_on_pty(reply)
    link = Link(path, Epuck1Binary(), timeout=0.5)
    r = link.cycle(100, 100)
    assert r.prox == tuple(range(8)) and r.ambient == tuple(range(8, 16))
    link.close()
    stop.set()


def test_a_silent_robot_is_a_protocol_error():
    path, stop, _ = robot_on_pty(b"", silent=True)
    link = Link(path, Epuck1Binary(), timeout=0.2)
    with pytest.raises(ProtocolError, match="short reply"):
        link.cycle(0, 0)
    stop.set()


def test_a_port_that_does_not_exist():
    with pytest.raises(ProtocolError, match="cannot open /dev/nonexistent"):
        Link("/dev/nonexistent", Epuck1Binary())
