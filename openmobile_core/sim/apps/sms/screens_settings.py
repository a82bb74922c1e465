"""SMS Messenger's settings: the settings page, its theme and font-size choices and the blocked
numbers."""

from __future__ import annotations

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.sms.state import (
    FONT_SIZES,
    THEMES,
    SmsState,
    is_blocked,
    looks_like_number,
    same_number,
)
from openmobile_core.sim.patterns import choice_dialog, switch


def settings(app: App) -> None:
    """The settings page: appearance, messaging switches, blocked numbers."""

    @app.screen("settings")
    def build(c: Ctx) -> None:
        s: SmsState = c.state
        c.ui.app_bar("Settings", back=c.back())
        with c.ui.scroll("settings_holder"):
            c.ui.header("Appearance")
            c.ui.row("Theme", s.theme, on_click=c.go("theme"), func=c.f("theme"))
            c.ui.row("Font size", s.font_size, on_click=c.go("font_size"), func=c.f("font"))
            c.ui.header("Messaging")
            switch(
                c,
                "Delivery reports",
                "delivery_reports",
                "delivery",
                subtitle="Show when a sent message was delivered",
            )
            switch(c, "Send message on Enter", "send_on_enter", "enter")
            switch(c, "Show character counter", "char_counter", "counter")
            c.ui.header("Privacy")
            c.ui.row(
                "Manage blocked numbers",
                f"{len(s.blocked)} blocked",
                on_click=c.go("blocked"),
                func=c.f("blocked"),
            )


def font_size(app: App) -> None:
    """The message text size choice."""
    choice_dialog(app, "font_size", options=FONT_SIZES, attr="font_size")


def theme(app: App) -> None:
    """The colour theme choice."""
    choice_dialog(app, "theme", options=THEMES, attr="theme")


def blocked(app: App) -> None:
    """The blocked numbers: block a typed number, tap one to unblock it."""

    @app.screen("blocked", state_key=lambda c: "" if c.state.blocked else "empty")
    def build(c: Ctx) -> None:
        s: SmsState = c.state

        def add() -> None:
            number = c.form("number").strip()
            if looks_like_number(number) and not is_blocked(s, number):
                s.blocked.append(number)
                c.set_form("number", "")
                c.focus(None)

        c.ui.app_bar("Blocked numbers", back=c.back())
        c.ui.field("number", "Block a number", hint="Phone number", func=c.f("field"), on_submit=add)
        c.ui.button("Block", add, func=c.f("add"), style="outlined")
        if not s.blocked:
            c.ui.empty("You have not blocked anyone")
            return
        c.ui.text("Tap a number to unblock it", size=T.SMALL, color=T.TEXT2)
        with c.ui.scroll("blocked_list"):
            for number in s.blocked:
                contact = next((x.name for x in s.contacts if same_number(x.number, number)), "")

                def unblock(number: str = number) -> None:
                    s.blocked.remove(number)

                c.ui.row(
                    number,
                    contact,
                    icon="phone",
                    on_click=unblock,
                    func=c.f("number"),
                    rid="blocked_number",
                )
