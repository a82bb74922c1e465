"""``U2Device``: the Device protocol over uiautomator2 + adbutils — the only module importing them.

What it takes care of beyond calling the client:
- lossless screenshots: ``screencap -p`` over ``adb shell`` (uiautomator2's own is a quality-80 JPEG);
- integer pixels sent straight to the JSON-RPC ``click``/``swipe`` (uiautomator2's helpers read a
  value below 1 as a screen fraction);
- a timeout on every call: each socket gets ``call_timeout`` and each call runs under a guard
  thread that gives up after it, so a hung adb server or device never hangs the caller;
- no surprise adb: adbutils starts ``adb start-server`` when it cannot connect; here a dead server
  is a lost device (``DeviceDisconnectedError``, transient) and nothing is spawned;
- errors mapped to the typed errors of ``openmobile_core.errors``;
- episode resets from ``reset_plan`` (app-data copy, ``pm clear`` or an emulator snapshot).
"""

from __future__ import annotations

import logging
import re
import socket
import subprocess
import uuid
from collections.abc import Callable
from typing import TypeVar

import adbutils
import uiautomator2
from adbutils.errors import AdbConnectionError, AdbError, AdbTimeout
from uiautomator2 import exceptions as u2err

from openmobile_core.config import DevicesConfig
from openmobile_core.device import reset_plan
from openmobile_core.device.base import ForegroundApp, Key
from openmobile_core.device.guard import CallGuard
from openmobile_core.device.stability import wait_until_stable
from openmobile_core.errors import DeviceDisconnectedError, DeviceError, DeviceTimeoutError, ImageDecodeError
from openmobile_core.ui.hierarchy import checked_hierarchy
from openmobile_core.ui.png import check_png

log = logging.getLogger(__name__)
T = TypeVar("T")
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
UIA_MAIN = "com.wetest.uia2.Main"
_FOCUS_RE = re.compile(r"mCurrentFocus=Window\{.*\s+(?P<package>[^\s/]+)/(?P<activity>[^\s}]+)\}")


# adbutils without the surprises ----------------------------------------------------------------------
class _Socket(socket.socket):
    """A socket whose timeout never exceeds ``ceiling`` (adbutils sets 600 s on shell reads)."""

    ceiling: float | None = None

    def settimeout(self, value: float | None) -> None:
        if self.ceiling is not None:
            value = self.ceiling if value is None else min(value, self.ceiling)
        super().settimeout(value)


class _Connection(adbutils.AdbConnection):
    """An adb server connection with bounded timeouts that never spawns ``adb start-server``."""

    def __init__(self, host: str, port: int, ceiling: float) -> None:
        self._address, self._ceiling = (host, port), ceiling
        super().__init__(host, port)

    def _safe_connect(self) -> socket.socket:
        # adbutils runs `adb start-server` when it cannot connect; a dead server is a lost device.
        sock = _Socket(socket.AF_INET, socket.SOCK_STREAM)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_KEEPALIVE, 1)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        try:
            sock.settimeout(min(3.0, self._ceiling))
            sock.connect(self._address)
        except TimeoutError:
            sock.close()
            raise AdbTimeout("connect to adb server timeout") from None
        except OSError as exc:
            sock.close()
            raise AdbConnectionError(f"connect to adb server failed: {exc}") from None
        sock.ceiling = self._ceiling
        sock.settimeout(self._ceiling)
        return sock

    def send_command(self, cmd: str) -> None:
        if cmd.startswith("shell") and UIA_MAIN in cmd:
            # The uiautomator server's shell stays open for the session: no read timeout on it.
            sock = self.conn
            if isinstance(sock, _Socket):
                sock.ceiling = None
            sock.settimeout(None)
        super().send_command(cmd)

    def close(self) -> None:
        # adbutils sleeps 10 ms after every shutdown; a closed socket needs no wait.
        if self.closed:
            return
        try:
            self.conn.shutdown(socket.SHUT_WR)
        except OSError:
            pass
        self.conn.close()
        self._AdbConnection__conn = None  # type: ignore[attr-defined]


