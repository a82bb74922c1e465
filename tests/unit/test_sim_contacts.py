"""The simulated Contacts app: create/read/update/delete through taps and typing, favorites,
search filtering, labels, sort order, scrolling and checkers."""

from __future__ import annotations

import random

import pytest

from openmobile_core.sim import theme as T
from openmobile_core.sim.apps.contacts import ContactsApp
from openmobile_core.sim.apps.contacts.state import digits, full_name
from openmobile_core.sim.catalog import template_ids
from openmobile_core.sim.checks import Check
from openmobile_core.sim.phone import Phone
from openmobile_core.sim.walk import random_walk
from openmobile_core.ui.hierarchy import parse_hierarchy

PKG = "com.google.android.contacts"
CHECK = ContactsApp().checkers()


def _els(phone: Phone):
    return parse_hierarchy(phone.hierarchy())


def _find(phone: Phone, text: str, *, rid: str | None = None):
    for e in _els(phone):
        if (e.text == text or e.content_desc == text) and (
            rid is None or e.resource_id.endswith(f"id/{rid}")
        ):
            return e
    raise AssertionError(
        f"no {text!r} on {phone.frame().state_id}: {[e.text for e in _els(phone) if e.text]}"
    )


def _tap(phone: Phone, text: str, *, rid: str | None = None) -> None:
    phone.tap(*_find(phone, text, rid=rid).bounds.center)


def _texts(phone: Phone, rid: str) -> list[str]:
    return [
        e.text
        for e in _els(phone)
        if e.resource_id.endswith(f"id/{rid}") and e.text and e.bounds.top >= T.CONTENT_TOP
    ]


def _type_into(phone: Phone, rid: str, text: str) -> None:
    field = next(e for e in _els(phone) if e.is_editable and e.resource_id.endswith(f"id/{rid}"))
    phone.tap(*field.bounds.center)
    phone.clear_text()
    phone.type_text(text)


def _template(phone: Phone) -> str:
    return phone.frame().screen.template_id


@pytest.fixture
def phone() -> Phone:
    p = Phone(seed=0)
    p.launch(PKG)
    return p


def _open(phone: Phone, name: str) -> None:
    """Open a contact's details through the search screen."""
    _tap(phone, "Search contacts")
    _type_into(phone, "query", name)
    phone.press_key("back")
    _tap(phone, name, rid="title")
    assert _template(phone) == "contacts.detail"


def test_create_contact_through_the_form(phone):
    s = phone.app_state(PKG)
    n = len(s.contacts)
    _tap(phone, "Create contact")
    assert phone.frame().state_id == "contacts.edit#create"
    _type_into(phone, "first", "Marta")
    _type_into(phone, "last", "Quintero")
    _type_into(phone, "phone", "(415) 555-0142")
    _type_into(phone, "email", "marta.q@example.com")
    phone.press_key("back")
    _tap(phone, "Work")
    _tap(phone, "Save")
    assert _template(phone) == "contacts.detail"
    assert _find(phone, "Marta Quintero", rid="name")
    assert CHECK["contact_exists"](s, "Marta Quintero", "4155550142")
    assert CHECK["contact_exists"](s, "marta quintero")
    assert CHECK["contact_email_is"](s, "Marta Quintero", "marta.q@example.com")
    assert CHECK["phone_number_saved"](s, "+1 415 555 0142"[3:])
    assert len(s.contacts) == n + 1 and s.contacts[-1].phone_type == "Work"
    phone.press_key("back")
    assert _template(phone) == "contacts.main"


def test_empty_form_is_not_saved(phone):
    s = phone.app_state(PKG)
    n = len(s.contacts)
    _tap(phone, "Create contact")
    _tap(phone, "Save")
    assert _template(phone) == "contacts.edit" and len(s.contacts) == n
    assert _find(phone, "Enter a name or a phone number")


def test_edit_prefills_and_updates(phone):
    s = phone.app_state(PKG)
    x = s.contacts[3]
    name = full_name(x)
    _open(phone, name)
    _tap(phone, "Edit contact")
    assert phone.frame().state_id == "contacts.edit"
    assert _find(phone, x.first, rid="first") and _find(phone, x.phone, rid="phone")
    _type_into(phone, "phone", "212-555-0199")
    _type_into(phone, "company", "Hooli")
    phone.press_key("back")
    _tap(phone, "Save")
    assert _template(phone) == "contacts.detail"
    assert CHECK["contact_phone_is"](s, name, "2125550199")
    assert CHECK["contact_company_is"](s, name, "Hooli")
    assert _find(phone, "212-555-0199")


def test_delete_through_menu_and_confirm(phone):
    s = phone.app_state(PKG)
    n = len(s.contacts)
    name = full_name(s.contacts[5])
    _open(phone, name)
    _tap(phone, "More options")
    assert _template(phone) == "contacts.detail_menu"
    _tap(phone, "Delete")
    assert _template(phone) == "contacts.delete_confirm"
    _tap(phone, "CANCEL")
    assert CHECK["contact_exists"](s, name)
    _tap(phone, "More options")
    _tap(phone, "Delete")
    _tap(phone, "DELETE")
    assert CHECK["contact_absent"](s, name) and CHECK["contact_count_is"](s, n - 1)
    assert _template(phone) == "contacts.search"  # back where the contact was opened from


