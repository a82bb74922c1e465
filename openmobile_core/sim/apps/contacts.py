"""Contacts (``com.google.android.contacts``): the contact list with letter headers, favorites,
search, contact details with call/text/email, delete and share; the edit form, labels and
settings live in ``contacts_screens``, the state and seed data in ``contacts_data``.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from datetime import datetime

from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps import contacts_data as D
from openmobile_core.sim.apps.contacts_data import Contact, ContactsState
from openmobile_core.sim.apps.contacts_screens import contact_row, register_forms
from openmobile_core.sim.patterns import confirm_dialog, mark_message, menu_screen, opens
from openmobile_core.sim.views import View


def _main_key(c: Ctx) -> str:
    s: ContactsState = c.state
    if s.tab == "favorites":
        return "favorites" if any(x.starred for x in s.contacts) else "favorites-empty"
    return "contacts" if s.contacts else "contacts-empty"


class ContactsApp(App):
    package = "com.google.android.contacts"
    key = "contacts"
    label = "Contacts"
    launch_screen = "main"
    main_activity = "com.android.contacts.activities.PeopleActivity"
    icon_color = (26, 115, 232)

    def initial_state(self, rng: random.Random, now: datetime) -> ContactsState:
        return D.initial_state(rng, now)

    def register(self) -> None:
        self._register_list()
        self._register_detail()
        register_forms(self)

    # list, favorites, search ----------------------------------------------------------------------
    def _register_list(self) -> None:
        @self.screen(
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
            state_key=_main_key,
        )
        def main(c: Ctx) -> None:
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
                stars = [x for x in people if x.starred]
                if not stars:
                    c.ui.empty("No favorites yet. Tap the star on a contact to add it here.")
                with c.ui.scroll("favorites_list"):
                    for x in stars:
                        contact_row(c, x, x.phone, "favorite", rid="favorite_row", icon="star")
                    c.ui.spacer(220)
            else:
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
            c.ui.fab("Create contact", c.go("edit"), func=c.f("create"))

        menu_screen(
            self,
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

        @self.screen(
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
        def search(c: Ctx) -> None:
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

    # details, menu, delete, share -----------------------------------------------------------------
    def _register_detail(self) -> None:
        @self.screen(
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
        def detail(c: Ctx) -> None:
            s: ContactsState = c.state
            x = D.find(s, c.arg("cid"))
            if x is None:
                c.ui.app_bar("Contact", back=c.back())
                c.ui.empty("This contact was deleted")
                return
            name = D.full_name(x) or x.phone

            def star() -> None:
                x.starred = not x.starred

            def log(verb: str) -> Callable[[], None]:
                return lambda: s.log.append(f"{verb} {name}")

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
                    c.ui.row(
                        x.email, "Email", on_click=log("Emailed"), func=c.f("email"), rid="email", icon="send"
                    )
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

        def this(c: Ctx) -> dict[str, int]:
            return {"cid": c.arg("cid")}

        menu_screen(
            self,
            "detail_menu",
            title="Contact options",
            items=[
                ("share", "Share", "Share the contact with another app", opens("share", this)),
                ("label", "Change label", "Put the contact under a label", opens("label_choice", this)),
                ("delete", "Delete", "Delete this contact", opens("delete_confirm", this)),
            ],
        )

        def doomed(c: Ctx) -> str:
            x = D.find(c.state, c.arg("cid"))
            return f"{D.full_name(x) or x.phone} will be deleted from this device" if x else ""

        def delete(c: Ctx) -> None:
            x = D.find(c.state, c.arg("cid"))
            if x is not None:
                c.state.contacts.remove(x)
                c.pop()  # the deleted contact's details

        confirm_dialog(
            self,
            "delete_confirm",
            title="Delete contact",
            confirm="Permanently delete the selected contact",
            cancel="Keep the contact",
            subject=("which", "Contact", "The name of the contact about to be deleted"),
            heading="Delete this contact?",
            message=doomed,
            on_confirm=delete,
        )

        @self.screen(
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
        def share(c: Ctx) -> None:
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
                message=_card(x),
                items=[(t, send(t), c.f("target")) for t in D.SHARE_TARGETS],
                buttons=[("Cancel", c.back(), c.f("cancel"))],
            )
            mark_message(card, c.f("card"))

    def checkers(self) -> dict[str, Callable[..., bool]]:
        def one(s: ContactsState, name: str, test: Callable[[Contact], bool]) -> bool:
            return any(test(x) for x in D.named(s, name))

        return {
            "contact_exists": lambda s, name, phone=None: one(
                s, name, lambda x: phone is None or D.digits(x.phone) == D.digits(phone)
            ),
            "contact_absent": lambda s, name: not D.named(s, name),
            "contact_phone_is": lambda s, name, phone: one(
                s, name, lambda x: D.digits(x.phone) == D.digits(phone)
            ),
            "contact_email_is": lambda s, name, email: one(
                s, name, lambda x: x.email.lower() == str(email).lower()
            ),
            "contact_company_is": lambda s, name, company: one(s, name, lambda x: x.company == company),
            "contact_starred_is": lambda s, name, on: one(s, name, lambda x: x.starred == on),
            "contact_has_label": lambda s, name, label: one(s, name, lambda x: x.label == label),
            "phone_number_saved": lambda s, phone: any(
                D.digits(x.phone) == D.digits(phone) for x in s.contacts
            ),
            "label_exists": lambda s, label: label in s.labels,
            "contact_count_is": lambda s, n: len(s.contacts) == n,
            "sort_by_is": lambda s, value: s.sort_by == value,
            "name_format_is": lambda s, value: s.name_format == value,
        }


def _card(x: Contact | None) -> str:
    if x is None:
        return ""
    return f"{D.full_name(x)} · {x.phone}" if x.phone else D.full_name(x)
