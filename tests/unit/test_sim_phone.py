"""The simulated phone: catalog size, determinism, state ids, input semantics, snapshots, faults."""

from __future__ import annotations

import random

import pytest

from openmobile_core.config import SimConfig
from openmobile_core.device.base import Device
from openmobile_core.device.sim import SimDevice
from openmobile_core.errors import DeviceDisconnectedError, HierarchyParseError
from openmobile_core.sim.apps import user_packages
from openmobile_core.sim.catalog import catalog, template_ids, template_of
from openmobile_core.sim.phone import LAUNCHER, Phone
from openmobile_core.sim.walk import random_walk
from openmobile_core.ui.hierarchy import parse_hierarchy

SETTINGS = "com.android.settings"


def _tap_text(phone: Phone, text: str) -> None:
    for e in parse_hierarchy(phone.hierarchy()):
        if e.text == text or e.content_desc == text:
            phone.tap(*e.bounds.center)
            return
    raise AssertionError(f"no {text!r} on {phone.frame().state_id}")


def test_sim_device_implements_the_protocol():
    assert isinstance(SimDevice("sim-0"), Device)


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


def test_revisit_gives_same_state_id_and_templates_never_share():
    phone = Phone(seed=0)
    phone.launch(SETTINGS)
    first = phone.frame().state_id
    _tap_text(phone, "Display")
    display = phone.frame().state_id
    phone.press_key("back")
    assert phone.frame().state_id == first
    _tap_text(phone, "Display")
    assert phone.frame().state_id == display != first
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


def test_toggle_changes_state_and_pixels():
    phone = Phone(seed=0)
    phone.launch(SETTINGS)
    _tap_text(phone, "Display")
    before = phone.screenshot()
    dark_before = phone.app_state(SETTINGS).dark_theme
    _tap_text(phone, "Dark theme")
    assert phone.app_state(SETTINGS).dark_theme is not dark_before
    switch = [
        e
        for e in parse_hierarchy(phone.hierarchy())
        if e.class_name == "android.widget.Switch" and e.content_desc == "Dark theme"
    ][0]
    assert switch.checked is not dark_before
    assert phone.screenshot() != before


def test_keyboard_text_entry_and_back_order():
    phone = Phone(seed=0)
    phone.launch(SETTINGS)
    _tap_text(phone, "About phone")
    _tap_text(phone, "Device name")
    assert phone.frame().screen.template_id == "settings.device_name"
    field = [e for e in parse_hierarchy(phone.hierarchy()) if e.is_editable][0]
    phone.tap(*field.bounds.center)
    assert phone.frame().keyboard and phone.frame().state_id.endswith("+kbd")
    assert any(e.focused for e in parse_hierarchy(phone.hierarchy()))
    phone.clear_text()
    phone.type_text("Work phone")
    assert phone.focused_text() == "Work phone"
    phone.press_key("back")  # 1: keyboard
    assert not phone.frame().keyboard and phone.frame().screen.template_id == "settings.device_name"
    phone.press_key("back")  # 2: dialog
    assert phone.frame().screen.template_id == "settings.about"
    assert phone.app_state(SETTINGS).device_name != "Work phone"
    phone.press_key("back")  # 3: screen
    assert phone.frame().screen.template_id == "settings.main"
    phone.press_key("back")  # 4: the app
    assert phone.foreground()[0] == LAUNCHER


def test_enter_submits_single_line_field():
    phone = Phone(seed=0)
    phone.launch(SETTINGS)
    _tap_text(phone, "About phone")
    _tap_text(phone, "Device name")
    field = [e for e in parse_hierarchy(phone.hierarchy()) if e.is_editable][0]
    phone.tap(*field.bounds.center)
    phone.clear_text()
    phone.type_text("Lab phone")
    phone.press_key("enter")
    assert phone.app_state(SETTINGS).device_name == "Lab phone"
    assert phone.frame().screen.template_id == "settings.about"


def test_xml_bounds_match_pixels_and_only_on_screen():
    phone = Phone(seed=0)
    phone.launch(SETTINGS)
    for e in parse_hierarchy(phone.hierarchy()):
        b = e.bounds
        assert 0 <= b.left < b.right <= 1080 and 0 <= b.top < b.bottom <= 2400


def test_home_and_app_switching_keep_back_stack():
    phone = Phone(seed=0)
    phone.launch(SETTINGS)
    _tap_text(phone, "Battery")
    phone.press_key("home")
    assert phone.foreground()[0] == LAUNCHER
    _tap_text(phone, "Settings")
    assert phone.frame().screen.template_id == "settings.battery"


def test_snapshot_restore_round_trip():
    phone = Phone(seed=0)
    phone.launch(SETTINGS)
    token = phone.snapshot()
    shot = phone.screenshot()
    _tap_text(phone, "Display")
    _tap_text(phone, "Dark theme")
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
