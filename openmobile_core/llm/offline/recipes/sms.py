"""Offline task recipes for SMS Messenger: sending, blocking, archiving, deleting, settings, lookups."""

from __future__ import annotations

from openmobile_core.llm.offline.recipes.base import Draft, RecipeCtx, q, recipe
from openmobile_core.sim.apps.sms.state import FONT_SIZES, THEMES, is_blocked

_TEXTS = [
    "Running 10 minutes late, save me a seat",
    "Can you send me the address for Saturday?",
    "Happy birthday! Dinner is on me this week",
    "The package arrived, thanks a lot",
    "Are we still on for tennis at 6?",
]


def _named_threads(c: RecipeCtx) -> list:
    count: dict[str, int] = {}
    for t in c.state.threads:
        count[t.name.lower()] = count.get(t.name.lower(), 0) + 1
    return [
        t
        for t in c.state.threads
        if t.messages and count[t.name.lower()] == 1 and any(ch.isalpha() for ch in t.name)
    ]


@recipe("sms.send", "send", "message", "compose", "text", "new conversation")
def send(c: RecipeCtx) -> Draft | None:
    who = c.maybe_pick([x.name for x in c.state.contacts] + [t.name for t in _named_threads(c)])
    if who is None:
        return None
    text = c.pick(_TEXTS)
    return Draft(
        f"Text {q(who)}: {q(text)}.",
        f"{who} can be messaged from a new conversation.",
        (("message_sent", (who, text)),),
    )


@recipe("sms.block", "block", "spam", "number")
def block(c: RecipeCtx) -> Draft | None:
    t = c.maybe_pick([t for t in _named_threads(c) if not is_blocked(c.state, t.number)])
    if t is None:
        return None
    return Draft(
        f"Block {q(t.name)} so their messages stop reaching me.",
        "Conversations can block their number.",
        (("number_blocked", (t.name,)),),
    )


@recipe("sms.unblock", "blocked numbers", "unblock", "settings")
def unblock(c: RecipeCtx) -> Draft | None:
    if not c.state.blocked:
        return None
    number = c.pick(c.state.blocked)
    return Draft(
        f"Unblock the number {number} in the Messages app.",
        "Settings list the blocked numbers.",
        (("number_unblocked", (number,)),),
    )


@recipe("sms.archive", "archive", "conversation", "inbox")
def archive(c: RecipeCtx) -> Draft | None:
    t = c.maybe_pick([t for t in _named_threads(c) if not t.archived])
    if t is None:
        return None
    return Draft(
        f"Archive my conversation with {q(t.name)} to clear it out of the inbox.",
        "Conversations can be archived.",
        (("thread_archived", (t.name,)),),
    )


@recipe("sms.delete", "delete", "conversation", "remove")
def delete(c: RecipeCtx) -> Draft | None:
    t = c.maybe_pick(_named_threads(c))
    if t is None:
        return None
    return Draft(
        f"Delete the whole conversation with {q(t.name)}.",
        "Conversations can be deleted.",
        (("thread_absent", (t.name,)),),
    )


@recipe("sms.look", "settings", "font", "theme", "appearance")
def look(c: RecipeCtx) -> Draft | None:
    size = c.pick([f for f in FONT_SIZES if f != c.state.font_size])
    theme = c.pick([t for t in THEMES if t != c.state.theme])
    return Draft(
        f"Make the Messages app use the {q(theme)} theme with {q(size)} text.",
        "Appearance settings hold theme and font size.",
        (("theme_is", (theme,)), ("font_size_is", (size,))),
    )


@recipe("sms.sending", "settings", "delivery", "enter", "send")
def sending(c: RecipeCtx) -> Draft | None:
    return Draft(
        f"In the Messages settings, {'enable' if not c.state.delivery_reports else 'disable'} 'Delivery reports' and "
        f"{'stop' if c.state.send_on_enter else 'start'} sending messages with the 'Enter' key.",
        "Both are sending options in settings.",
        (
            ("delivery_reports_is", (not c.state.delivery_reports,)),
            ("send_on_enter_is", (not c.state.send_on_enter,)),
        ),
    )


@recipe("sms.mark_read", "unread", "read", "conversation")
def mark_read(c: RecipeCtx) -> Draft | None:
    t = c.maybe_pick([t for t in _named_threads(c) if t.unread])
    if t is None:
        return None
    return Draft(
        f"Open and read the unread conversation with {q(t.name)} so it no longer shows as unread.",
        "Unread conversations are bold in the list.",
        (("thread_read", (t.name,)),),
    )


@recipe("sms.ask_last", "conversation", "message", "thread", "read")
def ask_last(c: RecipeCtx) -> Draft | None:
    t = c.maybe_pick([t for t in _named_threads(c) if any(not m.outgoing for m in t.messages)])
    if t is None:
        return None
    last = [m for m in t.messages if not m.outgoing][-1]
    return Draft(
        f"What did {q(t.name)} last write to me? Answer with the message text only.",
        "The conversation shows every message.",
        (),
        last.text,
    )


@recipe("sms.ask_unread", "unread", "inbox", "conversations")
def ask_unread(c: RecipeCtx) -> Draft | None:
    n = sum(t.unread and not t.archived for t in c.state.threads if t.messages)
    return Draft(
        "How many conversations in the 'Messages' inbox are still unread? Answer with a single number.",
        "Unread conversations are marked in the inbox.",
        (),
        str(n),
    )


RECIPES = (send, block, unblock, archive, delete, look, sending, mark_read, ask_last, ask_unread)
