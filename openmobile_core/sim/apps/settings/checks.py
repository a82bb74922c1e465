"""Settings' checker vocabulary: pure predicates over ``SettingsState`` with typed parameters (see
``sim.checks``)."""

from __future__ import annotations

from openmobile_core.sim.apps.settings.state import FONT_SIZES, TIMEOUTS, SettingsState
from openmobile_core.sim.vocab import C, EntityKind, P, spec, uses


def _networks(s: SettingsState) -> list[tuple[str]]:
    return [(n.ssid,) for n in s.networks]


def _devices(s: SettingsState) -> list[tuple[str]]:
    return [(d,) for d in [*s.paired, *s.available_bt]]


ENTITIES = (
    EntityKind("network", "Wi-Fi networks in range (ssid)", _networks),
    EntityKind("bt_device", "Bluetooth devices, paired or available (name)", _devices),
)

CHECKERS = (
    spec("wifi_is", "Wi-Fi is on (True) or off (False)", lambda s, on: s.wifi == on, P("on", "bool")),
    spec("bluetooth_is", "Bluetooth is on or off", lambda s, on: s.bluetooth == on, P("on", "bool")),
    spec("airplane_is", "airplane mode is on or off", lambda s, on: s.airplane == on, P("on", "bool")),
    spec("dark_theme_is", "the dark theme is on or off", lambda s, on: s.dark_theme == on, P("on", "bool")),
    spec(
        "brightness_is",
        "the brightness slider is at level (0-100)",
        lambda s, level: s.brightness == level,
        P("level", "int"),
    ),
    spec("font_size_is", "the font size is size", lambda s, size: s.font_size == size, C("size", FONT_SIZES)),
    spec(
        "screen_timeout_is",
        "the screen turns off after value",
        lambda s, value: s.screen_timeout == value,
        C("value", TIMEOUTS),
    ),
    spec("device_name_is", "the device is named name", lambda s, name: s.device_name == name, P("name")),
    spec(
        "connected_to",
        "Wi-Fi is on and connected to ssid",
        lambda s, ssid: s.wifi and s.connected == ssid,
        P("ssid"),
        entity=uses("network", "ssid"),
    ),
    spec(
        "network_saved",
        "the network ssid is saved",
        lambda s, ssid: any(n.ssid == ssid and n.saved for n in s.networks),
        P("ssid"),
        entity=uses("network", "ssid"),
    ),
    spec(
        "paired_with",
        "the Bluetooth device name is paired",
        lambda s, name: name in s.paired,
        P("name"),
        entity=uses("bt_device", "name"),
    ),
    spec(
        "battery_saver_is", "battery saver is on or off", lambda s, on: s.battery_saver == on, P("on", "bool")
    ),
    spec("hotspot_is", "the Wi-Fi hotspot is on or off", lambda s, on: s.hotspot == on, P("on", "bool")),
    spec("hotspot_name_is", "the hotspot is named name", lambda s, name: s.hotspot_name == name, P("name")),
    spec("dnd_is", "Do Not Disturb is on or off", lambda s, on: s.dnd == on, P("on", "bool")),
    spec(
        "volume_is",
        "the ring, media or alarm volume is at level (0-10)",
        lambda s, kind, level: getattr(s, f"{kind}_volume") == level,
        C("kind", ("ring", "media", "alarm")),
        P("level", "int"),
    ),
)
