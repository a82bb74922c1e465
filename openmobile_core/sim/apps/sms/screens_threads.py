"""SMS Messenger's list and page screens: the conversation list, a conversation, its details and the
archive."""

from __future__ import annotations

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.sms.state import (
    SmsMessage,
    SmsState,
    archived_threads,
    find_thread,
    inbox,
    is_blocked,
    new_message_id,
    same_number,
)
from openmobile_core.sim.apps.sms.widgets import (
    PAD,
    ask_delete,
    block_label,
    block_toggle,
    bubbles,
    clock,
    compose,
    focused,
    status_text,
    thread_key,
    thread_row,
)
from openmobile_core.sim.patterns import gone_page


def main(app: App) -> None:
    """The conversation list, newest first, unread ones in bold."""

    @app.screen("main", state_key=lambda c: "" if inbox(c.state) else "empty")
    def build(c: Ctx) -> None:
        s: SmsState = c.state
        c.ui.app_bar(
            "Messages",
            actions=(
                ("search", "Search", focused(c, "search", "query"), c.f("search")),
                ("more", "More options", c.go("main_more"), c.f("more")),
            ),
        )
        threads = inbox(s)
        new = focused(c, "new_conversation", "to")
        if not threads:
            c.ui.empty("No stored conversations have been found")
            c.ui.button("Start a conversation", new, func=c.f("new"), style="outlined")
            return
        with c.ui.scroll("conversations_list"):
            for t in threads:
                thread_row(c, t, c.f("thread"))
            c.ui.spacer(PAD + 120)
        c.ui.fab("Start conversation", new, icon="message", func=c.f("new"))


def thread(app: App) -> None:
    """One conversation: its bubbles and the compose bar (or Unblock when blocked)."""

    @app.screen("thread", state_key=lambda c: thread_key(c))
    def build(c: Ctx) -> None:
        s: SmsState = c.state
        t = find_thread(s, c.arg("tid"))
        if t is None:
            return gone_page(c, "Conversation", "This conversation was deleted")
        c.ui.app_bar(
            t.name,
            back=c.back(),
            actions=(("more", "More options", c.go("thread_more", tid=t.id), c.f("more")),),
        )
        compose_top = c.ui.bottom - 200
        bubbles(c, s, t, compose_top)
        c.ui.y = compose_top
        if is_blocked(s, t.number):

            def unblock() -> None:
                s.blocked = [n for n in s.blocked if not same_number(n, t.number)]

            c.ui.text("You blocked this number", size=T.TINY, color=T.TEXT2, align="center", h=50)
            c.ui.buttons([("Unblock", unblock, c.f("unblock"))])
            return

        def send() -> None:
            text = c.form("message").strip()
            if text:
                t.messages.append(SmsMessage(new_message_id(s), text, True, c.now()))
                c.set_form("message", "")
                c.set_arg("end", None)

        compose(c, send, c.f("compose"), c.f("send"))


def details(app: App) -> None:
    """A conversation's contact, message counts and status, with Delete and Block."""

    @app.screen("details")
    def build(c: Ctx) -> None:
        s: SmsState = c.state
        t = find_thread(s, c.arg("tid"))
        c.ui.app_bar("Details", back=c.back())
        if t is None or not t.messages:
            c.ui.empty("This conversation was deleted")
            return
        got = sum(not m.outgoing for m in t.messages)
        first, last = t.messages[0].time, t.messages[-1].time
        c.ui.row("Name", t.name, icon="person", func=c.f("contact"))
        c.ui.row("Phone number", t.number, icon="phone", func=c.f("contact"))
        c.ui.row(
            "Messages", f"{got} received, {len(t.messages) - got} sent", icon="message", func=c.f("stats")
        )
        c.ui.row("First message", f"{first:%b %-d, %Y}, {clock(first)}", icon="calendar", func=c.f("stats"))
        c.ui.row("Last message", f"{last:%b %-d, %Y}, {clock(last)}", icon="calendar", func=c.f("stats"))
        c.ui.row("Status", status_text(s, t), icon="info", func=c.f("contact"))
        c.ui.spacer(40)
        c.ui.buttons(
            [
                ("Delete", ask_delete(c, tid=t.id), c.f("delete")),
                (block_label(s, t), block_toggle(c, s, t, close=False), c.f("block")),
            ]
        )


def archived(app: App) -> None:
    """The archived conversations, with Delete all."""

    @app.screen("archived", state_key=lambda c: "" if archived_threads(c.state) else "empty")
    def build(c: Ctx) -> None:
        s: SmsState = c.state
        threads = archived_threads(s)
        c.ui.app_bar(
            "Archived",
            back=c.back(),
            actions=(("delete", "Delete all archived", ask_delete(c), c.f("delete_all")),) if threads else (),
        )
        if not threads:
            c.ui.empty("No archived conversations have been found")
            return
        n = len(threads)
        c.ui.text(
            f"{n} archived conversation{'s' * (n != 1)}", size=T.SMALL, color=T.TEXT2, func=c.f("count")
        )
        with c.ui.scroll("archived_list"):
            for t in threads:
                thread_row(c, t, c.f("thread"))
