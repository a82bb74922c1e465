"""Screen patterns the apps share: confirm, choice, text, search and menu screens, switches, pickers.

Over 400 lines on purpose: one place where an app's author finds every shared screen shape."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, TypeVar

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.views import Handler, View

Hit = TypeVar("Hit")
FuncSpec = tuple[str, str, str] | tuple[str, str, str, str]
Options = Sequence[str] | Sequence[tuple[str, Any]]


def flip(obj: object, attr: str) -> Handler:
    """A handler that turns the boolean ``obj.attr`` on or off."""
    return lambda: setattr(obj, attr, not getattr(obj, attr))


def switch(c: Ctx, title: str, attr: str, func: str, *, subtitle: str = "") -> View:
    """A switch row for the boolean ``attr`` of the app state, declared as functionality ``func``."""
    return c.ui.switch_row(
        title, getattr(c.state, attr), flip(c.state, attr), subtitle=subtitle, func=c.f(func)
    )


def mark_message(card: View, func: str) -> None:
    """Tag a dialog's message text as data: it names what the dialog acts on."""
    for view in card.children:
        if view.rid == "android:id/message":
            view.func = func


def confirm_dialog(
    app: App,
    id: str,
    *,
    title: str,
    confirm: str,
    cancel: str,
    heading: str | Callable[[Ctx], str],
    message: Callable[[Ctx], str],
    on_confirm: Callable[[Ctx], None],
    pops: int = 1,
    confirm_id: str = "delete",
    confirm_label: str = "Delete",
    subject: tuple[str, str, str] | None = None,
) -> None:
    """An overlay dialog asking to confirm an action, with Cancel and ``confirm_label`` buttons.

    ``confirm`` and ``cancel`` describe the two buttons' functionalities; ``subject`` (id, label,
    description) declares the message as data naming what is acted on. Confirming closes ``pops``
    screens (the dialog first), then calls ``on_confirm`` (which may navigate further itself).
    """
    funcs: list[FuncSpec] = [(confirm_id, confirm_label, confirm), ("cancel", "Cancel", cancel)]
    if subject is not None:
        funcs.append((*subject, "data"))

    @app.screen(id, title=title, kind="dialog", overlay=True, funcs=funcs)
    def dialog(c: Ctx) -> None:
        def yes() -> None:
            for _ in range(pops):
                c.pop()
            on_confirm(c)

        card = c.ui.dialog(
            heading(c) if callable(heading) else heading,
            message=message(c),
            buttons=[("Cancel", c.back(), c.f("cancel")), (confirm_label, yes, c.f(confirm_id))],
        )
        if subject is not None:
            mark_message(card, c.f(subject[0]))


def delete_record_dialog(
    app: App,
    id: str,
    *,
    noun: str,
    find: Callable[[Ctx], Any],
    records: Callable[[Ctx], list[Any]],
    pops: int = 2,
) -> None:
    """A "Delete {noun}?" confirmation for the record ``find`` gives (named by its ``title``): it is
    removed from ``records`` after ``pops`` screens close (the dialog and the page it was opened on)."""

    def message(c: Ctx) -> str:
        record = find(c)
        return f'"{record.title}" will be deleted.' if record else f"This {noun} no longer exists."

    def remove(c: Ctx) -> None:
        record, items = find(c), records(c)
        if record is not None and record in items:
            items.remove(record)

    confirm_dialog(
        app,
        id,
        title=f"Delete {noun}",
        confirm=f"Delete the {noun} for good",
        cancel=f"Keep the {noun}",
        heading=f"Delete {noun}?",
        message=message,
        on_confirm=remove,
        pops=pops,
    )


