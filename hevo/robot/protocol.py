"""The e-puck's serial protocols (docs/offboard.md) as the off-board runner speaks them, over any pyserial port.

Each protocol turns one control cycle — set the wheel speeds, read the 8 calibrated proximity values and the 8
ambient values — into request bytes and back:

    epuck1-ascii   advanced sercom, text: `D,l,r`, `N`, `O`, one line each, replies `d`, `n,...`, `o,...`
    epuck1-binary  advanced sercom, binary: `BC ll lh rl rh B2 B1 00` -> 32 bytes (one exchange per cycle)
    epuck2         sercom v2: `F7` + 19 bytes (actuators), `F8` -> 103 bytes (prox at 37, ambient at 53)

Replies are checked for length and shape; anything else raises `ProtocolError`, which the runner treats as a
lost link (motors stopped, reconnect).
"""

from __future__ import annotations

import contextlib
import struct
import time
from dataclasses import dataclass
from typing import ClassVar

import serial


class ProtocolError(IOError):
    """A reply that is missing, short, or not what the command asks for."""


@dataclass(frozen=True)
class Readings:
    prox: tuple[int, ...]  # 8 calibrated proximity values, IR0..IR7
    ambient: tuple[int, ...]  # 8 ambient light values (higher = darker)


MAX_SPEED = 1000  # steps/s (e-puck2 accepts 1100; hevo never sends more than 777)


def clamp_speed(v: int) -> int:
    return max(-MAX_SPEED, min(MAX_SPEED, int(v)))


class Protocol:
    name: ClassVar[str]

    def request(self, left: int, right: int) -> list[tuple[bytes, int | None]]:
        """The writes of one cycle, each with the reply length to read (None: a line)."""
        raise NotImplementedError

    def parse(self, replies: list[bytes]) -> Readings:
        raise NotImplementedError

    def stop(self) -> list[tuple[bytes, int | None]]:
        return self.request(0, 0)


class Epuck1Ascii(Protocol):
    name = "epuck1-ascii"

    def request(self, left, right):
        return [(f"D,{clamp_speed(left)},{clamp_speed(right)}\r".encode(), None), (b"N\r", None), (b"O\r", None)]

    def parse(self, replies):
        d, n, o = (r.decode("ascii", "replace").strip() for r in replies)
        if d != "d":
            raise ProtocolError(f"expected 'd' after D, got {d!r}")
        return Readings(_fields(n, "n"), _fields(o, "o"))


def _fields(line: str, letter: str) -> tuple[int, ...]:
    parts = line.split(",")
    if parts[0] != letter or len(parts) != 9:
        raise ProtocolError(f"expected '{letter},v0,...,v7', got {line!r}")
    try:
        return tuple(int(v) for v in parts[1:])
    except ValueError:
        raise ProtocolError(f"non-numeric field in {line!r}") from None


def neg(cmd: str) -> int:
    """The binary form of an ASCII command letter: its negation as a byte."""
    return (-ord(cmd)) & 0xFF


class Epuck1Binary(Protocol):
    name = "epuck1-binary"

    def request(self, left, right):
        msg = bytes([neg("D")]) + struct.pack("<hh", clamp_speed(left), clamp_speed(right))
        return [(msg + bytes([neg("N"), neg("O"), 0]), 32)]

    def parse(self, replies):
        (r,) = replies
        if len(r) != 32:
            raise ProtocolError(f"expected 32 bytes, got {len(r)}")
        v = struct.unpack("<16h", r)
        return Readings(v[:8], v[8:])


class Epuck2(Protocol):
    name = "epuck2"
    SET, GET = 0xF7, 0xF8
    SENSORS_LEN = 103
    PROX_AT, AMBIENT_AT = 37, 53

    def request(self, left, right):
        # flags, left, right, LEDs, 4 x RGB, sound
        act = bytes([self.SET, 0]) + struct.pack("<hh", clamp_speed(left), clamp_speed(right)) + bytes(14)
        return [(act, 0), (bytes([self.GET]), self.SENSORS_LEN)]

    def parse(self, replies):
        r = replies[-1]
        if len(r) != self.SENSORS_LEN:
            raise ProtocolError(f"expected {self.SENSORS_LEN} bytes, got {len(r)}")
        prox = struct.unpack_from("<8h", r, self.PROX_AT)
        amb = struct.unpack_from("<8h", r, self.AMBIENT_AT)
        return Readings(prox, amb)


PROTOCOLS: dict[str, type[Protocol]] = {p.name: p for p in (Epuck1Ascii, Epuck1Binary, Epuck2)}


class Link:
    """A serial link to a robot (any pyserial URL or device) speaking one protocol."""

    def __init__(self, port: str, protocol: Protocol, baudrate: int = 115200, timeout: float = 0.5):
        self.protocol = protocol
        try:
            self.ser = serial.serial_for_url(port, baudrate=baudrate, timeout=timeout, write_timeout=timeout)
        except (serial.SerialException, ValueError) as exc:
            raise ProtocolError(f"cannot open {port}: {exc}") from None
        self.flush_banner()

    def flush_banner(self, quiet: float = 0.2, limit: float = 2.0) -> bytes:
        """Read and drop what the robot sends on connect, until it has been quiet for `quiet` seconds."""
        got, t0, last = b"", time.monotonic(), time.monotonic()
        old = self.ser.timeout
        self.ser.timeout = 0.05
        try:
            while time.monotonic() - last < quiet and time.monotonic() - t0 < limit:
                chunk = self.ser.read(256)
                if chunk:
                    got += chunk
                    last = time.monotonic()
        finally:
            self.ser.timeout = old
        return got

    def exchange(self, writes: list[tuple[bytes, int | None]]) -> list[bytes]:
        replies = []
        try:
            for data, n in writes:
                self.ser.write(data)
                if n is None:
                    line = self.ser.read_until(b"\n")
                    if not line.endswith(b"\n"):
                        raise ProtocolError(f"no reply line to {data!r} (got {line!r})")
                    replies.append(line)
                elif n:
                    r = self.ser.read(n)
                    if len(r) != n:
                        raise ProtocolError(f"short reply to {data!r}: {len(r)} of {n} bytes")
                    replies.append(r)
        except serial.SerialException as exc:
            raise ProtocolError(f"link lost: {exc}") from None
        return replies

    def cycle(self, left: int, right: int) -> Readings:
        return self.protocol.parse(self.exchange(self.protocol.request(left, right)))

    def stop(self) -> None:
        """Motors off; best effort (the link may be what failed)."""
        with contextlib.suppress(ProtocolError):
            self.exchange(self.protocol.stop())

    def close(self) -> None:
        self.stop()
        self.ser.close()
