"""``SimDevice``: the Device protocol over an in-process simulated phone, with latency and faults."""

from __future__ import annotations

import itertools
import random
import time

from openmobile_core.config import DevicesConfig, SimConfig
from openmobile_core.device.base import ForegroundApp, GroundTruth, Key
from openmobile_core.device.stability import wait_until_stable
from openmobile_core.errors import DeviceDisconnectedError, DeviceError
from openmobile_core.sim import theme as T
from openmobile_core.sim.phone import LAUNCHER, SYSTEM, Phone
from openmobile_core.sim.render import blank_png
from openmobile_core.ui.hierarchy import checked_hierarchy

# Seconds per operation on a real emulator over adb, roughly; scaled by SimConfig.latency_scale.
LATENCY = {
    "screenshot": 0.25,
    "hierarchy": 0.2,
    "tap": 0.1,
    "long_press": 1.0,
    "swipe": 0.4,
    "type_text": 0.2,
    "press_key": 0.1,
    "launch_app": 0.8,
    "stop_app": 0.2,
    "foreground": 0.05,
}


class SimDevice:
    """An independent simulated phone; each instance has its own state, seed and fault stream."""

    def __init__(
        self,
        serial: str = "sim-0",
        seed: int = 0,
        config: SimConfig | None = None,
        max_hierarchy_bytes: int = DevicesConfig().max_hierarchy_bytes,
    ) -> None:
        self.serial = serial
        self.max_hierarchy_bytes = max_hierarchy_bytes
        self.seed = seed
        self.config = config or SimConfig()
        self.phone = Phone(seed=seed)
        self._faults = random.Random(f"faults:{seed}:{serial}")
        self._closed = False
        # Snapshots stay in this process: the token is a name for a saved state, never the state's
        # bytes, so restoring never deserialises anything a caller (or a store) handed back.
        self._snapshots: dict[bytes, tuple[bytes, tuple]] = {}
        self._snapshot_ids = itertools.count(1)

    # plumbing --------------------------------------------------------------------------------------
    def _op(self, name: str) -> None:
        if self._closed:
            raise DeviceDisconnectedError(f"{self.serial}: device is closed")
        if self.serial in self.config.dead_devices:
            raise DeviceDisconnectedError(
                f"{self.serial}: device is gone (injected: devices.sim.dead_devices)"
            )
        if self.config.latency:
            time.sleep(LATENCY[name] * self.config.latency_scale)  # simulated latency model
        if self.config.disconnect_rate and self._faults.random() < self.config.disconnect_rate:
            raise DeviceDisconnectedError(f"{self.serial}: device disconnected during {name} (injected)")

    def _after_input(self) -> None:
        package = self.phone.foreground_package()
        if package in (LAUNCHER, SYSTEM):
            return
        if self.config.crash_rate and self._faults.random() < self.config.crash_rate:
            self.phone.crash(package)
        elif self.config.anr_rate and self._faults.random() < self.config.anr_rate:
            self.phone.anr(package)

    # Device protocol ---------------------------------------------------------------------------------
    def screen_size(self) -> tuple[int, int]:
        return (T.WIDTH, T.HEIGHT)

    def screenshot(self) -> bytes:
        self._op("screenshot")
        if self.config.blank_screenshot_rate and self._faults.random() < self.config.blank_screenshot_rate:
            return blank_png()
        return self.phone.screenshot()

    def hierarchy(self) -> str:
        self._op("hierarchy")
        xml = self.phone.hierarchy()
        if self.config.bad_hierarchy_rate and self._faults.random() < self.config.bad_hierarchy_rate:
            return "" if self._faults.random() < 0.5 else xml[: len(xml) // 2]
        if self.config.hierarchy_padding and self.phone.foreground_package() not in (LAUNCHER, SYSTEM):
            # Injected: an app whose tree is huge (a list of thousands of rows, say), as one long attribute.
            pad = f'<node index="0" text="" content-desc="{"x" * self.config.hierarchy_padding}" '
            xml = xml.replace("</hierarchy>", pad + 'bounds="[0,0][1,1]" /></hierarchy>', 1)
        return checked_hierarchy(xml, self.max_hierarchy_bytes, self.serial)

    def tap(self, x: int, y: int) -> None:
        self._op("tap")
        self.phone.tap(int(x), int(y))
        self._after_input()

    def long_press(self, x: int, y: int, seconds: float = 1.0) -> None:
        self._op("long_press")
        self.phone.long_press(int(x), int(y))
        self._after_input()

    def swipe(self, x1: int, y1: int, x2: int, y2: int, seconds: float = 0.3) -> None:
        self._op("swipe")
        self.phone.swipe(int(x1), int(y1), int(x2), int(y2))
        self._after_input()

    def type_text(self, text: str) -> None:
        self._op("type_text")
        self.phone.type_text(text)

    def clear_text(self) -> None:
        self._op("type_text")
        self.phone.clear_text()

    def press_key(self, key: Key) -> None:
        self._op("press_key")
        self.phone.press_key(key)
        self._after_input()

    def launch_app(self, package: str) -> None:
        self._op("launch_app")
        if package in self.config.broken_apps:
            raise DeviceError(f"{self.serial}: {package} does not start (injected: devices.sim.broken_apps)")
        self.phone.launch(package)

    def stop_app(self, package: str) -> None:
        self._op("stop_app")
        self.phone.stop(package)

    def foreground(self) -> ForegroundApp:
        self._op("foreground")
        package, activity = self.phone.foreground()
        return ForegroundApp(package, activity)

    def wait_until_stable(self, timeout: float = 5.0) -> str:
        return wait_until_stable(self.hierarchy, timeout=timeout, poll=0.0)

    def snapshot(self) -> bytes:
        """An opaque in-memory token (``sim-snapshot:<serial>:<n>``) naming the phone's and the fault
        stream's state, valid for this device object only."""
        token = f"sim-snapshot:{self.serial}:{next(self._snapshot_ids)}".encode()
        self._snapshots[token] = (self.phone.snapshot(), self._faults.getstate())
        return token

    def restore(self, token: bytes) -> None:
        saved = self._snapshots.get(token)
        if saved is None:
            raise DeviceError(
                f"{self.serial}: unknown snapshot token {token[:80]!r} (not taken on this device)"
            )
        phone_state, fault_state = saved
        self.phone.restore(phone_state)
        self._faults.setstate(fault_state)

    def phone_state(self) -> bytes:
        """The simulated phone's state alone (``Phone.snapshot()``), for the offline planner to copy
        onto a private phone: reading it never changes the device."""
        return self.phone.snapshot()

    def reset_app(self, package: str, seed: int | None = None) -> None:
        """A fresh phone seeded by ``seed`` (the episode's seed), so an exploration session or a rollout
        gives the same screens whichever device of the pool runs it."""
        if package not in self.phone.apps:
            raise KeyError(f"no such app on the simulated phone: {package}")
        self.phone = Phone(seed=self.seed if seed is None else seed)

    def ground_truth(self) -> GroundTruth:
        frame = self.phone.frame()
        return GroundTruth(frame.state_id, frame.screen.template_id, frame.package, frame.functionality_ids)

    def close(self) -> None:
        self._closed = True
