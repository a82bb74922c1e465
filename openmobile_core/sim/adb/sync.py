"""The adb ``sync:`` protocol of a simulated device: stat, list, pull and push, versions 1 and 2.

Every request is a 4-byte id, a little-endian path length and the path (AOSP's
``file_sync_protocol.h``). ``STAT`` answers mode/size/mtime (all zero for a missing path);
``STA2``/``LST2`` answer the 72-byte ``stat_v2`` record, with an errno (``ENOENT``) instead of
zeros. ``LIST``/``LIS2`` stream ``DENT``/``DNT2`` entries and end with ``DONE`` padded to the
entry's record size. ``SEND`` names ``path,mode``; ``SND2`` names the bare path and follows it with
a ``(SND2, mode, flags)`` record; both then carry ``DATA`` chunks up to ``DONE``, whose length
field is the file's mtime, and are answered ``OKAY``. ``RECV`` (``RCV2`` + a ``(RCV2, flags)``
record) answers ``DATA`` chunks and ``DONE``. The server advertises no compression, so the only
flag accepted is ``SND2``'s dry run. Files live in the device's small in-memory file system.
"""

from __future__ import annotations

import errno
import hashlib
import struct
from collections.abc import Callable
from typing import Protocol

from openmobile_core.sim.adb.android import SimAndroid

SYNC_CHUNK = 64 * 1024
MAX_PATH = 1024
DRY_RUN = 0x8000_0000
_STAT_V2 = struct.Struct("<4sIQQIIIIQqqq")  # id, error, dev, ino, mode, nlink, uid, gid, size, a/m/ctime
_DENT_V2 = struct.Struct("<4sIQQIIIIQqqqI")  # the same + name length
_DENT_V1 = struct.Struct("<4sIIII")  # id, mode, size, mtime, name length
_DEV = 0xFD00  # the device number every simulated file reports (one file system)
_SHELL_UID = 2000  # files pushed over adb belong to the shell user


class Stream(Protocol):
    def read_exact(self, n: int) -> bytes | None: ...

    def send(self, data: bytes) -> None: ...


# A handler answers one request; False ends the sync session (the client is gone or out of step).
Handler = Callable[[Stream, SimAndroid, str], bool]


def serve_sync(conn: Stream, device: SimAndroid) -> None:
    """Answer sync requests on one ``sync:`` stream until ``QUIT`` or the client closes it."""
    while True:
        head = conn.read_exact(8)
        if head is None:
            return
        cmd, size = head[:4], struct.unpack("<I", head[4:])[0]
        if cmd == b"QUIT":
            return
        if size > MAX_PATH:
            conn.send(_sync_fail("path too long"))
            return
        raw = conn.read_exact(size)
        if raw is None:
            return
        handler = HANDLERS.get(cmd)
        if handler is None:
            conn.send(_sync_fail(f"unknown sync command {cmd!r}"))
            return
        with device.lock:
            if not handler(conn, device, raw.decode("utf-8", errors="replace")):
                return


# stat and list ---------------------------------------------------------------------------------------
def _stat_v1(conn: Stream, device: SimAndroid, path: str) -> bool:
    conn.send(b"STAT" + struct.pack("<III", *device.stat(path)))
    return True


def _stat_v2_record(device: SimAndroid, path: str) -> tuple[int, ...]:
    """(error, dev, ino, mode, nlink, uid, gid, size, atime, mtime, ctime) of ``path``."""
    mode, size, mtime = device.stat(path)
    if mode == 0:
        return (errno.ENOENT, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0)
    # A stable inode per path: the same file reports the same number on every stat.
    ino = int.from_bytes(hashlib.sha256(device.norm(path).encode()).digest()[:4], "little")
    return (0, _DEV, ino, mode, 1, _SHELL_UID, _SHELL_UID, size, mtime, mtime, mtime)


def _stat_v2(conn: Stream, device: SimAndroid, path: str) -> bool:
    # STA2 follows symlinks and LST2 does not; the simulated file system has none, so one answer.
    conn.send(_STAT_V2.pack(b"STA2", *_stat_v2_record(device, path)))
    return True


def _lstat_v2(conn: Stream, device: SimAndroid, path: str) -> bool:
    conn.send(_STAT_V2.pack(b"LST2", *_stat_v2_record(device, path)))
    return True


