"""Contacts' shared row: a contact, named in the chosen format, that opens the contact's details."""

from __future__ import annotations

from openmobile_core.sim.app import Ctx
from openmobile_core.sim.apps.contacts.state import Contact, display_name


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
