"""Markor's document screens: the editor and the rendered view."""

from __future__ import annotations

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.markor.state import MarkorState, find_file, render_markdown
from openmobile_core.sim.patterns import gone_page
from openmobile_core.sim.views import View


def editor(app: App) -> None:
    """The editor: one multiline field, with line numbers when they are on."""

    @app.screen("editor", state_key=lambda c: "lines" if c.state.line_numbers else "")
    def build(c: Ctx) -> None:
        s: MarkorState = c.state
        f = find_file(s, c.arg("file"))
        if f is None:
            return gone_page(c, "Edit file", "This file was deleted")

        def save() -> None:
            text = c.form("content", f.content)
            if text != f.content:
                f.content = text
                f.modified = c.now()

        def view() -> None:
            if s.auto_save:
                save()
            c.replace("viewer", file=f.id)

        if s.auto_save:  # like Markor, edits are written as you type when auto-save is on
            save()
        c.ui.app_bar(
            f.name,
            back=c.back(),
            actions=(("note", "View mode", view, c.f("view")), ("check", "Save", save, c.f("save"))),
        )
        text = c.form("content", f.content)
        lines = text.count("\n") + 1
        fill = (c.ui.bottom - c.ui.y - 190) // 60 + 1  # the field fills the screen above the keyboard
        with c.ui.scroll("editor_scroll"):
            view_ = c.ui.field(
                "content",
                "Content",
                value=f.content,
                hint="Start writing…",
                multiline=True,
                lines=max(fill, lines + 1),
                func=c.f("content"),
            )
            if s.line_numbers:
                x1, y1, x2, y2 = view_.rect
                view_.rect = (x1 + 96, y1, x2, y2)
                line_h = int(T.BODY * 1.25)
                shown = min(lines, (y2 - y1 - 16) // line_h)
                c.ui.add(
                    View(
                        "text",
                        "android.widget.TextView",
                        (x1, y1 + 16, x1 + 80, y1 + 16 + line_h * shown),
                        text="\n".join(str(i + 1) for i in range(shown)),
                        rid=c.ui.rid("line_numbers"),
                        style={"size": T.BODY, "color": T.TEXT2, "align": "right"},
                    )
                )


def viewer(app: App) -> None:
    """The file rendered as formatted markdown."""

    @app.screen("viewer")
    def build(c: Ctx) -> None:
        s: MarkorState = c.state
        f = find_file(s, c.arg("file"))
        if f is None:
            return gone_page(c, "View file", "This file was deleted")
        c.ui.app_bar(
            f.name,
            back=c.back(),
            actions=(
                ("edit", "Edit", lambda: c.replace("editor", file=f.id), c.f("edit")),
                ("more", "More options", c.go("file_menu", file=f.id), c.f("more")),
            ),
        )
        with c.ui.scroll("preview"):
            if not f.content.strip():
                c.ui.empty("This file is empty")
            for text, size, bold, color in render_markdown(f.content):
                if text == "---":
                    c.ui.spacer(20)
                    c.ui.divider()
                    c.ui.spacer(20)
                elif not text:
                    c.ui.spacer(24)
                else:
                    c.ui.text(text, size=size, bold=bold, color=color, h=int(size * 1.5), func=c.f("content"))
            c.ui.spacer(60)
