"""Contacts' initial data drawn from the seed: names, numbers, emails, companies, labels and notes."""

from __future__ import annotations

import random
from datetime import datetime

from openmobile_core.sim.apps.contacts.state import Contact, ContactsState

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


def seed_state(rng: random.Random, now: datetime) -> ContactsState:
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
