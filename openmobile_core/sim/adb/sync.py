"""The adb ``sync:`` protocol of a simulated device: STAT, LIST, RECV (pull) and SEND (push).

Requests are a 4-byte id + little-endian length + path; ``SEND`` carries ``path,mode`` and then
``DATA`` chunks up to ``DONE``. Files live in the device's small in-memory file system.
"""

from __future__ import annotations

import struct
from typing import Protocol

from openmobile_core.sim.adb.android import SimAndroid

SYNC_CHUNK = 64 * 1024


class Stream(Protocol):
    def read_exact(self, n: int) -> bytes | None: ...

    def send(self, data: bytes) -> None: ...


def serve_sync(conn: Stream, device: SimAndroid) -> None:
    """Answer sync requests on one ``sync:`` stream until ``QUIT`` or the client closes it."""
    while True:
        head = conn.read_exact(8)
        if head is None:
            return
        cmd, size = head[:4], struct.unpack("<I", head[4:])[0]
        if cmd == b"QUIT":
            return
        raw = conn.read_exact(size)
        if raw is None:
            return
        path = raw.decode("utf-8", errors="replace")
        with device.lock:
            if cmd == b"STAT":
                conn.send(b"STAT" + struct.pack("<III", *device.stat(path)))
            elif cmd == b"LIST":
                out = bytearray()
                for entry in device.listdir(path):
                    mode, fsize, mtime = device.stat(path.rstrip("/") + "/" + entry)
                    name = entry.encode()
                    out += b"DENT" + struct.pack("<IIII", mode, fsize, mtime, len(name)) + name
                conn.send(bytes(out) + b"DONE" + struct.pack("<IIII", 0, 0, 0, 0))
            elif cmd == b"RECV":
                _recv(conn, device, path)
            elif cmd == b"SEND":
                if not _receive_file(conn, device, path):
                    return
            else:
                conn.send(_sync_fail(f"unknown sync command {cmd!r}"))
                return


def _recv(conn: Stream, device: SimAndroid, path: str) -> None:
    data = device.read(path)
    if data is None:
        conn.send(_sync_fail(f"remote object '{path}' does not exist"))
        return
    out = bytearray()
    for i in range(0, len(data), SYNC_CHUNK):
        chunk = data[i : i + SYNC_CHUNK]
        out += b"DATA" + struct.pack("<I", len(chunk)) + chunk
    conn.send(bytes(out) + b"DONE" + struct.pack("<I", 0))


def _receive_file(conn: Stream, device: SimAndroid, spec: str) -> bool:
    path, _, mode_text = spec.rpartition(",")
    if not path:
        path, mode_text = spec, "33188"
    data = bytearray()
    while True:
        head = conn.read_exact(8)
        if head is None:
            return False
        tag, size = head[:4], struct.unpack("<I", head[4:])[0]
        if tag == b"DONE":
            break
        if tag != b"DATA":
            conn.send(_sync_fail(f"bad sync packet {tag!r}"))
            return False
        chunk = conn.read_exact(size)
        if chunk is None:
            return False
        data += chunk
    mode = int(mode_text) if mode_text.isdigit() else 0o644
    device.write(path, bytes(data), mode)
    conn.send(b"OKAY" + struct.pack("<I", 0))
    return True


def _sync_fail(message: str) -> bytes:
    raw = message.encode()
    return b"FAIL" + struct.pack("<I", len(raw)) + raw
