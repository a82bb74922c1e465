"""Settings' Bluetooth pages: the paired devices, one device's details, pairing a new device."""

from __future__ import annotations

from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.settings.state import SettingsState, end_airplane_mode
from openmobile_core.sim.patterns import toggle_page


def bluetooth(app: App) -> None:
    @app.screen(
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
    def build(c: Ctx) -> None:
        s: SettingsState = c.state
        if not toggle_page(
            c,
            "Bluetooth",
            "bluetooth",
            "Turn on Bluetooth to connect to devices",
            on_turned_on=end_airplane_mode,
        ):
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


def bt_device(app: App) -> None:
    @app.screen(
        "bt_device",
        title="Device details",
        kind="detail",
        funcs=[
            ("forget", "Forget", "Unpair this Bluetooth device"),
            ("name", "Device name", "The paired device's name", "data"),
        ],
    )
    def build(c: Ctx) -> None:
        s: SettingsState = c.state
        name = c.arg("name")
        c.ui.app_bar("Device details", back=c.back())
        c.ui.text(name, size=56, bold=True, func=c.f("name"))

        def forget() -> None:
            if name in s.paired:
                s.paired.remove(name)
                s.available_bt.append(name)
            c.pop()

        c.ui.button("Forget", forget, func=c.f("forget"), style="outlined")


def bt_pair(app: App) -> None:
    @app.screen(
        "bt_pair",
        title="Pair new device",
        kind="list",
        funcs=[
            ("device", "Available device", "Pair with this nearby Bluetooth device", "data"),
        ],
    )
    def build(c: Ctx) -> None:
        s: SettingsState = c.state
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