def test_star_toggle_and_favorites_tab(phone):
    s = phone.app_state(PKG)
    x = next(c for c in s.contacts if not c.starred)
    name = full_name(x)
    _open(phone, name)
    _tap(phone, "Add to favorites")
    assert CHECK["contact_starred_is"](s, name, True)
    assert _find(phone, "Remove from favorites")
    phone.press_key("back")
    phone.press_key("back")
    _tap(phone, "Favorites", rid="tab")
    assert phone.frame().state_id == "contacts.main#favorites"
    assert name in _texts(phone, "title")
    for c in s.contacts:
        c.starred = False
    phone.press_key("back")
    phone.launch(PKG)
    assert phone.frame().state_id == "contacts.main#favorites-empty"


def test_search_filters_by_name_and_number(phone):
    s = phone.app_state(PKG)
    _tap(phone, "Search contacts")
    assert phone.frame().state_id == "contacts.search"
    x = s.contacts[0]
    _type_into(phone, "query", x.last)
    hits = _texts(phone, "title")
    assert full_name(x) in hits
    assert all(x.last.lower() in h.lower() for h in hits)
    assert len(hits) < len(s.contacts)
    phone.clear_text()
    phone.type_text(digits(x.phone)[-7:])
    assert full_name(x) in _texts(phone, "title")
    phone.clear_text()
    phone.type_text("zzzz")
    assert _texts(phone, "title") == [] and _find(phone, "No contacts found")


def test_list_is_sorted_with_headers_and_scrolls(phone):
    s = phone.app_state(PKG)
    assert len(s.contacts) > 12
    s.sort_by = "First name"
    phone.press_key("back")
    phone.launch(PKG)
    first_page = _texts(phone, "title")
    headers = _texts(phone, "header")
    assert headers == sorted(headers) and all(len(h) == 1 for h in headers)
    assert first_page == sorted(first_page, key=str.lower)
    phone.swipe(540, 1900, 540, 500)
    second = _texts(phone, "title")
    assert set(second) - set(first_page)
    # sort by last name through the menu
    _tap(phone, "More options")
    _tap(phone, "Sort by")
    _tap(phone, "Last name")
    assert CHECK["sort_by_is"](s, "Last name")
    lasts = [t.split()[-1] for t in _texts(phone, "title")]
    assert lasts == sorted(lasts, key=str.lower)


def test_label_choice_create_and_labels_page(phone):
    s = phone.app_state(PKG)
    x = next(c for c in s.contacts if c.label != "Work")
    name = full_name(x)
    _open(phone, name)
    _tap(phone, "Label", rid="title")
    assert _template(phone) == "contacts.label_choice"
    _tap(phone, "Work")
    assert CHECK["contact_has_label"](s, name, "Work")
    _tap(phone, "Label", rid="title")
    _tap(phone, "NEW LABEL")
    assert _template(phone) == "contacts.label_create"
    _type_into(phone, "name", "Neighbors")
    phone.press_key("enter")
    assert CHECK["label_exists"](s, "Neighbors") and CHECK["contact_has_label"](s, name, "Neighbors")
    for _ in range(3):
        phone.press_key("back")
    phone.launch(PKG)
    _tap(phone, "More options")
    _tap(phone, "Labels")
    assert _template(phone) == "contacts.labels"
    for _ in range(6):
        phone.swipe(540, 1900, 540, 500)
    assert "Neighbors (1)" in _texts(phone, "header") and name in _texts(phone, "title")


def test_settings_name_format_and_phone_numbers(phone):
    s = phone.app_state(PKG)
    _tap(phone, "More options")
    _tap(phone, "Settings")
    assert _template(phone) == "contacts.settings"
    _tap(phone, "Name format")
    _tap(phone, "Last name first")
    assert CHECK["name_format_is"](s, "Last name first")
    _tap(phone, "Show phone numbers")
    assert s.show_phones
    phone.press_key("back")
    titles = _texts(phone, "title")
    assert titles and all(", " in t for t in titles)
    assert _texts(phone, "summary")


def test_call_text_share_are_recorded(phone):
    s = phone.app_state(PKG)
    x = s.contacts[2]
    _open(phone, full_name(x))
    _tap(phone, x.phone)
    assert s.log[-1] == f"Called {full_name(x)}"
    assert _find(phone, f"Recent: Called {full_name(x)}")
    _tap(phone, "More options")
    _tap(phone, "Share")
    assert _template(phone) == "contacts.share"
    _tap(phone, "Copy to clipboard")
    assert x.phone in phone.s.clipboard and s.log[-1].startswith("Shared")


def test_checkers_catalog_and_determinism():
    assert len(CHECK) >= 6
    p = Phone(seed=0)
    x = p.app_state(PKG).contacts[0]
    assert Check(PKG, "contact_exists", (full_name(x), x.phone))(p)
    assert Check.from_dict({"app": PKG, "name": "contact_absent", "args": ["Nobody Here"]})(p)
    app = ContactsApp()
    known = template_ids()
    assert all(sc.template_id in known for sc in app.screens.values())
    assert len({sc.kind for sc in app.screens.values()}) >= 6
    assert 20 <= len(p.app_state(PKG).contacts) <= 40

    def run() -> tuple[bytes, str]:
        ph = Phone(seed=9)
        random_walk(ph, PKG, 120, random.Random("contacts"))
        return ph.screenshot(), ph.hierarchy()

    assert run() == run()
    assert Phone(seed=1).app_state(PKG) != Phone(seed=2).app_state(PKG)
