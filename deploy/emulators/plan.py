#!/usr/bin/env python3
"""The commands that start N headless AndroidWorld emulators, wait for their boot and name the pool.

Standard library only (it runs on the emulator host, outside the project's virtualenv), used by
``start_emulators.sh``; ``python3 plan.py --count 4 --emit all`` prints everything it would run.

Emulator ``i`` gets console port ``5554 + 2i`` (so serial ``emulator-<port>``, adb port ``+1``) and
gRPC port ``8554 + i`` (AndroidWorld talks to the emulator over gRPC). More than one instance of
the same AVD needs ``-read-only``: the emulator refuses a second writable instance.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from dataclasses import dataclass

FIRST_CONSOLE_PORT = 5554
LAST_CONSOLE_PORT = 5682  # the emulator accepts even console ports 5554..5682
ADB_SCANS_UP_TO = (
    5585  # adb finds emulators on their own up to here; beyond, set ADB_LOCAL_TRANSPORT_MAX_PORT
)


@dataclass(frozen=True)
class Emulator:
    index: int
    console_port: int
    grpc_port: int

    @property
    def serial(self) -> str:
        return f"emulator-{self.console_port}"

    @property
    def adb_port(self) -> int:
        return self.console_port + 1


def emulators(count: int, base_port: int = FIRST_CONSOLE_PORT, grpc_base: int = 8554) -> list[Emulator]:
    if count < 1:
        raise ValueError("count must be at least 1")
    if base_port % 2 or base_port < FIRST_CONSOLE_PORT:
        raise ValueError(f"base port must be even and >= {FIRST_CONSOLE_PORT}")
    out = [Emulator(i, base_port + 2 * i, grpc_base + i) for i in range(count)]
    if out[-1].console_port > LAST_CONSOLE_PORT:
        raise ValueError(
            f"{count} emulators from port {base_port} pass the last console port {LAST_CONSOLE_PORT}"
        )
    return out


def start_command(
    e: Emulator,
    *,
    avd: str = "AndroidWorldAvd",
    emulator: str = "emulator",
    read_only: bool = False,
    extra: tuple[str, ...] = (),
) -> list[str]:
    argv = [
        emulator,
        "-avd", avd,
        "-no-window",
        "-no-snapshot",
        "-no-audio",
        "-no-boot-anim",
        "-gpu", "swiftshader_indirect",
        "-port", str(e.console_port),
        "-grpc", str(e.grpc_port),
    ]  # fmt: skip
    if read_only:
        argv.append("-read-only")
    return argv + list(extra)


def boot_probe(e: Emulator, adb: str = "adb") -> list[str]:
    """Blocks until adb sees the device, then prints ``1`` once Android has booted."""
    return [adb, "-s", e.serial, "wait-for-device", "shell", "getprop", "sys.boot_completed"]


def root_command(e: Emulator, adb: str = "adb") -> list[str]:
    """``adb root``: app-data resets copy /data/data, which needs a root adbd."""
    return [adb, "-s", e.serial, "root"]


def pool_spec(ems: list[Emulator]) -> str:
    return "adb:" + ",".join(e.serial for e in ems)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--count", "-n", type=int, default=4)
    parser.add_argument("--avd", default="AndroidWorldAvd")
    parser.add_argument(
        "--emulator", default="emulator", help="emulator binary ($ANDROID_HOME/emulator/emulator)"
    )
    parser.add_argument("--adb", default="adb")
    parser.add_argument("--base-port", type=int, default=FIRST_CONSOLE_PORT)
    parser.add_argument("--grpc-base", type=int, default=8554)
    parser.add_argument("--extra", default="", help="more emulator flags, one shell-quoted string")
    parser.add_argument("--emit", choices=("start", "wait", "root", "spec", "all"), default="all")
    args = parser.parse_args(argv)
    try:
        ems = emulators(args.count, args.base_port, args.grpc_base)
    except ValueError as exc:
        parser.error(str(exc))
    extra = tuple(shlex.split(args.extra))
    lines: list[str] = []
    if args.emit in ("start", "all"):
        lines += [
            shlex.join(
                start_command(e, avd=args.avd, emulator=args.emulator, read_only=len(ems) > 1, extra=extra)
            )
            for e in ems
        ]
    if args.emit in ("wait", "all"):
        lines += [shlex.join(boot_probe(e, args.adb)) for e in ems]
    if args.emit in ("root", "all"):
        lines += [shlex.join(root_command(e, args.adb)) for e in ems]
    if args.emit in ("spec", "all"):
        lines.append(pool_spec(ems))
    if ems[-1].console_port > ADB_SCANS_UP_TO:
        print(
            f"note: adb only finds emulators up to port {ADB_SCANS_UP_TO} on its own; "
            f"export ADB_LOCAL_TRANSPORT_MAX_PORT={ems[-1].adb_port} before starting the adb server",
            file=sys.stderr,
        )
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