class _Client(adbutils.AdbClient):
    """An adb client on an explicit host/port whose sockets all time out within ``call_timeout``."""

    def __init__(self, host: str, port: int, call_timeout: float) -> None:
        super().__init__(host=host, port=port)
        self.call_timeout = call_timeout
        self._version: int | None = None

    def make_connection(self, timeout: float | None = None) -> adbutils.AdbConnection:
        conn = _Connection(self.host, self.port, self.call_timeout)
        if timeout:
            conn.conn.settimeout(timeout)  # clamped to call_timeout by the socket
        return conn

    def server_version(self) -> int:
        # Asked before every transport switch by adbutils; it does not change while a server lives.
        if self._version is None:
            self._version = super().server_version()
        return self._version


def list_serials(config: DevicesConfig | None = None) -> list[str]:
    """Serials of every device in state ``device`` on the configured adb server (for ``adb:auto``)."""
    config = config or DevicesConfig()
    client = _Client(config.adb_host, config.adb_port, config.call_timeout)
    try:
        return [info.serial for info in client.list() if info.state == "device"]
    except Exception as exc:
        raise _translate(exc, "adb", "list devices") from exc


# errors --------------------------------------------------------------------------------------------------
_LOST_WORDS = ("connection closed", "not found", "offline", "connect failed", "unable to connect", "eof")


def _causes(exc: BaseException) -> list[BaseException]:
    seen: list[BaseException] = []
    todo: list[BaseException] = [exc]
    while todo and len(seen) < 12:
        cur = todo.pop(0)
        if cur in seen:
            continue
        seen.append(cur)
        todo.extend(a for a in cur.args if isinstance(a, BaseException))
        todo.extend(c for c in (cur.__cause__, cur.__context__) if c is not None)
    return seen


def _translate(exc: BaseException, serial: str, op: str) -> DeviceError:
    """The typed error for whatever uiautomator2/adbutils/sockets raised."""
    if isinstance(exc, DeviceError):
        return exc
    chain = _causes(exc)
    where = f"{serial}: {op}"
    if any(isinstance(e, (AdbTimeout, TimeoutError, u2err.HTTPTimeoutError)) for e in chain):
        return DeviceTimeoutError(f"{where} timed out: {exc}")
    lost_types = (
        AdbConnectionError,
        ConnectionError,
        EOFError,
        u2err.ConnectError,
        u2err.HTTPError,
        u2err.UiAutomationNotConnectedError,
        u2err.LaunchUiAutomationError,
    )
    if any(isinstance(e, lost_types) for e in chain):
        return DeviceDisconnectedError(f"{where}: device lost: {exc}")
    if any(isinstance(e, OSError) for e in chain):
        return DeviceDisconnectedError(f"{where}: device lost: {exc}")
    if any(isinstance(e, AdbError) for e in chain):
        text = " ".join(str(e) for e in chain).lower()
        if any(word in text for word in _LOST_WORDS):
            return DeviceDisconnectedError(f"{where}: device lost: {exc}")
        return DeviceError(f"{where}: adb error: {exc}", transient=True)
    return DeviceError(f"{where} failed: {type(exc).__name__}: {exc}")  # RPC errors: not transient


def _px(value: float) -> int:
    return max(0, round(float(value)))


