"""System UI screens of the simulated phone: the 'keeps stopping' and 'isn't responding' dialogs."""

from __future__ import annotations

import random
from datetime import datetime

from openmobile_core.sim.app import App, Ctx


class SystemApp(App):
    package = "android"
    key = "system"
    label = "Android System"
    launch_screen = "crash"
    main_activity = "com.android.server.am.AppErrorDialog"

    def initial_state(self, rng: random.Random, now: datetime) -> None:
        return None

    def register(self) -> None:
        crash(self)
        anr(self)


def crash(app: App) -> None:
    @app.screen(
        "crash",
        title="App crashed",
        kind="dialog",
        overlay=True,
        funcs=[
            ("close", "Close app", "Dismiss the crash dialog and return to the home screen"),
            ("info", "App info", "Open the crashed app's info page (dismisses the dialog)"),
        ],
    )
    def build(c: Ctx) -> None:
        phone = c.phone
        c.ui.dialog(
            f"{c.arg('app')} keeps stopping",
            buttons=[
                ("App info", phone.dismiss_system_dialog, c.f("info")),
                ("Close app", phone.dismiss_system_dialog, c.f("close")),
            ],
        )


def anr(app: App) -> None:
    @app.screen(
        "anr",
        title="App not responding",
        kind="dialog",
        overlay=True,
        funcs=[
            ("wait", "Wait", "Keep waiting for the unresponsive app"),
            ("close", "Close app", "Force-close the unresponsive app"),
        ],
    )
    def build(c: Ctx) -> None:
        phone = c.phone
        pkg = c.arg("package")

        def close() -> None:
            phone.dismiss_system_dialog()
            phone.stop(pkg)

        c.ui.dialog(
            f"{c.arg('app')} isn't responding",
            message="Do you want to close it?",
            buttons=[
                ("Wait", phone.dismiss_system_dialog, c.f("wait")),
                ("Close app", close, c.f("close")),
            ],
        )
