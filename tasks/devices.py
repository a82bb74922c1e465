"""Leasing a device for one task: the process pool's lease, plus the Prefect global concurrency slot
named after this host's pool (``devices-<host>-<spec>``) when runs span processes
(``orchestration.global_concurrency``)."""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

from openmobile_core.config import Settings
from openmobile_core.device.base import Device
from tasks.runtime import global_slot, host_name, pool_for


@contextlib.contextmanager
def leased_device(settings: Settings) -> Iterator[Device]:
    pool = pool_for(settings.devices, settings.seed)
    timeout = settings.orchestration.lease_timeout
    with contextlib.ExitStack() as stack:
        if settings.orchestration.global_concurrency:
            # strict: a limit that does not exist on the server is an error, not a silent no-op.
            name = pool.concurrency_name(host_name(settings.orchestration))
            stack.enter_context(global_slot(name, timeout))
        yield stack.enter_context(pool.lease(timeout=timeout))
