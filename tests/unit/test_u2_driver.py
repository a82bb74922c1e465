"""U2Device internals: failures mapped onto the typed, retry-aware errors; the call guard."""

from __future__ import annotations

import threading
import time

import pytest
from adbutils.errors import AdbConnectionError, AdbError, AdbTimeout
from uiautomator2 import exceptions as u2err

from openmobile_core.device.guard import CallGuard
from openmobile_core.device.u2 import _translate
from openmobile_core.errors import DeviceDisconnectedError, DeviceError, DeviceTimeoutError


def _wrapped(outer: BaseException, inner: BaseException) -> BaseException:
    try:
        try:
            raise inner
        except BaseException as exc:
            raise outer from exc
    except BaseException as exc:
        return exc


@pytest.mark.parametrize(
    "exc, kind, transient",
    [
        (
            AdbConnectionError("connect to adb server failed: [Errno 111] Connection refused"),
            DeviceDisconnectedError,
            True,
        ),
        (ConnectionResetError(104, "Connection reset by peer"), DeviceDisconnectedError, True),
        (EOFError("Expected 4 bytes, got 0"), DeviceDisconnectedError, True),
        (AdbError("device 'emulator-5560' not found"), DeviceDisconnectedError, True),
        (AdbError("connection closed"), DeviceDisconnectedError, True),
        (u2err.HTTPError("Unable to connect to uiautomator2 server"), DeviceDisconnectedError, True),
        (u2err.AdbShellError(AdbConnectionError("refused")), DeviceDisconnectedError, True),
        (_wrapped(u2err.HTTPError("x"), ConnectionRefusedError()), DeviceDisconnectedError, True),
        (AdbTimeout("adb read timeout"), DeviceTimeoutError, True),
        (TimeoutError("no answer within 1.0s"), DeviceTimeoutError, True),
        (AdbError("screencap error"), DeviceError, True),
        (u2err.RPCUnknownError("Unknown RPC error: -32601 Method not found"), DeviceError, False),
        (u2err.UiObjectNotFoundError(-32002, "not found", {}), DeviceError, False),
    ],
)
def test_errors_map_to_typed_errors(exc, kind, transient):
    mapped = _translate(exc, "emulator-5554", "op")
    assert type(mapped) is kind and mapped.transient is transient
    assert mapped.message.startswith("emulator-5554: op")


def test_guard_times_out_abandons_the_stuck_call_and_keeps_serving():
    guard = CallGuard("t", idle=0.2)
    release = threading.Event()
    start = time.monotonic()
    with pytest.raises(TimeoutError):
        guard.run(release.wait, timeout=0.2)
    assert time.monotonic() - start < 1.0
    assert guard.run(lambda: 42, timeout=1.0) == 42  # a fresh worker, not stuck behind the old call
    with pytest.raises(ZeroDivisionError):
        guard.run(lambda: 1 / 0, timeout=1.0)
    release.set()


def test_guard_worker_retires_when_idle():
    guard = CallGuard("idle", idle=0.1)
    assert guard.run(lambda: "x", timeout=1.0) == "x"
    deadline = time.monotonic() + 2
    while any(t.name == guard.name for t in threading.enumerate()) and time.monotonic() < deadline:
        time.sleep(0.02)
    assert not any(t.name == guard.name for t in threading.enumerate())
    assert guard.run(lambda: "y", timeout=1.0) == "y"
    guard.close()
