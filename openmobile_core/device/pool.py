"""``DevicePool``: the devices of a run, leased one flow shard at a time, health-checked, quarantined.

A spec names the devices: ``sim:4`` (four in-process simulated phones), ``adb:emulator-5554,
emulator-5556`` (those adb serials) or ``adb:auto`` (every device adb lists). Devices are created
lazily by a factory — ``SimDevice`` with a seed derived from the run seed and its index, or the
uiautomator2 driver, imported only when an adb device is first made — so a sim pool never imports
uiautomator2 and an adb pool never imports the simulator. The pool also says which apps it can
explore and their labels (``app_labels``): the simulated phone's own, or ``devices.app_labels`` and the
packages asked for on an adb pool. ``size`` is the parallelism of every flow; across processes, a Prefect global
concurrency limit named ``concurrency_name`` (per host and spec) bounds the shards (docs/deployments.md).
"""

from __future__ import annotations

import re
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field, replace

from openmobile_core.config import DevicesConfig, check_package
from openmobile_core.device.base import Device
from openmobile_core.errors import (
    ConfigError,
    DeviceError,
    DeviceTimeoutError,
    NoDeviceAvailableError,
)
from openmobile_core.ui.hierarchy import parse_hierarchy

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
Factory = Callable[[str, int], Device]


@dataclass(frozen=True, slots=True)
class PoolSpec:
    kind: str  # "sim" | "adb"
    count: int = 0  # sim:N
    serials: tuple[str, ...] = ()  # adb:S1,S2 (empty with auto)
    auto: bool = False

    @property
    def text(self) -> str:
        if self.kind == "sim":
            return f"sim:{self.count}"
        return "adb:auto" if self.auto else "adb:" + ",".join(self.serials)


def parse_spec(spec: str) -> PoolSpec:
    kind, _, rest = spec.strip().partition(":")
    rest = rest.strip()
    if kind == "sim":
        if not rest.isdigit() or int(rest) < 1:
            raise ConfigError(f"device spec {spec!r}: sim:N needs a positive device count")
        return PoolSpec("sim", count=int(rest))
    if kind == "adb":
        if rest == "auto":
            return PoolSpec("adb", auto=True)
        serials = tuple(s.strip() for s in rest.split(",") if s.strip())
        if not serials:
            raise ConfigError(f"device spec {spec!r}: adb: needs serials or 'auto'")
        if len(set(serials)) != len(serials):
            raise ConfigError(f"device spec {spec!r}: a serial is listed twice")
        return PoolSpec("adb", serials=serials)
    raise ConfigError(f"device spec {spec!r}: expected 'sim:N', 'adb:SERIAL,…' or 'adb:auto'")


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")


def concurrency_name(spec: str, host: str) -> str:
    """The Prefect global concurrency limit for a pool on a host: ``sim:4`` on ``lab-1`` →
    ``devices-lab-1-sim-4``. The host is in the name because ``sim:4`` (or ``adb:auto``) on two hosts
    are different devices; the entry passes it in (``orchestration.host``, default the hostname)."""
    host_slug = _slug(host)
    if not host_slug:
        raise ConfigError(f"host name {host!r} has no letters or digits to name a concurrency limit")
    return f"devices-{host_slug}-{_slug(parse_spec(spec).text)}"


def app_labels(spec: str, config: DevicesConfig, wanted: str | Sequence[str] = "all") -> dict[str, str]:
    """package → label of the apps ``wanted`` (``'all'``, a comma-separated string or a list) on a pool
    of ``spec``, in the order asked. Unknown apps are refused with a ``ConfigError`` naming the known
    ones: on the simulated phone its registry; on an adb pool ``devices.app_labels`` when set (any
    package otherwise: only the device knows what is installed), a package without a label named by
    itself."""
    kind = parse_spec(spec).kind
    packages = _wanted(wanted)
    for package in packages or ():
        check_package(package)  # before anything names a shard, a file or an adb argument after it
    known = _sim_labels() if kind == "sim" else dict(config.app_labels)
    if packages is None:
        if not known:
            raise ConfigError(
                f"device spec {spec!r}: explore.apps 'all' needs a list of packages on an adb pool "
                "(--apps PKG,… or devices.app_labels)"
            )
        return known
    if not packages:
        raise ConfigError("no app given: name packages (comma-separated) or 'all'")
    unknown = [p for p in packages if known and p not in known]
    if unknown:
        where = "the simulated phone" if kind == "sim" else "devices.app_labels"
        raise ConfigError(f"unknown app(s) {', '.join(unknown)}; {where} has: {', '.join(known)}")
    return {p: known.get(p, p) for p in packages}


def _wanted(wanted: str | Sequence[str]) -> list[str] | None:
    items = [a.strip() for a in wanted.split(",")] if isinstance(wanted, str) else [a.strip() for a in wanted]
    items = [a for a in items if a]
    if items == ["all"]:
        return None
    return list(dict.fromkeys(items))


def _sim_labels() -> dict[str, str]:
    from openmobile_core.sim.apps import all_apps  # lazily: an adb pool never imports the simulator

    return {a.package: a.label for a in all_apps() if a.key != "launcher"}


