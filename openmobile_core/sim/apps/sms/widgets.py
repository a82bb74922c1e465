"""View helpers of the SMS Messenger screens: time labels, conversation rows, message bubbles, the
compose bar, and the handlers several screens share (block, delete, open)."""

from __future__ import annotations

from collections.abc import Callable
from datetime import datetime

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import Ctx
from openmobile_core.sim.apps.sms.state import (
    FONT_PX,
    SmsState,
    Thread,
    find_thread,
    is_blocked,
    same_number,
    search_all,
)
from openmobile_core.sim.views import View

PAD = 2 * T.MARGIN  # bottom space under lists so the FAB never hides the last row's text
BUBBLE_W = 760
END = 10**7  # a scroll offset past any list's end: the scroll helper clamps it to "show the newest"


# time and text -------------------------------------------------------------------------------------
def clock(t: datetime) -> str:
    return f"{(t.hour - 1) % 12 + 1}:{t.minute:02d} {'AM' if t.hour < 12 else 'PM'}"


def when(t: datetime, now: datetime) -> str:
    """The conversation list's time label: the time today, else the weekday, else the date."""
    days = (now.date() - t.date()).days
    if days <= 0:
        return clock(t)
    if days == 1:
        return "Yesterday"
    if days < 7:
        return t.strftime("%a")
    return t.strftime("%b %-d") if t.year == now.year else t.strftime("%b %-d, %Y")


def day_label(t: datetime, now: datetime) -> str:
    days = (now.date() - t.date()).days
    if days <= 0:
        return "Today"
    if days == 1:
        return "Yesterday"
    return t.strftime("%A, %B %-d") if t.year == now.year else t.strftime("%B %-d, %Y")


def wrap(text: str, size: int, width: int, max_lines: int = 12) -> str:
    """Break ``text`` at spaces into lines that fit ``width`` pixels (the renderer splits on newlines)."""
    return "\n".join(T.wrap(text, size, width)[:max_lines])


# rows, bubbles, compose bar and shared handlers ---------------------------------------------------
def status_text(s: SmsState, t: Thread) -> str:
    parts = [
        "Blocked" if is_blocked(s, t.number) else "Not blocked",
        "archived" if t.archived else "in inbox",
    ]
    return ", ".join(parts)


def search_key(c: Ctx) -> str:
    q = c.form("query").strip().lower()
    if not q:
        return ""
    people, hits = search_all(c.state, q)
    return "results" if people or hits else "none"


def thread_key(c: Ctx) -> str:
    t = find_thread(c.state, c.arg("tid"))
    if t is None:
        return "gone"
    return "blocked" if is_blocked(c.state, t.number) else ""


def block_label(s: SmsState, t: Thread) -> str:
    return "Unblock number" if is_blocked(s, t.number) else "Block number"


def block_toggle(c: Ctx, s: SmsState, t: Thread, *, close: bool = True) -> Callable[[], None]:
    def handler() -> None:
        if is_blocked(s, t.number):
            s.blocked = [n for n in s.blocked if not (same_number(n, t.number) or n == t.number)]
        else:
            s.blocked.append(t.number)
        if close:
            c.pop()

    return handler


def ask_delete(c: Ctx, **args: object) -> Callable[[], None]:
    """Open the delete confirmation: from an overlay menu it replaces the menu, else it is pushed."""
    if c.screen.overlay:
        return lambda: c.replace("delete_dialog", **args)
    return c.go("delete_dialog", **args)


def focused(c: Ctx, screen: str, key: str) -> Callable[[], None]:
    """Push ``screen`` with its text field ``key`` focused (the keyboard comes up, as on Android)."""
    return lambda: c.push_focused(screen, key)


def opener(c: Ctx, t: Thread) -> Callable[[], None]:
    def handler() -> None:
        t.unread = False
        c.push("thread", tid=t.id)

    return handler


