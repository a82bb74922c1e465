"""The Device contract, run against SimDevice in process and U2Device over the fake adb server.

Same screens, same effects: every test here is parametrised over both devices, and one test drives
both with the same script and compares the bytes. Then what only the wire can show: killing or
hanging the adb server makes U2Device raise the transient device errors within its timeout.
"""

from __future__ import annotations

import io
import threading
import time

import pytest
from PIL import Image

from openmobile_core.device.base import Device, GroundTruth
from openmobile_core.device.sim import SimDevice
from openmobile_core.errors import DeviceDisconnectedError, DeviceTimeoutError
from openmobile_core.sim.phone import LAUNCHER
from openmobile_core.ui.hierarchy import parse_hierarchy
from tests.contract.conftest import u2_config

pytestmark = pytest.mark.network

SETTINGS = "com.android.settings"
SMS = "com.simplemobiletools.smsmessenger"


def _find(device: Device, label: str):
    for element in parse_hierarchy(device.hierarchy()):
        if label in (element.text, element.content_desc):
            return element
    raise AssertionError(f"no {label!r} on screen")


def _tap(device: Device, label: str) -> None:
    device.tap(*_find(device, label).bounds.center)


def _texts(device: Device) -> set[str]:
    return {e.text for e in parse_hierarchy(device.hierarchy()) if e.text}


def test_implements_the_protocol(device):
    assert isinstance(device, Device)
    assert device.screen_size() == (1080, 2400)


def test_screenshot_is_a_lossless_png_of_the_screen(device, phone_of):
    png = device.screenshot()
    image = Image.open(io.BytesIO(png))
    assert image.format == "PNG" and image.size == (1080, 2400)
    assert png == phone_of(device).screenshot()  # byte for byte: nothing re-encoded on the way


def test_hierarchy_parses_and_shows_the_launcher(device):
    elements = parse_hierarchy(device.hierarchy())
    assert elements and any(e.package == LAUNCHER for e in elements)
    assert device.foreground().package == LAUNCHER
    assert "Settings" in {e.text or e.content_desc for e in elements}


def test_start_app_and_current_app(device):
    device.launch_app(SETTINGS)
    assert device.foreground().package == SETTINGS
    assert device.foreground().activity == f"{SETTINGS}/.Settings"
    device.stop_app(SETTINGS)
    assert device.foreground().package == LAUNCHER


def test_tap_display_in_settings_changes_the_screen(device, phone_of):
    device.launch_app(SETTINGS)
    before = device.hierarchy()
    _tap(device, "Display")
    after = device.wait_until_stable()
    assert after != before and "Dark theme" in _texts(device) | {
        e.content_desc for e in parse_hierarchy(after)
    }
    assert phone_of(device).frame().screen.template_id == "settings.display"


def test_type_text_goes_into_the_focused_field(device, phone_of):
    device.launch_app(SETTINGS)
    _tap(device, "About phone")
    _tap(device, "Device name")
    field = next(e for e in parse_hierarchy(device.hierarchy()) if e.is_editable)
    device.tap(*field.bounds.center)
    assert any(e.focused and e.is_editable for e in parse_hierarchy(device.hierarchy()))
    before = phone_of(device).focused_text()
    device.type_text("Lab phone")
    assert phone_of(device).focused_text() == before + "Lab phone"
    typed = next(e for e in parse_hierarchy(device.hierarchy()) if e.is_editable and e.focused)
    assert typed.text == before + "Lab phone"


def test_back_and_home(device):
    device.launch_app(SETTINGS)
    _tap(device, "Battery")
    assert "Battery" in _texts(device)
    device.press_key("back")
    assert "Display" in _texts(device)
    _tap(device, "Display")
    device.press_key("home")
    assert device.foreground().package == LAUNCHER
    device.launch_app(SETTINGS)  # the back stack survived home
    assert "Dark theme" in {e.text or e.content_desc for e in parse_hierarchy(device.hierarchy())}


def test_swipe_scrolls_a_list_and_long_press_opens_the_row_menu(device):
    device.launch_app(SMS)
    top = _texts(device)
    bounds = next(e for e in parse_hierarchy(device.hierarchy()) if e.scrollable).bounds
    x, low, high = bounds.center[0], bounds.bottom - 100, bounds.top + 100
    device.swipe(x, low, x, high, seconds=0.2)
    scrolled = _texts(device)
    assert scrolled - top and top - scrolled  # rows came in from below, the first ones left
    device.swipe(x, high, x, low, seconds=0.2)
    assert _texts(device) == top
    row = next(e for e in parse_hierarchy(device.hierarchy()) if e.long_clickable)
    device.long_press(*row.bounds.center, seconds=0.6)
    assert {"Delete", "Archive"} <= _texts(device) - top  # the conversation's context menu
    assert device.foreground().package == SMS
    device.press_key("back")
    assert _texts(device) == top
    device.tap(*row.bounds.center)  # the same row tapped opens the conversation, not the menu
    assert not {"Delete", "Archive"} & _texts(device) and _texts(device) != top


