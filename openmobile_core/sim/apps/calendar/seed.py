"""The Calendar's seed data: events around the phone's date, some repeating, drawn from the rng."""

from __future__ import annotations

import random
from datetime import datetime, timedelta

from openmobile_core.sim.apps.calendar.state import REMINDERS, CalendarState, Event

TITLES = [
    "Dentist appointment",
    "Team standup",
    "Lunch with Sarah",
    "Project review",
    "Yoga class",
    "Flight to Chicago",
    "Parent-teacher meeting",
    "Car service",
    "Book club",
    "Quarterly planning",
    "1:1 with manager",
    "Doctor checkup",
    "Emma's birthday party",
    "Gym session",
    "Coffee with Mark",
    "Design sync",
    "Haircut",
    "Piano lesson",
    "Team offsite",
    "Grocery pickup",
    "Sprint retrospective",
    "Client call with Acme",
    "Movie night",
    "Soccer practice",
    "Budget meeting",
    "Interview: backend role",
    "Vet appointment",
    "Farmers market",
    "Dinner with parents",
    "Talk rehearsal",
    "Kotlin webinar",
    "Date night",
    "Volunteer shift",
    "Plumber visit",
    "Board game night",
    "Marathon training",
    "Tax consultation",
    "Photography workshop",
    "Anniversary dinner",
    "Wine tasting",
    "School pickup",
    "Hackathon kickoff",
]
LOCATIONS = [
    "Conference room B",
    "City Dental Clinic",
    "Blue Bottle Coffee",
    "Downtown Gym",
    "Online (Google Meet)",
    "Online (Zoom)",
    "Central Library",
    "O'Hare Airport",
    "Lincoln Elementary",
    "Main Street Auto",
    "Riverside Park",
    "Home",
    "Office, 4th floor",
    "Green Leaf Bistro",
    "Community Center",
]
DESCRIPTIONS = [
    "Bring the printed agenda.",
    "Remember to confirm the booking the day before.",
    "Discuss the Q4 roadmap and open hiring questions.",
    "Pack the charger and the boarding pass.",
    "Ask about the new insurance forms.",
    "Prepare the slides and a short demo.",
    "Pick up a gift on the way.",
    "Weekly sync, keep it under 30 minutes.",
    "Bring yoga mat and water bottle.",
    "Review last sprint's action items first.",
    "Parking is available behind the building.",
    "Call ahead if running late.",
]


def seed_state(rng: random.Random, now: datetime) -> CalendarState:
    today = now.date()
    n = rng.randint(24, 36)
    titles = rng.sample(TITLES, n)
    events = []
    for i, title in enumerate(titles):
        if i < 3:
            offset = 0
        elif i < 6:
            offset = i - 2
        else:
            offset = rng.randint(-25, 45)
        roll = rng.random()
        repeat = (
            "weekly" if roll < 0.12 else "monthly" if roll < 0.16 else "yearly" if roll < 0.19 else "none"
        )
        events.append(
            Event(
                id=i + 1,
                title=title,
                day=today + timedelta(days=offset),
                start=rng.randrange(7 * 60, 20 * 60 + 1, 15),
                duration=rng.choice([30, 45, 60, 60, 60, 90, 120]),
                description=rng.choice(DESCRIPTIONS) if rng.random() < 0.6 else "",
                location=rng.choice(LOCATIONS) if rng.random() < 0.7 else "",
                repeat=repeat,
                reminder=rng.choice(REMINDERS),
            )
        )
    return CalendarState(
        events=events,
        next_id=n + 1,
        week_start=rng.choice(["Sunday", "Sunday", "Monday"]),
        use_24h=rng.random() < 0.3,
        default_reminder=rng.choice([10, 10, 30, 60]),
    )