def choice_dialog(
    app: App,
    id: str,
    *,
    title: str,
    options: Options | Callable[[Ctx], Options],
    what: str,
    attr: str | None = None,
    current: Callable[[Ctx], Any] | None = None,
    choose: Callable[[Ctx, Any], None] | None = None,
    option_label: str | None = None,
    cancel: str = "Close without changing",
) -> None:
    """An overlay single-choice dialog: tapping an option chooses it and closes the dialog.

    ``options`` are values shown as they are, or (label, value) pairs (or a function of the screen
    giving them). The chosen value is the state's ``attr``, or read with ``current`` and written with
    ``choose``. Declares ``option`` ("Choose {what}") and ``cancel``.
    """
    if (attr is None) == (current is None or choose is None):
        raise ValueError(f"choice_dialog {id!r}: give either attr or both current and choose")
    get: Callable[[Ctx], Any] = current or (lambda c: getattr(c.state, attr))
    put: Callable[[Ctx, Any], None] = choose or (lambda c, value: setattr(c.state, attr, value))

    @app.screen(
        id,
        title=title,
        kind="dialog",
        overlay=True,
        funcs=[("option", option_label or title, f"Choose {what}"), ("cancel", "Cancel", cancel)],
    )
    def dialog(c: Ctx) -> None:
        def pick(value: Any) -> Handler:
            def handler() -> None:
                put(c, value)
                c.pop()

            return handler

        shown = options(c) if callable(options) else options
        pairs = [o if isinstance(o, tuple) else (o, o) for o in shown]
        values = [v for _, v in pairs]
        chosen = get(c)
        c.ui.dialog(
            title,
            items=[(label, pick(v), c.f("option")) for label, v in pairs],
            choice=values.index(chosen) if chosen in values else -1,
            buttons=[("Cancel", c.back(), c.f("cancel"))],
        )


def text_dialog(
    app: App,
    id: str,
    *,
    title: str,
    field: tuple[str, str, str],
    ok: str,
    cancel: str,
    on_ok: Callable[[Ctx, str], bool],
    key: str = "name",
    label: str | None = None,
    heading: str | None = None,
    value: Callable[[Ctx], str] | None = None,
    message: Callable[[Ctx], str] | None = None,
    ok_id: str = "ok",
) -> None:
    """An overlay dialog with one text field ``key`` (``field`` is its functionality: id, label and
    description; ``label`` the field's own, by default the same), Cancel and OK. OK (or Enter) calls
    ``on_ok`` with the typed text; the dialog closes when it returns True."""
    func = field[0]
    label = label or field[1]

    @app.screen(
        id,
        title=title,
        kind="dialog",
        overlay=True,
        funcs=[field, (ok_id, "OK", ok), ("cancel", "Cancel", cancel)],
    )
    def dialog(c: Ctx) -> None:
        def submit() -> None:
            if on_ok(c, c.form(key)):
                c.pop()

        spec: dict[str, Any] = dict(key=key, label=label, func=c.f(func), on_submit=submit)
        if value is not None:
            spec["value"] = value(c)
        c.ui.dialog(
            heading or title,
            message=message(c) if message is not None else "",
            fields=[spec],
            buttons=[("Cancel", c.back(), c.f("cancel")), ("OK", submit, c.f(ok_id))],
        )


def rename_dialog(app: App, id: str, *, title: str, attr: str, field: str, ok: str, cancel: str) -> None:
    """A text dialog renaming the state's ``attr`` (prefilled; a blank name keeps the old one);
    ``field``, ``ok`` and ``cancel`` describe its field and buttons."""

    def rename(c: Ctx, text: str) -> bool:
        if text.strip():
            setattr(c.state, attr, text.strip())
        return True

    text_dialog(
        app,
        id,
        title=title,
        field=("field", title, field),
        ok=ok,
        cancel=cancel,
        on_ok=rename,
        value=lambda c: getattr(c.state, attr),
    )


