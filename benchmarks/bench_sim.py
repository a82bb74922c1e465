"""Simulated steps per second on the embedded phone, per app: one step = PNG screenshot + XML dump + a tap.

Each phase is timed separately — compose (build the view tree after an input), render (draw and
encode the PNG), XML (serialise the hierarchy), tap (hit-test and run the handler) — and the render
cost is reported as a ratio against the XML cost measured in the same run, so the numbers compare
across machines.

    .venv/bin/python benchmarks/bench_sim.py [--steps 200] [--seed 0] [--app sms ...]
"""

from __future__ import annotations

import argparse
import random
import statistics
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from openmobile_core.sim.apps import all_apps
from openmobile_core.sim.phone import Phone


@dataclass
class Timings:
    compose: list[float] = field(default_factory=list)
    render: list[float] = field(default_factory=list)
    xml: list[float] = field(default_factory=list)
    tap: list[float] = field(default_factory=list)
    png_bytes: list[int] = field(default_factory=list)
    xml_bytes: list[int] = field(default_factory=list)

    def step_seconds(self) -> float:
        return sum(self.compose) + sum(self.render) + sum(self.xml) + sum(self.tap)


def _targets(phone: Phone) -> list[tuple[int, int]]:
    """Centres of the clickable views a user could tap now (top modal layer and above)."""
    layers = phone.frame().layers
    base = max((i for i, layer in enumerate(layers) if layer.modal), default=0)
    return [
        ((v.rect[0] + v.rect[2]) // 2, (v.rect[1] + v.rect[3]) // 2)
        for layer in layers[base:]
        if layer.root.kind != "keyboard"
        for v in layer.root.walk()
        if v.enabled and v.on_click is not None
    ]


def bench_app(package: str, steps: int, seed: int) -> Timings:
    phone = Phone(seed=seed)
    phone.launch(package)
    rng = random.Random(f"bench:{seed}:{package}")
    t = Timings()
    clock = time.perf_counter
    for _ in range(steps):
        if phone.s.foreground != package:  # backed out to the launcher: start the app again
            phone.launch(package)
        a = clock()
        phone.frame()
        b = clock()
        png = phone.screenshot()
        c = clock()
        xml = phone.hierarchy()
        d = clock()
        targets = _targets(phone)
        if targets and rng.random() > 0.08:
            x, y = rng.choice(targets)
            e = clock()
            phone.tap(x, y)
        else:
            e = clock()
            phone.press_key("back")
        f = clock()
        t.compose.append(b - a)
        t.render.append(c - b)
        t.xml.append(d - c)
        t.tap.append(f - e)
        t.png_bytes.append(len(png))
        t.xml_bytes.append(len(xml))
    return t


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200, help="steps per app")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--app", action="append", default=[], help="only these apps (key or package)")
    args = parser.parse_args()
    apps = [a for a in all_apps() if not args.app or a.key in args.app or a.package in args.app]
    ms = 1000.0
    header = (
        f"{'app':<10} {'steps/s':>8} {'ms/step':>8} {'compose':>8} {'render':>8} {'xml':>7} "
        f"{'tap':>7} {'render/xml':>10} {'PNG KB':>7} {'XML KB':>7}"
    )
    print(f"simulated phone, {args.steps} steps per app, seed {args.seed} (times are means in ms)")
    print(header)
    print("-" * len(header))
    totals = Timings()
    for app in apps:
        t = bench_app(app.package, args.steps, args.seed)
        for name in ("compose", "render", "xml", "tap", "png_bytes", "xml_bytes"):
            getattr(totals, name).extend(getattr(t, name))
        _row(app.key, t, ms)
    print("-" * len(header))
    _row("all", totals, ms)
    render, xml = statistics.mean(totals.render), statistics.mean(totals.xml)
    print(
        f"\nrender costs {render / xml:.1f}x the XML dump; an XML-only step (compose + XML + tap) would "
        f"run at {1 / (statistics.mean(totals.compose) + xml + statistics.mean(totals.tap)):.0f} steps/s"
    )


def _row(name: str, t: Timings, ms: float) -> None:
    n = len(t.render)
    per_step = t.step_seconds() / n
    print(
        f"{name:<10} {1 / per_step:>8.1f} {per_step * ms:>8.2f} {statistics.mean(t.compose) * ms:>8.2f} "
        f"{statistics.mean(t.render) * ms:>8.2f} {statistics.mean(t.xml) * ms:>7.2f} "
        f"{statistics.mean(t.tap) * ms:>7.2f} {statistics.mean(t.render) / statistics.mean(t.xml):>10.1f} "
        f"{statistics.mean(t.png_bytes) / 1024:>7.0f} {statistics.mean(t.xml_bytes) / 1024:>7.1f}"
    )


if __name__ == "__main__":
    main()
