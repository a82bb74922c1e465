"""``SimAndroid``: one simulated phone as the fake adb server sees it — the Android around the screen.

It owns what a real emulator would have besides the UI: a serial and transport id, system
properties, a tiny file system (for ``sync:``, ``md5sum``, ``uiautomator dump``), the clipboard,
the on-device uiautomator server's state and app-data copies (``cp -a /data/data/<pkg>``). Every
access to the phone goes through ``lock`` — one lock per phone — because each adb connection is
served on its own thread.
"""

from __future__ import annotations

import hashlib
import importlib.util
import pickle
import stat
import threading
import time
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from openmobile_core.sim import theme as T
from openmobile_core.sim.phone import LAUNCHER, SYSTEM, Phone

U2_JAR = "/data/local/tmp/u2.jar"
UIAUTOMATOR_PORT = 9008
PROPS = {
    "ro.build.version.sdk": "34",
    "ro.build.version.release": "14",
    "ro.product.brand": "google",
    "ro.product.manufacturer": "Google",
    "ro.product.model": "sdk_gphone64_x86_64",
    "ro.product.name": "sdk_gphone64_x86_64",
    "ro.product.device": "emu64xa",
    "ro.product.cpu.abi": "x86_64",
    "ro.kernel.qemu": "1",
    "ro.boot.qemu": "1",
    "sys.boot_completed": "1",
    "dev.bootcomplete": "1",
    "init.svc.bootanim": "stopped",
    "persist.sys.locale": "en-US",
}
LATIN_IME = "com.google.android.inputmethod.latin/com.android.inputmethod.latin.LatinIME"
_BASE_DIRS = (
    "/",
    "/data",
    "/data/local",
    "/data/local/tmp",
    "/data/data",
    "/sdcard",
    "/system",
    "/system/bin",
)


@dataclass
class FileEntry:
    """A file on the fake device: its bytes, or only its md5 and size for a preinstalled blob."""

    data: bytes | None
    md5: str
    size: int
    mode: int = 0o644
    mtime: int = 0

    @classmethod
    def of(cls, data: bytes, mode: int = 0o644, mtime: int | None = None) -> FileEntry:
        when = int(time.time()) if mtime is None else mtime
        return cls(data, hashlib.md5(data).hexdigest(), len(data), mode & 0o7777, when)


@lru_cache(maxsize=1)
def bundled_u2_jar() -> tuple[str, int] | None:
    """md5 and size of the ``u2.jar`` that the installed uiautomator2 client would push, if found.

    Located on disk without importing uiautomator2 (only the device driver may import it); with it
    preinstalled, ``u2.connect`` sees a matching ``md5sum`` and skips the 3.7 MB push.
    """
    try:
        spec = importlib.util.find_spec("uiautomator2")
    except (ImportError, ValueError):
        return None
    for location in (spec.submodule_search_locations or []) if spec else []:
        jar = Path(location) / "assets" / "u2.jar"
        if jar.is_file():
            data = jar.read_bytes()
            return hashlib.md5(data).hexdigest(), len(data)
    return None


