"""Settings' top level: the main list of sections and the settings search."""

from __future__ import annotations

from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.settings.state import SettingsState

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
            c.ui.row(
                "Network & internet",
                "Wi-Fi, hotspot" + (", airplane mode on" if s.airplane else ""),
                on_click=c.go("network"),
                func=c.f("network"),
                icon="wifi",
            )
            c.ui.row(
                "Connected devices",
                "Bluetooth" + (", on" if s.bluetooth else ", off"),
                on_click=c.go("bluetooth"),
                func=c.f("devices"),
                icon="phone",
            )
            c.ui.row(
                "Display",
                "Dark theme, font size, brightness",
                on_click=c.go("display"),
                func=c.f("display"),
                icon="settings",
            )
            c.ui.row(
                "Battery",
                "84%" + (" - Battery Saver on" if s.battery_saver else ""),
                on_click=c.go("battery"),
                func=c.f("battery"),
                icon="battery",
            )
            c.ui.row(
                "Sound & vibration",
                "Volume, haptics, Do Not Disturb",
                on_click=c.go("sound"),
                func=c.f("sound"),
                icon="sound",
            )
            c.ui.row("About phone", s.device_name, on_click=c.go("about"), func=c.f("about"), icon="info")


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
