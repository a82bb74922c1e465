"""Contacts' typed state, seed data and name helpers (kept apart from the screens in ``contacts.py``)."""

from __future__ import annotations

import random
from dataclasses import dataclass, field
from datetime import datetime

FIRST_NAMES = [
    "Aaron", "Abigail", "Adam", "Aisha", "Alex", "Amelia", "Andre", "Ava", "Benjamin", "Bianca",
    "Caleb", "Camila", "Carlos", "Chloe", "Daniel", "Diana", "Elena", "Ethan", "Fatima", "Gabriel",
    "Grace", "Hannah", "Hiro", "Isaac", "Isabella", "Jack", "Jasmine", "Javier", "Julia", "Kevin",
    "Laura", "Leo", "Liam", "Lucy", "Maya", "Mia", "Nathan", "Noah", "Olivia", "Omar",
    "Priya", "Rachel", "Ryan", "Samuel", "Sara", "Sofia", "Thomas", "Uma", "Victor", "Wei",
    "Yara", "Zoe",
]  # fmt: skip
LAST_NAMES = [
    "Adams", "Ahmed", "Baker", "Brooks", "Chen", "Clarke", "Cruz", "Davis", "Diaz", "Evans",
    "Fischer", "Foster", "Garcia", "Gupta", "Hall", "Hughes", "Ito", "Jensen", "Johnson", "Kim",
    "Kowalski", "Lee", "Lopez", "Martin", "Moreau", "Murphy", "Nguyen", "Okafor", "Patel", "Perez",
    "Quinn", "Reyes", "Rossi", "Schmidt", "Singh", "Smith", "Tanaka", "Taylor", "Turner", "Walker",
    "Wang", "Young",
]  # fmt: skip
COMPANIES = [
    "Acme Corp", "Blue Harbor Bank", "Brightside Dental", "Cedar Health", "City Library",
    "Delta Logistics", "Evergreen School", "Globex", "Greenleaf Cafe", "Initech",
    "Lakeside Realty", "Maple Insurance", "Northwind Traders", "Pioneer Law", "Riverside Clinic",
    "Summit Fitness", "Sunrise Bakery", "Umbrella Studio", "Vertex Labs", "Willow Design",
]  # fmt: skip
DOMAINS = ["gmail.com", "outlook.com", "yahoo.com", "icloud.com", "proton.me", "hotmail.com"]
AREA_CODES = ["212", "312", "415", "503", "617", "646", "718", "773", "206", "512", "305", "404"]
LABELS = ["Family", "Friends", "Work", "Book club", "Soccer team"]
PHONE_TYPES = ["Mobile", "Home", "Work"]
SORT_OPTIONS = ["First name", "Last name"]
FORMAT_OPTIONS = ["First name first", "Last name first"]
NOTES = [
    "Met at the Denver conference",
    "Birthday in March",
    "Prefers texts over calls",
    "Neighbor, apartment 4B",
    "Dentist appointment reminders",
    "Kids: Emma and Jack",
    "Call after 6 pm",
    "Landlord",
]
SHARE_TARGETS = ["Messages", "Gmail", "Bluetooth", "Nearby Share", "Copy to clipboard"]


@dataclass
class Contact:
    id: int
    first: str
    last: str = ""
    phone: str = ""
    phone_type: str = "Mobile"
    email: str = ""
    company: str = ""
    label: str = ""  # "" = no label
    starred: bool = False
    notes: str = ""


@dataclass
class ContactsState:
    contacts: list[Contact]
    labels: list[str]
    next_id: int
    account: str
    tab: str = "contacts"  # or "favorites"
    sort_by: str = "First name"
    name_format: str = "First name first"
    show_phones: bool = False
    log: list[str] = field(default_factory=list)  # "Called Ava Chen", "Shared Ava Chen via Gmail" ...


def initial_state(rng: random.Random, now: datetime) -> ContactsState:
    n = rng.randint(26, 36)
    pairs = rng.sample([(f, last) for f in FIRST_NAMES for last in LAST_NAMES], n)
    contacts = []
    for i, (first, last) in enumerate(pairs):
        phone = f"({rng.choice(AREA_CODES)}) {rng.randint(201, 989)}-{rng.randint(0, 9999):04d}"
        email = ""
        if rng.random() < 0.75:
            user = rng.choice([f"{first}.{last}", f"{first[0]}{last}", f"{first}{rng.randint(1, 99)}"])
            email = f"{user.lower()}@{rng.choice(DOMAINS)}"
        contacts.append(
            Contact(
                id=i + 1,
                first=first,
                last=last,
                phone=phone,
                phone_type=rng.choice(["Mobile", "Mobile", "Mobile", "Home", "Work"]),
                email=email,
                company=rng.choice(COMPANIES) if rng.random() < 0.45 else "",
                label=rng.choice(LABELS) if rng.random() < 0.5 else "",
                starred=rng.random() < 0.2,
                notes=rng.choice(NOTES) if rng.random() < 0.2 else "",
            )
        )
    owner = rng.choice(["alex.morgan", "sam.rivera", "jordan.lee", "casey.park"])
    return ContactsState(
        contacts=contacts,
        labels=list(LABELS),
        next_id=n + 1,
        account=f"{owner}@gmail.com",
        sort_by=rng.choice(["First name", "First name", "Last name"]),
    )


def full_name(c: Contact) -> str:
    return f"{c.first} {c.last}".strip()


def display_name(c: Contact, fmt: str) -> str:
    if fmt == "Last name first" and c.last and c.first:
        return f"{c.last}, {c.first}"
    return full_name(c) or c.phone or c.email or "(No name)"


def sort_key(c: Contact, sort_by: str) -> tuple[str, str, int]:
    primary = (c.last or c.first) if sort_by == "Last name" else (c.first or c.last)
    secondary = c.first if sort_by == "Last name" else c.last
    return (primary.lower() or "~", secondary.lower(), c.id)


def letter(c: Contact, sort_by: str) -> str:
    key = sort_key(c, sort_by)[0]
    return key[0].upper() if key[0].isalpha() else "#"


def digits(text: str) -> str:
    return "".join(ch for ch in str(text) if ch.isdigit())


def find(s: ContactsState, cid: int | None) -> Contact | None:
    return next((c for c in s.contacts if c.id == cid), None)


def named(s: ContactsState, name: str) -> list[Contact]:
    want = " ".join(str(name).lower().split())
    return [c for c in s.contacts if full_name(c).lower() == want]


def matches(c: Contact, query: str) -> bool:
    q = query.strip().lower()
    if not q:
        return False
    if q in full_name(c).lower() or q in f"{c.last} {c.first}".lower() or q in c.email.lower():
        return True
    number = digits(q)
    return bool(number) and not any(ch.isalpha() for ch in q) and number in digits(c.phone)
