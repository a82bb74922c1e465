"""SMS Messenger's menus and dialogs: the overflow menus, the long-press menus of a conversation and a
message, and the delete confirmation."""

from __future__ import annotations

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.sms.state import SmsState, find_message, find_thread
from openmobile_core.sim.apps.sms.widgets import ask_delete, block_label, block_toggle, clock, wrap
from openmobile_core.sim.patterns import confirm_dialog, does, menu_screen, opens


def _read_all(c: Ctx) -> None:
    for t in c.state.threads:
        t.unread = False
    c.pop()


def main_more(app: App) -> None:
    """The conversation list's overflow menu: archive, mark all as read, settings."""
    menu_screen(
        app,
        "main_more",
        items=[
            ("archived", opens("archived")),
            ("read_all", does(_read_all)),
            ("settings", opens("settings")),
        ],
    )


def thread_more(app: App) -> None:
    """A conversation's overflow menu: details, unread, archive, block, delete."""

    @app.screen("thread_more")
    def build(c: Ctx) -> None:
        s: SmsState = c.state
        t = find_thread(s, c.arg("tid"))
        if t is None:
            c.ui.menu([("Details", c.back(), c.f("details"))])
            return

        def unread() -> None:
            t.unread = True
            c.pop()
            c.pop()

        def archive() -> None:
            t.archived = not t.archived
            c.pop()
            if t.archived:
                c.pop()

        c.ui.menu(
            [
                ("Details", lambda: c.replace("details", tid=t.id), c.f("details")),
                ("Mark as unread", unread, c.f("unread")),
                ("Unarchive" if t.archived else "Archive", archive, c.f("archive")),
                (block_label(s, t), block_toggle(c, s, t), c.f("block")),
                ("Delete conversation", ask_delete(c, tid=t.id), c.f("delete")),
            ]
        )


def thread_menu(app: App) -> None:
    """The long-press menu of a conversation in a list."""

    @app.screen("thread_menu")
    def build(c: Ctx) -> None:
        s: SmsState = c.state
        t = find_thread(s, c.arg("tid"))
        if t is None:
            c.ui.dialog("Conversation", items=[("Close", c.back(), c.f("delete"))])
            return

        def read() -> None:
            t.unread = not t.unread
            c.pop()

        def archive() -> None:
            t.archived = not t.archived
            c.pop()

        def copy() -> None:
            c.phone.set_clipboard(t.number)
            c.pop()

        c.ui.dialog(
            t.name,
            items=[
                ("Delete", ask_delete(c, tid=t.id), c.f("delete")),
                ("Mark as read" if t.unread else "Mark as unread", read, c.f("read")),
                ("Unarchive" if t.archived else "Archive", archive, c.f("archive")),
                (block_label(s, t), block_toggle(c, s, t), c.f("block")),
                ("Copy number", copy, c.f("copy")),
            ],
        )


def message_menu(app: App) -> None:
    """The long-press menu of a message: copy, forward, delete, with its time."""

    @app.screen("message_menu")
    def build(c: Ctx) -> None:
        s: SmsState = c.state
        t = find_thread(s, c.arg("tid"))
        m = find_message(t, c.arg("mid"))
        if t is None or m is None:
            c.ui.dialog("Message", items=[("Close", c.back(), c.f("copy"))])
            return

        def copy() -> None:
            c.phone.set_clipboard(m.text)
            c.pop()

        sent = "Sent" if m.outgoing else "Received"
        c.ui.dialog(
            "Message",
            message=f"{sent} {m.time.strftime('%b %-d')}, {clock(m.time)}",
            items=[
                ("Copy text", copy, c.f("copy")),
                ("Forward", lambda: c.replace("new_conversation", body=m.text), c.f("forward")),
                ("Delete", ask_delete(c, tid=t.id, mid=m.id), c.f("delete")),
            ],
        )


def delete_dialog(app: App) -> None:
    """The confirmation before deleting a message, a conversation or the whole archive."""
    confirm_dialog(
        app,
        "delete_dialog",
        confirm_id="confirm",
        subject="what",
        heading="Delete",
        message=lambda c: wrap(_question(c) + " This cannot be undone.", T.SMALL, 820, max_lines=2),
        on_confirm=_delete,
    )


def _question(c: Ctx) -> str:
    """What the delete confirmation asks: all archived conversations, one message or a conversation."""
    s: SmsState = c.state
    tid, mid = c.arg("tid"), c.arg("mid")
    t = find_thread(s, tid)
    if tid is None:
        n = sum(x.archived for x in s.threads)
        return f"Delete all {n} archived conversations?"
    if t is not None and mid is not None:
        return "Delete this message?"
    return f"Delete the conversation with {t.name if t else 'this contact'}?"


def _delete(c: Ctx) -> None:
    """Delete what ``_question`` asked about; a conversation left without messages goes too, and the
    screens showing it close."""
    s: SmsState = c.state
    tid, mid = c.arg("tid"), c.arg("mid")
    if tid is None:
        s.threads = [x for x in s.threads if not x.archived]
        return
    t = find_thread(s, tid)
    if t is None:
        return
    if mid is not None:
        t.messages = [m for m in t.messages if m.id != mid]
    if mid is None or not t.messages:
        s.threads.remove(t)
        c.pop_while(lambda e: e.args.get("tid") == tid)
