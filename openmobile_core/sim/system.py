"""System UI screens of the simulated phone: the 'keeps stopping' and 'isn't responding' dialogs."""

from __future__ import annotations

from openmobile_core.sim.app import App, Ctx


def crash(app: App) -> None:
    @app.screen("crash")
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
    @app.screen("anr")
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


class SystemApp(App):
    package = "android"
    key = "system"
    label = "Android System"
    launch_screen = "crash"
    main_activity = "com.android.server.am.AppErrorDialog"
    templates_file = "system_templates.json"
    SCREENS = (crash, anr)
