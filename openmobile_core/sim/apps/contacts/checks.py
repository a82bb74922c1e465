"""Contacts' checker vocabulary: pure predicates over ``ContactsState`` with typed parameters (see
``sim.checks``)."""

from __future__ import annotations

from collections.abc import Callable

from openmobile_core.sim.apps.contacts.state import (
    FORMAT_OPTIONS,
    SORT_OPTIONS,
    Contact,
    ContactsState,
    digits,
    full_name,
    named,
)
from openmobile_core.sim.vocab import C, EntityKind, P, makes, spec, uses


def _one(s: ContactsState, name: str, test: Callable[[Contact], bool]) -> bool:
    return any(test(x) for x in named(s, name))


ENTITIES = (
    EntityKind("contact", "contacts (full name)", lambda s: [(full_name(c),) for c in s.contacts]),
    EntityKind("label", "contact labels (name)", lambda s: [(label,) for label in s.labels]),
)

_CONTACT = uses("contact", "name")

CHECKERS = (
    spec(
        "contact_exists",
        "a contact with the full name exists (with that phone number, if given)",
        lambda s, name, phone=None: _one(
            s, name, lambda x: phone is None or digits(x.phone) == digits(phone)
        ),
        P("name"),
        P("phone", optional=True),
        entity=makes("contact", "name"),
    ),
    spec(
        "contact_absent",
        "no contact has the full name",
        lambda s, name: not named(s, name),
        P("name"),
        entity=_CONTACT,
    ),
    spec(
        "contact_phone_is",
        "the contact's phone number is phone (digits compared)",
        lambda s, name, phone: _one(s, name, lambda x: digits(x.phone) == digits(phone)),
        P("name"),
        P("phone"),
        entity=_CONTACT,
    ),
    spec(
        "contact_email_is",
        "the contact's email is email",
        lambda s, name, email: _one(s, name, lambda x: x.email.lower() == str(email).lower()),
        P("name"),
        P("email"),
        entity=_CONTACT,
    ),
    spec(
        "contact_company_is",
        "the contact's company is company",
        lambda s, name, company: _one(s, name, lambda x: x.company == company),
        P("name"),
        P("company"),
        entity=_CONTACT,
    ),
    spec(
        "contact_starred_is",
        "the contact is a favourite (True) or not",
        lambda s, name, on: _one(s, name, lambda x: x.starred == on),
        P("name"),
        P("on", "bool"),
        entity=_CONTACT,
    ),
    spec(
        "contact_has_label",
        "the contact has the label",
        lambda s, name, label: _one(s, name, lambda x: x.label == label),
        P("name"),
        P("label"),
        entity=_CONTACT,
    ),
    spec(
        "phone_number_saved",
        "some contact has the phone number",
        lambda s, phone: any(digits(x.phone) == digits(phone) for x in s.contacts),
        P("phone"),
    ),
    spec(
        "label_exists",
        "a label named label exists",
        lambda s, label: label in s.labels,
        P("label"),
        entity=makes("label", "label"),
    ),
    spec(
        "contact_count_is", "exactly n contacts are saved", lambda s, n: len(s.contacts) == n, P("n", "int")
    ),
    spec(
        "sort_by_is",
        "contacts are sorted by value",
        lambda s, value: s.sort_by == value,
        C("value", SORT_OPTIONS),
    ),
    spec(
        "name_format_is",
        "names are shown in the format value",
        lambda s, value: s.name_format == value,
        C("value", FORMAT_OPTIONS),
    ),
)
