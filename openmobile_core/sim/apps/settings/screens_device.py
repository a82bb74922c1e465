"""Settings' device pages: Display with its brightness wheel and font size and timeout choices,
Battery, Sound & vibration with its volume wheel, and About phone."""

from __future__ import annotations

from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.settings.state import FONT_SIZES, TIMEOUTS, SettingsState
from openmobile_core.sim.patterns import choice_dialog, picker_page, rename_dialog, switch


def display(app: App) -> None:
    @app.screen("display", state_key=lambda c: "dark" if c.state.dark_theme else "")
    def build(c: Ctx) -> None:
        s: SettingsState = c.state
        c.ui.app_bar("Display", back=c.back())
        c.ui.row("Brightness level", f"{s.brightness}%", on_click=c.go("brightness"), func=c.f("brightness"))
        switch(c, "Adaptive brightness", "adaptive_brightness", "adaptive")
        switch(c, "Dark theme", "dark_theme", "dark")
        c.ui.row("Font size", s.font_size, on_click=c.go("font_size"), func=c.f("font"))
        c.ui.row("Screen timeout", s.screen_timeout, on_click=c.go("screen_timeout"), func=c.f("timeout"))


def brightness(app: App) -> None:
    @app.screen("brightness")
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
    choice_dialog(app, "font_size", options=FONT_SIZES, attr="font_size")


def screen_timeout(app: App) -> None:
    choice_dialog(app, "screen_timeout", options=TIMEOUTS, attr="screen_timeout")


def battery(app: App) -> None:
    @app.screen("battery")
    def build(c: Ctx) -> None:
        c.ui.app_bar("Battery", back=c.back())
        c.ui.text("84%", size=96, bold=True, h=200, func=c.f("level"))
        switch(c, "Battery Saver", "battery_saver", "saver")
        switch(c, "Battery percentage", "battery_percentage", "percentage")


def sound(app: App) -> None:
    @app.screen("sound")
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
    @app.screen("volume")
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
    @app.screen("about")
    def build(c: Ctx) -> None:
        s: SettingsState = c.state
        c.ui.app_bar("About phone", back=c.back())
        c.ui.row("Device name", s.device_name, on_click=c.go("device_name"), func=c.f("name"))
        c.ui.row("Model", s.model, func=c.f("model"))
        c.ui.row("Android version", s.android_version, func=c.f("version"))
        c.ui.row("Build number", s.build, func=c.f("build"))


def device_name(app: App) -> None:
    rename_dialog(app, "device_name", attr="device_name")