def toggle_page(
    c: Ctx, title: str, attr: str, off: str, *, on_turned_on: Callable[[Any], None] | None = None
) -> bool:
    """The top of a page about one radio or feature: the app bar and the "Use {title}" switch for the
    boolean ``attr`` (functionality ``toggle``; ``on_turned_on`` gets the state when it turns on).
    While it is off the page shows ``off`` and this returns False."""
    s = c.state

    def toggle() -> None:
        setattr(s, attr, not getattr(s, attr))
        if getattr(s, attr) and on_turned_on is not None:
            on_turned_on(s)

    c.ui.app_bar(title, back=c.back())
    c.ui.switch_row(f"Use {title}", getattr(s, attr), toggle, func=c.f("toggle"))
    if not getattr(s, attr):
        c.ui.empty(off)
        return False
    return True


def picker_page(
    c: Ctx,
    title: str,
    rid: str,
    values: list[str],
    index: int,
    on_change: Callable[[int], None],
    *,
    label: str,
    caption: str = "",
) -> None:
    """A page with one wheel (functionality ``picker``) and a Done button (``done``) that closes it."""
    c.ui.app_bar(title, back=c.back())
    if caption:
        c.ui.text(caption, color=(96, 98, 108))
    c.ui.picker(rid, values, index, on_change, label=label, func=c.f("picker"))
    c.ui.button("Done", c.back(), func=c.f("done"))


def search_screen(
    app: App,
    id: str,
    *,
    title: str,
    funcs: list[FuncSpec],
    bar_title: str,
    label: str,
    hint: str,
    hits: Callable[[Ctx], Sequence[Hit]],
    row: Callable[[Ctx, Hit], None],
    no_hits: str,
    typed_only: bool = False,
    field_rid: str | None = None,
    list_rid: str = "results",
    clear: str = "Clear search",
    state_key: Callable[[Ctx], str] | None = None,
) -> None:
    """A search page: an app bar with a clear action (``clear``), the ``query`` field and the
    ``hits`` as rows drawn by ``row``; ``no_hits`` shows when there are none (once a query is typed
    with ``typed_only``). ``funcs`` are declared as given: they must include query, clear and the
    functionalities ``row`` uses."""

    @app.screen(id, title=title, kind="search", funcs=funcs, state_key=state_key)
    def search(c: Ctx) -> None:
        c.ui.app_bar(
            bar_title,
            back=c.back(),
            actions=(("close", clear, lambda: c.set_form("query", ""), c.f("clear")),),
        )
        c.ui.field("query", label, hint=hint, func=c.f("query"), rid=field_rid)
        found = hits(c)
        with c.ui.scroll(list_rid):
            if not found and (not typed_only or c.form("query").strip()):
                c.ui.empty(no_hits)
            for hit in found:
                row(c, hit)


Action = Callable[[Ctx], Handler]  # a menu item's handler, made when the menu is drawn


def opens(screen: str, args: Callable[[Ctx], dict[str, Any]] | None = None, **fixed: Any) -> Action:
    """A menu action: the menu gives way to ``screen``, opened with ``fixed`` and the ``args`` worked
    out from the menu's screen when it is drawn."""

    def action(c: Ctx) -> Handler:
        more = {**fixed, **(args(c) if args is not None else {})}
        return lambda: c.replace(screen, **more)

    return action


def does(fn: Callable[[Ctx], None]) -> Action:
    """A menu action that calls ``fn`` with the menu's screen (which closes the menu itself)."""
    return lambda c: lambda: fn(c)


def menu_screen(
    app: App, id: str, *, items: list[tuple[str, str, str, Action]], title: str = "More options"
) -> None:
    """An overflow popup menu. Each item (id, label, description, action) declares the functionality
    ``id``, shows ``label`` and runs ``action``'s handler."""

    @app.screen(
        id,
        title=title,
        kind="menu",
        overlay=True,
        funcs=[(func, label, description) for func, label, description, _ in items],
    )
    def menu(c: Ctx) -> None:
        c.ui.menu([(label, action(c), c.f(func)) for func, label, _, action in items])


