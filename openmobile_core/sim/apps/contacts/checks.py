"""Contacts' checkers: pure predicates over ``ContactsState`` (see ``sim.checks``)."""

from __future__ import annotations

from collections.abc import Callable

from openmobile_core.sim.apps.contacts.state import Contact, ContactsState, digits, named


def _one(s: ContactsState, name: str, test: Callable[[Contact], bool]) -> bool:
    return any(test(x) for x in named(s, name))


CHECKERS: dict[str, Callable[..., bool]] = {
    "contact_exists": lambda s, name, phone=None: _one(
        s, name, lambda x: phone is None or digits(x.phone) == digits(phone)
    ),
    "contact_absent": lambda s, name: not named(s, name),
    "contact_phone_is": lambda s, name, phone: _one(s, name, lambda x: digits(x.phone) == digits(phone)),
    "contact_email_is": lambda s, name, email: _one(s, name, lambda x: x.email.lower() == str(email).lower()),
    "contact_company_is": lambda s, name, company: _one(s, name, lambda x: x.company == company),
    "contact_starred_is": lambda s, name, on: _one(s, name, lambda x: x.starred == on),
    "contact_has_label": lambda s, name, label: _one(s, name, lambda x: x.label == label),
    "phone_number_saved": lambda s, phone: any(digits(x.phone) == digits(phone) for x in s.contacts),
    "label_exists": lambda s, label: label in s.labels,
    "contact_count_is": lambda s, n: len(s.contacts) == n,
    "sort_by_is": lambda s, value: s.sort_by == value,
    "name_format_is": lambda s, value: s.name_format == value,
}
