"""The simulated Contacts app: create/read/update/delete through taps and typing, favorites,
search filtering, labels, sort order, scrolling and checkers."""

from __future__ import annotations

import random

import pytest

from openmobile_core.sim.apps.contacts import ContactsApp
from openmobile_core.sim.apps.contacts.state import digits, full_name
from openmobile_core.sim.catalog import template_ids
from openmobile_core.sim.checks import Check
from openmobile_core.sim.phone import Phone
from openmobile_core.sim.walk import random_walk
from tests.sim_driver import SimDriver

PKG = "com.google.android.contacts"
CHECK = ContactsApp().checkers()


@pytest.fixture
def phone() -> Phone:
    p = Phone(seed=0)
    p.launch(PKG)
    return p


@pytest.fixture
def d(phone: Phone) -> SimDriver:
    return SimDriver(phone, PKG)


def _open(d: SimDriver, name: str) -> None:
    """Open a contact's details through the search screen."""
    d.tap("Search contacts")
    d.type_into("query", name)
    d.phone.press_key("back")
    d.tap(name, rid="title")
    assert d.template() == "contacts.detail"


def test_create_contact_through_the_form(phone, d):
    s = phone.app_state(PKG)
    n = len(s.contacts)
    d.tap("Create contact")
    assert d.state_id() == "contacts.edit#create"
    d.type_into("first", "Marta")
    d.type_into("last", "Quintero")
    d.type_into("phone", "(415) 555-0142")
    d.type_into("email", "marta.q@example.com")
    phone.press_key("back")
    d.tap("Work")
    d.tap("Save")
    assert d.template() == "contacts.detail"
    assert d.get("Marta Quintero", rid="name")
    assert CHECK["contact_exists"](s, "Marta Quintero", "4155550142")
    assert CHECK["contact_exists"](s, "marta quintero")
    assert CHECK["contact_email_is"](s, "Marta Quintero", "marta.q@example.com")
    assert CHECK["phone_number_saved"](s, "+1 415 555 0142"[3:])
    assert len(s.contacts) == n + 1 and s.contacts[-1].phone_type == "Work"
    phone.press_key("back")
    assert d.template() == "contacts.main"


def test_empty_form_is_not_saved(phone, d):
    s = phone.app_state(PKG)
    n = len(s.contacts)
    d.tap("Create contact")
    d.tap("Save")
    assert d.template() == "contacts.edit" and len(s.contacts) == n
    assert d.get("Enter a name or a phone number")


def test_edit_prefills_and_updates(phone, d):
    s = phone.app_state(PKG)
    x = s.contacts[3]
    name = full_name(x)
    _open(d, name)
    d.tap("Edit contact")
    assert d.state_id() == "contacts.edit"
    assert d.get(x.first, rid="first") and d.get(x.phone, rid="phone")
    d.type_into("phone", "212-555-0199")
    d.type_into("company", "Hooli")
    phone.press_key("back")
    d.tap("Save")
    assert d.template() == "contacts.detail"
    assert CHECK["contact_phone_is"](s, name, "2125550199")
    assert CHECK["contact_company_is"](s, name, "Hooli")
    assert d.get("212-555-0199")


def test_delete_through_menu_and_confirm(phone, d):
    s = phone.app_state(PKG)
    n = len(s.contacts)
    name = full_name(s.contacts[5])
    _open(d, name)
    d.tap("More options")
    assert d.template() == "contacts.detail_menu"
    d.tap("Delete")
    assert d.template() == "contacts.delete_confirm"
    d.tap("CANCEL")
    assert CHECK["contact_exists"](s, name)
    d.tap("More options")
    d.tap("Delete")
    d.tap("DELETE")
    assert CHECK["contact_absent"](s, name) and CHECK["contact_count_is"](s, n - 1)
    assert d.template() == "contacts.search"  # back where the contact was opened from


