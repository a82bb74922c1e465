"""SMS Messenger's checkers: pure predicates over ``SmsState`` (see ``sim.checks``)."""

from __future__ import annotations

from collections.abc import Callable

from openmobile_core.sim.apps.sms.state import is_blocked, named, numbers_of

CHECKERS: dict[str, Callable[..., bool]] = {
    "message_sent": lambda s, to, text: any(
        m.outgoing and text.lower() in m.text.lower() for t in named(s, to) for m in t.messages
    ),
    "message_received": lambda s, frm, text: any(
        not m.outgoing and text.lower() in m.text.lower() for t in named(s, frm) for m in t.messages
    ),
    "last_message_is": lambda s, to, text: any(
        t.messages and t.messages[-1].text.strip().lower() == text.strip().lower() for t in named(s, to)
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
