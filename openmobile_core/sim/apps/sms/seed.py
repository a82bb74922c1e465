"""The SMS Messenger app's seed data: contacts, scripted conversations and automated senders drawn
from the rng."""

from __future__ import annotations

import random
from datetime import datetime, timedelta

from openmobile_core.sim.apps.sms.state import SmsContact, SmsMessage, SmsState, Thread

NAMES = [
    "Emma Johnson", "Liam Smith", "Olivia Brown", "Noah Davis", "Ava Martinez", "Ethan Wilson",
    "Sophia Anderson", "Mason Thomas", "Isabella Taylor", "Lucas Moore", "Mia Jackson", "James White",
    "Charlotte Harris", "Benjamin Martin", "Amelia Thompson", "Henry Garcia", "Harper Clark",
    "Alexander Lewis", "Evelyn Robinson", "Daniel Walker", "Abigail Young", "Matthew Allen",
    "Emily King", "Samuel Wright", "Grace Scott", "David Nguyen", "Chloe Hill", "Joseph Green",
    "Zoe Adams", "Ryan Baker", "Nora Patel", "Jack Rivera", "Lily Campbell", "Owen Mitchell",
    "Hannah Carter", "Mom", "Dad", "Grandma", "Aunt Susan", "Coach Mike",
]  # fmt: skip
AREAS = ["415", "628", "510", "650", "408", "212", "646", "312", "206", "617", "512", "303"]
RESTAURANTS = ["Luigi's", "the Thai place", "Blue Fin Sushi", "Taqueria El Sol", "The Green Fork"]
PLACES = ["the lake", "Santa Cruz", "the mountains", "Napa", "the coast", "Big Sur"]
MEETINGS = ["budget", "design review", "planning", "client", "team sync", "quarterly"]
MOVIES = ["Dune", "Spider-Man", "Mission Impossible", "Toy Story", "Avatar"]
DAYS = ["Monday", "Tuesday", "Wednesday", "Thursday", "Friday", "Saturday"]
TIMES = ["9:30", "10", "11", "1:30", "2", "3", "4:15"]
STORES = ["Target", "Whole Foods", "Shell", "Amazon", "Starbucks", "Costco", "Walgreens"]

# Conversations between the phone's owner and a contact: the lines alternate between the two sides.
SCRIPTS = [
    ["Hey, are we still on for dinner tonight?", "Yes! 7:30 at {restaurant}?",
     "Perfect. Should I book a table?", "Already did, it's under my name", "Great, see you there",
     "Running about 10 minutes late, sorry!", "No worries, I'll grab us a drink",
     "Just parked, coming in now"],
    ["Can you pick up milk and eggs on your way home?", "Sure, anything else?",
     "Bread too if they have the sourdough", "Got it. Do we need coffee?",
     "Yes please, the dark roast", "Ok, at the store now", "Thank you!!"],
    ["Is the {meeting} meeting still at {time}?", "It got moved to {time2}, sorry for the late notice",
     "No problem. Do you need the slides from last week?", "Yes, could you email them to me?",
     "Sent. Let me know if anything is missing", "Got them, thanks", "See you in the conference room"],
    ["Are you free this weekend? Thinking of driving to {place}", "Maybe! Saturday or Sunday?",
     "Saturday morning, leave around 8", "That's early haha but ok", "I'll bring snacks",
     "I can drive if you want", "Deal. The forecast says sunny", "Can't wait"],
    ["Happy birthday!! Hope you have an amazing day", "Thank you so much!",
     "Any plans for tonight?", "Just a small dinner with family",
     "Sounds lovely. Let's celebrate next week", "Definitely, I'll hold you to that"],
    ["The vet said Max is doing fine", "Oh good, that's a relief",
     "He needs his next shot in {n} weeks", "Can you put it in the calendar?", "Done",
     "Thanks for taking him"],
    ["Gym at 6 tomorrow?", "I'm in. Leg day?", "Ugh, fine", "Meet you at the front desk",
     "Might be 5 min late", "Ok see you"],
    ["Did you see the new {movie} trailer?", "Yes! Looks so good", "Want to go on opening night?",
     "Sure, which theater?", "The one downtown, I'll get tickets",
     "Get seats in the middle if you can", "Got row F, seats 7 and 8"],
    ["Hi, the plumber will come by on {day} between 10 and 12", "Thanks for letting me know",
     "Will someone be home to let him in?", "Yes, I'm working from home that day",
     "Great, I'll tell him to text you when he arrives", "Sounds good"],
    ["Call me when you get a chance", "Is everything ok?",
     "Yes, all fine. Just want to talk about Thanksgiving", "Ok, I'll call after work",
     "Talk soon, love you", "Love you too"],
    ["Do you still have my charger?", "Oh yes, sorry! I'll bring it tomorrow", "No rush",
     "Left it on your desk", "Found it, thanks"],
    ["Can you do school pickup today? I'm stuck in a meeting", "Yes, what time?",
     "3:15 at the side entrance", "Ok, I'll be there", "They're both in the car",
     "You're a lifesaver, thank you"],
    ["I sent you ${amount} for the concert tickets", "Got it, thanks!", "When do they arrive?",
     "They're digital, I'll forward them to you", "Perfect"],
    ["Did you finish your part of the report?", "Almost, just the conclusion left",
     "Can you send it by {day}?", "Yes, tomorrow night at the latest",
     "Thanks, I'll merge everything on Friday", "Sounds like a plan"],
    ["Practice is moved to the north field on {day}", "Thanks coach, what time?",
     "Same time, 5:30. Bring water", "Will do", "Great hustle today everyone"],
    ["Want to grab lunch?", "Sure, where?", "{restaurant} at noon?", "See you there"],
]  # fmt: skip