def _entries(device: SimAndroid, path: str) -> list[tuple[str, str]]:
    return [(name, path.rstrip("/") + "/" + name) for name in device.listdir(path)]


def _list_v1(conn: Stream, device: SimAndroid, path: str) -> bool:
    out = bytearray()
    for name, full in _entries(device, path):
        raw = name.encode()
        out += _DENT_V1.pack(b"DENT", *device.stat(full), len(raw)) + raw
    conn.send(bytes(out) + _DENT_V1.pack(b"DONE", 0, 0, 0, 0))
    return True


def _list_v2(conn: Stream, device: SimAndroid, path: str) -> bool:
    out = bytearray()
    for name, full in _entries(device, path):
        raw = name.encode()
        out += _DENT_V2.pack(b"DNT2", *_stat_v2_record(device, full), len(raw)) + raw
    conn.send(bytes(out) + _DENT_V2.pack(b"DONE", *(0,) * 12))
    return True


# pull ------------------------------------------------------------------------------------------------
def _recv_v1(conn: Stream, device: SimAndroid, path: str) -> bool:
    data = device.read(path)
    if data is None:
        conn.send(_sync_fail(f"remote object '{path}' does not exist"))
        return True
    out = bytearray()
    for i in range(0, len(data), SYNC_CHUNK):
        chunk = data[i : i + SYNC_CHUNK]
        out += b"DATA" + struct.pack("<I", len(chunk)) + chunk
    conn.send(bytes(out) + b"DONE" + struct.pack("<I", 0))
    return True


def _recv_v2(conn: Stream, device: SimAndroid, path: str) -> bool:
    setup = conn.read_exact(8)
    if setup is None:
        return False
    tag, flags = setup[:4], struct.unpack("<I", setup[4:])[0]
    if tag != b"RCV2":
        conn.send(_sync_fail(f"bad recv_v2 setup packet {tag!r}"))
        return False
    if flags:
        conn.send(_sync_fail(f"unknown flags: {flags}"))
        return False
    return _recv_v1(conn, device, path)


# push ------------------------------------------------------------------------------------------------
def _send_v1(conn: Stream, device: SimAndroid, spec: str) -> bool:
    path, _, mode_text = spec.rpartition(",")
    if not path:
        path, mode_text = spec, "33188"
    mode = int(mode_text) if mode_text.isdigit() else 0o100644
    return _receive_file(conn, device, path, mode, dry_run=False)


def _send_v2(conn: Stream, device: SimAndroid, path: str) -> bool:
    setup = conn.read_exact(12)
    if setup is None:
        return False
    tag, mode, flags = setup[:4], *struct.unpack("<II", setup[4:])
    if tag != b"SND2":
        conn.send(_sync_fail(f"bad send_v2 setup packet {tag!r}"))
        return False
    if flags & ~DRY_RUN:
        conn.send(_sync_fail(f"unknown flags: {flags}"))
        return False
    return _receive_file(conn, device, path, mode, dry_run=bool(flags & DRY_RUN))


def _receive_file(conn: Stream, device: SimAndroid, path: str, mode: int, dry_run: bool) -> bool:
    """Read ``DATA`` chunks up to ``DONE`` (its length field is the mtime) and store the file."""
    data = bytearray()
    while True:
        head = conn.read_exact(8)
        if head is None:
            return False
        tag, size = head[:4], struct.unpack("<I", head[4:])[0]
        if tag == b"DONE":
            mtime = size
            break
        if tag != b"DATA":
            conn.send(_sync_fail(f"bad sync packet {tag!r}"))
            return False
        chunk = conn.read_exact(size)
        if chunk is None:
            return False
        data += chunk
    if not dry_run:
        device.write(path, bytes(data), mode, mtime=mtime)
    conn.send(b"OKAY" + struct.pack("<I", 0))
    return True


def _sync_fail(message: str) -> bytes:
    raw = message.encode()
    return b"FAIL" + struct.pack("<I", len(raw)) + raw


HANDLERS: dict[bytes, Handler] = {
    b"STAT": _stat_v1,
    b"STA2": _stat_v2,
    b"LST2": _lstat_v2,
    b"LIST": _list_v1,
    b"LIS2": _list_v2,
    b"RECV": _recv_v1,
    b"RCV2": _recv_v2,
    b"SEND": _send_v1,
    b"SND2": _send_v2,
}
