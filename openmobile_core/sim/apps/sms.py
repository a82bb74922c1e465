"""SMS Messenger (``com.simplemobiletools.smsmessenger``): conversations, compose, reply, archive, block.

Records, seed data and state queries live in ``apps/sms_data.py``, view helpers (conversation rows,
message bubbles, the compose bar) in ``apps/sms_ui.py``, the compose, search, details, archive and
settings screens in ``apps/sms_screens.py``; this module holds the app, the conversation screens with
their menus and delete confirmation, and the checkers, in the style of the reference app
``apps/settings.py``.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from datetime import datetime

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.sms_data import (
    Message,
    SmsState,
    clock,
    find_message,
    find_thread,
    inbox,
    is_blocked,
    named,
    new_message_id,
    numbers_of,
    same_number,
    seed_state,
    wrap,
)
from openmobile_core.sim.apps.sms_screens import register_screens
from openmobile_core.sim.apps.sms_ui import (
    PAD,
    ask_delete,
    block_label,
    block_toggle,
    bubbles,
    compose,
    focused,
    thread_key,
    thread_row,
)
from openmobile_core.sim.patterns import confirm_dialog, does, menu_screen, opens


class SmsApp(App):
    package = "com.simplemobiletools.smsmessenger"
    key = "sms"
    label = "Messages"
    launch_screen = "main"
    main_activity = ".activities.MainActivity"
    icon_color = (0, 137, 123)

    def initial_state(self, rng: random.Random, now: datetime) -> SmsState:
        return seed_state(rng, now)

    def register(self) -> None:
        self._conversations()
        register_screens(self)

    def _conversations(self) -> None:
        S = SmsState

        @self.screen(
            "main",
            title="Conversations",
            kind="list",
            funcs=[
                (
                    "thread",
                    "Conversation",
                    "Open a conversation (contact, latest message and time); long-press it for actions",
                    "data",
                ),
                ("new", "Start conversation", "Start a new conversation with a contact or phone number"),
                ("search", "Search", "Search messages and contact names"),
                ("more", "More options", "Open archived conversations, mark all as read or settings"),
            ],
            state_key=lambda c: "" if inbox(c.state) else "empty",
        )
        def main(c: Ctx) -> None:
            s: S = c.state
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

        def read_all(c: Ctx) -> None:
            for t in c.state.threads:
                t.unread = False
            c.pop()

        menu_screen(
            self,
            "main_more",
            items=[
                (
                    "archived",
                    "Archived conversations",
                    "Open the list of archived conversations",
                    opens("archived"),
                ),
                ("read_all", "Mark all as read", "Mark every conversation as read", does(read_all)),
                ("settings", "Settings", "Open the app's settings", opens("settings")),
            ],
        )

        @self.screen(
            "thread",
            title="Conversation",
            kind="detail",
            activity=".activities.ThreadActivity",
            funcs=[
                (
                    "message",
                    "Message",
                    "A message of the conversation; long-press to copy, forward or delete it",
                    "data",
                ),
                ("compose", "Type a message", "Type the text of a reply"),
                ("send", "Send", "Send the typed message to this contact"),
                ("more", "More options", "Open conversation details, archive, block and delete"),
                ("unblock", "Unblock", "Unblock this number so that messages can be sent to it again"),
            ],
            state_key=lambda c: thread_key(c),
        )
        def thread(c: Ctx) -> None:
            s: S = c.state
            t = find_thread(s, c.arg("tid"))
            if t is None:
                c.ui.app_bar("Conversation", back=c.back())
                c.ui.empty("This conversation was deleted")
                return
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
                    t.messages.append(Message(new_message_id(s), text, True, c.now()))
                    c.set_form("message", "")
                    c.set_arg("end", None)

            compose(c, send, c.f("compose"), c.f("send"))

        @self.screen(
            "thread_more",
            title="Conversation options",
            kind="menu",
            overlay=True,
            funcs=[
                ("details", "Details", "Show the conversation's contact, number and message counts"),
                ("unread", "Mark as unread", "Mark this conversation as unread and close it"),
                ("archive", "Archive", "Archive or unarchive this conversation"),
                ("block", "Block number", "Block or unblock this conversation's phone number"),
                ("delete", "Delete conversation", "Delete this conversation and all its messages"),
            ],
        )
        def thread_more(c: Ctx) -> None:
            s: S = c.state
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

        @self.screen(
            "thread_menu",
            title="Conversation actions",
            kind="menu",
            overlay=True,
            funcs=[
                ("delete", "Delete", "Delete this conversation after a confirmation"),
                ("read", "Mark as read/unread", "Mark this conversation as read or as unread"),
                ("archive", "Archive", "Archive or unarchive this conversation"),
                ("block", "Block number", "Block or unblock this conversation's phone number"),
                ("copy", "Copy number", "Copy the conversation's phone number to the clipboard"),
            ],
        )
        def thread_menu(c: Ctx) -> None:
            s: S = c.state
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

        @self.screen(
            "message_menu",
            title="Message actions",
            kind="menu",
            overlay=True,
            funcs=[
                ("copy", "Copy text", "Copy the message text to the clipboard"),
                ("forward", "Forward", "Send this message's text to another contact"),
                ("delete", "Delete", "Delete this message after a confirmation"),
                ("time", "Sent or received time", "When the message was sent or received", "data"),
            ],
        )
        def message_menu(c: Ctx) -> None:
            s: S = c.state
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

        confirm_dialog(
            self,
            "delete_dialog",
            title="Delete",
            confirm_id="confirm",
            confirm="Confirm deleting the conversation or message",
            cancel="Close the dialog without deleting anything",
            subject=("what", "What will be deleted", "Which conversation or message is about to be deleted"),
            heading="Delete",
            message=lambda c: wrap(_question(c) + " This cannot be undone.", T.SMALL, 820, max_lines=2),
            on_confirm=_delete,
        )

    def checkers(self) -> dict[str, Callable[..., bool]]:
        return {
            "message_sent": lambda s, to, text: any(
                m.outgoing and text.lower() in m.text.lower() for t in named(s, to) for m in t.messages
            ),
            "message_received": lambda s, frm, text: any(
                not m.outgoing and text.lower() in m.text.lower() for t in named(s, frm) for m in t.messages
            ),
            "last_message_is": lambda s, to, text: any(
                t.messages and t.messages[-1].text.strip().lower() == text.strip().lower()
                for t in named(s, to)
            ),
            "thread_exists": lambda s, name: bool(named(s, name)),
            "thread_absent": lambda s, name: not named(s, name),
            "message_exists": lambda s, text: any(
                text.lower() in m.text.lower() for t in s.threads for m in t.messages
            ),
            "message_absent": lambda s, text: (
                not any(text.lower() in m.text.lower() for t in s.threads for m in t.messages)
            ),
            "message_count_is": lambda s, name, n: any(len(t.messages) == n for t in named(s, name)),
            "thread_unread": lambda s, name: any(t.unread for t in named(s, name)),
            "thread_read": lambda s, name: bool(named(s, name)) and not any(t.unread for t in named(s, name)),
            "thread_archived": lambda s, name: any(t.archived for t in named(s, name)),
            "thread_in_inbox": lambda s, name: any(not t.archived for t in named(s, name)),
            "number_blocked": lambda s, who: any(is_blocked(s, n) for n in numbers_of(s, who)),
            "number_unblocked": lambda s, who: not any(is_blocked(s, n) for n in numbers_of(s, who)),
            "font_size_is": lambda s, size: s.font_size == size,
            "theme_is": lambda s, theme: s.theme == theme,
            "delivery_reports_is": lambda s, on: s.delivery_reports == on,
            "send_on_enter_is": lambda s, on: s.send_on_enter == on,
        }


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