class U2Device:
    """A real (or fake-adb-served) Android device driven by uiautomator2."""

    def __init__(
        self,
        serial: str,
        config: DevicesConfig | None = None,
        *,
        adb_host: str | None = None,
        adb_port: int | None = None,
        adb_path: str = "adb",
    ) -> None:
        self.serial = serial
        self.config = config or DevicesConfig()
        self.timeout = self.config.call_timeout
        self.adb_path = adb_path
        self._client = _Client(
            adb_host or self.config.adb_host, adb_port or self.config.adb_port, self.timeout
        )
        self._guard = CallGuard(f"u2:{serial}")
        self._size: tuple[int, int] | None = None
        self._closed = False
        self._adb: adbutils.AdbDevice = self._client.device(serial)
        self._d: uiautomator2.Device = self._call("connect", lambda: uiautomator2.connect(self._adb))

    # plumbing ------------------------------------------------------------------------------------------
    def _call(self, op: str, fn: Callable[[], T], timeout: float | None = None) -> T:
        if self._closed:
            raise DeviceDisconnectedError(f"{self.serial}: device is closed")
        try:
            return self._guard.run(fn, timeout or self.timeout)
        except Exception as exc:
            raise _translate(exc, self.serial, op) from exc

    def _shell(self, argv: list[str] | tuple[str, ...], op: str) -> tuple[str, int]:
        def run() -> tuple[str, int]:
            result = self._adb.shell2(list(argv), timeout=self.timeout)
            return result.output, result.returncode

        return self._call(op, run)

    # Device protocol -------------------------------------------------------------------------------------
    def screen_size(self) -> tuple[int, int]:
        if self._size is None:
            w, h = self._call("screen_size", self._d.window_size)
            self._size = (int(w), int(h))
        return self._size

    def screenshot(self) -> bytes:
        png = self._call("screenshot", lambda: self._adb.shell(["screencap", "-p"], encoding=None))
        if not isinstance(png, bytes) or not png.startswith(PNG_MAGIC):
            raise DeviceError(
                f"{self.serial}: screencap returned no PNG ({bytes(png[:40])!r})", transient=True
            )
        try:
            check_png(png, f"{self.serial}: screencap output")
        except ImageDecodeError as exc:  # a cut-off transfer: reading the screen again may succeed
            raise DeviceError(str(exc), transient=True) from None
        return png

    def hierarchy(self) -> str:
        xml = self._call("hierarchy", self._d.dump_hierarchy)
        return checked_hierarchy(xml, self.config.max_hierarchy_bytes, self.serial)

    def tap(self, x: int, y: int) -> None:
        self._call("tap", lambda: self._d.jsonrpc.click(_px(x), _px(y), http_timeout=self.timeout))

    def long_press(self, x: int, y: int, seconds: float = 1.0) -> None:
        seconds = max(seconds, 0.6)  # shorter is a tap for Android (long-press timeout 400-500 ms)
        ms = int(seconds * 1000)
        self._call(
            "long_press",
            lambda: self._d.jsonrpc.click(_px(x), _px(y), ms, http_timeout=self.timeout + seconds),
            self.timeout + seconds,
        )

    def swipe(self, x1: int, y1: int, x2: int, y2: int, seconds: float = 0.3) -> None:
        steps = max(2, int(seconds * 200))  # uiautomator: one step ≈ 5 ms
        self._call(
            "swipe",
            lambda: self._d.jsonrpc.swipe(
                _px(x1), _px(y1), _px(x2), _px(y2), steps, http_timeout=self.timeout + seconds
            ),
            self.timeout + seconds,
        )

    def type_text(self, text: str) -> None:
        self._call("type_text", lambda: self._d.send_keys(text))

    def clear_text(self) -> None:
        self._call("clear_text", self._d.clear_text)

    def press_key(self, key: Key) -> None:
        if key not in ("back", "home", "enter", "menu"):
            raise DeviceError(f"{self.serial}: unknown key {key!r}")
        self._call("press_key", lambda: self._d.press(key))

    def launch_app(self, package: str) -> None:
        reset_plan.check_package(package)
        out, code = self._shell(
            ["monkey", "-p", package, "-c", "android.intent.category.LAUNCHER", "1"], "launch_app"
        )
        if code != 0 or "No activities found" in out:
            raise DeviceError(f"{self.serial}: cannot launch {package}: {out.strip()[:200]}")

    def stop_app(self, package: str) -> None:
        reset_plan.check_package(package)
        self._shell(["am", "force-stop", package], "stop_app")

    def foreground(self) -> ForegroundApp:
        out, _ = self._shell(["dumpsys", "window", "windows"], "foreground")
        match = _FOCUS_RE.search(out)
        if match is None:
            info = self._call("foreground", self._d.app_current)
            package, activity = info["package"], info["activity"]
        else:
            package, activity = match.group("package"), match.group("activity")
        # The simulated phone's form: 'pkg/.Short' for a package-relative activity, else the class.
        return ForegroundApp(package, f"{package}/{activity}" if activity.startswith(".") else activity)

    def wait_until_stable(self, timeout: float = 5.0) -> str:
        return wait_until_stable(self.hierarchy, timeout=timeout, poll=0.05)

    # resets -------------------------------------------------------------------------------------------
    def _run_steps(self, steps: list[reset_plan.Step], op: str) -> bool:
        """Run the steps in order; False when a probe says 'absent'; DeviceError on a failing step."""
        for step in steps:
            if step.where == "host":
                out, code = self._host(step.argv, op)
            else:
                out, code = self._shell(step.argv, op)
            if step.probe:
                if code != 0:
                    return False
                continue
            ok = step.expect in out if step.expect is not None else code == 0
            if not ok:
                hint = " (app-data resets need a root adbd: adb root)" if "ermission denied" in out else ""
                raise DeviceError(
                    f"{self.serial}: {op}: {' '.join(step.argv)!r} → {code}: {out.strip()[:200]}{hint}"
                )
        return True

    def _host(self, argv: tuple[str, ...], op: str) -> tuple[str, int]:
        try:
            proc = subprocess.run(
                list(argv), capture_output=True, text=True, timeout=max(self.timeout, 60.0), check=False
            )
        except FileNotFoundError:
            raise DeviceError(f"{self.serial}: {op}: {argv[0]!r} is not installed") from None
        except subprocess.TimeoutExpired:
            raise DeviceTimeoutError(f"{self.serial}: {op}: {' '.join(argv)} timed out") from None
        return proc.stdout + proc.stderr, proc.returncode

    def save_app_data(self, package: str) -> None:
        """Record the app's current data as the copy ``reset_app`` restores (method app_data)."""
        self._run_steps(reset_plan.save_app_data(package), "save_app_data")

    def reset_app(self, package: str, seed: int | None = None) -> None:
        """Reset ``package`` with the configured method; ``seed`` means nothing on a real device.

        With ``app_data``, the first reset of a package on a device records its current data as
        the copy (log line), so start from a clean device or call ``save_app_data`` first.
        """
        method = self.config.reset
        if method in ("snapshot", "app_data") and not self._run_steps(
            [reset_plan.has_app_data_copy(package)], "reset_app"
        ):
            log.info(
                "%s: no saved data for %s yet: saving the current data as its copy", self.serial, package
            )
            self.save_app_data(package)
        steps = reset_plan.reset_plan(
            method, package, self.serial, snapshot_name=self.config.emulator_snapshot, adb=self.adb_path
        )
        self._run_steps(steps, "reset_app")
        if method == "emulator_snapshot":
            self._size = None

    def snapshot(self) -> bytes:
        """Save an emulator snapshot; the token is its name."""
        name = f"openmobile-{uuid.uuid4().hex[:12]}"
        self._run_steps(reset_plan.emulator_snapshot_save(self.serial, name, self.adb_path), "snapshot")
        return name.encode()

    def restore(self, token: bytes) -> None:
        steps = reset_plan.emulator_snapshot_load(self.serial, token.decode(), self.adb_path)
        self._run_steps(steps, "restore")

    def ground_truth(self) -> None:
        return None

    def close(self) -> None:
        if self._closed:
            return
        try:
            self._guard.run(lambda: self._d.stop_uiautomator(wait=False), min(self.timeout, 5.0))
        except Exception:
            pass
        self._closed = True
        self._guard.close()

    def __repr__(self) -> str:
        return f"U2Device({self.serial!r}, adb={self._client.host}:{self._client.port})"
