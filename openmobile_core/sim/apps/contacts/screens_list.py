"""Contacts' list screens: the contact list and favorites tabs, the overflow menu, and the search."""

from __future__ import annotations

from collections.abc import Callable

import openmobile_core.sim.apps.contacts.state as D
from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.contacts.state import Contact, ContactsState
from openmobile_core.sim.apps.contacts.widgets import contact_row
from openmobile_core.sim.patterns import menu_screen, opens


def main_key(c: Ctx) -> str:
    s: ContactsState = c.state
    if s.tab == "favorites":
        return "favorites" if any(x.starred for x in s.contacts) else "favorites-empty"
    return "contacts" if s.contacts else "contacts-empty"


def main(app: App) -> None:
    @app.screen(
        "main",
        title="Contacts",
        kind="list",
        funcs=[
            ("search", "Search contacts", "Open the search to find contacts by name, number or email"),
            ("more", "More options", "Open the menu with Labels, Sort by and Settings"),
            ("tab", "Tabs", "Switch between all contacts and favorites"),
            ("contact", "Contact", "A saved contact; open it to see the details", "data"),
            ("favorite", "Favorite", "A starred contact; open it to see the details", "data"),
            ("count", "Contact count", "How many contacts are saved", "data"),
            ("create", "Create contact", "Create a new contact"),
        ],
        state_key=main_key,
    )
    def build(c: Ctx) -> None:
        s: ContactsState = c.state
        c.ui.app_bar(
            "Contacts",
            actions=(
                ("search", "Search contacts", c.go("search"), c.f("search")),
                ("more", "More options", c.go("main_menu"), c.f("more")),
            ),
        )
        tabs = ["contacts", "favorites"]

        def select(i: int) -> Callable[[], None]:
            return lambda: setattr(s, "tab", tabs[i])

        c.ui.tabs(["Contacts", "Favorites"], int(s.tab == "favorites"), select, func=c.f("tab"))
        people = sorted(s.contacts, key=lambda x: D.sort_key(x, s.sort_by))
        if s.tab == "favorites":
            favorites_tab(c, people)
        else:
            contacts_tab(c, people)
        c.ui.fab("Create contact", c.go("edit"), func=c.f("create"))


def favorites_tab(c: Ctx, people: list[Contact]) -> None:
    stars = [x for x in people if x.starred]
    if not stars:
        c.ui.empty("No favorites yet. Tap the star on a contact to add it here.")
    with c.ui.scroll("favorites_list"):
        for x in stars:
            contact_row(c, x, x.phone, "favorite", rid="favorite_row", icon="star")
        c.ui.spacer(220)


def contacts_tab(c: Ctx, people: list[Contact]) -> None:
    s: ContactsState = c.state
    c.ui.text(
        f"{len(people)} contacts" if people else "No contacts",
        size=T.SMALL,
        color=T.TEXT2,
        rid="count",
        func=c.f("count"),
    )
    with c.ui.scroll("contact_list"):
        current = None
        for x in people:
            head = D.letter(x, s.sort_by)
            if head != current:
                c.ui.header(head)
                current = head
            contact_row(c, x, x.phone if s.show_phones else "", "contact", rid="contact_row")
        c.ui.spacer(220)


def main_menu(app: App) -> None:
    menu_screen(
        app,
        "main_menu",
        items=[
            ("labels", "Labels", "Open the labels and the contacts in each", opens("labels")),
            (
                "sort",
                "Sort by",
                "Choose whether contacts are sorted by first or last name",
                opens("sort_by"),
            ),
            ("settings", "Settings", "Open the contacts settings", opens("settings")),
        ],
    )


def search(app: App) -> None:
    @app.screen(
        "search",
        title="Search contacts",
        kind="search",
        funcs=[
            ("query", "Search field", "Type a name, phone number or email to filter contacts"),
            ("result", "Matching contact", "A contact matching the search; open it", "data"),
            ("clear", "Clear", "Clear the search text"),
        ],
        state_key=lambda c: "query" if c.form("query").strip() else "",
    )
    def build(c: Ctx) -> None:
        s: ContactsState = c.state
        c.ui.app_bar(
            "Search contacts",
            back=c.back(),
            actions=(("close", "Clear search", lambda: c.set_form("query", ""), c.f("clear")),),
        )
        c.ui.field("query", "Search contacts", hint="Search contacts", func=c.f("query"))
        q = c.form("query")
        hits = sorted((x for x in s.contacts if D.matches(x, q)), key=lambda x: D.sort_key(x, s.sort_by))
        with c.ui.scroll("results"):
            if not q.strip():
                c.ui.empty("Search by name, phone number or email")
            elif not hits:
                c.ui.empty("No contacts found")
            else:
                c.ui.header(f"{len(hits)} found")
            for x in hits:
                contact_row(c, x, f"{x.phone_type} {x.phone}", "result", rid="result")
