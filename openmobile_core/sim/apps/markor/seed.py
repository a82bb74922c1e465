"""Seed content for Markor: a folder tree of realistic markdown and text notes drawn from the seed."""

from __future__ import annotations

import random
from datetime import datetime, timedelta

from openmobile_core.sim.apps.markor.state import MarkorState, MdFile

FOLDERS = ["Archive", "Journal", "Notes", "Recipes", "Travel", "Work", "Work/Meetings"]

GROCERIES = [
    "Milk",
    "Eggs",
    "Sourdough bread",
    "Bananas",
    "Spinach",
    "Greek yogurt",
    "Coffee beans",
    "Chicken thighs",
    "Rice",
    "Olive oil",
    "Tomatoes",
    "Cheddar",
    "Oat milk",
    "Apples",
    "Pasta",
    "Garlic",
]
BOOKS = [
    "Project Hail Mary - Andy Weir",
    "The Midnight Library - Matt Haig",
    "Atomic Habits - James Clear",
    "Dune - Frank Herbert",
    "Sapiens - Yuval Noah Harari",
    "Educated - Tara Westover",
    "The Three-Body Problem - Liu Cixin",
    "Deep Work - Cal Newport",
    "Circe - Madeline Miller",
    "Klara and the Sun - Kazuo Ishiguro",
]
MOVIES = [
    "Past Lives",
    "Oppenheimer",
    "Everything Everywhere All at Once",
    "The Grand Budapest Hotel",
    "Arrival",
    "Spirited Away",
    "Knives Out",
    "Dune: Part Two",
    "Parasite",
    "Interstellar",
]
PEOPLE = ["Priya", "Marcus", "Elena", "Tom", "Aisha", "Daniel", "Sofia", "Kenji", "Olivia", "Ravi"]
TASKS = [
    "Call the dentist",
    "Renew car insurance",
    "Pay the electricity bill",
    "Book flights for December",
    "Return library books",
    "Fix the bike tyre",
    "Email landlord about the heater",
    "Back up phone photos",
    "Buy a birthday card",
    "Schedule the annual checkup",
    "Clean out the garage",
    "Update the budget sheet",
]
MOODS = ["calm", "tired but content", "productive", "a bit stressed", "energised", "grateful", "restless"]
JOURNAL_LINES = [
    "Went for a run along the river before work.",
    "Long day of meetings, but the demo went well.",
    "Cooked a new recipe for dinner and it turned out great.",
    "Called Mum and caught up on family news.",
    "Read two chapters before bed.",
    "Rainy afternoon, stayed in and tidied the flat.",
    "Coffee with an old friend downtown.",
    "Finally finished the report that was due Friday.",
    "Tried the new yoga class at the gym.",
    "Spent the evening planning the next trip.",
]


def _checklist(rng: random.Random, items: list[str], k: int, done: float = 0.3) -> str:
    return "\n".join(f"- [{'x' if rng.random() < done else ' '}] {item}" for item in rng.sample(items, k))


def _bullets(rng: random.Random, items: list[str], k: int) -> str:
    return "\n".join(f"- {item}" for item in rng.sample(items, k))


def _d(day: datetime) -> str:
    return day.strftime("%Y-%m-%d")


def _root(rng: random.Random, now: datetime) -> dict[str, str]:
    return {
        "todo.md": "# To do\n\n" + _checklist(rng, TASKS, rng.randint(5, 8)) + "\n",
        "Quick note.txt": rng.choice(
            [
                "Wifi password for the cabin is on the fridge.\nGate code: 4821",
                "Parking spot B14, level 2.\nTicket paid until 18:00.",
                "Call back the plumber on Monday morning.\nAsk about the warranty.",
            ]
        )
        + "\n",
        "README.md": "# My notes\n\nPersonal notes synced with Markor.\n\n## Folders\n"
        "- Notes: lists and everyday stuff\n- Work: projects and meetings\n"
        "- Recipes: things worth cooking again\n- Journal: one file per day\n",
        "Ideas.md": "# Ideas\n\n"
        + _bullets(
            rng,
            [
                "Start a small herb garden on the balcony",
                "Learn to make fresh pasta",
                "Build a budget tracker spreadsheet",
                "Write a short story every month",
                "Plan a weekend cycling trip",
                "Organise a board game night",
                "Take a pottery class",
                "Set up a home media server",
            ],
            rng.randint(4, 6),
        )
        + "\n",
        "Reading list.md": "# Reading list\n\n## Now\n- "
        + rng.choice(BOOKS)
        + "\n\n## Next\n"
        + _bullets(rng, BOOKS, 4)
        + "\n",
        "Groceries.md": "# Groceries\n\n" + _checklist(rng, GROCERIES, rng.randint(6, 9), 0.2) + "\n",
        "Weekend plans.md": "# Weekend plans\n\n## Saturday\n- Farmers market at 9\n- "
        + rng.choice(["Hike with ", "Lunch with ", "Tennis with "])
        + rng.choice(PEOPLE)
        + "\n\n## Sunday\n- Meal prep for the week\n- Laundry\n",
        "Wishlist.txt": "Noise cancelling headphones\nCast iron pan\nRain jacket\nKindle Paperwhite\n",
        "Birthday party.md": f"# {rng.choice(PEOPLE)}'s birthday party\n\n**Date:** "
        + _d(now + timedelta(days=rng.randint(5, 30)))
        + "\n\n## Guests\n"
        + _bullets(rng, PEOPLE, 5)
        + "\n\n## To buy\n- Cake\n- Balloons\n- Drinks\n",
        "Habits.md": "# Habits\n\n| Habit | Goal |\n| --- | --- |\n| Read | 20 min a day |\n"
        "| Walk | 8000 steps |\n| Water | 2 litres |\n",
    }


