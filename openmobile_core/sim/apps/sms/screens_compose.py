"""SMS Messenger's new-conversation form and message search."""

from __future__ import annotations

from collections.abc import Callable

from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.sms.state import (
    SmsMessage,
    SmsState,
    Thread,
    looks_like_number,
    new_message_id,
    same_number,
    search_all,
    suggest,
)
from openmobile_core.sim.apps.sms.widgets import compose, opener, search_key, when


def new_conversation(app: App) -> None:
    """The new-conversation form: pick a recipient from the suggestions or type a number, then write."""

    @app.screen("new_conversation", state_key=lambda c: "to" if c.arg("to") else "")
    def build(c: Ctx) -> None:
        s: SmsState = c.state
        c.ui.app_bar("New conversation", back=c.back())
        if not c.arg("to"):
            _recipients(c, s, c.form("to").strip())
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
            t.messages.append(SmsMessage(new_message_id(s), text, True, c.now()))
            t.unread = False
            c.replace("thread", tid=t.id)

        compose(c, send, c.f("compose"), c.f("send"), value=c.arg("body", ""))


def _recipients(c: Ctx, s: SmsState, q: str) -> None:
    """The "To" field with the contacts matching ``q`` (and ``q`` itself when it is a new number)."""

    def pick(name: str, number: str) -> Callable[[], None]:
        def handler() -> None:
            c.set_arg("to", name)
            c.set_arg("number", number)
            c.focus("message")

        return handler

    matches = suggest(s, q)
    typed = looks_like_number(q) and not any(same_number(q, m.number) for m in matches)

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


def search(app: App) -> None:
    """Search over messages and contact names, conversations first."""

    @app.screen("search", state_key=lambda c: search_key(c))
    def build(c: Ctx) -> None:
        s: SmsState = c.state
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
