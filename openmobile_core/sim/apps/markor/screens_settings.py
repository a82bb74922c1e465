"""Markor's settings page and its sort-order and default-extension choices."""

from __future__ import annotations

from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.markor.state import SORTS, MarkorState
from openmobile_core.sim.patterns import choice_dialog, switch


def settings(app: App) -> None:
    """The settings page: editor switches, default extension, sort order."""

    @app.screen("settings")
    def build(c: Ctx) -> None:
        s: MarkorState = c.state
        c.ui.app_bar("Settings", back=c.back())
        with c.ui.scroll("settings_list"):
            c.ui.header("Editor")
            switch(c, "Show line numbers", "line_numbers", "line_numbers")
            switch(c, "Auto-save", "auto_save", "auto_save", subtitle="Save while typing")
            switch(c, "Open in view mode", "open_in_view", "view_mode", subtitle="Show files rendered first")
            c.ui.header("Files")
            c.ui.row(
                "Default file extension",
                s.default_ext,
                on_click=c.go("default_ext"),
                func=c.f("default_ext"),
            )
            c.ui.row("Sort order", dict(SORTS)[s.sort], on_click=c.go("sort"), func=c.f("sort"))
            c.ui.header("About")
            c.ui.row("Version", "2.11.1", func=c.f("version"))


def sort(app: App) -> None:
    """The sort-order choice."""
    choice_dialog(app, "sort", options=[(label, key) for key, label in SORTS], attr="sort")


def default_ext(app: App) -> None:
    """The default-extension choice."""
    choice_dialog(
        app,
        "default_ext",
        options=[(".md (Markdown)", ".md"), (".txt (Plain text)", ".txt")],
        attr="default_ext",
    )