@dataclass(frozen=True, slots=True)
class HealthReport:
    serial: str
    healthy: bool
    seconds: float
    screen: tuple[int, int] | None = None
    foreground: str = ""
    elements: int = 0
    error: str = ""
    quarantined: bool = False


def check_health(device: Device, timeout: float) -> HealthReport:
    """Screenshot and hierarchy within ``timeout`` seconds: a PNG and a parseable dump."""
    start = time.monotonic()
    box: dict[str, object] = {}

    def probe() -> None:
        try:
            shot = device.screenshot()
            if not shot.startswith(PNG_MAGIC):
                raise DeviceError(f"screenshot is not a PNG ({shot[:8]!r})")
            box["elements"] = len(parse_hierarchy(device.hierarchy()))
            box["screen"] = device.screen_size()
            box["foreground"] = device.foreground().package
        except Exception as exc:  # reported, not raised: a health check never throws
            box["error"] = exc

    worker = threading.Thread(target=probe, name=f"health:{device.serial}", daemon=True)
    worker.start()
    worker.join(timeout)
    seconds = time.monotonic() - start
    if worker.is_alive():
        return HealthReport(device.serial, False, seconds, error=f"no answer within {timeout:.1f}s")
    if "error" in box:
        exc = box["error"]
        return HealthReport(device.serial, False, seconds, error=f"{type(exc).__name__}: {exc}")
    return HealthReport(
        device.serial,
        True,
        seconds,
        screen=box["screen"],  # type: ignore[arg-type]
        foreground=str(box["foreground"]),
        elements=int(box["elements"]),  # type: ignore[call-overload]
    )


@dataclass
class _Slot:
    serial: str
    index: int
    device: Device | None = None
    leased: bool = False
    failures: int = 0
    quarantined: bool = False
    last_error: str = ""
    suspect: bool = False  # failed last time: health-check before the next lease
    making: threading.Lock = field(default_factory=threading.Lock)  # one creation per slot


