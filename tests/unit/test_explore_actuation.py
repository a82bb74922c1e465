"""Exploration acts the one way (``ui.actuation.perform``): the action recorded is the action executed."""

from __future__ import annotations

import hashlib

import pytest

from openmobile_core.config import ExploreConfig
from openmobile_core.device.sim import SimDevice
from openmobile_core.explore.observe import observe
from openmobile_core.explore.policy import ExplorationLedger, RandomWalk
from openmobile_core.explore.session import SessionSpec, run_session
from openmobile_core.explore.text import RoleTextSource
from openmobile_core.llm.offline.text_input import HintTextInput
from openmobile_core.store import Store
from openmobile_core.ui.actions import Action
from openmobile_core.ui.actuation import perform

TEXT = RoleTextSource(lambda req: HintTextInput().run(req).text)


class _Recorder:
    """A phone that only records the calls ``perform`` makes (an ``Actuator``)."""

    def __init__(self) -> None:
        self.calls: list[tuple] = []

    def screen_size(self) -> tuple[int, int]:
        return (1080, 2400)

    def tap(self, x: int, y: int) -> None:
        self.calls.append(("tap", x, y))

    def long_press(self, x: int, y: int, seconds: float = 1.0) -> None:
        self.calls.append(("long_press", x, y, seconds))

    def swipe(self, x1: int, y1: int, x2: int, y2: int, seconds: float = 0.3) -> None:
        self.calls.append(("swipe", x1, y1, x2, y2))

    def type_text(self, text: str) -> None:
        self.calls.append(("type", text))

    def press_key(self, key: str) -> None:
        self.calls.append(("key", key))


def test_perform_maps_the_grid_to_pixels_and_buttons_to_keys():
    phone = _Recorder()
    for action in (
        Action.click(0, 999),
        Action.long_press(500, 500, 2.0),
        Action.swipe(500, 800, 500, 200),
        Action.type_text("hi"),
        Action.system_button("Back"),
        Action.system_button("Enter"),
        Action.answer("42"),
        Action.terminate("success"),
    ):
        perform(phone, action)
    assert phone.calls == [
        ("tap", 0, 2399),
        ("long_press", 540, 1201, 2.0),
        ("swipe", 540, 1921, 540, 480),
        ("type", "hi"),
        ("key", "back"),
        ("key", "enter"),
    ]


def _digest(xml: str) -> str:
    return hashlib.sha1(xml.encode()).hexdigest()


def _session_with_typing(store: Store, app: str):
    """The first of a few sessions of ``app`` in which the walk typed (deterministic: fixed seeds)."""
    for seed in range(12):
        spec = SessionSpec("r1", app, 0, 10, seed)
        record, _ = run_session(
            SimDevice("sim-0", seed=0),
            spec,
            RandomWalk(ExploreConfig()),
            ExplorationLedger(),
            TEXT,
            store.blobs,
        )
        if "type" in {t.action_type for t in record.transitions}:
            return spec, record
    raise AssertionError(f"no session of {app} typed")


@pytest.mark.parametrize("app", ["org.tasks", "net.gsantner.markor", "com.google.android.contacts"])
def test_recorded_actions_replay_the_session_on_a_fresh_phone(data_dir, app):
    """Every stored transition's action, performed on a fresh phone from the same state, gives the
    recorded next screen (typing included: the focusing click is a step of its own)."""
    with Store(data_dir) as store:
        spec, record = _session_with_typing(store, app)
    hierarchy = {o.id: o.hierarchy for o in record.observations}
    fresh = SimDevice("sim-1", seed=42)
    fresh.reset_app(app, spec.seed)
    fresh.launch_app(app)
    screen = observe(fresh, 1.0)
    for t in record.transitions:
        assert _digest(screen.hierarchy) == _digest(hierarchy[t.from_observation_id]), t.step
        perform(fresh, Action.from_json(t.action))
        after = observe(fresh, 1.0)
        assert _digest(after.hierarchy) == _digest(hierarchy[t.to_observation_id]), (t.step, t.action)
        if t.left_app:  # the session relaunches the app; so does the replay
            fresh.launch_app(app)
            after = observe(fresh, 1.0)
        screen = after
