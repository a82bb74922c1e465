"""The SMS Messenger app's state: its records, option lists, phone-number matching and state queries."""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime

FONT_SIZES = ["Small", "Medium", "Large", "Extra large"]
FONT_PX = {"Small": 38, "Medium": 44, "Large": 50, "Extra large": 56}
THEMES = ["Light", "Dark", "Black & White", "System default"]


@dataclass
class SmsMessage:
    id: int
    text: str
    outgoing: bool
    time: datetime


@dataclass
class Thread:
    id: int
    name: str  # the contact's name, or the number itself when it is not a contact
    number: str
    messages: list[SmsMessage]
    unread: bool = False
    archived: bool = False


@dataclass
class SmsContact:
    name: str
    number: str


@dataclass
class SmsState:
    threads: list[Thread]
    contacts: list[SmsContact]
    blocked: list[str]  # blocked phone numbers, as displayed
    next_id: int
    font_size: str = "Medium"
    delivery_reports: bool = False
    send_on_enter: bool = True
    char_counter: bool = False
    theme: str = "System default"


# phone numbers ---------------------------------------------------------------------------------------
def digits(text: str) -> str:
    return "".join(ch for ch in text if ch.isdigit())


def same_number(a: str, b: str) -> bool:
    da, db = digits(a), digits(b)
    return bool(da) and da[-10:] == db[-10:]


def looks_like_number(text: str) -> bool:
    return len(digits(text)) >= 3 and all(ch in "0123456789+()- " for ch in text)


# queries ---------------------------------------------------------------------------------------------
def inbox(s: SmsState) -> list[Thread]:
    return [t for t in by_time(s) if not t.archived]


def archived_threads(s: SmsState) -> list[Thread]:
    return [t for t in by_time(s) if t.archived]


def by_time(s: SmsState) -> list[Thread]:
    return sorted(
        (t for t in s.threads if t.messages), key=lambda t: (t.messages[-1].time, t.id), reverse=True
    )


def find_thread(s: SmsState, tid: int | None) -> Thread | None:
    return next((t for t in s.threads if t.id == tid), None)


def find_message(t: Thread | None, mid: int | None) -> SmsMessage | None:
    return next((m for m in t.messages if m.id == mid), None) if t is not None else None


def named(s: SmsState, who: str) -> list[Thread]:
    """Threads whose contact name (case-insensitive) or phone number matches ``who``."""
    return [t for t in s.threads if t.name.lower() == who.strip().lower() or same_number(t.number, who)]


def numbers_of(s: SmsState, who: str) -> list[str]:
    found = [t.number for t in named(s, who)]
    found += [x.number for x in s.contacts if x.name.lower() == who.strip().lower()]
    return found or [who]


def is_blocked(s: SmsState, number: str) -> bool:
    return any(same_number(b, number) or b == number for b in s.blocked)


def new_message_id(s: SmsState) -> int:
    s.next_id += 1
    return s.next_id - 1


def suggest(s: SmsState, q: str) -> list[SmsContact]:
    ql, qd = q.lower(), digits(q)
    return [x for x in s.contacts if not q or ql in x.name.lower() or (qd and qd in digits(x.number))]


def search_all(s: SmsState, q: str) -> tuple[list[Thread], list[tuple[Thread, SmsMessage]]]:
    threads = by_time(s)
    people = [t for t in threads if q in t.name.lower() or (digits(q) and digits(q) in digits(t.number))]
    hits = sorted(
        ((t, m) for t in threads for m in t.messages if q in m.text.lower()),
        key=lambda tm: (tm[1].time, tm[1].id),
        reverse=True,
    )
    return people, hits[:40]
