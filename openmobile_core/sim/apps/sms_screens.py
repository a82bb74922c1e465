"""SMS Messenger's other screens: the new-conversation form, search, conversation details, the
archive, and the settings with their choice dialogs and blocked numbers (registered on ``SmsApp``)."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import Ctx
from openmobile_core.sim.apps.sms_data import (
    FONT_SIZES,
    THEMES,
    Message,
    SmsState,
    Thread,
    archived_threads,
    clock,
    find_thread,
    is_blocked,
    looks_like_number,
    new_message_id,
    same_number,
    search_all,
    suggest,
    when,
)
from openmobile_core.sim.apps.sms_ui import (
    ask_delete,
    block_label,
    block_toggle,
    compose,
    opener,
    search_key,
    status_text,
    thread_row,
)
from openmobile_core.sim.patterns import choice_dialog, switch

if TYPE_CHECKING:
    from openmobile_core.sim.apps.sms import SmsApp

S = SmsState


def register_screens(app: SmsApp) -> None:
    @app.screen(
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
                c.focus("message")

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
            c.focus("to")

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

    @app.screen(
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

    @app.screen(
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

    @app.screen(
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

    @app.screen(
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
        c.ui.app_bar("Settings", back=c.back())
        with c.ui.scroll("settings_holder"):
            c.ui.header("Appearance")
            c.ui.row("Theme", s.theme, on_click=c.go("theme"), func=c.f("theme"))
            c.ui.row("Font size", s.font_size, on_click=c.go("font_size"), func=c.f("font"))
            c.ui.header("Messaging")
            switch(
                c,
                "Delivery reports",
                "delivery_reports",
                "delivery",
                subtitle="Show when a sent message was delivered",
            )
            switch(c, "Send message on Enter", "send_on_enter", "enter")
            switch(c, "Show character counter", "char_counter", "counter")
            c.ui.header("Privacy")
            c.ui.row(
                "Manage blocked numbers",
                f"{len(s.blocked)} blocked",
                on_click=c.go("blocked"),
                func=c.f("blocked"),
            )

    choice_dialog(
        app,
        "font_size",
        title="Font size",
        options=FONT_SIZES,
        attr="font_size",
        what="the text size of messages",
    )
    choice_dialog(app, "theme", title="Theme", options=THEMES, attr="theme", what="the app's colour theme")

    @app.screen(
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
                c.focus(None)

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
