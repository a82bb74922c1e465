"""Settings' typed state: the Wi-Fi networks, radios and device preferences, and the queries on them."""

from __future__ import annotations

from dataclasses import dataclass, field

FONT_SIZES = ["Small", "Default", "Large", "Largest"]
TIMEOUTS = ["15 seconds", "30 seconds", "1 minute", "2 minutes", "5 minutes", "10 minutes", "30 minutes"]


@dataclass
class Network:
    ssid: str
    secured: bool
    signal: int  # 1..4 bars
    saved: bool = False
    password: str = ""


@dataclass
class SettingsState:
    wifi: bool
    networks: list[Network]
    connected: str | None
    bluetooth: bool
    paired: list[str]
    available_bt: list[str]
    airplane: bool = False
    hotspot: bool = False
    hotspot_name: str = "Pixel_7"
    hotspot_password: str = "android123"
    brightness: int = 60
    adaptive_brightness: bool = True
    dark_theme: bool = False
    font_size: str = "Default"
    screen_timeout: str = "30 seconds"
    battery_saver: bool = False
    battery_percentage: bool = False
    dnd: bool = False
    vibrate: bool = True
    ring_volume: int = 5
    media_volume: int = 7
    alarm_volume: int = 6
    device_name: str = "Pixel 7"
    model: str = "Pixel 7"
    android_version: str = "14"
    build: str = "UQ1A.240205.004"
    extra: dict[str, str] = field(default_factory=dict)


def find_network(s: SettingsState, ssid: str | None) -> Network | None:
    return next((n for n in s.networks if n.ssid == ssid), None)


def end_airplane_mode(s: SettingsState) -> None:
    """Turning a radio on ends airplane mode."""
    s.airplane = False