def _notes(rng: random.Random) -> dict[str, str]:
    return {
        "Shopping list.md": "# Shopping list\n\n" + _checklist(rng, GROCERIES, rng.randint(5, 8)) + "\n",
        "Books to read.md": "# Books to read\n\n" + _checklist(rng, BOOKS, rng.randint(4, 6), 0.4) + "\n",
        "Movies to watch.md": "# Movies to watch\n\n"
        + _checklist(rng, MOVIES, rng.randint(4, 7), 0.3)
        + "\n",
        "Gift ideas.md": "# Gift ideas\n\n"
        + "\n".join(
            f"- **{p}**: {g}"
            for p, g in zip(
                rng.sample(PEOPLE, 3),
                rng.sample(["Scarf", "Board game", "Cookbook", "Plant", "Concert tickets", "Mug"], 3),
                strict=True,
            )
        )
        + "\n",
        "Packing list.md": "# Packing list\n\n## Clothes\n- T-shirts x4\n- Jeans\n- Sweater\n\n"
        "## Toiletries\n- Toothbrush\n- Sunscreen\n\n## Tech\n- Phone charger\n- Adapter\n",
        "Quotes.txt": "The best time to plant a tree was 20 years ago.\n"
        "Simplicity is the ultimate sophistication.\nDone is better than perfect.\n",
        "Car maintenance.md": "# Car maintenance\n\n- Oil change: every 10000 km\n"
        f"- Last service: {rng.choice(['March', 'April', 'June'])} 2026\n- Tyre pressure: 2.3 bar\n",
    }


def _work(rng: random.Random, now: datetime) -> dict[str, str]:
    q = (now.month - 1) // 3 + 1
    return {
        "Project plan.md": "# Project plan: "
        + rng.choice(["Website redesign", "Mobile app v2", "Data migration"])
        + "\n\n## Milestones\n1. Requirements signed off\n2. First prototype\n3. Beta release\n\n"
        "## Risks\n- Vendor delays\n- Scope creep\n",
        f"Q{q} goals.md": f"# Q{q} goals\n\n"
        + _checklist(
            rng,
            [
                "Ship the onboarding flow",
                "Cut page load time by 30%",
                "Hire two engineers",
                "Write the API docs",
                "Run a customer survey",
            ],
            4,
            0.4,
        )
        + "\n",
        "Onboarding checklist.md": "# Onboarding checklist\n\n- [x] Laptop set up\n- [x] Accounts created\n"
        "- [ ] Read the architecture docs\n- [ ] Pair with a teammate\n",
        "Contacts.txt": "\n".join(
            f"{p}: +1 555 {rng.randint(100, 999)} {rng.randint(1000, 9999)}" for p in rng.sample(PEOPLE, 4)
        )
        + "\n",
    }


def _meetings(rng: random.Random, now: datetime) -> dict[str, str]:
    out = {}
    for back in sorted(rng.sample(range(1, 21), 4)):
        day = now - timedelta(days=back)
        kind = rng.choice(["Standup", "Retro", "Planning", f"1-on-1 with {rng.choice(PEOPLE)}"])
        out[f"{kind} {_d(day)}.md"] = (
            f"# {kind}\n\n**Date:** {_d(day)}\n\n## Notes\n"
            + _bullets(
                rng,
                [
                    "Release moved to next sprint",
                    "Bug backlog is down to 12 items",
                    "Need a decision on the database",
                    "Design review on Thursday",
                    "Customer demo went well",
                    "On-call rotation starts Monday",
                ],
                3,
            )
            + "\n\n## Action items\n- [ ] "
            + rng.choice(TASKS[6:])
            + "\n"
        )
    return out


