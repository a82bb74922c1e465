"""Per-operation device latency: U2Device over the wire (fake adb server) vs SimDevice in process.

    .venv/bin/python benchmarks/bench_device.py [--iterations 20]

Both drive the same simulated phone code, so the difference is the cost of the wire: adbutils and
uiautomator2 on the client, the adb host protocol, a shell or JSON-RPC over HTTP, and the fake
server. Rendering a 1080x2400 PNG dominates screenshots on both sides. Not a timed test.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from openmobile_core.config import DevicesConfig
from openmobile_core.device.sim import SimDevice
from openmobile_core.sim.adb.server import FakeAdbServer, sim_androids
from openmobile_core.sim.seeds import derive_seed

SETTINGS = "com.android.settings"


def _ops(device) -> dict[str, Callable[[], object]]:
    return {
        "screenshot": device.screenshot,
        "hierarchy": device.hierarchy,
        "tap": lambda: device.tap(540, 40),  # the status bar: no state change, same screen each time
        "press_key": lambda: device.press_key("menu"),
        "foreground": device.foreground,
    }


def _measure(
    a: Callable[[], object], b: Callable[[], object], iterations: int
) -> tuple[list[float], list[float]]:
    """Interleaved timings of ``a`` and ``b`` (ms), so that machine load hits both alike."""
    a(), b()  # warm up (first frame, first connection)
    times: tuple[list[float], list[float]] = ([], [])
    for _ in range(iterations):
        for fn, out in ((a, times[0]), (b, times[1])):
            start = time.perf_counter()
            fn()
            out.append((time.perf_counter() - start) * 1000)
    return times


def _p90(values: list[float]) -> float:
    return sorted(values)[max(0, int(len(values) * 0.9) - 1)]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--iterations", "-n", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)

    from openmobile_core.device.u2 import U2Device

    server = FakeAdbServer(sim_androids(1, seed=args.seed)).start()
    try:
        wire = U2Device("emulator-5554", DevicesConfig(adb_port=server.port, call_timeout=10))
        local = SimDevice("sim-0", seed=derive_seed(args.seed, 0))
        for device in (wire, local):
            device.launch_app(SETTINGS)
        rows = []
        for name in _ops(local):
            u2_ms, sim_ms = _measure(_ops(wire)[name], _ops(local)[name], args.iterations)
            rows.append(
                (name, statistics.median(u2_ms), _p90(u2_ms), statistics.median(sim_ms), _p90(sim_ms))
            )
        wire.close()
    finally:
        server.stop()

    print(f"device latency, {args.iterations} calls each (ms; median and p90)")
    header = f"{'operation':<12} {'U2 wire med':>11} {'p90':>7} {'in-proc med':>11} {'p90':>7} {'ratio':>7} {'+ms':>7}"
    print(header)
    print("-" * len(header))
    for name, u2_med, u2_p90, sim_med, sim_p90 in rows:
        ratio = u2_med / sim_med if sim_med > 0 else float("inf")
        print(
            f"{name:<12} {u2_med:>11.2f} {u2_p90:>7.2f} {sim_med:>11.2f} {sim_p90:>7.2f} "
            f"{ratio:>6.1f}x {u2_med - sim_med:>7.2f}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
