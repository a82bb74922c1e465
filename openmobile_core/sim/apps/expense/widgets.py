"""View helpers of the Expense screens: expense rows, text labels, wrapped filter chips, category bars."""

from __future__ import annotations

from collections.abc import Callable

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import Ctx
from openmobile_core.sim.apps.expense.state import Expense, money, short_date
from openmobile_core.sim.views import View


def expense_row(c: Ctx, e: Expense, func: str) -> None:
    c.ui.row(
        e.name,
        f"{e.category} · {short_date(e.day)}",
        on_click=c.go("detail", expense=e.id),
        func=func,
        icon=e.category,
        rid="expense_row",
        meta=money(e.cents, c.state.currency),
    )


def text_label(
    rect, text: str, size: int, color, *, bold: bool = False, rid: str = "", align: str = "left"
) -> View:
    return View(
        "text",
        "android.widget.TextView",
        rect,
        text=text,
        rid=rid,
        style={"size": size, "color": color, "bold": bold, "align": align},
    )


def chip_rows(c: Ctx, labels: list[str], selected: int, on_select: Callable[[int], None], func: str) -> None:
    """Filter chips wrapped over as many rows as they need (``UI.chips`` lays out one row)."""
    rows: list[list[int]] = [[]]
    x = T.MARGIN
    for i, label in enumerate(labels):
        w = T.text_width(label, T.SMALL) + 72
        if rows[-1] and x + w > T.WIDTH - T.MARGIN:
            rows.append([])
            x = T.MARGIN
        rows[-1].append(i)
        x += w + 20
    for row in rows:
        c.ui.chips(
            [labels[i] for i in row],
            selected - row[0] if selected in row else None,
            lambda j, row=row: lambda: on_select(row[j]),
            func=func,
        )


def bar(c: Ctx, cat: str, cents: int, top_cents: int, total: int, func: str) -> None:
    """One category's total with a horizontal bar whose width is proportional to its share."""
    top = c.ui.y
    c.ui.spacer(176)
    x1, x2 = T.MARGIN, T.WIDTH - T.MARGIN
    fill = x1 + max(40, (x2 - x1) * cents // max(1, top_cents))
    pct = round(100 * cents / max(1, total))
    c.ui.add(
        View(
            "group",
            "android.widget.LinearLayout",
            (0, top, T.WIDTH, top + 176),
            desc=cat,
            rid=c.ui.rid("category_row"),
            clickable=True,
            focusable=True,
            on_click=c.go("list", cat=cat),
            func=func,
            children=[
                text_label((x1, top + 16, 620, top + 96), cat, T.BODY, T.TEXT, rid=c.ui.rid("category")),
                text_label(
                    (560, top + 16, x2, top + 96),
                    f"{money(cents, c.state.currency)}  ·  {pct}%",
                    T.SMALL,
                    T.TEXT2,
                    align="right",
                    rid=c.ui.rid("amount"),
                ),
                View("card", "android.view.View", (x1, top + 108, x2, top + 148), rid=c.ui.rid("bar_track")),
                View(
                    "button",  # drawn as a filled pill in the primary colour: the bar itself
                    "android.view.View",
                    (x1, top + 108, fill, top + 148),
                    rid=c.ui.rid("bar"),
                    style={"variant": "filled"},
                ),
            ],
        )
    )
