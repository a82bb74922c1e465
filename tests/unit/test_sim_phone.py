"""The simulated phone: catalog size, determinism, state ids, input semantics, snapshots, faults."""

from __future__ import annotations

import inspect
import random

import pytest

from openmobile_core.config import SimConfig
from openmobile_core.device.base import Device
from openmobile_core.device.sim import SimDevice
from openmobile_core.errors import DeviceDisconnectedError, HierarchyParseError
from openmobile_core.sim.app import PhoneControl
from openmobile_core.sim.apps import user_packages
from openmobile_core.sim.catalog import catalog, template_ids, template_of
from openmobile_core.sim.phone import LAUNCHER, Phone
from openmobile_core.sim.walk import random_walk
from openmobile_core.ui.hierarchy import parse_hierarchy
from tests.sim_driver import SimDriver

SETTINGS = "com.android.settings"


@pytest.fixture
def phone() -> Phone:
    p = Phone(seed=0)
    p.launch(SETTINGS)
    return p


@pytest.fixture
def d(phone: Phone) -> SimDriver:
    return SimDriver(phone, SETTINGS)


def test_sim_device_implements_the_protocol():
    assert isinstance(SimDevice("sim-0"), Device)


def test_the_phone_offers_all_that_screens_may_use():
    # Screens see the phone only through ``PhoneControl``; the concrete phone must implement all of it.
    phone = Phone(seed=0)
    members = [n for n in vars(PhoneControl) if not n.startswith("_")]
    assert {"push", "pop", "launch", "set_clipboard"} <= set(members)
    for name in members:
        want = inspect.signature(getattr(PhoneControl, name))
        assert inspect.signature(getattr(Phone, name)).parameters.keys() == want.parameters.keys(), name
    assert isinstance(phone.apps, dict) and "apps" in PhoneControl.__annotations__


def test_catalog_size():
    cat = catalog()
    apps = [a for a in cat["apps"] if a["key"] not in ("launcher", "system")]
    templates = [t for a in cat["apps"] for t in a["templates"]]
    funcs = [f for t in templates for f in t["functionalities"]]
    assert len(apps) >= 8, [a["package"] for a in apps]
    assert len(templates) >= 60
    assert len(funcs) >= 200
    assert len({t["id"] for t in templates}) == len(templates)
    assert len({f["id"] for f in funcs}) == len(funcs)
    for app in apps:
        assert len({t["kind"] for t in app["templates"]}) >= 6, app["package"]


@pytest.mark.parametrize("package", user_packages())
def test_random_walk_stays_valid_and_in_catalog(package):
    phone = Phone(seed=3)
    seen = random_walk(phone, package, 2000, random.Random(f"walk:{package}"))
    known = template_ids()
    unknown = {s for s in seen if template_of(s) not in known}
    assert not unknown
    parse_hierarchy(phone.hierarchy())  # still a valid screen
    assert phone.screenshot()[:8] == b"\x89PNG\r\n\x1a\n"
    assert len({template_of(s) for s in seen}) >= 5  # the walk really moves around


def _replay(seed: int) -> tuple[bytes, str]:
    phone = Phone(seed=seed)
    random_walk(phone, SETTINGS, 60, random.Random("same-actions"))
    return phone.screenshot(), phone.hierarchy()


def test_same_seed_same_actions_identical_bytes():
    assert _replay(5) == _replay(5)


def test_different_seeds_different_data():
    a, b = Phone(seed=1), Phone(seed=2)
    states = [(a.app_state(p), b.app_state(p)) for p in user_packages()]
    assert any(x != y for x, y in states)
    assert sum(x != y for x, y in states) >= len(states) - 1


def test_revisit_gives_same_state_id_and_templates_never_share(phone, d):
    first = d.state_id()
    d.tap("Display")
    display = d.state_id()
    phone.press_key("back")
    assert d.state_id() == first
    d.tap("Display")
    assert d.state_id() == display != first
    # Over walks in every app, each state id belongs to exactly one template, and it names it.
    template_of_state: dict[str, set[str]] = {}
    for package in user_packages():
        walker = Phone(seed=1)
        rng = random.Random(f"states:{package}")
        walker.launch(package)
        for _ in range(150):
            frame = walker.frame()
            template_of_state.setdefault(frame.state_id, set()).add(frame.screen.template_id)
            random_walk(walker, package, 1, rng)
    assert len(template_of_state) > 40
    for state, templates in template_of_state.items():
        assert templates == {template_of(state)}, (state, templates)


def test_toggle_changes_state_and_pixels(phone, d):
    d.tap("Display")
    before = phone.screenshot()
    dark_before = d.state().dark_theme
    d.tap("Dark theme")
    assert d.state().dark_theme is not dark_before
    switch = d.get(desc="Dark theme", rid="switch")
    assert switch.class_name == "android.widget.Switch" and switch.checked is not dark_before
    assert phone.screenshot() != before


