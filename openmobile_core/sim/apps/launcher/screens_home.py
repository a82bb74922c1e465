"""The launcher's screens: the home screen of app icons and the all-apps list."""

from __future__ import annotations

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.views import View


def home(app: App) -> None:
    @app.screen(
        "home",
        title="Home",
        kind="home",
        funcs=[
            ("open_app", "App icon", "Open an app from its icon on the home screen"),
            ("all_apps", "All apps", "Open the list of all installed apps"),
        ],
    )
    def build(c: Ctx) -> None:
        apps = _user_apps(c)
        cols, cell_w, cell_h = 4, T.WIDTH // 4, 290
        top = 420
        c.ui.add(
            View(
                "text",
                "android.widget.TextView",
                (T.MARGIN, 180, T.WIDTH - T.MARGIN, 330),
                text=c.now().strftime("%A, %B %-d"),
                style={"size": T.TITLE},
            )
        )
        for i, app in enumerate(apps):
            x = (i % cols) * cell_w
            y = top + (i // cols) * cell_h
            c.ui.add(
                View(
                    "appicon",
                    "android.widget.TextView",
                    (x, y, x + cell_w, y + cell_h),
                    text=app.label,
                    desc=app.label,
                    clickable=True,
                    focusable=True,
                    long_clickable=True,
                    on_click=_launcher(c, app.package),
                    func=c.f("open_app"),
                    style={"color": app.icon_color},
                )
            )
        c.ui.y = T.CONTENT_BOTTOM - 170
        c.ui.button("All apps", c.go("all_apps"), func=c.f("all_apps"), style="outlined", rid="all_apps")


def all_apps(app: App) -> None:
    @app.screen(
        "all_apps",
        title="All apps",
        kind="list",
        funcs=[
            ("open_app", "App entry", "Open an app from the all-apps list"),
        ],
    )
    def build(c: Ctx) -> None:
        c.ui.app_bar("All apps", back=c.back())
        with c.ui.scroll("apps_list"):
            for app in sorted(_user_apps(c), key=lambda a: a.label):
                c.ui.row(
                    app.label,
                    on_click=_launcher(c, app.package),
                    func=c.f("open_app"),
                    icon="app",
                    rid="app_row",
                )


def _user_apps(c: Ctx) -> list[App]:
    return [a for pkg, a in c.phone.apps.items() if pkg not in (c.app.package, "android")]


def _launcher(c: Ctx, package: str):
    return lambda: c.phone.launch(package)
