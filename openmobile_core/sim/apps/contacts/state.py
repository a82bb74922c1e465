"""Contacts' typed state, its fixed choices, and the name, sort and search helpers on it."""

from __future__ import annotations

from dataclasses import dataclass, field

PHONE_TYPES = ["Mobile", "Home", "Work"]
SORT_OPTIONS = ["First name", "Last name"]
FORMAT_OPTIONS = ["First name first", "Last name first"]
SHARE_TARGETS = ["Messages", "Gmail", "Bluetooth", "Nearby Share", "Copy to clipboard"]


@dataclass
class Contact:
    id: int
    first: str
    last: str = ""
    phone: str = ""
    phone_type: str = "Mobile"
    email: str = ""
    company: str = ""
    label: str = ""  # "" = no label
    starred: bool = False
    notes: str = ""


@dataclass
class ContactsState:
    contacts: list[Contact]
    labels: list[str]
    next_id: int
    account: str
    tab: str = "contacts"  # or "favorites"
    sort_by: str = "First name"
    name_format: str = "First name first"
    show_phones: bool = False
    log: list[str] = field(default_factory=list)  # "Called Ava Chen", "Shared Ava Chen via Gmail" ...


def full_name(c: Contact) -> str:
    return f"{c.first} {c.last}".strip()


def display_name(c: Contact, fmt: str) -> str:
    if fmt == "Last name first" and c.last and c.first:
        return f"{c.last}, {c.first}"
    return full_name(c) or c.phone or c.email or "(No name)"


def sort_key(c: Contact, sort_by: str) -> tuple[str, str, int]:
    primary = (c.last or c.first) if sort_by == "Last name" else (c.first or c.last)
    secondary = c.first if sort_by == "Last name" else c.last
    return (primary.lower() or "~", secondary.lower(), c.id)


def letter(c: Contact, sort_by: str) -> str:
    key = sort_key(c, sort_by)[0]
    return key[0].upper() if key[0].isalpha() else "#"


def digits(text: str) -> str:
    return "".join(ch for ch in str(text) if ch.isdigit())


def find(s: ContactsState, cid: int | None) -> Contact | None:
    return next((c for c in s.contacts if c.id == cid), None)


def named(s: ContactsState, name: str) -> list[Contact]:
    want = " ".join(str(name).lower().split())
    return [c for c in s.contacts if full_name(c).lower() == want]


def matches(c: Contact, query: str) -> bool:
    q = query.strip().lower()
    if not q:
        return False
    if q in full_name(c).lower() or q in f"{c.last} {c.first}".lower() or q in c.email.lower():
        return True
    number = digits(q)
    return bool(number) and not any(ch.isalpha() for ch in q) and number in digits(c.phone)
