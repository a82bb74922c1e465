"""DevicePool: specs, lazy creation, leases (blocking, timeouts, threads), health, quarantine, CLI."""

from __future__ import annotations

import subprocess
import sys
import threading
import time

import pytest
from typer.testing import CliRunner

from openmobile_core.config import DevicesConfig
from openmobile_core.device.pool import DevicePool, PoolSpec, concurrency_name, parse_spec
from openmobile_core.device.sim import SimDevice
from openmobile_core.errors import ConfigError, DeviceDisconnectedError, NoDeviceAvailableError
from openmobile_core.sim.seeds import derive_seed


def test_parse_specs():
    assert parse_spec("sim:4") == PoolSpec("sim", count=4)
    assert parse_spec("adb:emulator-5554, emulator-5556") == PoolSpec(
        "adb", serials=("emulator-5554", "emulator-5556")
    )
    assert parse_spec("adb:auto") == PoolSpec("adb", auto=True)
    for bad in ("sim:0", "sim:x", "adb:", "usb:1", "adb:a,a"):
        with pytest.raises(ConfigError):
            parse_spec(bad)


def test_concurrency_limit_names():
    assert concurrency_name("sim:4", "lab-1") == "devices-lab-1-sim-4"
    assert concurrency_name("sim:4", "Lab_2.local") == "devices-lab-2-local-sim-4"
    assert (
        concurrency_name("adb:emulator-5554,emulator-5556", "h")
        == "devices-h-adb-emulator-5554-emulator-5556"
    )
    assert concurrency_name("adb:auto", "h") == "devices-h-adb-auto"
    with pytest.raises(ConfigError):
        concurrency_name("sim:1", "--")


