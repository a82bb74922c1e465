"""Settings (``com.android.settings``): network, Wi-Fi, hotspot, Bluetooth, display, battery, sound, about.

This module is the reference for writing a simulated app: a typed state dataclass drawn from the
seed, screens registered with ``self.screen(...)`` that declare their functionalities, handlers that
mutate state or navigate, and checkers (pure predicates over the state) at the bottom.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import datetime

from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.patterns import choice_dialog, switch, text_dialog

SSIDS = [
    "HomeNet",
    "Starbucks WiFi",
    "Office-5G",
    "NETGEAR42",
    "Linksys_Guest",
    "TP-Link_8C1A",
    "CoffeeHouse",
    "Library Public",
    "xfinitywifi",
    "AndroidAP",
    "Pixel Hotspot",
    "GuestNetwork",
]
BT_DEVICES = [
    "Pixel Buds Pro",
    "JBL Flip 5",
    "Car Audio",
    "Galaxy Watch",
    "Bose QC45",
    "Logitech K380",
    "Sony WH-1000XM4",
    "Fitbit Charge 5",
    "Echo Dot",
    "MX Master 3",
]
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


class SettingsApp(App):
    package = "com.android.settings"
    key = "settings"
    label = "Settings"
    launch_screen = "main"
    main_activity = ".Settings"
    icon_color = (95, 99, 104)

    def initial_state(self, rng: random.Random, now: datetime) -> SettingsState:
        ssids = rng.sample(SSIDS, rng.randint(5, 9))
        networks = [Network(s, rng.random() < 0.8, rng.randint(1, 4)) for s in ssids]
        networks[0].saved = True
        networks[0].password = "".join(rng.choice("abcdefgh12345678") for _ in range(10))
        devices = rng.sample(BT_DEVICES, 6)
        return SettingsState(
            wifi=rng.random() < 0.8,
            networks=networks,
            connected=networks[0].ssid,
            bluetooth=rng.random() < 0.5,
            paired=devices[:2],
            available_bt=devices[2:],
            brightness=rng.choice([30, 40, 50, 60, 70, 80]),
            dark_theme=rng.random() < 0.2,
            font_size=rng.choice(["Default", "Default", "Large"]),
            screen_timeout=rng.choice(TIMEOUTS[1:4]),
            battery_percentage=rng.random() < 0.5,
            device_name=rng.choice(["Pixel 7", "My Pixel", "Alex's phone", "Pixel"]),
        )

    def register(self) -> None:
        S = SettingsState

        def name_dialog(screen: str, title: str, attr: str, field: str, ok: str, cancel: str) -> None:
            """A dialog renaming the state's ``attr`` (a blank name keeps the old one)."""

            def rename(c: Ctx, text: str) -> bool:
                if text.strip():
                    setattr(c.state, attr, text.strip())
                return True

            text_dialog(
                self,
                screen,
                title=title,
                field=("field", title, field),
                ok=ok,
                cancel=cancel,
                on_ok=rename,
                value=lambda c: getattr(c.state, attr),
            )

        @self.screen(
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
        def main(c: Ctx) -> None:
            s: S = c.state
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

        @self.screen(
            "search",
            title="Search settings",
            kind="search",
            funcs=[
                ("query", "Search field", "Type to filter settings by name"),
                ("result", "Search result", "Open the matching settings page"),
            ],
        )
        def search(c: Ctx) -> None:
            c.ui.app_bar("Search settings", back=c.back())
            c.ui.field("query", "Search settings", hint="Search settings", func=c.f("query"))
            q = c.form("query").strip().lower()
            targets = [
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
            hits = [t for t in targets if q and q in t[0].lower()]
            with c.ui.scroll("results"):
                if q and not hits:
                    c.ui.empty("No results")
                for title, screen in hits:
                    c.ui.row(title, on_click=c.go(screen), func=c.f("result"), rid="result")

        @self.screen(
            "network",
            title="Network & internet",
            kind="settings",
            funcs=[
                ("wifi", "Wi-Fi", "Open the Wi-Fi networks page"),
                ("hotspot", "Hotspot & tethering", "Open Wi-Fi hotspot settings"),
                ("airplane", "Airplane mode", "Turn airplane mode on or off"),
            ],
            state_key=lambda c: "",
        )
        def network(c: Ctx) -> None:
            s: S = c.state
            c.ui.app_bar("Network & internet", back=c.back())
            c.ui.row(
                "Wi-Fi",
                (s.connected or "Not connected") if s.wifi else "Off",
                on_click=c.go("wifi"),
                func=c.f("wifi"),
                icon="wifi",
            )
            c.ui.row(
                "Hotspot & tethering",
                "On" if s.hotspot else "Off",
                on_click=c.go("hotspot"),
                func=c.f("hotspot"),
                icon="wifi",
            )

            def airplane() -> None:
                s.airplane = not s.airplane
                if s.airplane:
                    s.wifi = False
                    s.bluetooth = False

            c.ui.switch_row("Airplane mode", s.airplane, airplane, func=c.f("airplane"))

        @self.screen(
            "wifi",
            title="Wi-Fi",
            kind="list",
            activity=".wifi.WifiSettings",
            funcs=[
                ("toggle", "Use Wi-Fi", "Turn Wi-Fi on or off"),
                (
                    "network",
                    "Wi-Fi network",
                    "Select a Wi-Fi network to connect to or see its details",
                    "data",
                ),
                ("add", "Add network", "Add a Wi-Fi network by name and password"),
            ],
            state_key=lambda c: "on" if c.state.wifi else "off",
        )
        def wifi(c: Ctx) -> None:
            s: S = c.state
            if not _radio(c, "Wi-Fi", "wifi", "To see available networks, turn Wi-Fi on"):
                return
            with c.ui.scroll("wifi_list"):
                for net in sorted(s.networks, key=lambda n: (n.ssid != s.connected, -n.signal, n.ssid)):
                    status = (
                        "Connected"
                        if net.ssid == s.connected
                        else ("Saved" if net.saved else ("Secured" if net.secured else "Open"))
                    )
                    target = "network_detail" if net.ssid == s.connected or net.saved else "wifi_connect"
                    c.ui.row(
                        net.ssid,
                        status,
                        on_click=c.go(target, ssid=net.ssid),
                        func=c.f("network"),
                        icon="wifi",
                        rid="network_row",
                        meta=f"{net.signal}/4",
                    )
                c.ui.row("Add network", on_click=c.go("add_network"), func=c.f("add"), icon="plus")

        @self.screen(
            "wifi_connect",
            title="Connect to network",
            kind="dialog",
            overlay=True,
            funcs=[
                ("password", "Password", "Enter the Wi-Fi network's password"),
                ("connect", "Connect", "Connect to the selected Wi-Fi network"),
                ("cancel", "Cancel", "Close the dialog without connecting"),
            ],
        )
        def wifi_connect(c: Ctx) -> None:
            s: S = c.state
            ssid = c.arg("ssid")
            net = _network(s, ssid)

            def connect() -> None:
                if net is not None and (not net.secured or len(c.form("password")) >= 8):
                    net.saved = True
                    net.password = c.form("password")
                    s.connected = net.ssid
                    c.pop()

            fields = (
                [
                    dict(
                        key="password",
                        label="Password",
                        password=True,
                        func=c.f("password"),
                        on_submit=connect,
                    )
                ]
                if net is not None and net.secured
                else []
            )
            c.ui.dialog(
                ssid,
                fields=fields,
                buttons=[("Cancel", c.back(), c.f("cancel")), ("Connect", connect, c.f("connect"))],
            )

        @self.screen(
            "network_detail",
            title="Network details",
            kind="detail",
            funcs=[
                ("forget", "Forget", "Forget this saved Wi-Fi network"),
                ("disconnect", "Disconnect", "Disconnect from this Wi-Fi network"),
                ("connect", "Connect", "Connect to this saved Wi-Fi network"),
                ("info", "Network details", "Signal strength and security of the network", "data"),
            ],
        )
        def network_detail(c: Ctx) -> None:
            s: S = c.state
            net = _network(s, c.arg("ssid"))
            c.ui.app_bar(c.arg("ssid", "Network"), back=c.back())
            if net is None:
                c.ui.empty("This network is no longer available")
                return
            c.ui.row(
                "Signal strength", ["", "Weak", "Fair", "Good", "Excellent"][net.signal], func=c.f("info")
            )
            c.ui.row("Security", "WPA2-Personal" if net.secured else "None", func=c.f("info"))

            def forget() -> None:
                net.saved = False
                net.password = ""
                if s.connected == net.ssid:
                    s.connected = None
                c.pop()

            def disconnect() -> None:
                s.connected = None

            def connect() -> None:
                s.connected = net.ssid

            c.ui.spacer(40)
            if s.connected == net.ssid:
                c.ui.buttons(
                    [("Forget", forget, c.f("forget")), ("Disconnect", disconnect, c.f("disconnect"))]
                )
            else:
                c.ui.buttons([("Forget", forget, c.f("forget")), ("Connect", connect, c.f("connect"))])

        @self.screen(
            "add_network",
            title="Add network",
            kind="form",
            funcs=[
                ("name", "Network name", "Enter the name (SSID) of the network to add"),
                ("password", "Password", "Enter the password of the network to add"),
                ("save", "Save", "Save the new Wi-Fi network"),
            ],
        )
        def add_network(c: Ctx) -> None:
            s: S = c.state

            def save() -> None:
                name = c.form("ssid").strip()
                if not name:
                    return
                existing = _network(s, name)
                if existing is None:
                    s.networks.append(
                        Network(name, bool(c.form("password")), 3, saved=True, password=c.form("password"))
                    )
                else:
                    existing.saved = True
                c.pop()

            c.ui.app_bar("Add network", back=c.back(), actions=(("check", "Save", save, c.f("save")),))
            c.ui.field("ssid", "Network name", hint="Enter the SSID", func=c.f("name"))
            c.ui.field("password", "Password", password=True, func=c.f("password"), on_submit=save)
            c.ui.button("Save", save, func=c.f("save"))

        @self.screen(
            "hotspot",
            title="Wi-Fi hotspot",
            kind="settings",
            funcs=[
                ("toggle", "Use Wi-Fi hotspot", "Turn the Wi-Fi hotspot on or off"),
                ("name", "Hotspot name", "Change the name of the Wi-Fi hotspot"),
                ("password", "Hotspot password", "Show the Wi-Fi hotspot password", "data"),
            ],
        )
        def hotspot(c: Ctx) -> None:
            s: S = c.state

            def toggle() -> None:
                s.hotspot = not s.hotspot

            c.ui.app_bar("Wi-Fi hotspot", back=c.back())
            c.ui.switch_row("Use Wi-Fi hotspot", s.hotspot, toggle, func=c.f("toggle"))
            c.ui.row("Hotspot name", s.hotspot_name, on_click=c.go("hotspot_name"), func=c.f("name"))
            c.ui.row("Hotspot password", "*" * len(s.hotspot_password), func=c.f("password"))

        name_dialog(
            "hotspot_name",
            "Hotspot name",
            "hotspot_name",
            "Type a new name for the Wi-Fi hotspot",
            "Save the new hotspot name",
            "Keep the current hotspot name",
        )

        @self.screen(
            "bluetooth",
            title="Bluetooth",
            kind="list",
            activity=".bluetooth.BluetoothSettings",
            funcs=[
                ("toggle", "Use Bluetooth", "Turn Bluetooth on or off"),
                (
                    "device",
                    "Paired device",
                    "A Bluetooth device paired with the phone; open its settings",
                    "data",
                ),
                ("pair", "Pair new device", "Search for and pair a new Bluetooth device"),
            ],
            state_key=lambda c: "on" if c.state.bluetooth else "off",
        )
        def bluetooth(c: Ctx) -> None:
            s: S = c.state
            if not _radio(c, "Bluetooth", "bluetooth", "Turn on Bluetooth to connect to devices"):
                return
            c.ui.header("Paired devices")
            for name in s.paired:
                c.ui.row(
                    name,
                    "Saved",
                    on_click=c.go("bt_device", name=name),
                    func=c.f("device"),
                    rid="device_row",
                    icon="phone",
                )
            c.ui.row("Pair new device", on_click=c.go("bt_pair"), func=c.f("pair"), icon="plus")

        @self.screen(
            "bt_device",
            title="Device details",
            kind="detail",
            funcs=[
                ("forget", "Forget", "Unpair this Bluetooth device"),
                ("name", "Device name", "The paired device's name", "data"),
            ],
        )
        def bt_device(c: Ctx) -> None:
            s: S = c.state
            name = c.arg("name")
            c.ui.app_bar("Device details", back=c.back())
            c.ui.text(name, size=56, bold=True, func=c.f("name"))

            def forget() -> None:
                if name in s.paired:
                    s.paired.remove(name)
                    s.available_bt.append(name)
                c.pop()

            c.ui.button("Forget", forget, func=c.f("forget"), style="outlined")

        @self.screen(
            "bt_pair",
            title="Pair new device",
            kind="list",
            funcs=[
                ("device", "Available device", "Pair with this nearby Bluetooth device", "data"),
            ],
        )
        def bt_pair(c: Ctx) -> None:
            s: S = c.state
            c.ui.app_bar("Pair new device", back=c.back())
            c.ui.header("Available devices")
            for name in s.available_bt:

                def pair(name: str = name) -> None:
                    s.available_bt.remove(name)
                    s.paired.append(name)
                    c.pop()

                c.ui.row(name, on_click=pair, func=c.f("device"), rid="device_row", icon="phone")
            if not s.available_bt:
                c.ui.empty("No devices found")

        @self.screen(
            "display",
            title="Display",
            kind="settings",
            activity=".DisplaySettings",
            funcs=[
                ("brightness", "Brightness level", "Change the screen brightness level"),
                ("adaptive", "Adaptive brightness", "Turn adaptive brightness on or off"),
                ("dark", "Dark theme", "Turn the dark theme on or off"),
                ("font", "Font size", "Choose a bigger or smaller font size"),
                ("timeout", "Screen timeout", "Choose how long until the screen turns off"),
            ],
            state_key=lambda c: "dark" if c.state.dark_theme else "",
        )
        def display(c: Ctx) -> None:
            s: S = c.state
            c.ui.app_bar("Display", back=c.back())
            c.ui.row(
                "Brightness level", f"{s.brightness}%", on_click=c.go("brightness"), func=c.f("brightness")
            )
            switch(c, "Adaptive brightness", "adaptive_brightness", "adaptive")
            switch(c, "Dark theme", "dark_theme", "dark")
            c.ui.row("Font size", s.font_size, on_click=c.go("font_size"), func=c.f("font"))
            c.ui.row("Screen timeout", s.screen_timeout, on_click=c.go("screen_timeout"), func=c.f("timeout"))

        @self.screen(
            "brightness",
            title="Brightness level",
            kind="picker",
            funcs=[
                ("picker", "Brightness", "Pick the brightness level in percent"),
                ("done", "Done", "Apply the brightness level"),
            ],
        )
        def brightness(c: Ctx) -> None:
            s: S = c.state
            values = [f"{v}%" for v in range(0, 101, 10)]

            def change(i: int) -> None:
                s.brightness = i * 10

            c.ui.app_bar("Brightness level", back=c.back())
            c.ui.text("Slide to adjust the brightness", color=(96, 98, 108))
            c.ui.picker(
                "brightness_picker",
                values,
                s.brightness // 10,
                change,
                label="Brightness",
                func=c.f("picker"),
            )
            c.ui.button("Done", c.back(), func=c.f("done"))

        choice_dialog(
            self, "font_size", title="Font size", options=FONT_SIZES, attr="font_size", what="the font size"
        )
        choice_dialog(
            self,
            "screen_timeout",
            title="Screen timeout",
            options=TIMEOUTS,
            attr="screen_timeout",
            what="the screen timeout",
        )

        @self.screen(
            "battery",
            title="Battery",
            kind="settings",
            activity=".fuelgauge.PowerUsageSummary",
            funcs=[
                ("saver", "Battery Saver", "Turn Battery Saver on or off"),
                ("percentage", "Battery percentage", "Show or hide the battery percentage in the status bar"),
                ("level", "Battery level", "The current battery level", "data"),
            ],
        )
        def battery(c: Ctx) -> None:
            c.ui.app_bar("Battery", back=c.back())
            c.ui.text("84%", size=96, bold=True, h=200, func=c.f("level"))
            switch(c, "Battery Saver", "battery_saver", "saver")
            switch(c, "Battery percentage", "battery_percentage", "percentage")

        @self.screen(
            "sound",
            title="Sound & vibration",
            kind="settings",
            funcs=[
                ("ring", "Ring volume", "Change the ring volume"),
                ("media", "Media volume", "Change the media volume"),
                ("alarm", "Alarm volume", "Change the alarm volume"),
                ("dnd", "Do Not Disturb", "Turn Do Not Disturb on or off"),
                ("vibrate", "Vibrate for calls", "Turn vibration for calls on or off"),
            ],
        )
        def sound(c: Ctx) -> None:
            s: S = c.state
            c.ui.app_bar("Sound & vibration", back=c.back())
            with c.ui.scroll("sound_list"):
                for label, attr, func in (
                    ("Ring volume", "ring_volume", "ring"),
                    ("Media volume", "media_volume", "media"),
                    ("Alarm volume", "alarm_volume", "alarm"),
                ):
                    c.ui.row(
                        label,
                        f"{getattr(s, attr)} of 10",
                        on_click=c.go("volume", attr=attr, label=label),
                        func=c.f(func),
                    )
                switch(c, "Do Not Disturb", "dnd", "dnd")
                switch(c, "Vibrate for calls", "vibrate", "vibrate")

        @self.screen(
            "volume",
            title="Volume",
            kind="picker",
            funcs=[
                ("picker", "Volume level", "Pick a volume level from 0 to 10"),
                ("done", "Done", "Apply the volume level"),
            ],
        )
        def volume(c: Ctx) -> None:
            s: S = c.state
            attr = c.arg("attr", "ring_volume")
            c.ui.app_bar(c.arg("label", "Volume"), back=c.back())
            c.ui.picker(
                "volume_picker",
                [str(v) for v in range(11)],
                getattr(s, attr),
                lambda i: setattr(s, attr, i),
                label=c.arg("label", "Volume"),
                func=c.f("picker"),
            )
            c.ui.button("Done", c.back(), func=c.f("done"))

        @self.screen(
            "about",
            title="About phone",
            kind="detail",
            activity=".DeviceInfoSettings",
            funcs=[
                ("name", "Device name", "Change the phone's device name"),
                ("model", "Model", "The phone's model", "data"),
                ("version", "Android version", "The installed Android version", "data"),
                ("build", "Build number", "The build number of the installed software", "data"),
            ],
        )
        def about(c: Ctx) -> None:
            s: S = c.state
            c.ui.app_bar("About phone", back=c.back())
            c.ui.row("Device name", s.device_name, on_click=c.go("device_name"), func=c.f("name"))
            c.ui.row("Model", s.model, func=c.f("model"))
            c.ui.row("Android version", s.android_version, func=c.f("version"))
            c.ui.row("Build number", s.build, func=c.f("build"))

        name_dialog(
            "device_name",
            "Device name",
            "device_name",
            "Type a new device name",
            "Save the new device name",
            "Keep the current device name",
        )

    def checkers(self) -> dict[str, Callable[..., bool]]:
        return {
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


def _radio(c: Ctx, title: str, attr: str, off: str) -> bool:
    """The top of a radio's page: the app bar and the "Use ..." switch (turning the radio on ends
    airplane mode). While the radio is off it shows ``off`` and returns False."""
    s: SettingsState = c.state

    def toggle() -> None:
        setattr(s, attr, not getattr(s, attr))
        if getattr(s, attr):
            s.airplane = False

    c.ui.app_bar(title, back=c.back())
    c.ui.switch_row(f"Use {title}", getattr(s, attr), toggle, func=c.f("toggle"))
    if not getattr(s, attr):
        c.ui.empty(off)
        return False
    return True


def _network(s: SettingsState, ssid: str | None) -> Network | None:
    return next((n for n in s.networks if n.ssid == ssid), None)