def captions(c: Ctx, labels: list[str], spans: list[tuple[int, int]], h: int = 80) -> None:
    """Small captions side by side (above a row of pickers), one per (x1, x2) span."""
    top = c.ui.y
    for label, (x1, x2) in zip(labels, spans, strict=True):
        c.ui.add(
            View(
                "text",
                "android.widget.TextView",
                (x1, top, x2, top + h),
                text=label,
                style={"size": T.SMALL, "color": T.TEXT2, "align": "center"},
            )
        )
    c.ui.y += h


def column_spans(n: int) -> list[tuple[int, int]]:
    """``n`` equal columns across the content width, 24 px apart: (x1, x2) each."""
    gap = 24
    w = (T.WIDTH - 2 * T.MARGIN - (n - 1) * gap) // n
    return [(T.MARGIN + i * (w + gap), T.MARGIN + i * (w + gap) + w) for i in range(n)]


def date_wheels(
    c: Ctx,
    *,
    day: int,
    month: int,
    year: int,
    days: int,
    months: list[str],
    years: list[int],
    change: Callable[[str, int], None],
) -> None:
    """Day, month and year wheels side by side (functionalities ``day``, ``month``, ``year``); turning
    one calls ``change(part, value)`` with part ``"d"``, ``"m"`` or ``"y"`` (``years`` run one by one)."""
    wheels = (
        ("day", [str(i) for i in range(1, days + 1)], day - 1, 1, (48, 330)),
        ("month", months, month - 1, 1, (330, 750)),
        ("year", [str(v) for v in years], years.index(year) if year in years else 0, years[0], (750, 1032)),
    )
    for name, values, index, base, x in wheels:
        c.ui.picker(
            f"{name}_picker",
            values,
            index,
            lambda i, part=name[0], base=base: change(part, base + i),
            label=name.title(),
            x=x,
            func=c.f(name),
            advance=name == "year",
        )


def time_wheels(
    c: Ctx,
    *,
    hour: int,
    minute: int,
    h24: bool,
    spans: list[tuple[int, int]],
    set_hour: Callable[[int], None],
    set_minute: Callable[[int], None],
    step: int = 1,
    suffix: str = "",
) -> None:
    """Hour and minute wheels, and AM/PM ones in 12-hour format, one per span (functionalities
    ``hour``, ``minute``, ``ampm``; pickers named so, plus ``suffix``). ``set_hour`` gets the hour
    from 0 to 23, ``set_minute`` the minute; the minute wheel moves in ``step`` minutes."""
    pm = hour >= 12
    hours = [f"{v:02d}" for v in range(24)] if h24 else [str(v) for v in range(1, 13)]

    def turn_hour(i: int) -> None:
        set_hour(i if h24 else (i + 1) % 12 + 12 * pm)

    minutes = [f"{v:02d}" for v in range(0, 60, step)]
    wheels = [
        ("hour", "Hour", hours, hour if h24 else (hour % 12 or 12) - 1, turn_hour),
        ("minute", "Minute", minutes, minute // step, lambda i: set_minute(i * step)),
    ]
    if not h24:
        wheels.append(("ampm", "AM/PM", ["AM", "PM"], int(pm), lambda i: set_hour(hour % 12 + 12 * i)))
    for (name, label, values, index, change), x in zip(wheels, spans, strict=True):
        c.ui.picker(
            name + suffix,
            values,
            index,
            change,
            label=label,
            x=x,
            func=c.f(name),
            advance=name == wheels[-1][0],
        )


# -- patterns added for calendar/tasks/markor/expense/sms --
def date_args_from_today(c: Ctx) -> None:
    """Start a date-wheels screen at today: its ``y``, ``m`` and ``d`` args (which the wheels turn)
    get today's year, month and day where they are not set yet."""
    today = c.now().date()
    for key, value in (("y", today.year), ("m", today.month), ("d", today.day)):
        c.entry.args.setdefault(key, value)
