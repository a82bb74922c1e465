"""Episode resets on real devices, as plain commands: built here, run by ``U2Device``.

Methods (``devices.reset``):
- ``app_data`` (also what ``snapshot`` means on a real device): AndroidWorld style — keep a copy of
  ``/data/data/<pkg>`` on the device and copy it back (``cp -a``, then ``restorecon``). Needs root
  (``adb root``; emulator images without Play Store allow it).
- ``pm_clear``: ``pm clear <pkg>`` — the app's data as freshly installed.
- ``emulator_snapshot``: ``adb emu avd snapshot load NAME`` — the whole emulator, from the host.

Pure functions so that the exact commands are unit-tested without a device.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from openmobile_core import config
from openmobile_core.errors import ConfigError

SNAPSHOT_ROOT = "/data/local/tmp/openmobile_snapshots"
METHODS = ("snapshot", "app_data", "pm_clear", "emulator_snapshot")
_SNAPSHOT_NAME_RE = re.compile(r"^[A-Za-z0-9_.-]+$")


@dataclass(frozen=True, slots=True)
class Step:
    """One command: ``shell`` argv run through ``adb shell`` on the device, or ``host`` argv run locally.

    ``expect`` is text the output must contain (``None``: the exit code must be 0). ``probe`` marks
    a test whose non-zero exit means 'not there' rather than an error.
    """

    where: str  # "shell" | "host"
    argv: tuple[str, ...]
    expect: str | None = None
    probe: bool = False


check_package = config.check_package  # the one rule, also applied by the CLI and the flows


def app_data_path(package: str) -> str:
    return f"/data/data/{check_package(package)}"


def snapshot_path(package: str, root: str = SNAPSHOT_ROOT) -> str:
    return f"{root.rstrip('/')}/{check_package(package)}"


def save_app_data(package: str, root: str = SNAPSHOT_ROOT) -> list[Step]:
    """Record the app's current data as the copy that ``app_data`` resets restore."""
    data, snap = app_data_path(package), snapshot_path(package, root)
    return [
        Step("shell", ("am", "force-stop", package)),
        Step("shell", ("rm", "-rf", snap)),
        Step("shell", ("mkdir", "-p", root.rstrip("/"))),
        Step("shell", ("cp", "-a", data, snap)),
    ]


def has_app_data_copy(package: str, root: str = SNAPSHOT_ROOT) -> Step:
    return Step("shell", ("test", "-d", snapshot_path(package, root)), probe=True)


def restore_app_data(package: str, root: str = SNAPSHOT_ROOT) -> list[Step]:
    """Stop the app, replace its data directory with the saved copy, restore SELinux labels."""
    data, snap = app_data_path(package), snapshot_path(package, root)
    return [
        Step("shell", ("am", "force-stop", package)),
        Step("shell", ("rm", "-rf", data)),
        Step("shell", ("cp", "-a", snap, data)),
        Step("shell", ("restorecon", "-RD", data)),
    ]


def pm_clear(package: str) -> list[Step]:
    return [Step("shell", ("pm", "clear", check_package(package)), expect="Success")]


def emulator_snapshot_load(serial: str, name: str, adb: str = "adb") -> list[Step]:
    """Load a saved emulator snapshot (the emulator console, through ``adb emu``), then wait for boot."""
    if not serial.startswith("emulator-"):
        raise ConfigError(f"{serial}: emulator snapshots need an emulator serial (emulator-PORT)")
    if not _SNAPSHOT_NAME_RE.match(name):
        raise ConfigError(f"bad emulator snapshot name {name!r}")
    return [
        Step("host", (adb, "-s", serial, "emu", "avd", "snapshot", "load", name), expect="OK"),
        Step("host", (adb, "-s", serial, "wait-for-device")),
        Step("shell", ("getprop", "sys.boot_completed"), expect="1"),
    ]


def emulator_snapshot_save(serial: str, name: str, adb: str = "adb") -> list[Step]:
    if not serial.startswith("emulator-"):
        raise ConfigError(f"{serial}: emulator snapshots need an emulator serial (emulator-PORT)")
    if not _SNAPSHOT_NAME_RE.match(name):
        raise ConfigError(f"bad emulator snapshot name {name!r}")
    return [Step("host", (adb, "-s", serial, "emu", "avd", "snapshot", "save", name), expect="OK")]


def reset_plan(
    method: str,
    package: str,
    serial: str,
    *,
    snapshot_name: str = "openmobile",
    root: str = SNAPSHOT_ROOT,
    adb: str = "adb",
) -> list[Step]:
    """The commands that reset ``package`` on ``serial`` with ``method`` (see the module doc)."""
    if method in ("snapshot", "app_data"):
        return restore_app_data(package, root)
    if method == "pm_clear":
        return pm_clear(package)
    if method == "emulator_snapshot":
        check_package(package)
        return emulator_snapshot_load(serial, snapshot_name, adb)
    raise ConfigError(f"unknown reset method {method!r}; expected one of {', '.join(METHODS)}")
