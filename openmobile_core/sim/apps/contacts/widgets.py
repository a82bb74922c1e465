"""Contacts' shared rows: a contact row that opens the contact's details, and the shared card text."""

from __future__ import annotations

from openmobile_core.sim.app import Ctx
from openmobile_core.sim.apps.contacts.state import Contact, display_name, full_name


def contact_row(c: Ctx, x: Contact, subtitle: str, func: str, *, rid: str, icon: str = "person") -> None:
    """A row for the contact ``x`` (named in the chosen name format) that opens its details."""
    c.ui.row(
        display_name(x, c.state.name_format),
        subtitle,
        on_click=c.go("detail", cid=x.id),
        func=c.f(func),
        rid=rid,
        icon=icon,
    )


def card_text(x: Contact | None) -> str:
    """What sharing ``x`` sends: name and number."""
    if x is None:
        return ""
    return f"{full_name(x)} · {x.phone}" if x.phone else full_name(x)