class SimAndroid:
    """The device side of one simulated phone behind the fake adb server."""

    def __init__(self, serial: str, phone: Phone, transport_id: int = 1) -> None:
        self.serial = serial
        self.phone = phone
        self.transport_id = transport_id
        self.lock = threading.RLock()
        self.props = {**PROPS, "ro.serialno": serial}
        self.files: dict[str, FileEntry] = {}
        self.dirs: set[str] = set(_BASE_DIRS) | {f"/data/data/{p}" for p in phone.apps}
        self.app_copies: dict[str, tuple[str, bytes]] = {}  # path → (package, pickled app state)
        self._uia_streams = 0
        self.uiautomator_port = UIAUTOMATOR_PORT
        self.touch_down: tuple[int, int] | None = None
        self._pids = {p: 2000 + 37 * i for i, p in enumerate(sorted(phone.apps))}
        jar = bundled_u2_jar()
        if jar is not None:
            self.files[U2_JAR] = FileEntry(None, jar[0], jar[1], 0o644, int(time.time()))

    # the on-device uiautomator server ---------------------------------------------------------------
    @property
    def uiautomator_running(self) -> bool:
        return self._uia_streams > 0

    def uiautomator_started(self) -> None:
        with self.lock:
            self._uia_streams += 1

    def uiautomator_stopped(self) -> None:
        with self.lock:
            self._uia_streams = max(0, self._uia_streams - 1)

    # screen ------------------------------------------------------------------------------------------
    @property
    def size(self) -> tuple[int, int]:
        return (T.WIDTH, T.HEIGHT)

    def foreground(self) -> tuple[str, str]:
        """(package, activity in the short form dumpsys prints: '.Settings' or a full class)."""
        package, activity = self.phone.foreground()
        if "/" in activity:
            activity = activity.split("/", 1)[1]
        return package, activity

    def running_packages(self) -> list[str]:
        running = {LAUNCHER, SYSTEM}
        running.update(self.phone.running_packages())
        return sorted(running)

    def pid_of(self, package: str) -> int:
        return self._pids.get(package, 9999)

    # files -------------------------------------------------------------------------------------------
    @staticmethod
    def norm(path: str) -> str:
        parts: list[str] = []
        for part in path.split("/"):
            if part in ("", "."):
                continue
            if part == "..":
                if parts:
                    parts.pop()
                continue
            parts.append(part)
        return "/" + "/".join(parts)

    def stat(self, path: str) -> tuple[int, int, int]:
        """(mode, size, mtime) as adb ``STAT`` reports it; all zero for a missing path."""
        path = self.norm(path)
        if path in self.files:
            f = self.files[path]
            return (stat.S_IFREG | f.mode, f.size, f.mtime)
        if path in self.dirs or path in self.app_copies:
            return (stat.S_IFDIR | 0o771, 4096, int(time.time()))
        return (0, 0, 0)

    def write(self, path: str, data: bytes, mode: int = 0o644, mtime: int | None = None) -> None:
        """Store a file; ``mtime`` is the pusher's (adb sends it), else now."""
        path = self.norm(path)
        self.files[path] = FileEntry.of(data, mode, mtime)
        self._mkdirs(path.rsplit("/", 1)[0] or "/")

    def read(self, path: str) -> bytes | None:
        entry = self.files.get(self.norm(path))
        if entry is None:
            return None
        if entry.data is None:  # a preinstalled blob we only know by hash
            return b"\0" * entry.size
        return entry.data

    def listdir(self, path: str) -> list[str]:
        path = self.norm(path).rstrip("/") or "/"
        prefix = path if path.endswith("/") else path + "/"
        names = {p[len(prefix) :].split("/", 1)[0] for p in [*self.files, *self.dirs] if p.startswith(prefix)}
        return sorted(n for n in names if n)

    def _mkdirs(self, path: str) -> None:
        path = self.norm(path)
        while path not in self.dirs:
            self.dirs.add(path)
            path = path.rsplit("/", 1)[0] or "/"

    def mkdir(self, path: str) -> None:
        self._mkdirs(path)

    def remove(self, path: str) -> bool:
        """``rm -rf``: files and directories below ``path``; app data becomes 'cleared'."""
        path = self.norm(path)
        found = False
        for p in [p for p in self.files if p == path or p.startswith(path + "/")]:
            del self.files[p]
            found = True
        for p in [p for p in self.dirs if p == path or p.startswith(path + "/")]:
            self.dirs.discard(p)
            found = True
        for p in [p for p in self.app_copies if p == path or p.startswith(path + "/")]:
            del self.app_copies[p]
            found = True
        package = self.app_data_package(path)
        if package is not None:
            self.phone.reset_app(package, 0)  # no data left: the next launch starts as installed
            found = True
        return found

    # app data (AndroidWorld-style resets copy /data/data/<pkg> with cp -a) ---------------------------
    def app_data_package(self, path: str) -> str | None:
        path = self.norm(path)
        if path.startswith("/data/data/"):
            package = path[len("/data/data/") :].split("/", 1)[0]
            if package in self.phone.apps:
                return package
        return None

    def copy(self, src: str, dst: str) -> bool:
        """``cp -a``: app data to a copy, a copy back to app data, or a plain file."""
        src, dst = self.norm(src), self.norm(dst)
        package = self.app_data_package(src)
        if package is not None:
            self.app_copies[dst] = (package, pickle.dumps(self.phone.app_state(package)))
            self._mkdirs(dst.rsplit("/", 1)[0] or "/")
            return True
        if src in self.app_copies:
            saved_package, state = self.app_copies[src]
            target = self.app_data_package(dst)
            if target is None:
                self.app_copies[dst] = (saved_package, state)
                return True
            self.phone.set_app_state(target, pickle.loads(state))
            self.phone.stop(target)  # restored data: a closed app (resets force-stop it anyway)
            self._mkdirs(dst)
            return True
        if src in self.files:
            self.files[dst] = self.files[src]
            return True
        return False

    def exists(self, path: str) -> bool:
        return self.stat(path)[0] != 0
