"""A small seeded exploration of the simulated phone written straight into a store (test helper).

Independent of the explore stage on purpose: the memory tests only need realistic rows —
sessions, observations with real screenshots and ground truth, transitions — to run on.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

from openmobile_core.sim.phone import Phone
from openmobile_core.store.db import Store
from openmobile_core.store.ids import stable_id
from openmobile_core.ui.hierarchy import parse_hierarchy


@dataclass(frozen=True)
class Shot:
    observation_id: str
    app: str
    package: str
    png: bytes
    state_id: str


def walk(phone: Phone, app: str, steps: int, rng: random.Random) -> list[tuple[Shot, str | None]]:
    """(screen, action type that led away from it) for ``steps`` random actions inside ``app``."""
    phone.reset_app(app, rng.randrange(1000))
    phone.launch(app)
    out: list[tuple[Shot, str | None]] = []
    for step in range(steps + 1):
        frame = phone.frame()
        shot = Shot(f"{app}:{step}", app, frame.package, phone.screenshot(), frame.state_id)
        if step == steps:
            out.append((shot, None))
            break
        if frame.package != app:
            phone.launch(app)
            out.append((shot, "launch"))
            continue
        elements = [e for e in parse_hierarchy(phone.hierarchy()) if e.is_interactable]
        roll = rng.random()
        if roll < 0.1 or not elements:
            phone.press_key("back")
            action = "back"
        elif roll < 0.2:
            phone.swipe(540, 1800, 540, 700)
            action = "scroll"
        elif roll < 0.25 and phone.focused_text() is not None:
            phone.type_text("hello")
            action = "type"
        else:
            phone.tap(*rng.choice(elements).bounds.center)
            action = "click"
        out.append((shot, action))
    return out


def write_exploration(
    store: Store, run_id: str, app: str, sessions: int, steps: int, seed: int = 0
) -> list[Shot]:
    """Explore ``app`` for ``sessions`` × ``steps`` and write the rows; returns every screen seen."""
    phone = Phone(seed=seed)
    rng = random.Random(f"{seed}:{app}")
    shots: list[Shot] = []
    for index in range(sessions):
        sid = stable_id("sess", run_id, app, index)
        seen = walk(phone, app, steps, rng)
        obs, trs = [], []
        for step, (shot, action) in enumerate(seen):
            oid = stable_id("obs", sid, step)
            shots.append(Shot(oid, app, shot.package, shot.png, shot.state_id))
            obs.append(
                {
                    "id": oid,
                    "run_id": run_id,
                    "session_id": sid,
                    "app": app,
                    "step": step,
                    "screenshot_sha": store.blobs.put(shot.png),
                    "package": shot.package,
                    "gt_state_id": shot.state_id,
                }
            )
            if action is not None:
                trs.append(
                    {
                        "id": stable_id("tr", sid, step),
                        "run_id": run_id,
                        "session_id": sid,
                        "app": app,
                        "step": step,
                        "from_observation_id": oid,
                        "to_observation_id": stable_id("obs", sid, step + 1),
                        "action": {"type": action},
                        "action_type": action,
                    }
                )
        with store.transaction() as cur:
            store.upsert("observations", obs, cur=cur)
            store.upsert("transitions", trs, cur=cur)
            store.upsert(
                "sessions",
                [{"id": sid, "run_id": run_id, "app": app, "session_index": index, "steps": steps}],
                cur=cur,
            )
    return shots
