"""Offline task recipes for Contacts: creating, editing, deleting, favourites, labels, settings, lookups."""

from __future__ import annotations

from openmobile_core.llm.offline.recipes.base import Draft, RecipeCtx, q, recipe
from openmobile_core.sim.apps.contacts.state import FORMAT_OPTIONS, SORT_OPTIONS, full_name

_NEW_PEOPLE = [
    ("Priya Raman", "(415) 555-0182", "priya.raman@example.com", "Northwind"),
    ("Tomas Lindqvist", "(206) 555-0137", "tomas.l@example.com", "Globex"),
    ("Grace Okonkwo", "(312) 555-0166", "grace.okonkwo@example.com", "Initech"),
    ("Diego Alvarez", "(646) 555-0119", "diego.alvarez@example.com", "Umbrella Labs"),
    ("Hana Suzuki", "(503) 555-0173", "hana.suzuki@example.com", "Stark Studio"),
]
_NEW_LABELS = ["Neighbors", "Climbing buddies", "Parents group", "Clients"]


def _names(c: RecipeCtx) -> list[str]:
    return [full_name(x) for x in c.state.contacts if full_name(x)]


@recipe("contacts.create", "create", "add", "new contact", "contact", "save")
def create(c: RecipeCtx) -> Draft | None:
    taken = {n.lower() for n in _names(c)}
    free = [p for p in _NEW_PEOPLE if p[0].lower() not in taken]
    name, phone, email, company = c.pick(free)
    return Draft(
        f"Add a new contact {q(name)} with mobile number {phone}, email {email} and company {q(company)}.",
        "The contact form has name, phone, email and company fields.",
        (
            ("contact_exists", (name, phone)),
            ("contact_email_is", (name, email)),
            ("contact_company_is", (name, company)),
        ),
    )


@recipe("contacts.delete", "delete", "remove", "contact")
def delete(c: RecipeCtx) -> Draft | None:
    name = c.pick(_names(c))
    return Draft(
        f"Delete {q(name)} from my contacts.",
        f"{name} is in the contact list.",
        (("contact_absent", (name,)), ("contact_count_is", (len(c.state.contacts) - 1,))),
    )


@recipe("contacts.new_number", "edit", "phone", "number", "contact")
def new_number(c: RecipeCtx) -> Draft | None:
    name = c.pick(_names(c))
    phone = f"(650) 555-01{c.rng.randrange(10, 99)}"
    return Draft(
        f"{q(name)} got a new phone number: update their contact to {phone}.",
        "Contacts can be edited from their detail page.",
        (("contact_phone_is", (name, phone)),),
    )


@recipe("contacts.favourites", "favorite", "favourite", "star", "favorites")
def favourites(c: RecipeCtx) -> Draft | None:
    plain = [full_name(x) for x in c.state.contacts if not x.starred and full_name(x)]
    if len(plain) < 2:
        return None
    a, b = c.sample(plain, 2)
    return Draft(
        f"Mark both {q(a)} and {q(b)} as favourite contacts.",
        "The star on a contact's page adds it to Favorites.",
        (("contact_starred_is", (a, True)), ("contact_starred_is", (b, True))),
    )


@recipe("contacts.label", "label", "group", "contact")
def label(c: RecipeCtx) -> Draft | None:
    name = c.pick(_names(c))
    person = next(x for x in c.state.contacts if full_name(x) == name)
    choice = c.pick([lb for lb in c.state.labels if lb != person.label])
    return Draft(
        f"Put {q(name)} under the {q(choice)} label.",
        "Each contact can carry one label.",
        (("contact_has_label", (name, choice)),),
    )


@recipe("contacts.new_label", "label", "create label", "group")
def new_label(c: RecipeCtx) -> Draft | None:
    new = c.fresh(_NEW_LABELS, c.state.labels)
    if new is None:
        return None
    name = c.pick(_names(c))
    return Draft(
        f"Create a contact label called {q(new)} and assign {q(name)} to it.",
        "Labels can be created while editing a contact.",
        (("label_exists", (new,)), ("contact_has_label", (name, new))),
    )


@recipe("contacts.display", "settings", "sort", "name format", "display")
def display(c: RecipeCtx) -> Draft | None:
    sort = c.pick([s for s in SORT_OPTIONS if s != c.state.sort_by])
    fmt = c.pick([f for f in FORMAT_OPTIONS if f != c.state.name_format])
    return Draft(
        f"In the Contacts settings, sort contacts by {q(sort)} and show names as {q(fmt)}.",
        "Both display options are in Contacts settings.",
        (("sort_by_is", (sort,)), ("name_format_is", (fmt,))),
    )


@recipe("contacts.ask_phone", "phone", "number", "call", "detail")
def ask_phone(c: RecipeCtx) -> Draft | None:
    x = c.maybe_pick([x for x in c.state.contacts if x.phone and full_name(x)])
    if x is None:
        return None
    return Draft(
        f"What is {q(full_name(x))}'s phone number in Contacts? Answer with the number only.",
        "A contact's detail page shows the number.",
        (),
        x.phone,
    )


@recipe("contacts.ask_label_count", "label", "group", "count")
def ask_label_count(c: RecipeCtx) -> Draft | None:
    lb = c.pick(c.state.labels)
    n = sum(x.label == lb for x in c.state.contacts)
    return Draft(
        f"How many contacts carry the {q(lb)} label? Answer with a single number.",
        "The Labels page lists the members of each label.",
        (),
        str(n),
    )


RECIPES = (create, delete, new_number, favourites, label, new_label, display, ask_phone, ask_label_count)
