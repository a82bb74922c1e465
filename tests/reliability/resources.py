"""Peak resident memory, open file descriptors and threads of this process while a block runs (Linux /proc).

    with ResourceWatch() as watch:
        ...
    watch.rss_growth_mb, watch.peak_fds, watch.peak_threads   # a leak shows as growth

Sampled on a thread every ``interval`` seconds, so short peaks between samples can be missed; a leak,
which grows and stays, cannot.
"""

from __future__ import annotations

import os
import threading
from pathlib import Path


def rss_mb() -> float:
    """This process's resident set size now, in MiB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS in /proc/self/status")


def open_fds() -> int:
    return len(os.listdir("/proc/self/fd"))


class ResourceWatch:
    def __init__(self, interval: float = 0.05) -> None:
        self.interval = interval
        self.start_rss_mb = self.peak_rss_mb = self.end_rss_mb = 0.0
        self.start_fds = self.peak_fds = self.end_fds = 0
        self.start_threads = self.peak_threads = self.end_threads = 0
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="resource-watch", daemon=True)

    @property
    def rss_growth_mb(self) -> float:
        return self.peak_rss_mb - self.start_rss_mb

    def _sample(self) -> None:
        self.peak_rss_mb = max(self.peak_rss_mb, rss_mb())
        self.peak_fds = max(self.peak_fds, open_fds())
        self.peak_threads = max(self.peak_threads, threading.active_count())

    def _run(self) -> None:
        while not self._stop.wait(self.interval):
            self._sample()

    def __enter__(self) -> ResourceWatch:
        self.start_rss_mb, self.start_fds = rss_mb(), open_fds()
        self.start_threads = threading.active_count()
        self._sample()
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()
        self._sample()
        self.end_rss_mb, self.end_fds, self.end_threads = rss_mb(), open_fds(), threading.active_count()

    def summary(self) -> str:
        return (
            f"RSS {self.start_rss_mb:.0f} → peak {self.peak_rss_mb:.0f} MiB (growth {self.rss_growth_mb:.0f}), "
            f"end {self.end_rss_mb:.0f}; fds {self.start_fds} → peak {self.peak_fds}, end {self.end_fds}; "
            f"threads {self.start_threads} → peak {self.peak_threads}, end {self.end_threads}"
        )
