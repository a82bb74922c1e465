"""U2Device internals: failures mapped onto the typed, retry-aware errors; the call guard; the stability wait."""

from __future__ import annotations

import itertools
import threading
import time

import pytest
from adbutils.errors import AdbConnectionError, AdbError, AdbTimeout
from uiautomator2 import exceptions as u2err

from openmobile_core.device.guard import CallGuard
from openmobile_core.device.stability import wait_until_stable
from openmobile_core.device.u2 import _translate
from openmobile_core.errors import (
    DeviceDisconnectedError,
    DeviceError,
    DeviceTimeoutError,
    ScreenNotStableError,
)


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
    release, finished = threading.Event(), threading.Event()
    stuck_thread: list[threading.Thread] = []

    def stuck() -> None:
        stuck_thread.append(threading.current_thread())
        release.wait()  # unbounded: only the guard's deadline can end the caller's wait
        finished.set()

    with pytest.raises(TimeoutError):
        guard.run(stuck, timeout=0.2)
    # The caller got its error while the call is still blocked: the guard stopped waiting for it.
    assert stuck_thread and stuck_thread[0].is_alive() and not finished.is_set()
    # The next call runs on a fresh worker, not queued behind the stuck one.
    assert guard.run(threading.current_thread, timeout=1.0) is not stuck_thread[0]
    with pytest.raises(ZeroDivisionError):
        guard.run(lambda: 1 / 0, timeout=1.0)
    release.set()
    stuck_thread[0].join(timeout=5)
    assert finished.is_set() and not stuck_thread[0].is_alive()  # the abandoned worker exits after it
    guard.close()


def test_guard_worker_retires_when_idle():
    guard = CallGuard("idle", idle=0.1)
    assert guard.run(lambda: "x", timeout=1.0) == "x"
    deadline = time.monotonic() + 2
    while any(t.name == guard.name for t in threading.enumerate()) and time.monotonic() < deadline:
        time.sleep(0.02)
    assert not any(t.name == guard.name for t in threading.enumerate())
    assert guard.run(lambda: "y", timeout=1.0) == "y"
    guard.close()


def _dumps(*sequence: str):
    """A hierarchy source that replays ``sequence`` (then repeats its last dump) and counts calls."""
    calls: list[str] = []

    def dump() -> str:
        value = sequence[min(len(calls), len(sequence) - 1)]
        calls.append(value)
        return value

    return dump, calls


def test_stability_wait_returns_the_first_dump_seen_twice_in_a_row():
    dump, calls = _dumps("a", "b", "c", "c", "d")
    assert wait_until_stable(dump, timeout=5.0, poll=0.0) == "c"
    assert calls == ["a", "b", "c", "c"]  # stops at the first identical pair, no extra dump
    dump, calls = _dumps("x")
    assert wait_until_stable(dump, timeout=5.0, poll=0.0) == "x" and len(calls) == 2


def test_stability_wait_is_bounded_by_its_clock():
    readings = itertools.count()
    clock = lambda: float(next(readings))  # noqa: E731 - a fake clock: one second per reading
    changing = itertools.count()
    dumps: list[int] = []

    def dump() -> str:
        dumps.append(next(changing))
        return str(dumps[-1])

    with pytest.raises(ScreenNotStableError):
        wait_until_stable(dump, timeout=3.0, poll=0.0, clock=clock)
    # the deadline is read at 0 s; the checks at 1 and 2 s see a changed screen; the one at 3 s gives up
    assert len(dumps) == 4 and next(readings) == 4
