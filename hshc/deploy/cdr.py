"""A robot's enabled events as a ROS 2 message in CDR, beside the JSON message.

The message type, as a ROS 2 ``.msg`` file of a package ``hshc_msgs``
(:data:`ENABLED_EVENTS_MSG`)::

    string robot
    uint64 seq
    bool stale
    string[] enabled

``hshc serve`` publishes it on ``P/robot/<r>/enabled/cdr`` with every JSON message of
``P/robot/<r>/enabled`` (same fields; ``after`` is left out).  The encoding is plain
little-endian CDR (XCDR1, encapsulation header ``00 01 00 00``), as ROS 2's rmw layers
write it: each primitive aligned to its size from the end of the header, strings as a
``uint32`` length counting the terminating NUL, then UTF-8 bytes and the NUL.  The tests
compare these bytes with the serializer of the ``rosbags`` package.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from typing import Any

from .protocol import ProtocolError

__all__ = ["ENABLED_EVENTS_MSG", "ENABLED_EVENTS_TYPE", "encode_enabled", "decode_enabled"]

#: The ROS 2 message definition.
ENABLED_EVENTS_MSG = "string robot\nuint64 seq\nbool stale\nstring[] enabled\n"
#: Its type name.
ENABLED_EVENTS_TYPE = "hshc_msgs/msg/EnabledEvents"
_HEADER = b"\x00\x01\x00\x00"


class _Writer:
    def __init__(self) -> None:
        self.buf = bytearray()

    def align(self, n: int) -> None:
        self.buf += b"\x00" * (-len(self.buf) % n)

    def u32(self, v: int) -> None:
        self.align(4)
        self.buf += struct.pack("<I", v)

    def string(self, s: str) -> None:
        data = s.encode("utf-8") + b"\x00"
        self.u32(len(data))
        self.buf += data


def encode_enabled(robot: str, seq: int, stale: bool, enabled: Sequence[str]) -> bytes:
    """One ``hshc_msgs/msg/EnabledEvents`` message in CDR.

    Parameters
    ----------
    robot : str
        Instance name.
    seq : int
        Events processed since the last reset.
    stale : bool
        The robot's connection is lost.
    enabled : sequence of str
        Its enabled team events.

    Examples
    --------
    >>> encode_enabled("r", 1, False, []).hex()
    '00010000020000007200000001000000000000000000000000000000'
    """
    w = _Writer()
    w.string(robot)
    w.align(8)
    w.buf += struct.pack("<Q", seq)
    w.buf += b"\x01" if stale else b"\x00"
    w.u32(len(enabled))
    for e in enabled:
        w.string(e)
    return _HEADER + bytes(w.buf)


class _Reader:
    def __init__(self, data: bytes) -> None:
        self.data, self.pos = data, 0

    def take(self, n: int, align: int = 1) -> bytes:
        self.pos += -self.pos % align
        if self.pos + n > len(self.data):
            raise ProtocolError("CDR message ends early")
        out = self.data[self.pos : self.pos + n]
        self.pos += n
        return out

    def u32(self) -> int:
        return int(struct.unpack("<I", self.take(4, 4))[0])

    def string(self) -> str:
        raw = self.take(self.u32())
        if not raw.endswith(b"\x00"):
            raise ProtocolError("CDR string without its terminating NUL")
        return raw[:-1].decode("utf-8")


def decode_enabled(data: bytes) -> dict[str, Any]:
    """The fields of a CDR ``hshc_msgs/msg/EnabledEvents`` message.

    Parameters
    ----------
    data : bytes
        From :func:`encode_enabled` (or any little-endian CDR writer).

    Raises
    ------
    ProtocolError
        Not little-endian CDR, or cut short.
    """
    if data[:4] != _HEADER:
        raise ProtocolError("not a little-endian CDR message (header 00 01 00 00)")
    r = _Reader(data[4:])
    robot = r.string()
    seq = int(struct.unpack("<Q", r.take(8, 8))[0])
    stale = r.take(1) != b"\x00"
    enabled = [r.string() for _ in range(r.u32())]
    return {"robot": robot, "seq": seq, "stale": stale, "enabled": enabled}
