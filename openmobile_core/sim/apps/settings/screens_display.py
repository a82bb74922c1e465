"""Settings' display pages: Display, the brightness wheel, and the font size and timeout choices."""

from __future__ import annotations

from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.settings.state import FONT_SIZES, TIMEOUTS, SettingsState
from openmobile_core.sim.patterns import choice_dialog, picker_page, switch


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
