"""Fixtures for the device contract: a fake adb server on a free port, and devices of both kinds.

The server is started in a background thread and is listening before any client connects. The
adb server port reaches adbutils both ways it looks: ``ANDROID_ADB_SERVER_PORT`` (read when a
client is created) and the explicit port in ``DevicesConfig``; and adbutils' fallback of starting
a real ``adb`` is made to fail loudly, so a test can never spawn one.
"""

from __future__ import annotations

import pytest

from openmobile_core.config import DevicesConfig
from openmobile_core.device.sim import SimDevice
from openmobile_core.sim.adb.server import FakeAdbServer, sim_androids
from openmobile_core.sim.seeds import derive_seed

SEED = 7
CALL_TIMEOUT = 3.0


def _no_real_adb(*args, **kwargs):
    raise AssertionError("a test tried to start a real adb server")


@pytest.fixture()
def no_real_adb(monkeypatch):
    import adbutils._adb

    monkeypatch.setattr(adbutils._adb, "adb_path", _no_real_adb)


@pytest.fixture()
def fake_adb(monkeypatch, no_real_adb):
    server = FakeAdbServer(sim_androids(2, seed=SEED)).start()
    monkeypatch.setenv("ANDROID_ADB_SERVER_PORT", str(server.port))
    yield server
    server.stop()


def u2_config(server: FakeAdbServer, **extra) -> DevicesConfig:
    return DevicesConfig(adb_port=server.port, call_timeout=extra.pop("call_timeout", CALL_TIMEOUT), **extra)


@pytest.fixture()
def u2_device(fake_adb):
    from openmobile_core.device.u2 import U2Device

    device = U2Device("emulator-5554", u2_config(fake_adb))
    yield device
    device.close()


@pytest.fixture()
def sim_device():
    # The same phone seed as the fake server's first emulator: the same data, the same screens.
    device = SimDevice("sim-0", seed=derive_seed(SEED, 0))
    yield device
    device.close()


@pytest.fixture(params=["sim", "u2"])
def device(request):
    """Each contract test runs on the in-process SimDevice and on U2Device over the fake adb server."""
    return request.getfixturevalue("sim_device" if request.param == "sim" else "u2_device")


@pytest.fixture()
def phone_of(request):
    """The simulated phone behind a device (in process, or the server's first emulator)."""

    def get(device):
        if isinstance(device, SimDevice):
            return device.phone
        return request.getfixturevalue("fake_adb").devices[device.serial].phone

    return get
