"""SMS Messenger (``com.simplemobiletools.smsmessenger``): conversations, compose, reply, archive, block.

Records, seed data and state queries live in ``apps/sms_data.py``, view helpers (conversation rows,
message bubbles, the compose bar) in ``apps/sms_ui.py``; this module holds the screens and the
checkers, in the style of the reference app ``apps/settings.py``.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from datetime import datetime

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.sms_data import (
    FONT_SIZES,
    THEMES,
    Message,
    SmsState,
    Thread,
    archived_threads,
    clock,
    find_message,
    find_thread,
    inbox,
    is_blocked,
    looks_like_number,
    named,
    new_message_id,
    numbers_of,
    same_number,
    search_all,
    seed_state,
    suggest,
    when,
    wrap,
)
from openmobile_core.sim.apps.sms_ui import (
    PAD,
    ask_delete,
    block_label,
    block_toggle,
    bubbles,
    compose,
    focused,
    opener,
    search_key,
    status_text,
    thread_key,
    thread_row,
)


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

        @self.screen(
            "main_more",
            title="More options",
            kind="menu",
            overlay=True,
            funcs=[
                ("archived", "Archived conversations", "Open the list of archived conversations"),
                ("read_all", "Mark all as read", "Mark every conversation as read"),
                ("settings", "Settings", "Open the app's settings"),
            ],
        )
        def main_more(c: Ctx) -> None:
            s: S = c.state

            def read_all() -> None:
                for t in s.threads:
                    t.unread = False
                c.pop()

            c.ui.menu(
                [
                    ("Archived conversations", lambda: c.replace("archived"), c.f("archived")),
                    ("Mark all as read", read_all, c.f("read_all")),
                    ("Settings", lambda: c.replace("settings"), c.f("settings")),
                ]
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
                c.phone.s.clipboard = t.number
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
                c.phone.s.clipboard = m.text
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

        @self.screen(
            "delete_dialog",
            title="Delete",
            kind="dialog",
            overlay=True,
            funcs=[
                ("confirm", "Delete", "Confirm deleting the conversation or message"),
                ("cancel", "Cancel", "Close the dialog without deleting anything"),
                (
                    "what",
                    "What will be deleted",
                    "Which conversation or message is about to be deleted",
                    "data",
                ),
            ],
        )
        def delete_dialog(c: Ctx) -> None:
            s: S = c.state
            tid, mid = c.arg("tid"), c.arg("mid")
            t = find_thread(s, tid)
            if tid is None:
                n = sum(x.archived for x in s.threads)
                question = f"Delete all {n} archived conversations?"
            elif t is not None and mid is not None:
                question = "Delete this message?"
            else:
                question = f"Delete the conversation with {t.name if t else 'this contact'}?"

            def confirm() -> None:
                c.pop()
                if tid is None:
                    s.threads = [x for x in s.threads if not x.archived]
                    return
                if t is None:
                    return
                if mid is not None:
                    t.messages = [m for m in t.messages if m.id != mid]
                if mid is None or not t.messages:
                    s.threads.remove(t)
                    stack = c.phone.s.stacks[c.app.package]
                    while len(stack) > 1 and stack[-1].args.get("tid") == tid:
                        c.pop()

            card = c.ui.dialog(
                "Delete",
                message=wrap(question + " This cannot be undone.", T.SMALL, 820, max_lines=2),
                buttons=[("Cancel", c.back(), c.f("cancel")), ("Delete", confirm, c.f("confirm"))],
            )
            card.children[1].func = c.f("what")  # the message names what is about to be deleted

        @self.screen(
            "new_conversation",
            title="New conversation",
            kind="form",
            activity=".activities.NewConversationActivity",
            funcs=[
                ("to", "To", "Type a contact name or phone number to find the recipient"),
                ("suggestion", "Contact suggestion", "Pick a matching contact as the recipient", "data"),
                ("recipient", "Recipient", "The chosen recipient; tap to pick another one"),
                ("compose", "Message", "Type the text of the new message"),
                ("send", "Send", "Send the message and open the conversation"),
            ],
            state_key=lambda c: "to" if c.arg("to") else "",
        )
        def new_conversation(c: Ctx) -> None:
            s: S = c.state
            c.ui.app_bar("New conversation", back=c.back())
            q = c.form("to").strip()

            def pick(name: str, number: str) -> Callable[[], None]:
                def handler() -> None:
                    c.set_arg("to", name)
                    c.set_arg("number", number)
                    c.entry.focus = "message"

                return handler

            matches = suggest(s, q)
            typed = looks_like_number(q) and not any(same_number(q, m.number) for m in matches)
            if not c.arg("to"):

                def submit() -> None:
                    if matches:
                        pick(matches[0].name, matches[0].number)()
                    elif looks_like_number(q):
                        pick(q, q)()

                c.ui.field("to", "To", hint="Enter a name or number", func=c.f("to"), on_submit=submit)
                with c.ui.scroll("suggestions"):
                    if typed:
                        c.ui.row(f"Send to {q}", icon="phone", on_click=pick(q, q), func=c.f("suggestion"))
                    for m in matches:
                        c.ui.row(
                            m.name,
                            m.number,
                            icon="person",
                            on_click=pick(m.name, m.number),
                            func=c.f("suggestion"),
                            rid="suggestion",
                        )
                    if not matches and not typed:
                        c.ui.empty("No matching contacts")
                return

            def change() -> None:
                c.set_arg("to", None)
                c.entry.focus = "to"

            name, number = c.arg("to"), c.arg("number", "")
            c.ui.row(
                name,
                number if number != name else "Tap to change the recipient",
                icon="person",
                on_click=change,
                func=c.f("recipient"),
                desc="Change recipient",
                rid="recipient",
            )

            def send() -> None:
                text = c.form("message").strip()
                if not text:
                    return
                t = next((x for x in s.threads if same_number(x.number, number) or x.name == name), None)
                if t is None:
                    t = Thread(max((x.id for x in s.threads), default=0) + 1, name, number, [])
                    s.threads.append(t)
                t.messages.append(Message(new_message_id(s), text, True, c.now()))
                t.unread = False
                c.replace("thread", tid=t.id)

            compose(c, send, c.f("compose"), c.f("send"), value=c.arg("body", ""))

        @self.screen(
            "search",
            title="Search",
            kind="search",
            funcs=[
                ("query", "Search", "Type text to search messages and contact names"),
                ("result", "Search result", "A matching conversation or message; tap to open it", "data"),
                ("clear", "Clear", "Clear the search text"),
            ],
            state_key=lambda c: search_key(c),
        )
        def search(c: Ctx) -> None:
            s: S = c.state
            c.ui.app_bar(
                "Search",
                back=c.back(),
                actions=(("close", "Clear search", lambda: c.set_form("query", ""), c.f("clear")),),
            )
            c.ui.field("query", "Search", hint="Search messages", func=c.f("query"))
            q = c.form("query").strip().lower()
            if not q:
                c.ui.empty("Search messages and contacts")
                return
            people, hits = search_all(s, q)
            if not people and not hits:
                c.ui.empty(f'No results for "{c.form("query").strip()}"')
                return
            with c.ui.scroll("search_results"):
                if people:
                    c.ui.header("Conversations")
                for t in people:
                    c.ui.row(t.name, t.number, icon="person", on_click=opener(c, t), func=c.f("result"))
                if hits:
                    c.ui.header("Messages")
                for t, m in hits:
                    c.ui.row(
                        t.name,
                        m.text.replace("\n", " "),
                        meta=when(m.time, c.now()),
                        icon="message",
                        on_click=opener(c, t),
                        func=c.f("result"),
                        rid="search_result",
                    )

        @self.screen(
            "details",
            title="Conversation details",
            kind="detail",
            funcs=[
                ("contact", "Contact", "The conversation's contact name and phone number", "data"),
                ("stats", "Messages", "How many messages were received and sent, first and last", "data"),
                ("block", "Block number", "Block or unblock this conversation's phone number"),
                ("delete", "Delete conversation", "Delete this conversation after a confirmation"),
            ],
        )
        def details(c: Ctx) -> None:
            s: S = c.state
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
            c.ui.row(
                "First message", f"{first:%b %-d, %Y}, {clock(first)}", icon="calendar", func=c.f("stats")
            )
            c.ui.row("Last message", f"{last:%b %-d, %Y}, {clock(last)}", icon="calendar", func=c.f("stats"))
            c.ui.row("Status", status_text(s, t), icon="info", func=c.f("contact"))
            c.ui.spacer(40)
            c.ui.buttons(
                [
                    ("Delete", ask_delete(c, tid=t.id), c.f("delete")),
                    (block_label(s, t), block_toggle(c, s, t, close=False), c.f("block")),
                ]
            )

        @self.screen(
            "archived",
            title="Archived conversations",
            kind="list",
            activity=".activities.ArchivedConversationsActivity",
            funcs=[
                (
                    "thread",
                    "Archived conversation",
                    "Open an archived conversation; long-press it for actions",
                    "data",
                ),
                ("delete_all", "Delete all", "Delete all archived conversations after a confirmation"),
                ("count", "Archived count", "How many conversations are archived", "data"),
            ],
            state_key=lambda c: "" if archived_threads(c.state) else "empty",
        )
        def archived(c: Ctx) -> None:
            s: S = c.state
            threads = archived_threads(s)
            c.ui.app_bar(
                "Archived",
                back=c.back(),
                actions=(("delete", "Delete all archived", ask_delete(c), c.f("delete_all")),)
                if threads
                else (),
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

        @self.screen(
            "settings",
            title="Settings",
            kind="settings",
            activity=".activities.SettingsActivity",
            funcs=[
                ("theme", "Theme", "Choose the app's colour theme"),
                ("font", "Font size", "Choose the text size of messages"),
                ("delivery", "Delivery reports", "Turn delivery reports for sent messages on or off"),
                (
                    "enter",
                    "Send on Enter",
                    "Choose whether the Enter key sends the message or adds a new line",
                ),
                ("counter", "Character counter", "Show or hide the character counter while typing"),
                ("blocked", "Blocked numbers", "Open the list of blocked phone numbers"),
            ],
        )
        def settings(c: Ctx) -> None:
            s: S = c.state

            def flip(attr: str) -> Callable[[], None]:
                return lambda: setattr(s, attr, not getattr(s, attr))

            c.ui.app_bar("Settings", back=c.back())
            with c.ui.scroll("settings_holder"):
                c.ui.header("Appearance")
                c.ui.row("Theme", s.theme, on_click=c.go("theme"), func=c.f("theme"))
                c.ui.row("Font size", s.font_size, on_click=c.go("font_size"), func=c.f("font"))
                c.ui.header("Messaging")
                c.ui.switch_row(
                    "Delivery reports",
                    s.delivery_reports,
                    flip("delivery_reports"),
                    subtitle="Show when a sent message was delivered",
                    func=c.f("delivery"),
                )
                c.ui.switch_row(
                    "Send message on Enter", s.send_on_enter, flip("send_on_enter"), func=c.f("enter")
                )
                c.ui.switch_row(
                    "Show character counter", s.char_counter, flip("char_counter"), func=c.f("counter")
                )
                c.ui.header("Privacy")
                c.ui.row(
                    "Manage blocked numbers",
                    f"{len(s.blocked)} blocked",
                    on_click=c.go("blocked"),
                    func=c.f("blocked"),
                )

        def choice_dialog(screen: str, title: str, attr: str, options: list[str], what: str) -> None:
            @self.screen(
                screen,
                title=title,
                kind="dialog",
                overlay=True,
                funcs=[
                    ("option", title, f"Choose the {what}"),
                    ("cancel", "Cancel", "Close without changing"),
                ],
            )
            def dialog(c: Ctx) -> None:
                s: S = c.state

                def pick(value: str) -> Callable[[], None]:
                    def handler() -> None:
                        setattr(s, attr, value)
                        c.pop()

                    return handler

                current = getattr(s, attr)
                c.ui.dialog(
                    title,
                    items=[(o, pick(o), c.f("option")) for o in options],
                    choice=options.index(current) if current in options else -1,
                    buttons=[("Cancel", c.back(), c.f("cancel"))],
                )

        choice_dialog("font_size", "Font size", "font_size", FONT_SIZES, "text size of messages")
        choice_dialog("theme", "Theme", "theme", THEMES, "app's colour theme")

        @self.screen(
            "blocked",
            title="Blocked numbers",
            kind="list",
            activity=".activities.ManageBlockedNumbersActivity",
            funcs=[
                ("number", "Blocked number", "A blocked phone number; tap it to unblock it", "data"),
                ("field", "Number to block", "Type a phone number to block"),
                ("add", "Block", "Block the typed phone number"),
            ],
            state_key=lambda c: "" if c.state.blocked else "empty",
        )
        def blocked(c: Ctx) -> None:
            s: S = c.state

            def add() -> None:
                number = c.form("number").strip()
                if looks_like_number(number) and not is_blocked(s, number):
                    s.blocked.append(number)
                    c.set_form("number", "")
                    c.entry.focus = None

            c.ui.app_bar("Blocked numbers", back=c.back())
            c.ui.field("number", "Block a number", hint="Phone number", func=c.f("field"), on_submit=add)
            c.ui.button("Block", add, func=c.f("add"), style="outlined")
            if not s.blocked:
                c.ui.empty("You have not blocked anyone")
                return
            c.ui.text("Tap a number to unblock it", size=T.SMALL, color=T.TEXT2)
            with c.ui.scroll("blocked_list"):
                for number in s.blocked:
                    contact = next((x.name for x in s.contacts if same_number(x.number, number)), "")

                    def unblock(number: str = number) -> None:
                        s.blocked.remove(number)

                    c.ui.row(
                        number,
                        contact,
                        icon="phone",
                        on_click=unblock,
                        func=c.f("number"),
                        rid="blocked_number",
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
