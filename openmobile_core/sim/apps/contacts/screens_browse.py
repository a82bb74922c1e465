"""Contacts' browsing screens: the contact list and favorites tabs, the overflow menu, the search, a
contact's page with call/text/email, its options menu, deleting and sharing it."""

from __future__ import annotations

from collections.abc import Callable

import openmobile_core.sim.apps.contacts.state as D
from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.contacts.state import Contact, ContactsState
from openmobile_core.sim.apps.contacts.widgets import contact_row
from openmobile_core.sim.patterns import confirm_dialog, mark_message, menu_screen, opens
from openmobile_core.sim.views import View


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


def detail(app: App) -> None:
    @app.screen(
        "detail",
        title="Contact details",
        kind="detail",
        activity="com.android.contacts.quickcontact.QuickContactActivity",
        funcs=[
            ("name", "Name", "The contact's name and company", "data"),
            ("star", "Favorite", "Add the contact to favorites or remove it"),
            ("edit", "Edit contact", "Edit the contact's name, phone, email and company"),
            ("more", "More options", "Open the menu with Share, Change label and Delete"),
            ("call", "Call", "Call the contact's phone number", "data"),
            ("text", "Text", "Send a text message to the contact", "data"),
            ("email", "Email", "Email the contact", "data"),
            ("company", "Company", "The company the contact works for", "data"),
            ("notes", "Notes", "Notes saved with the contact", "data"),
            ("label", "Label", "The contact's label; tap to change it"),
        ],
    )
    def build(c: Ctx) -> None:
        s: ContactsState = c.state
        x = D.find(s, c.arg("cid"))
        if x is None:
            c.ui.app_bar("Contact", back=c.back())
            c.ui.empty("This contact was deleted")
            return

        def star() -> None:
            x.starred = not x.starred

        c.ui.app_bar(
            "",
            back=c.back(),
            actions=(
                ("star", "Remove from favorites" if x.starred else "Add to favorites", star, c.f("star")),
                ("edit", "Edit contact", c.go("edit", cid=x.id), c.f("edit")),
                ("more", "More options", c.go("detail_menu", cid=x.id), c.f("more")),
            ),
        )
        with c.ui.scroll("detail"):
            _heading(c, x)
            _contact_info(c, x)


def _heading(c: Ctx, x: Contact) -> None:
    """The photo, the name in the chosen format, and the company and favorite mark under it."""
    s: ContactsState = c.state
    top = c.ui.y + 10
    c.ui.add(
        View(
            "icon",
            "android.widget.ImageView",
            (T.WIDTH // 2 - 110, top, T.WIDTH // 2 + 110, top + 220),
            desc="Contact photo",
            rid=c.ui.rid("photo"),
            style={"icon": "person"},
        )
    )
    c.ui.y += 240
    c.ui.text(
        D.display_name(x, s.name_format),
        size=T.TITLE + 8,
        h=120,
        bold=True,
        align="center",
        rid="name",
        func=c.f("name"),
    )
    sub = " · ".join(p for p in (x.company, "Favorite" if x.starred else "") if p)
    if sub:
        c.ui.text(sub, size=T.SMALL, color=T.TEXT2, align="center", rid="subtitle")
    c.ui.spacer(20)


def _contact_info(c: Ctx, x: Contact) -> None:
    """Call, text and email rows (each logged when tapped), company, notes, label, the last action."""
    s: ContactsState = c.state
    name = D.full_name(x) or x.phone

    def log(verb: str) -> Callable[[], None]:
        return lambda: s.log.append(f"{verb} {name}")

    c.ui.header("Contact info")
    if x.phone:
        c.ui.row(
            x.phone,
            f"Call · {x.phone_type}",
            on_click=log("Called"),
            func=c.f("call"),
            rid="call",
            icon="call",
        )
        c.ui.row(
            f"Text {x.phone}",
            "Send a message",
            on_click=log("Texted"),
            func=c.f("text"),
            rid="sms",
            icon="message",
        )
    if x.email:
        c.ui.row(x.email, "Email", on_click=log("Emailed"), func=c.f("email"), rid="email", icon="send")
    if x.company:
        c.ui.row("Company", x.company, func=c.f("company"), rid="company")
    if x.notes:
        c.ui.row("Notes", x.notes, func=c.f("notes"), rid="notes")
    c.ui.row(
        "Label",
        x.label or "No label",
        on_click=c.go("label_choice", cid=x.id),
        func=c.f("label"),
        rid="label",
    )
    last = next((e for e in reversed(s.log) if e.endswith(f" {name}")), "")
    if last:
        c.ui.text(f"Recent: {last}", size=T.SMALL, color=T.TEXT2, rid="recent")


def _this(c: Ctx) -> dict[str, int]:
    return {"cid": c.arg("cid")}


def detail_menu(app: App) -> None:
    menu_screen(
        app,
        "detail_menu",
        title="Contact options",
        items=[
            ("share", "Share", "Share the contact with another app", opens("share", _this)),
            ("label", "Change label", "Put the contact under a label", opens("label_choice", _this)),
            ("delete", "Delete", "Delete this contact", opens("delete_confirm", _this)),
        ],
    )


def _doomed(c: Ctx) -> str:
    x = D.find(c.state, c.arg("cid"))
    return f"{D.full_name(x) or x.phone} will be deleted from this device" if x else ""


def _delete(c: Ctx) -> None:
    x = D.find(c.state, c.arg("cid"))
    if x is not None:
        c.state.contacts.remove(x)
        c.pop()  # the deleted contact's details


def delete_confirm(app: App) -> None:
    confirm_dialog(
        app,
        "delete_confirm",
        title="Delete contact",
        confirm="Permanently delete the selected contact",
        cancel="Keep the contact",
        subject=("which", "Contact", "The name of the contact about to be deleted"),
        heading="Delete this contact?",
        message=_doomed,
        on_confirm=_delete,
    )


def share(app: App) -> None:
    @app.screen(
        "share",
        title="Share contact",
        kind="dialog",
        overlay=True,
        funcs=[
            ("target", "Share with", "Send the contact card to this app"),
            ("cancel", "Cancel", "Close without sharing"),
            ("card", "Contact card", "The name and number being shared", "data"),
        ],
    )
    def build(c: Ctx) -> None:
        s: ContactsState = c.state
        x = D.find(s, c.arg("cid"))

        def send(target: str) -> Callable[[], None]:
            def handler() -> None:
                if x is not None:
                    if target == "Copy to clipboard":
                        c.phone.set_clipboard(f"{D.full_name(x)}\n{x.phone}".strip())
                    s.log.append(f"Shared {D.full_name(x) or x.phone} via {target}")
                c.pop()

            return handler

        card = c.ui.dialog(
            "Share contact",
            message=_card_text(x),
            items=[(t, send(t), c.f("target")) for t in D.SHARE_TARGETS],
            buttons=[("Cancel", c.back(), c.f("cancel"))],
        )
        mark_message(card, c.f("card"))


def _card_text(x: Contact | None) -> str:
    """What sharing ``x`` sends: name and number."""
    if x is None:
        return ""
    return f"{D.full_name(x)} · {x.phone}" if x.phone else D.full_name(x)