def thread_row(c: Ctx, t: Thread, func: str) -> None:
    last = t.messages[-1]
    snippet = ("You: " if last.outgoing else "") + last.text.replace("\n", " ")
    row = c.ui.row(
        t.name,
        snippet,
        meta=when(last.time, c.now()),
        icon="person",
        on_click=opener(c, t),
        on_long_click=c.go("thread_menu", tid=t.id),
        func=func,
        rid="conversation",
    )
    if t.unread:
        for child in row.children:
            if child.rid.endswith(("/title", "/summary", "/meta")):
                child.style.update(bold=True, color=T.TEXT)


def bubbles(c: Ctx, s: SmsState, t: Thread, bottom: int) -> None:
    """The messages as bubbles (incoming left, outgoing right) under day headers, newest at the end."""
    ui = c.ui
    size = FONT_PX.get(s.font_size, T.BODY)
    line_h = int(size * 1.25)
    end = c.arg("end")
    if end is None or c.entry.scroll.get("messages", 0) >= end:
        c.entry.scroll["messages"] = END  # stick to the newest message unless the user scrolled up
    last_out = max((i for i, m in enumerate(t.messages) if m.outgoing), default=-1)
    day = None
    with ui.scroll("messages", bottom=bottom) as box:
        ui.spacer(16)
        for i, m in enumerate(t.messages):
            if m.time.date() != day:
                day = m.time.date()
                ui.text(day_label(m.time, c.now()), size=T.TINY, color=T.TEXT2, align="center", h=90)
            body = wrap(m.text, size, BUBBLE_W - 80)
            lines = body.split("\n")
            w = min(BUBBLE_W, max(T.text_width(x, size) for x in lines) + 80)
            h = len(lines) * line_h + 48
            x1 = T.WIDTH - T.MARGIN - w if m.outgoing else T.MARGIN
            top = ui.y
            ui.spacer(h)
            text = View(
                "text",
                "android.widget.TextView",
                (x1 + 40, top + 20, x1 + w - 36, top + h - 20),
                text=body,
                rid=ui.rid("thread_message_body"),
                style={"size": size},
            )
            ui.add(
                View(
                    "card",
                    "android.widget.RelativeLayout",
                    (x1, top, x1 + w, top + h),
                    rid=ui.rid("thread_message_holder"),
                    long_clickable=True,
                    on_long_click=c.go("message_menu", tid=t.id, mid=m.id),
                    func=c.f("message"),
                    children=[text],
                )
            )
            stamp = clock(m.time) + ("  ·  Delivered" if i == last_out and s.delivery_reports else "")
            ui.text(stamp, size=T.TINY, color=T.TEXT2, align="right" if m.outgoing else "left", h=56)
            ui.spacer(12)
    c.set_arg("end", box.style["max_offset"])


def compose(c: Ctx, on_send: Callable[[], None], field_func: str, send_func: str, value: str = "") -> None:
    """The message field at the bottom with a Send icon beside it; Enter sends unless switched off."""
    s: SmsState = c.state
    ui = c.ui
    ui.y = ui.bottom - 200
    on_enter = s.send_on_enter
    view = ui.field(
        "message",
        "",
        value=value,
        hint="Type a message",
        multiline=not on_enter,
        func=field_func,
        on_submit=on_send if on_enter else None,
        rid="thread_type_message",
    )
    x1, y1, x2, y2 = view.rect
    view.rect = (x1, y1, x2 - 150, y2)
    ui.add(
        View(
            "icon",
            "android.widget.ImageButton",
            (x2 - 130, y1 + 5, x2, y2 - 5),
            desc="Send",
            rid=ui.rid("thread_send_message"),
            clickable=True,
            focusable=True,
            on_click=on_send,
            func=send_func,
            style={"icon": "send"},
        )
    )
    if s.char_counter:
        n = len(c.form("message"))
        ui.add(
            View(
                "text",
                "android.widget.TextView",
                (x2 - 330, y1 - 40, x2 - 150, y1),
                text=f"{n}/{160 * max(1, -(-n // 160))}",
                rid=ui.rid("thread_character_counter"),
                style={"size": T.TINY, "color": T.TEXT2, "align": "right"},
            )
        )
