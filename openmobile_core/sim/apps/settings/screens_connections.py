"""Settings' connection pages: Network & internet, the Wi-Fi list, connecting, a network's details,
adding a network, the hotspot; Bluetooth with its paired devices and pairing."""

from __future__ import annotations

from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.settings.state import (
    Network,
    SettingsState,
    end_airplane_mode,
    find_network,
)
from openmobile_core.sim.patterns import rename_dialog, switch, toggle_page


def network(app: App) -> None:
    @app.screen(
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
    def build(c: Ctx) -> None:
        s: SettingsState = c.state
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


def wifi(app: App) -> None:
    @app.screen(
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
    def build(c: Ctx) -> None:
        s: SettingsState = c.state
        if not toggle_page(
            c, "Wi-Fi", "wifi", "To see available networks, turn Wi-Fi on", on_turned_on=end_airplane_mode
        ):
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


def wifi_connect(app: App) -> None:
    @app.screen(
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
    def build(c: Ctx) -> None:
        s: SettingsState = c.state
        ssid = c.arg("ssid")
        net = find_network(s, ssid)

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


def network_detail(app: App) -> None:
    @app.screen(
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
    def build(c: Ctx) -> None:
        s: SettingsState = c.state
        net = find_network(s, c.arg("ssid"))
        c.ui.app_bar(c.arg("ssid", "Network"), back=c.back())
        if net is None:
            c.ui.empty("This network is no longer available")
            return
        c.ui.row("Signal strength", ["", "Weak", "Fair", "Good", "Excellent"][net.signal], func=c.f("info"))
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
            c.ui.buttons([("Forget", forget, c.f("forget")), ("Disconnect", disconnect, c.f("disconnect"))])
        else:
            c.ui.buttons([("Forget", forget, c.f("forget")), ("Connect", connect, c.f("connect"))])


def add_network(app: App) -> None:
    @app.screen(
        "add_network",
        title="Add network",
        kind="form",
        funcs=[
            ("name", "Network name", "Enter the name (SSID) of the network to add"),
            ("password", "Password", "Enter the password of the network to add"),
            ("save", "Save", "Save the new Wi-Fi network"),
        ],
    )
    def build(c: Ctx) -> None:
        s: SettingsState = c.state

        def save() -> None:
            name = c.form("ssid").strip()
            if not name:
                return
            existing = find_network(s, name)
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


def hotspot(app: App) -> None:
    @app.screen(
        "hotspot",
        title="Wi-Fi hotspot",
        kind="settings",
        funcs=[
            ("toggle", "Use Wi-Fi hotspot", "Turn the Wi-Fi hotspot on or off"),
            ("name", "Hotspot name", "Change the name of the Wi-Fi hotspot"),
            ("password", "Hotspot password", "Show the Wi-Fi hotspot password", "data"),
        ],
    )
    def build(c: Ctx) -> None:
        s: SettingsState = c.state
        c.ui.app_bar("Wi-Fi hotspot", back=c.back())
        switch(c, "Use Wi-Fi hotspot", "hotspot", "toggle")
        c.ui.row("Hotspot name", s.hotspot_name, on_click=c.go("hotspot_name"), func=c.f("name"))
        c.ui.row("Hotspot password", "*" * len(s.hotspot_password), func=c.f("password"))


def hotspot_name(app: App) -> None:
    rename_dialog(
        app,
        "hotspot_name",
        title="Hotspot name",
        attr="hotspot_name",
        field="Type a new name for the Wi-Fi hotspot",
        ok="Save the new hotspot name",
        cancel="Keep the current hotspot name",
    )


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
