"""SMS Messenger's checker vocabulary: pure predicates over ``SmsState`` with typed parameters (see
``sim.checks``)."""

from __future__ import annotations

from openmobile_core.sim.apps.sms.state import FONT_SIZES, THEMES, SmsState, is_blocked, named, numbers_of
from openmobile_core.sim.vocab import C, EntityKind, P, makes, spec, uses


def _threads(s: SmsState) -> list[tuple[str]]:
    return [k for t in s.threads for k in ((t.name,), (t.number,))]


def _recipients(s: SmsState) -> list[tuple[str]]:
    return [
        *_threads(s),
        *((c.name,) for c in s.contacts),
        *((c.number,) for c in s.contacts),
        *((n,) for n in s.blocked),
    ]


ENTITIES = (
    EntityKind("thread", "conversations (contact name or number)", _threads),
    EntityKind(
        "recipient",
        "people one can text or block: contacts, conversations, blocked numbers (name or number)",
        _recipients,
    ),
)

_THREAD = uses("thread", "name")

CHECKERS = (
    spec(
        "message_sent",
        "a message containing text was sent to to (name or number)",
        lambda s, to, text: any(
            m.outgoing and text.lower() in m.text.lower() for t in named(s, to) for m in t.messages
        ),
        P("to"),
        P("text"),
        entity=uses("recipient", "to"),
    ),
    spec(
        "message_received",
        "a message containing text was received from frm",
        lambda s, frm, text: any(
            not m.outgoing and text.lower() in m.text.lower() for t in named(s, frm) for m in t.messages
        ),
        P("frm"),
        P("text"),
        entity=uses("thread", "frm"),
    ),
    spec(
        "last_message_is",
        "the last message of the conversation with to is text",
        lambda s, to, text: any(
            t.messages and t.messages[-1].text.strip().lower() == text.strip().lower() for t in named(s, to)
        ),
        P("to"),
        P("text"),
        entity=uses("recipient", "to"),
    ),
    spec(
        "thread_exists",
        "a conversation with name exists",
        lambda s, name: bool(named(s, name)),
        P("name"),
        entity=makes("thread", "name"),
    ),
    spec(
        "thread_absent",
        "no conversation with name",
        lambda s, name: not named(s, name),
        P("name"),
        entity=_THREAD,
    ),
    spec(
        "message_exists",
        "some message contains text",
        lambda s, text: any(text.lower() in m.text.lower() for t in s.threads for m in t.messages),
        P("text"),
    ),
    spec(
        "message_absent",
        "no message contains text",
        lambda s, text: not any(text.lower() in m.text.lower() for t in s.threads for m in t.messages),
        P("text"),
    ),
    spec(
        "message_count_is",
        "the conversation with name holds exactly n messages",
        lambda s, name, n: any(len(t.messages) == n for t in named(s, name)),
        P("name"),
        P("n", "int"),
        entity=_THREAD,
    ),
    spec(
        "thread_unread",
        "the conversation with name is unread",
        lambda s, name: any(t.unread for t in named(s, name)),
        P("name"),
        entity=_THREAD,
    ),
    spec(
        "thread_read",
        "the conversation with name is read",
        lambda s, name: bool(named(s, name)) and not any(t.unread for t in named(s, name)),
        P("name"),
        entity=_THREAD,
    ),
    spec(
        "thread_archived",
        "the conversation with name is archived",
        lambda s, name: any(t.archived for t in named(s, name)),
        P("name"),
        entity=_THREAD,
    ),
    spec(
        "thread_in_inbox",
        "the conversation with name is in the inbox (not archived)",
        lambda s, name: any(not t.archived for t in named(s, name)),
        P("name"),
        entity=_THREAD,
    ),
    spec(
        "number_blocked",
        "a number of who (name or number) is blocked",
        lambda s, who: any(is_blocked(s, n) for n in numbers_of(s, who)),
        P("who"),
        entity=uses("recipient", "who"),
    ),
    spec(
        "number_unblocked",
        "no number of who is blocked",
        lambda s, who: not any(is_blocked(s, n) for n in numbers_of(s, who)),
        P("who"),
        entity=uses("recipient", "who"),
    ),
    spec("font_size_is", "the font size is size", lambda s, size: s.font_size == size, C("size", FONT_SIZES)),
    spec("theme_is", "the theme is theme", lambda s, theme: s.theme == theme, C("theme", THEMES)),
    spec(
        "delivery_reports_is",
        "delivery reports are on or off",
        lambda s, on: s.delivery_reports == on,
        P("on", "bool"),
    ),
    spec(
        "send_on_enter_is",
        "Enter sends the message or not",
        lambda s, on: s.send_on_enter == on,
        P("on", "bool"),
    ),
)