def test_sim_pool_is_lazy_seeded_and_never_imports_uiautomator2():
    code = (
        "import sys\n"
        "from openmobile_core.device.pool import DevicePool\n"
        "pool = DevicePool('sim:2', seed=5)\n"
        "with pool.lease() as d: d.screenshot()\n"
        "assert 'uiautomator2' not in sys.modules and 'adbutils' not in sys.modules, 'imported'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
    made: list[tuple[str, int]] = []

    def factory(serial: str, index: int) -> SimDevice:
        made.append((serial, index))
        return SimDevice(serial, seed=derive_seed(5, index))

    pool = DevicePool("sim:3", seed=5, factory=factory)
    assert pool.size == 3 and pool.serials == ["sim-0", "sim-1", "sim-2"] and made == []
    with pool.lease() as device:
        assert made == [("sim-0", 0)] and device.seed == derive_seed(5, 0)
    default = DevicePool("sim:2", seed=5)
    assert default.device("sim-1").seed == derive_seed(5, 1) != derive_seed(5, 0) != derive_seed(6, 0)


def test_leases_are_exclusive_and_block_until_release():
    pool = DevicePool("sim:2")
    a, b = pool.acquire(), pool.acquire()
    assert a.serial != b.serial
    start = time.monotonic()
    with pytest.raises(NoDeviceAvailableError) as err:
        pool.acquire(timeout=0.2)
    assert err.value.transient and 0.2 <= time.monotonic() - start < 1.0

    got: list[str] = []
    waiter = threading.Thread(target=lambda: got.append(pool.acquire(timeout=5).serial))
    waiter.start()
    time.sleep(0.05)
    pool.release(a)
    waiter.join(5)
    assert got == [a.serial]


def test_many_threads_share_the_pool_safely():
    pool = DevicePool("sim:3")
    busy: set[str] = set()
    lock = threading.Lock()
    peak = [0]
    errors: list[BaseException] = []

    def work() -> None:
        try:
            for _ in range(5):
                with pool.lease(timeout=10) as device:
                    with lock:
                        assert device.serial not in busy
                        busy.add(device.serial)
                        peak[0] = max(peak[0], len(busy))
                    time.sleep(0.002)
                    with lock:
                        busy.discard(device.serial)
        except BaseException as exc:
            errors.append(exc)

    threads = [threading.Thread(target=work) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(30)
    assert not errors and 1 <= peak[0] <= 3


class Flaky(SimDevice):
    """A simulated phone that fails on demand."""

    broken = False

    def screenshot(self) -> bytes:
        if self.broken:
            raise DeviceDisconnectedError(f"{self.serial}: gone")
        return super().screenshot()


def test_quarantine_after_consecutive_failures_and_reinstate():
    devices: dict[str, Flaky] = {}

    def factory(serial: str, index: int) -> Flaky:
        devices[serial] = Flaky(serial, seed=index)
        devices[serial].broken = index == 0
        return devices[serial]

    pool = DevicePool("sim:2", config=DevicesConfig(quarantine_after=2), factory=factory)
    broken, healthy = pool.acquire(), pool.acquire()
    assert (broken.serial, healthy.serial) == ("sim-0", "sim-1")
    with pytest.raises(DeviceDisconnectedError):
        try:
            broken.screenshot()
        except DeviceDisconnectedError as exc:
            pool.release(broken, error=exc)  # strike one
            raise
    # strike two: the suspect fails its pre-lease health check, and nothing else is free
    with pytest.raises(NoDeviceAvailableError):
        pool.acquire(timeout=0.5)
    assert pool.quarantined() == ["sim-0"] and pool.size == 1
    pool.release(healthy)
    with pool.lease() as device:
        assert device.serial == "sim-1"
    # a non-device error (a bug in the caller) does not count against the device
    with pytest.raises(ValueError), pool.lease():
        raise ValueError("caller bug")
    assert pool.size == 1
    devices["sim-0"].broken = False
    pool.reinstate("sim-0")
    assert pool.size == 2


def test_a_suspect_device_is_health_checked_before_its_next_lease():
    devices: dict[str, Flaky] = {}

    def factory(serial: str, index: int) -> Flaky:
        devices[serial] = Flaky(serial, seed=index)
        return devices[serial]

    pool = DevicePool("sim:1", config=DevicesConfig(quarantine_after=2, health_timeout=5), factory=factory)
    with pytest.raises(DeviceDisconnectedError), pool.lease() as device:
        devices[device.serial].broken = True
        device.screenshot()
    # still broken: the pre-lease health check fails, which is the second strike → quarantine
    with pytest.raises(NoDeviceAvailableError):
        pool.acquire(timeout=1)
    assert pool.quarantined() == ["sim-0"]


def test_health_reports_and_quarantine_of_a_hung_device():
    class Hung(SimDevice):
        def hierarchy(self) -> str:
            time.sleep(6)  # past the health timeout: hung, not slow
            return super().hierarchy()

    def factory(serial: str, index: int) -> SimDevice:
        return (Hung if index == 1 else SimDevice)(serial, seed=index)

    SimDevice("warm", seed=0).screenshot()  # fonts and caches loaded: the healthy device answers at once
    pool = DevicePool("sim:2", config=DevicesConfig(quarantine_after=1), factory=factory)
    reports = pool.health(timeout=3.0)  # generous for the healthy one on a loaded machine (2 test workers)
    assert [r.healthy for r in reports] == [True, False]
    assert reports[0].screen == (1080, 2400) and reports[0].elements > 0
    assert "no answer" in reports[1].error and reports[1].quarantined
    assert pool.size == 1


def test_adb_auto_lists_devices_and_an_empty_list_is_an_error():
    pool = DevicePool("adb:auto", lister=lambda: ["emulator-5554", "emulator-5556"], factory=SimDevice)
    assert pool.serials == ["emulator-5554", "emulator-5556"] and pool.size == 2
    with pytest.raises(NoDeviceAvailableError):
        DevicePool("adb:auto", lister=list)


def test_closed_pool_leases_nothing():
    pool = DevicePool("sim:1")
    pool.close()
    with pytest.raises(NoDeviceAvailableError):
        pool.acquire(timeout=0.1)


def test_cli_devices_shows_three_healthy_sim_devices(tmp_path, monkeypatch):
    from openmobile_cli.main import app

    monkeypatch.setenv("OPENMOBILE_ORCHESTRATION__HOST", "lab-1")
    result = CliRunner().invoke(app, ["devices", "--devices", "sim:3", "--data-dir", str(tmp_path)])
    assert result.exit_code == 0, result.output
    assert result.output.count("healthy") == 3 + 1  # three rows and the "3/3 healthy" line
    assert "3/3 healthy" in result.output and "devices-lab-1-sim-3" in result.output
    as_json = CliRunner().invoke(app, ["devices", "--devices", "sim:2", "--json"])
    assert as_json.exit_code == 0 and '"size": 2' in as_json.output


def test_a_queue_that_moves_never_times_out_but_a_stuck_pool_does():
    """More shards than devices: a lease waits its turn behind others (the timeout counts from the
    last lease that ended), and fails only when every device stays held past the timeout."""
    import threading

    pool = DevicePool("sim:1")
    first = pool.acquire(timeout=1)
    got: list[str] = []
    waiters = [
        threading.Thread(target=lambda: got.append(pool.acquire(timeout=0.8).serial)) for _ in range(2)
    ]
    for w in waiters:
        w.start()

    def hand_on(device, hold: float) -> None:
        time.sleep(hold)  # a shard at work
        pool.release(device)

    hand_on(first, 0.5)
    deadline = time.monotonic() + 5
    while len(got) < 1 and time.monotonic() < deadline:
        time.sleep(0.01)
    hand_on(first, 0.5)  # the first waiter's lease ends (one phone: the same device object)
    for w in waiters:
        w.join(5)
    assert len(got) == 2  # the second waited ~1.0 s in all, past its 0.8 s timeout, and still got it
    with pytest.raises(NoDeviceAvailableError, match="handed back within the lease timeout"):
        pool.acquire(timeout=0.3)  # held by the second waiter, never released