class DevicePool:
    """Thread-safe leases over the devices of a spec."""

    def __init__(
        self,
        spec: str,
        config: DevicesConfig | None = None,
        seed: int = 0,
        factory: Factory | None = None,
        lister: Callable[[], list[str]] | None = None,
    ) -> None:
        self.config = config or DevicesConfig()
        self.spec = parse_spec(spec)
        self.seed = seed
        self._factory = factory or self._default_factory
        serials = self._serials(lister)
        if not serials:
            raise NoDeviceAvailableError(f"device spec {self.spec.text!r}: adb lists no device")
        self._slots = [_Slot(s, i) for i, s in enumerate(serials)]
        self._cond = threading.Condition()
        self._closed = False
        self._handed_back = time.monotonic()  # when a lease last ended: a moving queue never times out

    # construction ----------------------------------------------------------------------------------
    def _serials(self, lister: Callable[[], list[str]] | None) -> list[str]:
        if self.spec.kind == "sim":
            return [f"sim-{i}" for i in range(self.spec.count)]
        if not self.spec.auto:
            return list(self.spec.serials)
        if lister is None:
            from openmobile_core.device import u2  # lazily: only adb pools need uiautomator2

            def lister() -> list[str]:
                return u2.list_serials(self.config)

        return list(lister())

    def _default_factory(self, serial: str, index: int) -> Device:
        if self.spec.kind == "sim":
            # lazily, like the simulator itself: an adb pool never imports openmobile_core.sim
            from openmobile_core.device.sim import SimDevice
            from openmobile_core.sim.seeds import derive_seed

            return SimDevice(
                serial,
                seed=derive_seed(self.seed, index),
                config=self.config.sim,
                max_hierarchy_bytes=self.config.max_hierarchy_bytes,
            )
        from openmobile_core.device.u2 import U2Device

        return U2Device(serial, config=self.config)

    # facts -------------------------------------------------------------------------------------------
    @property
    def size(self) -> int:
        """How many shards may run at once: the number of devices not in quarantine."""
        with self._cond:
            return sum(not s.quarantined for s in self._slots)

    @property
    def serials(self) -> list[str]:
        return [s.serial for s in self._slots]

    def concurrency_name(self, host: str) -> str:
        """This pool's Prefect global concurrency limit on ``host`` (see ``concurrency_name``)."""
        return concurrency_name(self.spec.text, host)

    def app_labels(self, wanted: str | Sequence[str] = "all") -> dict[str, str]:
        """The apps this pool can explore, with labels (see the module function ``app_labels``)."""
        return app_labels(self.spec.text, self.config, wanted)

    def quarantined(self) -> list[str]:
        with self._cond:
            return [s.serial for s in self._slots if s.quarantined]

    def device(self, serial: str) -> Device:
        """The device for ``serial``, created on first use (not leased: for inspection)."""
        slot = self._slot(serial)
        return self._materialise(slot)

    def _slot(self, serial: str) -> _Slot:
        for slot in self._slots:
            if slot.serial == serial:
                return slot
        raise KeyError(f"no device {serial!r} in pool {self.spec.text!r}")

    def _materialise(self, slot: _Slot) -> Device:
        with slot.making:
            if slot.device is None:
                slot.device = self._factory(slot.serial, slot.index)
            return slot.device

    # leases ------------------------------------------------------------------------------------------
    def acquire(self, timeout: float | None = None) -> Device:
        """Lease a free, healthy device. Wait while the pool is busy; fail only when no lease has ended
        for ``timeout`` seconds (None: forever). A shard queued behind many others (more shards than
        devices) is not failed for waiting its turn, only when the pool stops moving."""
        while True:
            slot = self._take(timeout)
            try:
                device = self._materialise(slot)
            except DeviceError as exc:  # could not connect: counts toward quarantine, try another
                self._release_slot(slot, failed=exc)
                continue
            except BaseException:
                self._release_slot(slot, failed=None)
                raise
            if slot.suspect:
                report = check_health(device, self.config.health_timeout)
                if not report.healthy:
                    self._release_slot(slot, failed=DeviceError(report.error, transient=True))
                    continue
            return device

    def _take(self, timeout: float | None) -> _Slot:
        asked = time.monotonic()
        with self._cond:
            while True:
                if self._closed:
                    raise NoDeviceAvailableError(f"pool {self.spec.text!r} is closed")
                live = [s for s in self._slots if not s.quarantined]
                if not live:
                    raise NoDeviceAvailableError(
                        f"pool {self.spec.text!r}: every device is quarantined "
                        + "; ".join(f"{s.serial}: {s.last_error}" for s in self._slots)
                    )
                free = [s for s in live if not s.leased]
                if free:
                    slot = min(free, key=lambda s: (s.suspect, s.failures, s.index))
                    slot.leased = True
                    return slot
                since = max(asked, self._handed_back)
                remaining = None if timeout is None else since + timeout - time.monotonic()
                if remaining is not None and remaining <= 0:
                    raise NoDeviceAvailableError(
                        f"pool {self.spec.text!r}: no device was handed back within the lease timeout "
                        f"({timeout:g} s): every device is held"
                    )
                self._cond.wait(remaining)

    def release(self, device: Device, error: BaseException | None = None) -> None:
        """Return a leased device; a device error counts toward its quarantine."""
        slot = self._slot(device.serial)
        counted = error if isinstance(error, DeviceError) else None  # a bug in the caller is not the device's
        self._release_slot(slot, failed=counted)

    def _release_slot(self, slot: _Slot, failed: BaseException | None) -> None:
        with self._cond:
            slot.leased = False
            self._handed_back = time.monotonic()
            if failed is None:
                slot.failures, slot.suspect = 0, False
            else:
                slot.failures += 1
                slot.suspect = True
                slot.last_error = f"{type(failed).__name__}: {failed}"
                if slot.failures >= self.config.quarantine_after:
                    slot.quarantined = True
            self._cond.notify_all()

    @contextmanager
    def lease(self, timeout: float | None = None) -> Iterator[Device]:
        """``with pool.lease(timeout=30) as device:`` — released on exit, failures counted."""
        device = self.acquire(timeout)
        try:
            yield device
        except BaseException as exc:
            self.release(device, error=exc)
            raise
        self.release(device)

    def reinstate(self, serial: str) -> None:
        """Take a device out of quarantine (after an operator fixed it)."""
        slot = self._slot(serial)
        with self._cond:
            slot.quarantined, slot.failures, slot.suspect = False, 0, True
            self._cond.notify_all()

    # health --------------------------------------------------------------------------------------------
    def health(self, timeout: float | None = None) -> list[HealthReport]:
        """Check every device in parallel; a failing check counts toward quarantine like a lease."""
        timeout = timeout or self.config.health_timeout
        reports: dict[str, HealthReport] = {}

        def one(slot: _Slot) -> None:
            start = time.monotonic()
            try:
                device = self._materialise(slot)
            except Exception as exc:
                reports[slot.serial] = HealthReport(
                    slot.serial, False, time.monotonic() - start, error=f"{type(exc).__name__}: {exc}"
                )
                return
            reports[slot.serial] = check_health(device, timeout)

        threads = [threading.Thread(target=one, args=(s,), daemon=True) for s in self._slots]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout * 2 + 1)
        out = []
        for slot in self._slots:
            report = reports.get(slot.serial) or HealthReport(
                slot.serial, False, timeout, error=str(DeviceTimeoutError("device creation hung"))
            )
            with self._cond:
                if report.healthy:
                    slot.failures, slot.suspect = 0, False
                else:
                    slot.failures += 1
                    slot.suspect = True
                    slot.last_error = report.error
                    if slot.failures >= self.config.quarantine_after:
                        slot.quarantined = True
                quarantined = slot.quarantined
            out.append(replace(report, quarantined=quarantined))
        return out

    def close(self) -> None:
        with self._cond:
            self._closed = True
            devices = [s.device for s in self._slots if s.device is not None]
            self._cond.notify_all()
        for device in devices:
            try:
                device.close()
            except Exception:
                pass

    def __enter__(self) -> DevicePool:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