def test_star_toggle_and_favorites_tab(phone, d):
    s = phone.app_state(PKG)
    x = next(c for c in s.contacts if not c.starred)
    name = full_name(x)
    _open(d, name)
    d.tap("Add to favorites")
    assert CHECK["contact_starred_is"](s, name, True)
    assert d.get("Remove from favorites")
    phone.press_key("back")
    phone.press_key("back")
    d.tap("Favorites", rid="tab")
    assert d.state_id() == "contacts.main#favorites"
    assert name in d.content_texts("title")
    for c in s.contacts:
        c.starred = False
    phone.press_key("back")
    phone.launch(PKG)
    assert d.state_id() == "contacts.main#favorites-empty"


def test_search_filters_by_name_and_number(phone, d):
    s = phone.app_state(PKG)
    d.tap("Search contacts")
    assert d.state_id() == "contacts.search"
    x = s.contacts[0]
    d.type_into("query", x.last)
    hits = d.content_texts("title")
    assert full_name(x) in hits
    assert all(x.last.lower() in h.lower() for h in hits)
    assert len(hits) < len(s.contacts)
    phone.clear_text()
    phone.type_text(digits(x.phone)[-7:])
    assert full_name(x) in d.content_texts("title")
    phone.clear_text()
    phone.type_text("zzzz")
    assert d.content_texts("title") == [] and d.get("No contacts found")


def test_list_is_sorted_with_headers_and_scrolls(phone, d):
    s = phone.app_state(PKG)
    assert len(s.contacts) > 12
    s.sort_by = "First name"
    phone.press_key("back")
    phone.launch(PKG)
    first_page = d.content_texts("title")
    headers = d.content_texts("header")
    assert headers == sorted(headers) and all(len(h) == 1 for h in headers)
    assert first_page == sorted(first_page, key=str.lower)
    phone.swipe(540, 1900, 540, 500)
    second = d.content_texts("title")
    assert set(second) - set(first_page)
    # sort by last name through the menu
    d.tap("More options")
    d.tap("Sort by")
    d.tap("Last name")
    assert CHECK["sort_by_is"](s, "Last name")
    lasts = [t.split()[-1] for t in d.content_texts("title")]
    assert lasts == sorted(lasts, key=str.lower)


def test_label_choice_create_and_labels_page(phone, d):
    s = phone.app_state(PKG)
    x = next(c for c in s.contacts if c.label != "Work")
    name = full_name(x)
    _open(d, name)
    d.tap("Label", rid="title")
    assert d.template() == "contacts.label_choice"
    d.tap("Work")
    assert CHECK["contact_has_label"](s, name, "Work")
    d.tap("Label", rid="title")
    d.tap("NEW LABEL")
    assert d.template() == "contacts.label_create"
    d.tap(rid="name", editable=True)  # the dialog's field, not the contact's name under it
    phone.type_text("Neighbors")
    phone.press_key("enter")
    assert CHECK["label_exists"](s, "Neighbors") and CHECK["contact_has_label"](s, name, "Neighbors")
    for _ in range(3):
        phone.press_key("back")
    phone.launch(PKG)
    d.tap("More options")
    d.tap("Labels")
    assert d.template() == "contacts.labels"
    for _ in range(6):
        phone.swipe(540, 1900, 540, 500)
    assert "Neighbors (1)" in d.content_texts("header") and name in d.content_texts("title")


def test_settings_name_format_and_phone_numbers(phone, d):
    s = phone.app_state(PKG)
    d.tap("More options")
    d.tap("Settings")
    assert d.template() == "contacts.settings"
    d.tap("Name format")
    d.tap("Last name first")
    assert CHECK["name_format_is"](s, "Last name first")
    d.tap("Show phone numbers")
    assert s.show_phones
    phone.press_key("back")
    titles = d.content_texts("title")
    assert titles and all(", " in t for t in titles)
    assert d.content_texts("summary")


def test_call_text_share_are_recorded(phone, d):
    s = phone.app_state(PKG)
    x = s.contacts[2]
    _open(d, full_name(x))
    d.tap(x.phone)
    assert s.log[-1] == f"Called {full_name(x)}"
    assert d.get(f"Recent: Called {full_name(x)}")
    d.tap("More options")
    d.tap("Share")
    assert d.template() == "contacts.share"
    d.tap("Copy to clipboard")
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
