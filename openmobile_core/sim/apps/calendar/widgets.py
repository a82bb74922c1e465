"""View helpers of the Calendar screens: the '<  title  >' step header and the editor's arguments."""

from __future__ import annotations

from collections.abc import Callable
from datetime import date
from typing import Any

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import Ctx
from openmobile_core.sim.apps.calendar.state import Event
from openmobile_core.sim.views import View


def edit_args(ev: Event) -> dict[str, Any]:
    return dict(
        id=ev.id,
        date=ev.day.isoformat(),
        start=ev.start,
        duration=ev.duration,
        repeat=ev.repeat,
        reminder=ev.reminder,
    )


def new_args(c: Ctx, day: date) -> dict[str, Any]:
    now = c.now()
    start = min(23 * 60, (now.hour + 1) * 60)
    return dict(
        id=None,
        date=day.isoformat(),
        start=start,
        duration=60,
        repeat="none",
        reminder=c.state.default_reminder,
    )


def nav(c: Ctx, title: str, prev: Callable[[], None], nxt: Callable[[], None], what: str) -> None:
    """A '<  title  >' header row; ``what`` names the step ("month", "day")."""
    top = c.ui.y
    c.ui.spacer(140)
    arrows = (("<", f"Previous {what}", prev, "prev", 24), (">", f"Next {what}", nxt, "next", T.WIDTH - 184))
    for glyph, desc, handler, func, x in arrows:
        c.ui.add(
            View(
                "text",
                "android.widget.ImageButton",
                (x, top, x + 160, top + 140),
                text=glyph,
                desc=desc,
                rid=c.ui.rid(f"{func}_{what}"),
                clickable=True,
                focusable=True,
                on_click=handler,
                func=c.f(func),
                style={"size": T.TITLE + 12, "bold": True, "align": "center"},
            )
        )
    c.ui.add(
        View(
            "text",
            "android.widget.TextView",
            (184, top, T.WIDTH - 184, top + 140),
            text=title,
            rid=c.ui.rid(f"{what}_label"),
            style={"size": T.TITLE - 6, "bold": True, "align": "center"},
        )
    )
