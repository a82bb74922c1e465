"""Contacts' create/edit form, the labels page with its choice and create dialogs, and the settings
page with its sort and name-format dialogs."""

from __future__ import annotations

from collections.abc import Callable

import openmobile_core.sim.apps.contacts.state as D
from openmobile_core.sim import theme as T
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.contacts.state import Contact, ContactsState
from openmobile_core.sim.apps.contacts.widgets import contact_row
from openmobile_core.sim.patterns import choice_dialog, switch, text_dialog


def edit(app: App) -> None:
    @app.screen(
        "edit",
        title="Edit contact",
        kind="form",
        activity="com.android.contacts.activities.ContactEditorActivity",
        funcs=[
            ("first", "First name", "Type the contact's first name"),
            ("last", "Last name", "Type the contact's last name"),
            ("company", "Company", "Type the company the contact works for"),
            ("phone", "Phone", "Type the contact's phone number"),
            ("phone_type", "Phone label", "Choose whether the number is mobile, home or work"),
            ("email", "Email", "Type the contact's email address"),
            ("notes", "Notes", "Type notes about the contact"),
            ("save", "Save", "Save the contact"),
            ("cancel", "Cancel", "Discard the changes and go back"),
        ],
        state_key=lambda c: "" if c.arg("cid") is not None else "create",
    )
    def build(c: Ctx) -> None:
        s: ContactsState = c.state
        x = D.find(s, c.arg("cid"))
        editing = c.arg("cid") is not None
        if editing and x is None:
            c.ui.app_bar("Edit contact", back=c.back())
            c.ui.empty("This contact was deleted")
            return
        ptype = c.arg("ptype", x.phone_type if x else "Mobile")

        def save() -> None:
            vals = {k: " ".join(c.form(k).split()) for k in ("first", "last", "company", "phone", "email")}
            notes = c.form("notes").strip()
            if not (vals["first"] or vals["last"] or vals["phone"]):
                c.set_arg("error", True)
                return
            if x is None:
                new = Contact(s.next_id, vals["first"], vals["last"], vals["phone"], ptype, vals["email"])
                new.company, new.notes = vals["company"], notes
                s.contacts.append(new)
                s.next_id += 1
                c.replace("detail", cid=new.id)
                return
            x.first, x.last, x.company = vals["first"], vals["last"], vals["company"]
            x.phone, x.phone_type, x.email, x.notes = vals["phone"], ptype, vals["email"], notes
            c.pop()

        c.ui.app_bar(
            "Edit contact" if editing else "Create contact",
            back=c.back(),
            actions=(("check", "Save", save, c.f("save")),),
        )
        with c.ui.scroll("editor"):
            if c.arg("error"):
                c.ui.text("Enter a name or a phone number", size=T.SMALL, color=T.DANGER, rid="error")
            c.ui.field("first", "First name", value=x.first if x else "", func=c.f("first"))
            c.ui.field("last", "Last name", value=x.last if x else "", func=c.f("last"))
            c.ui.field("company", "Company", value=x.company if x else "", func=c.f("company"))
            c.ui.field("phone", "Phone", value=x.phone if x else "", hint="Phone number", func=c.f("phone"))

            def pick(i: int) -> Callable[[], None]:
                return lambda: c.set_arg("ptype", D.PHONE_TYPES[i])

            c.ui.chips(D.PHONE_TYPES, D.PHONE_TYPES.index(ptype), pick, func=c.f("phone_type"))
            c.ui.field("email", "Email", value=x.email if x else "", func=c.f("email"))
            c.ui.field(
                "notes", "Notes", value=x.notes if x else "", multiline=True, lines=3, func=c.f("notes")
            )
            c.ui.buttons([("Save", save, c.f("save")), ("Cancel", c.back(), c.f("cancel"))])