RECIPES = {
    "Banana bread": (["3 ripe bananas", "250 g flour", "100 g butter", "2 eggs", "1 tsp baking soda"], 60),
    "Chili con carne": (
        ["500 g beef mince", "1 can kidney beans", "2 onions", "1 can tomatoes", "Chili"],
        90,
    ),
    "Pancakes": (["200 g flour", "2 eggs", "300 ml milk", "1 tbsp sugar", "Pinch of salt"], 20),
    "Pad thai": (["Rice noodles", "Tofu", "Bean sprouts", "Peanuts", "Tamarind paste", "Lime"], 30),
    "Guacamole": (["3 avocados", "1 lime", "Half a red onion", "Coriander", "Salt"], 10),
    "Lentil soup": (["250 g red lentils", "1 carrot", "1 onion", "1 l stock", "Cumin"], 40),
    "Shakshuka": (["6 eggs", "1 can tomatoes", "1 red pepper", "Paprika", "Feta"], 25),
    "Overnight oats": (["50 g oats", "150 ml milk", "Chia seeds", "Berries", "Honey"], 5),
}


def _recipes(rng: random.Random) -> dict[str, str]:
    out = {}
    for name, (items, minutes) in RECIPES.items():
        serves = rng.choice([2, 4, 6])
        out[f"{name}.md"] = (
            f"# {name}\n\n*Serves {serves}, {minutes} minutes*\n\n## Ingredients\n"
            + "\n".join(f"- {i}" for i in items)
            + "\n\n## Steps\n1. Prepare the ingredients\n2. Cook and season to taste\n3. Serve warm\n"
        )
    return out


def _journal(rng: random.Random, now: datetime) -> dict[str, str]:
    out = {}
    for back in sorted(rng.sample(range(0, 30), 7)):
        day = now - timedelta(days=back)
        out[f"{_d(day)}.md"] = (
            f"# {day.strftime('%A, %B')} {day.day}\n\nMood: {rng.choice(MOODS)}\n\n"
            + "\n".join(rng.sample(JOURNAL_LINES, 2))
            + "\n"
        )
    return out


def _travel(rng: random.Random) -> dict[str, str]:
    return {
        "Lisbon trip.md": "# Lisbon trip\n\n## Must see\n- Belem Tower\n- Alfama by tram 28\n"
        "- LX Factory\n\n## Food\n- Pasteis de nata\n- Bacalhau\n",
        "Tokyo itinerary.md": "# Tokyo itinerary\n\n1. Shibuya and Harajuku\n2. Asakusa temple\n"
        "3. Day trip to Nikko\n4. Tsukiji outer market\n",
        "Camping checklist.md": "# Camping checklist\n\n"
        + _checklist(rng, ["Tent", "Sleeping bag", "Head torch", "Stove", "Water filter", "First aid kit"], 5)
        + "\n",
        "Visa documents.txt": "Passport (valid 6+ months)\nTwo photos\nBank statements\nHotel booking\n",
    }


def _archive(rng: random.Random) -> dict[str, str]:
    return {
        "2025 goals.md": "# 2025 goals\n\n- [x] Run a half marathon\n- [ ] Learn Spanish\n- [x] Save for a trip\n",
        "Apartment search.md": "# Apartment search\n\n| Place | Rent |\n| --- | --- |\n"
        f"| Elm Street | {rng.randint(14, 19)}00 |\n| Harbour View | {rng.randint(15, 21)}00 |\n",
        "Old resume notes.md": "# Resume notes\n\n- Lead with impact\n- Keep it to one page\n",
    }


def seed_files(rng: random.Random, now: datetime) -> list[tuple[str, str, str, datetime]]:
    """(folder, name, content, modified) for every seeded file, folders in ``FOLDERS``."""
    plan = [
        ("", _root(rng, now), (7, 8)),
        ("Notes", _notes(rng), (3, 5)),
        ("Work", _work(rng, now), (3, 4)),
        ("Work/Meetings", _meetings(rng, now), (2, 4)),
        ("Recipes", _recipes(rng), (4, 6)),
        ("Journal", _journal(rng, now), (4, 7)),
        ("Travel", _travel(rng), (2, 3)),
        ("Archive", _archive(rng), (1, 2)),
    ]
    out = []
    for folder, files, (lo, hi) in plan:
        names = list(files)
        keep = sorted(rng.sample(range(len(names)), min(len(names), rng.randint(lo, hi))))
        for i in keep:
            name = names[i]
            if folder == "Journal":
                day = datetime.strptime(name[:10], "%Y-%m-%d")
                modified = day.replace(hour=rng.randint(20, 22), minute=rng.randint(0, 59))
                modified = min(modified, now - timedelta(minutes=30))
            else:
                modified = now - timedelta(minutes=rng.randint(45, 60 * 24 * 60))
            out.append((folder, name, files[name], modified.replace(second=0, microsecond=0)))
    return out


def seed_state(rng: random.Random, now: datetime) -> MarkorState:
    files = [
        MdFile(i + 1, folder, name, content, modified)
        for i, (folder, name, content, modified) in enumerate(seed_files(rng, now))
    ]
    return MarkorState(
        folders=list(FOLDERS),
        files=files,
        next_id=len(files) + 1,
        sort=rng.choice(["name", "name", "date"]),
        line_numbers=rng.random() < 0.3,
    )