def test_reset_app_closes_it_and_next_launch_is_cold(device):
    device.launch_app(SETTINGS)
    _tap(device, "Display")
    device.reset_app(SETTINGS, seed=1)
    assert device.foreground().package == LAUNCHER
    device.launch_app(SETTINGS)
    assert "Display" in _texts(device) and "Dark theme" not in _texts(device)


def test_ground_truth_only_on_the_simulated_phone(device):
    truth = device.ground_truth()
    if isinstance(device, SimDevice):
        assert isinstance(truth, GroundTruth) and truth.app == LAUNCHER
    else:
        assert truth is None


def test_both_devices_show_the_same_bytes_for_the_same_script(sim_device, u2_device):
    script = [
        ("launch_app", (SETTINGS,)),
        ("tap_label", ("Display",)),
        ("tap_label", ("Dark theme",)),
        ("press_key", ("back",)),
        ("swipe", (540, 1800, 540, 700)),
        ("tap_label", ("About phone",)),
        ("press_key", ("home",)),
    ]
    for name, args in script:
        for device in (sim_device, u2_device):
            if name == "tap_label":
                _tap(device, *args)
            else:
                getattr(device, name)(*args)
        assert u2_device.hierarchy() == sim_device.hierarchy(), name
        assert u2_device.foreground() == sim_device.foreground(), name
    assert u2_device.screenshot() == sim_device.screenshot()


# the wire only ----------------------------------------------------------------------------------------
def _dark(fake_adb) -> bool:
    return fake_adb.devices["emulator-5554"].phone.app_state(SETTINGS).dark_theme


def test_app_data_reset_restores_the_saved_copy(fake_adb, u2_device):
    original = _dark(fake_adb)
    u2_device.reset_app(SETTINGS)  # first reset: records the current data as the copy
    u2_device.launch_app(SETTINGS)
    _tap(u2_device, "Display")
    _tap(u2_device, "Dark theme")
    assert _dark(fake_adb) is not original
    u2_device.reset_app(SETTINGS)
    assert _dark(fake_adb) is original and u2_device.foreground().package == LAUNCHER


def test_pm_clear_reset(fake_adb):
    from openmobile_core.device.u2 import U2Device

    device = U2Device("emulator-5556", u2_config(fake_adb, reset="pm_clear"))
    device.launch_app(SETTINGS)
    _tap(device, "Display")
    _tap(device, "Dark theme")
    phone = fake_adb.devices["emulator-5556"].phone
    changed = phone.app_state(SETTINGS).dark_theme
    device.reset_app(SETTINGS)
    assert phone.app_state(SETTINGS).dark_theme is not changed
    device.close()


@pytest.mark.parametrize("op", ["screenshot", "hierarchy", "tap", "foreground", "type_text"])
def test_killed_server_raises_transient_disconnect_quickly(fake_adb, op):
    from openmobile_core.device.u2 import U2Device

    device = U2Device("emulator-5554", u2_config(fake_adb, call_timeout=1.5))
    device.hierarchy()
    fake_adb.stop()
    args = {"tap": (10, 10), "type_text": ("x",)}.get(op, ())
    start = time.monotonic()
    with pytest.raises(DeviceDisconnectedError) as err:
        getattr(device, op)(*args)
    assert err.value.transient
    assert time.monotonic() - start < 1.5
    device.close()


def test_hung_server_raises_transient_timeout_within_the_call_timeout(fake_adb):
    from openmobile_core.device.u2 import U2Device

    device = U2Device("emulator-5554", u2_config(fake_adb, call_timeout=0.8))
    device.hierarchy()
    fake_adb.freeze()
    for op in ("hierarchy", "screenshot"):
        start = time.monotonic()
        with pytest.raises(DeviceTimeoutError) as err:
            getattr(device, op)()
        assert err.value.transient
        assert time.monotonic() - start < 0.8 + 0.5

    # The abandoned calls end too, each of their adb sockets timing out within the call timeout
    # (uiautomator2 retries a failed RPC once: up to three socket timeouts), not after adbutils' 600 s.
    def workers() -> list[threading.Thread]:
        return [t for t in threading.enumerate() if t.name == device._guard.name]

    deadline = time.monotonic() + 8
    while workers() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not workers()
    fake_adb.thaw()
    parse_hierarchy(device.hierarchy())  # the device recovers once the server answers again
    device.close()


def test_unreachable_server_fails_fast_without_starting_adb(no_real_adb):
    from openmobile_core.config import DevicesConfig
    from openmobile_core.device.u2 import U2Device
    from openmobile_core.sim.adb.server import FakeAdbServer

    server = FakeAdbServer([]).start()
    port = server.port
    server.stop()  # nothing listens on this port any more
    start = time.monotonic()
    with pytest.raises(DeviceDisconnectedError):
        U2Device("emulator-5554", DevicesConfig(adb_port=port, call_timeout=1.0))
    assert time.monotonic() - start < 1.0