# Automated senders (short codes and unknown numbers): incoming messages only.
SERVICES = [
    ("24273", ["Chase: A charge of ${amount} at {store} was made on your card ending in {last4}."]),
    ("32665", ["G-{code} is your Google verification code.", "Your verification code is {code}."]),
    ("72975", ["Walgreens: Your prescription is ready for pickup at your local store."]),
    ("88202", ["Your package was delivered at {time} PM. Reply STOP to opt out."]),
    ("46587", ["Reminder: your appointment with Dr. Lee is on {day} at {time}. Reply C to confirm."]),
    ("(833) 555-0199", ["Congrats! You won a $500 gift card. Claim now at bit.ly/win-{code}"]),
]  # fmt: skip


def seed_state(rng: random.Random, now: datetime) -> SmsState:
    names = rng.sample(NAMES, rng.randint(28, 36))
    contacts = [SmsContact(n, _number(rng)) for n in names]
    contacts.sort(key=lambda c: c.name)
    n_threads = rng.randint(16, 30)
    services = rng.sample(SERVICES, rng.randint(3, 5))
    unknown = [_number(rng) for _ in range(rng.randint(1, 2))]
    people = rng.sample(contacts, n_threads - len(services) - len(unknown))
    threads: list[Thread] = []
    next_id = 1
    for who in [*people, *unknown, *services]:
        if isinstance(who, SmsContact | str):
            name, number = (who.name, who.number) if isinstance(who, SmsContact) else (who, who)
            lines = _conversation(rng)
        else:
            name = number = who[0]
            lines = [(_fill(rng, rng.choice(who[1])), False, True) for _ in range(rng.randint(2, 6))]
        days = int(rng.random() ** 2 * 40)
        end = now - timedelta(minutes=rng.randint(3, 110)) if days == 0 else _daytime(rng, now, days)
        times = _times(rng, end, [fresh for _, _, fresh in lines])
        msgs = []
        for (text, outgoing, _), t in zip(lines, times, strict=True):
            msgs.append(SmsMessage(next_id, text, outgoing, t))
            next_id += 1
        threads.append(Thread(0, name, number, msgs, unread=not msgs[-1].outgoing and rng.random() < 0.4))
    threads.sort(key=lambda t: t.messages[-1].time, reverse=True)
    for i, t in enumerate(threads):
        t.id = i + 1
    for t in rng.sample(threads[5:], rng.randint(2, 3)):
        t.archived = True
    blocked = [_number(rng)] + [t.number for t in threads if t.number.startswith("(833)")]
    return SmsState(threads, contacts, blocked, next_id, font_size=rng.choice(["Medium", "Medium", "Large"]))


def _number(rng: random.Random) -> str:
    return f"({rng.choice(AREAS)}) 555-{rng.randint(100, 199):04d}"


def _fill(rng: random.Random, text: str) -> str:
    return text.format(
        restaurant=rng.choice(RESTAURANTS),
        place=rng.choice(PLACES),
        meeting=rng.choice(MEETINGS),
        movie=rng.choice(MOVIES),
        day=rng.choice(DAYS),
        time=rng.choice(TIMES),
        time2=rng.choice(TIMES),
        store=rng.choice(STORES),
        amount=f"{rng.randint(5, 240)}.{rng.randint(0, 99):02d}",
        code=rng.randint(100000, 999999),
        last4=rng.randint(1000, 9999),
        n=rng.randint(2, 6),
    )


def _conversation(rng: random.Random) -> list[tuple[str, bool, bool]]:
    """2–15 (text, outgoing, starts a new exchange) lines: a slice of one script, continued by more
    scripts on later days for longer threads; within a script the two sides take turns."""
    want = rng.randint(2, 15)
    lines: list[tuple[str, bool, bool]] = []
    for script in rng.sample(SCRIPTS, 4):
        start = rng.randint(0, max(0, len(script) - 2)) if not lines else 0
        me_first = rng.random() < 0.5
        for i, text in enumerate(script[start:]):
            lines.append((_fill(rng, text), (i % 2 == 0) == me_first, i == 0))
        if len(lines) >= want:
            break
    return lines[:want]


def _daytime(rng: random.Random, t: datetime, days_before: int) -> datetime:
    """A waking-hours time ``days_before`` days before ``t``'s date."""
    day = t - timedelta(days=days_before)
    return day.replace(hour=rng.randint(8, 21), minute=rng.randint(0, 59), second=rng.randint(0, 59))


def _times(rng: random.Random, end: datetime, fresh: list[bool]) -> list[datetime]:
    """Increasing times ending at ``end``: minutes apart within an exchange, days apart before a
    message that starts a new one (``fresh``), never at night."""
    out = [end]
    for i in range(len(fresh) - 1, 0, -1):
        if fresh[i]:
            prev = _daytime(rng, out[-1], rng.randint(1, 4))
        else:
            prev = out[-1] - timedelta(minutes=rng.randint(1, 25), seconds=rng.randint(0, 59))
        if prev.hour < 7:
            prev = _daytime(rng, prev, 1)
        out.append(prev)
    return out[::-1]
