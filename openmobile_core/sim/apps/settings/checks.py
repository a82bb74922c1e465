"""Settings' checkers: pure predicates over ``SettingsState`` (see ``sim.checks``)."""

from __future__ import annotations

from collections.abc import Callable

CHECKERS: dict[str, Callable[..., bool]] = {
    "wifi_is": lambda s, on: s.wifi == on,
    "bluetooth_is": lambda s, on: s.bluetooth == on,
    "airplane_is": lambda s, on: s.airplane == on,
    "dark_theme_is": lambda s, on: s.dark_theme == on,
    "brightness_is": lambda s, level: s.brightness == level,
    "font_size_is": lambda s, size: s.font_size == size,
    "screen_timeout_is": lambda s, value: s.screen_timeout == value,
    "device_name_is": lambda s, name: s.device_name == name,
    "connected_to": lambda s, ssid: s.wifi and s.connected == ssid,
    "network_saved": lambda s, ssid: any(n.ssid == ssid and n.saved for n in s.networks),
    "paired_with": lambda s, name: name in s.paired,
    "battery_saver_is": lambda s, on: s.battery_saver == on,
    "hotspot_is": lambda s, on: s.hotspot == on,
    "hotspot_name_is": lambda s, name: s.hotspot_name == name,
    "dnd_is": lambda s, on: s.dnd == on,
    "volume_is": lambda s, kind, level: getattr(s, f"{kind}_volume") == level,
}