def test_keyboard_text_entry_and_back_order(phone, d):
    d.tap("About phone")
    d.tap("Device name")
    assert d.template() == "settings.device_name"
    d.tap(editable=True)
    assert phone.frame().keyboard and d.state_id().endswith("+kbd")
    assert any(e.focused for e in d.elements())
    phone.clear_text()
    phone.type_text("Work phone")
    assert phone.focused_text() == "Work phone"
    phone.press_key("back")  # 1: keyboard
    assert not phone.frame().keyboard and d.template() == "settings.device_name"
    phone.press_key("back")  # 2: dialog
    assert d.template() == "settings.about"
    assert d.state().device_name != "Work phone"
    phone.press_key("back")  # 3: screen
    assert d.template() == "settings.main"
    phone.press_key("back")  # 4: the app
    assert phone.foreground()[0] == LAUNCHER


def test_enter_submits_single_line_field(phone, d):
    d.tap("About phone")
    d.tap("Device name")
    d.tap(editable=True)
    phone.clear_text()
    phone.type_text("Lab phone")
    phone.press_key("enter")
    assert d.check("device_name_is", "Lab phone")
    assert d.template() == "settings.about"


def test_wifi_list_turning_a_radio_on_ends_airplane_mode(phone, d):
    d.tap("Network & internet")
    d.tap("Airplane mode")
    assert d.check("airplane_is", True) and d.check("wifi_is", False)
    d.tap("Wi-Fi", rid="title")
    assert d.state_id() == "settings.wifi#off" and d.get("To see available networks, turn Wi-Fi on")
    d.tap("Use Wi-Fi")
    assert d.check("wifi_is", True) and d.check("airplane_is", False)
    assert d.state_id() == "settings.wifi#on"
    networks = d.find_all(rid="network_row")
    assert len(networks) == len(d.state().networks)
    open_or_secured = next(n for n in d.state().networks if not n.saved and n.ssid != d.state().connected)
    d.tap(open_or_secured.ssid)
    assert d.template() == "settings.wifi_connect"
    phone.press_key("back")
    phone.press_key("back")
    d.tap("Hotspot & tethering")
    d.tap("Hotspot name")
    d.type_into("name", "Lab hotspot")
    phone.press_key("enter")
    assert d.check("hotspot_name_is", "Lab hotspot") and d.template() == "settings.hotspot"


def test_bluetooth_pairing_and_brightness_wheel(phone, d):
    s = d.state()
    s.bluetooth = True
    d.tap("Connected devices")
    assert d.state_id() == "settings.bluetooth#on"
    new = s.available_bt[0]
    d.tap("Pair new device")
    d.tap(new)
    assert d.check("paired_with", new) and d.template() == "settings.bluetooth"
    d.tap(new)
    d.tap("Forget")
    assert not d.check("paired_with", new)
    phone.press_key("back")
    d.tap("Display")
    d.tap("Brightness level")
    assert d.template() == "settings.brightness" and d.get("Slide to adjust the brightness")
    level = s.brightness
    d.tap(f"{level + 10}%")  # the wheel's lower neighbour moves it one step
    d.tap("Done")
    assert d.check("brightness_is", level + 10) and d.template() == "settings.display"


def test_xml_bounds_match_pixels_and_only_on_screen():
    phone = Phone(seed=0)
    phone.launch(SETTINGS)
    for e in parse_hierarchy(phone.hierarchy()):
        b = e.bounds
        assert 0 <= b.left < b.right <= 1080 and 0 <= b.top < b.bottom <= 2400


def test_home_and_app_switching_keep_back_stack(phone, d):
    d.tap("Battery")
    phone.press_key("home")
    assert phone.foreground()[0] == LAUNCHER
    d.tap("Settings")
    assert d.template() == "settings.battery"


def test_snapshot_restore_round_trip(phone, d):
    token = phone.snapshot()
    shot = phone.screenshot()
    d.tap("Display")
    d.tap("Dark theme")
    assert phone.screenshot() != shot
    phone.restore(token)
    assert phone.screenshot() == shot


def test_faults_are_reproducible_and_typed():
    cfg = SimConfig(disconnect_rate=0.3)

    def run() -> list[str]:
        dev = SimDevice("sim-1", seed=4, config=cfg)
        out = []
        for _ in range(40):
            try:
                dev.tap(540, 1200)
                out.append("ok")
            except DeviceDisconnectedError as exc:
                assert exc.transient
                out.append("lost")
        return out

    a, b = run(), run()
    assert a == b and "lost" in a and "ok" in a


def test_crash_dialog_and_bad_hierarchy():
    dev = SimDevice("sim-2", seed=1, config=SimConfig(crash_rate=1.0))
    dev.launch_app(SETTINGS)
    dev.tap(540, 400)
    gt = dev.ground_truth()
    assert gt.state_id == "system.crash"
    assert "keeps stopping" in dev.hierarchy()
    dev.press_key("back")
    bad = SimDevice("sim-3", seed=1, config=SimConfig(bad_hierarchy_rate=1.0))
    with pytest.raises(HierarchyParseError):
        parse_hierarchy(bad.hierarchy())
    blank = SimDevice("sim-4", seed=1, config=SimConfig(blank_screenshot_rate=1.0))
    assert blank.screenshot() != SimDevice("sim-5", seed=1).screenshot()
