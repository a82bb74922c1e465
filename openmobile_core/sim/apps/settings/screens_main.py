"""Settings' top level: the main list of sections and the settings search."""

from __future__ import annotations

from collections.abc import Callable

from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.settings.state import SettingsState

# The main list: (title, subtitle from the state, screen opened, functionality, icon).
SECTIONS: list[tuple[str, Callable[[SettingsState], str], str, str, str]] = [
    (
        "Network & internet",
        lambda s: "Wi-Fi, hotspot" + (", airplane mode on" if s.airplane else ""),
        "network",
        "network",
        "wifi",
    ),
    (
        "Connected devices",
        lambda s: "Bluetooth" + (", on" if s.bluetooth else ", off"),
        "bluetooth",
        "devices",
        "phone",
    ),
    ("Display", lambda s: "Dark theme, font size, brightness", "display", "display", "settings"),
    (
        "Battery",
        lambda s: "84%" + (" - Battery Saver on" if s.battery_saver else ""),
        "battery",
        "battery",
        "battery",
    ),
    ("Sound & vibration", lambda s: "Volume, haptics, Do Not Disturb", "sound", "sound", "sound"),
    ("About phone", lambda s: s.device_name, "about", "about", "info"),
]
# (title shown, screen opened) for every setting the search finds.
SEARCH_TARGETS = [
    ("Wi-Fi", "wifi"),
    ("Bluetooth", "bluetooth"),
    ("Hotspot & tethering", "hotspot"),
    ("Dark theme", "display"),
    ("Font size", "display"),
    ("Brightness level", "brightness"),
    ("Battery Saver", "battery"),
    ("Do Not Disturb", "sound"),
    ("Device name", "about"),
    ("Airplane mode", "network"),
    ("Screen timeout", "display"),
]


def main(app: App) -> None:
    @app.screen(
        "main",
        title="Settings",
        kind="settings",
        activity=".Settings",
        funcs=[
            ("search", "Search settings", "Search all settings by name"),
            ("network", "Network & internet", "Open Wi-Fi, hotspot and airplane mode settings"),
            ("devices", "Connected devices", "Open Bluetooth and paired devices"),
            ("display", "Display", "Open brightness, dark theme, font size and screen timeout settings"),
            ("battery", "Battery", "Open battery saver and battery percentage settings"),
            ("sound", "Sound & vibration", "Open volume, Do Not Disturb and vibration settings"),
            ("about", "About phone", "Open device name, model and Android version information"),
        ],
    )
    def build(c: Ctx) -> None:
        s: SettingsState = c.state
        c.ui.app_bar("Settings", actions=(("search", "Search settings", c.go("search"), c.f("search")),))
        with c.ui.scroll("settings_list"):
            for title, subtitle, screen, func, icon in SECTIONS:
                c.ui.row(title, subtitle(s), on_click=c.go(screen), func=c.f(func), icon=icon)


def search(app: App) -> None:
    @app.screen(
        "search",
        title="Search settings",
        kind="search",
        funcs=[
            ("query", "Search field", "Type to filter settings by name"),
            ("result", "Search result", "Open the matching settings page"),
        ],
    )
    def build(c: Ctx) -> None:
        c.ui.app_bar("Search settings", back=c.back())
        c.ui.field("query", "Search settings", hint="Search settings", func=c.f("query"))
        q = c.form("query").strip().lower()
        hits = [t for t in SEARCH_TARGETS if q and q in t[0].lower()]
        with c.ui.scroll("results"):
            if q and not hits:
                c.ui.empty("No results")
            for title, screen in hits:
                c.ui.row(title, on_click=c.go(screen), func=c.f("result"), rid="result")