def labels(app: App) -> None:
    @app.screen(
        "labels",
        title="Labels",
        kind="list",
        funcs=[
            ("member", "Label member", "A contact under this label; open it", "data"),
            ("label", "Label", "A label with its number of contacts", "data"),
            ("create", "Create label", "Create a new label"),
        ],
    )
    def build(c: Ctx) -> None:
        s: ContactsState = c.state
        c.ui.app_bar(
            "Labels", back=c.back(), actions=(("plus", "Create label", c.go("label_create"), c.f("create")),)
        )
        with c.ui.scroll("label_list"):
            for label in s.labels:
                members = sorted(
                    (x for x in s.contacts if x.label == label), key=lambda x: D.sort_key(x, s.sort_by)
                )
                head = c.ui.header(f"{label} ({len(members)})")
                head.func = c.f("label")
                if not members:
                    c.ui.text("No contacts", size=T.SMALL, color=T.TEXT2, rid="no_members")
                for x in members:
                    contact_row(c, x, x.phone, "member", rid="member_row")
            c.ui.row("Create label", on_click=c.go("label_create"), func=c.f("create"), icon="plus")


def label_choice(app: App) -> None:
    @app.screen(
        "label_choice",
        title="Choose label",
        kind="dialog",
        overlay=True,
        funcs=[
            ("option", "Label", "Put the contact under this label (or no label)"),
            ("new", "New label", "Create a new label for this contact"),
            ("cancel", "Cancel", "Keep the current label"),
        ],
    )
    def build(c: Ctx) -> None:
        s: ContactsState = c.state
        x = D.find(s, c.arg("cid"))
        options = ["", *s.labels][:10]

        def pick(label: str) -> Callable[[], None]:
            def handler() -> None:
                if x is not None:
                    x.label = label
                c.pop()

            return handler

        current = x.label if x else ""
        c.ui.dialog(
            "Choose label",
            items=[(o or "No label", pick(o), c.f("option")) for o in options],
            choice=options.index(current) if current in options else -1,
            buttons=[
                ("Cancel", c.back(), c.f("cancel")),
                ("New label", lambda: c.replace("label_create", cid=c.arg("cid")), c.f("new")),
            ],
        )


def label_create(app: App) -> None:
    text_dialog(
        app,
        "label_create",
        title="Create label",
        field=("name", "Label name", "Type the name of the new label"),
        ok="Create the label",
        cancel="Close without creating a label",
        on_ok=_create_label,
    )


def settings(app: App) -> None:
    @app.screen(
        "settings",
        title="Settings",
        kind="settings",
        activity="com.android.contacts.preference.ContactsPreferenceActivity",
        funcs=[
            ("sort", "Sort by", "Choose whether contacts are sorted by first or last name"),
            ("format", "Name format", "Choose whether the first or the last name is shown first"),
            ("phones", "Show phone numbers", "Show each contact's phone number in the list"),
            ("account", "Default account", "The account new contacts are saved to", "data"),
            ("about", "About Contacts", "The app version", "data"),
        ],
    )
    def build(c: Ctx) -> None:
        s: ContactsState = c.state
        c.ui.app_bar("Settings", back=c.back())
        with c.ui.scroll("settings_list"):
            c.ui.header("Display options")
            c.ui.row("Sort by", s.sort_by, on_click=c.go("sort_by"), func=c.f("sort"))
            c.ui.row("Name format", s.name_format, on_click=c.go("name_format"), func=c.f("format"))
            switch(c, "Show phone numbers", "show_phones", "phones", subtitle="In the contact list")
            c.ui.header("Edit contacts")
            c.ui.row("Default account for new contacts", s.account, func=c.f("account"))
            c.ui.header("About")
            c.ui.row("About Contacts", "Version 4.22.37", func=c.f("about"))


def sort_by(app: App) -> None:
    choice_dialog(
        app,
        "sort_by",
        title="Sort by",
        options=D.SORT_OPTIONS,
        attr="sort_by",
        what="the name contacts are sorted by",
    )


def name_format(app: App) -> None:
    choice_dialog(
        app,
        "name_format",
        title="Name format",
        options=D.FORMAT_OPTIONS,
        attr="name_format",
        what="the order of first and last name",
    )


def _create_label(c: Ctx, text: str) -> bool:
    s: ContactsState = c.state
    name = " ".join(text.split())
    if not name:
        return False
    if name not in s.labels:
        s.labels.append(name)
    x = D.find(s, c.arg("cid"))
    if x is not None:
        x.label = name
    return True
