"""Settings' device pages: Display with its brightness wheel and font size and timeout choices,
Battery, Sound & vibration with its volume wheel, and About phone."""

from __future__ import annotations

from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.settings.state import FONT_SIZES, TIMEOUTS, SettingsState
from openmobile_core.sim.patterns import choice_dialog, picker_page, rename_dialog, switch


def display(app: App) -> None:
    @app.screen(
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
    def build(c: Ctx) -> None:
        s: SettingsState = c.state
        c.ui.app_bar("Display", back=c.back())
        c.ui.row("Brightness level", f"{s.brightness}%", on_click=c.go("brightness"), func=c.f("brightness"))
        switch(c, "Adaptive brightness", "adaptive_brightness", "adaptive")
        switch(c, "Dark theme", "dark_theme", "dark")
        c.ui.row("Font size", s.font_size, on_click=c.go("font_size"), func=c.f("font"))
        c.ui.row("Screen timeout", s.screen_timeout, on_click=c.go("screen_timeout"), func=c.f("timeout"))


def brightness(app: App) -> None:
    @app.screen(
        "brightness",
        title="Brightness level",
        kind="picker",
        funcs=[
            ("picker", "Brightness", "Pick the brightness level in percent"),
            ("done", "Done", "Apply the brightness level"),
        ],
    )
    def build(c: Ctx) -> None:
        s: SettingsState = c.state

        def change(i: int) -> None:
            s.brightness = i * 10

        picker_page(
            c,
            "Brightness level",
            "brightness_picker",
            [f"{v}%" for v in range(0, 101, 10)],
            s.brightness // 10,
            change,
            label="Brightness",
            caption="Slide to adjust the brightness",
        )


def font_size(app: App) -> None:
    choice_dialog(
        app, "font_size", title="Font size", options=FONT_SIZES, attr="font_size", what="the font size"
    )


def screen_timeout(app: App) -> None:
    choice_dialog(
        app,
        "screen_timeout",
        title="Screen timeout",
        options=TIMEOUTS,
        attr="screen_timeout",
        what="the screen timeout",
    )


def battery(app: App) -> None:
    @app.screen(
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
    def build(c: Ctx) -> None:
        c.ui.app_bar("Battery", back=c.back())
        c.ui.text("84%", size=96, bold=True, h=200, func=c.f("level"))
        switch(c, "Battery Saver", "battery_saver", "saver")
        switch(c, "Battery percentage", "battery_percentage", "percentage")


def sound(app: App) -> None:
    @app.screen(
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
    def build(c: Ctx) -> None:
        s: SettingsState = c.state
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


def volume(app: App) -> None:
    @app.screen(
        "volume",
        title="Volume",
        kind="picker",
        funcs=[
            ("picker", "Volume level", "Pick a volume level from 0 to 10"),
            ("done", "Done", "Apply the volume level"),
        ],
    )
    def build(c: Ctx) -> None:
        s: SettingsState = c.state
        attr = c.arg("attr", "ring_volume")
        picker_page(
            c,
            c.arg("label", "Volume"),
            "volume_picker",
            [str(v) for v in range(11)],
            getattr(s, attr),
            lambda i: setattr(s, attr, i),
            label=c.arg("label", "Volume"),
        )


def about(app: App) -> None:
    @app.screen(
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
    def build(c: Ctx) -> None:
        s: SettingsState = c.state
        c.ui.app_bar("About phone", back=c.back())
        c.ui.row("Device name", s.device_name, on_click=c.go("device_name"), func=c.f("name"))
        c.ui.row("Model", s.model, func=c.f("model"))
        c.ui.row("Android version", s.android_version, func=c.f("version"))
        c.ui.row("Build number", s.build, func=c.f("build"))


def device_name(app: App) -> None:
    rename_dialog(
        app,
        "device_name",
        title="Device name",
        attr="device_name",
        field="Type a new device name",
        ok="Save the new device name",
        cancel="Keep the current device name",
    )
