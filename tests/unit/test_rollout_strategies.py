"""The four strategies with scripted policies and monitors on the simulated phone: who acts, what is
recorded (the other proposal, the monitor verdict, the intervention flag), the disagreement rule,
seeded switching; and the error-recovery annotation on distance sequences."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from openmobile_core.config import RolloutConfig
from openmobile_core.device.sim import SimDevice
from openmobile_core.errors import ConfigError
from openmobile_core.rollout.episode import observe, play_episode
from openmobile_core.rollout.policy import MonitorOutcome, MonitorView
from openmobile_core.rollout.recovery import count_error_recoveries, error_recovery_flags
from openmobile_core.rollout.strategies import (
    ErrorIntervention,
    RandomSwitch,
    Seats,
    disagree,
    make_controller,
    strategy_rng,
)
from openmobile_core.store.blobs import BlobStore
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.rollout import MonitorRecord
from openmobile_core.ui.actions import Action
from tests.unit.test_rollout_episode import SIZE, Scripted, px, task

MONITOR = Producer("offline", "scripted-monitor", "monitor", "1")


def waits(n: int, base: float) -> list[Action]:
    """``n`` distinct no-op actions (distinct so the repeat guard stays quiet)."""
    return [Action.wait(round(base + i / 100, 2)) for i in range(n)]


@dataclass
class ScriptedMonitor:
    """Says "deviated" before the learner steps whose index (in the episode) is in ``deviate_at``."""

    deviate_at: set[int]
    views: list[MonitorView] = field(default_factory=list)

    def check(self, view: MonitorView) -> MonitorOutcome:
        self.views.append(view)
        bad = view.current.index in self.deviate_at
        return MonitorOutcome(
            MonitorRecord(bad, f"off track at {view.current.index}", "progress so far", MONITOR),
            call_ids=(f"m{view.current.index}",),
        )


def play(tmp_path: Path, controller, max_steps: int = 20):
    return play_episode(
        SimDevice(),
        BlobStore(tmp_path / "blobs"),
        task(),
        lambda: controller,
        trajectory_id="traj-s",
        config=RolloutConfig(max_steps=max_steps),
        stable_timeout=1.0,
    )


def blanks(n: int, x: int) -> list[Action]:
    """``n`` distinct taps on the launcher's empty middle (they change nothing)."""
    return [Action.from_pixels("click", SIZE, xy=(x, 1100 + 25 * i)) for i in range(n)]


# -- error-recovery annotation ------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("distances", "flags"),
    [
        ([3, 2, 3, 2, 1, 0], [False, False, True, False, False]),
        ([3, 4, 3, 4, 3], [False, True, False, True]),  # two detours, two recoveries
        ([3, 4, 5, 4], [False, False, True]),  # recovery only where the undoing starts
        ([3, 4, 4, 3], [False, False, False]),  # a flat step in between is not "this step undoes it"
        ([3, None, 2, 1], [False, False, False]),  # unknown distances never count
        ([2, 1, 0], [False, False]),
        ([5], []),
        ([], []),
    ],
)
def test_error_recovery_flags(distances: Sequence[int | None], flags: list[bool]) -> None:
    assert error_recovery_flags(distances) == flags
    assert count_error_recoveries(distances) == sum(flags)


# -- disagreement -------------------------------------------------------------------------------------
def test_disagreement_compares_the_element_under_the_point_not_raw_coordinates(tmp_path: Path) -> None:
    device = SimDevice()
    device.press_key("home")
    obs = observe(device, BlobStore(tmp_path), 0, 1.0)
    settings_a, settings_b, clock = px(135, 565), px(160, 590), px(405, 565)
    assert settings_a != settings_b
    assert not disagree(settings_a, settings_b, obs)  # two points on the Settings icon
    assert disagree(settings_a, clock, obs)
    assert disagree(settings_a, Action.long_press(*settings_a.coordinate), obs)  # type differs
    assert disagree(Action.type_text("Ava"), Action.type_text("Bob"), obs)
    assert not disagree(Action.type_text("Ava  Chen"), Action.type_text("ava chen"), obs)
    assert disagree(Action.system_button("Back"), Action.system_button("Home"), obs)
    assert disagree(Action.terminate("success"), Action.terminate("failure"), obs)
    # On no element: close points agree, far ones do not.
    blank = Action.from_pixels("click", SIZE, xy=(540, 1500))
    assert not disagree(blank, Action.from_pixels("click", SIZE, xy=(545, 1505)), obs)
    assert disagree(blank, Action.from_pixels("click", SIZE, xy=(540, 1900)), obs)
    up, down = Action.swipe(500, 800, 500, 200), Action.swipe(500, 200, 500, 800)
    assert disagree(up, down, obs) and not disagree(up, Action.swipe(500, 820, 500, 300), obs)


# -- expert / self-evolution ----------------------------------------------------------------------------
def test_expert_and_self_evolution_seat_one_policy(tmp_path: Path) -> None:
    cfg = RolloutConfig()
    expert, learner = Scripted(waits(3, 1), "expert"), Scripted(waits(3, 2), "learner")
    seats = Seats(expert=expert, learner=learner)
    out = play(tmp_path, make_controller("expert", seats, cfg, strategy_rng(1, "expert", 0, "t")), 3)
    assert {s.actor for s in out.steps} == {"expert"} and not learner.views
    out = play(tmp_path, make_controller("self_evolution", seats, cfg, strategy_rng(1, "x", 0, "t")), 3)
    assert {s.actor for s in out.steps} == {"learner"} and len(expert.views) == 3
    with pytest.raises(ConfigError, match="needs a monitor"):
        make_controller("error_intervention", seats, cfg, strategy_rng(1, "x", 0, "t"))


# -- random switching -------------------------------------------------------------------------------------
def test_random_switch_asks_both_and_records_the_other(tmp_path: Path) -> None:
    expert, learner = Scripted(blanks(6, 200), "expert"), Scripted(blanks(6, 800), "learner")
    out = play(tmp_path, RandomSwitch(expert, learner, 1.0, strategy_rng(1, "random_switch", 0, "t")), 6)
    assert len(expert.views) == len(learner.views) == 6
    assert [s.actor for s in out.steps] == ["learner"] * 6  # p = 1: every disagreement goes to the learner
    assert all(s.other_action == e for s, e in zip(out.steps, expert.actions, strict=True))
    assert all(s.other_producer is not None for s in out.steps)


def test_random_switch_learner_never_terminates(tmp_path: Path) -> None:
    expert = Scripted([*blanks(2, 200), Action.terminate("success")], "expert")
    learner = Scripted([*blanks(1, 800), Action.terminate("success"), Action.answer("42")], "learner")
    out = play(tmp_path, RandomSwitch(expert, learner, 1.0, strategy_rng(1, "random_switch", 0, "t")), 10)
    # Step 1: the learner would terminate on a disagreement → the expert's wait is executed instead.
    assert [s.actor for s in out.steps] == ["learner", "expert", "expert"]
    assert out.steps[1].action == expert.actions[1] and out.steps[1].other_action.type == "terminate"
    # Step 2: the learner would answer → the expert's terminate.
    assert out.end_reason == "terminated" and out.steps[2].other_action.type == "answer"


def test_random_switch_is_seeded_and_follows_p(tmp_path: Path) -> None:
    def actors(seed: int, p: float) -> list[str]:
        expert, learner = Scripted(blanks(40, 200), "expert"), Scripted(blanks(40, 800), "learner")
        ctrl = RandomSwitch(expert, learner, p, strategy_rng(seed, "random_switch", 0, "t"))
        return [s.actor for s in play(tmp_path, ctrl, 40).steps]

    a = actors(7, 0.5)
    assert a == actors(7, 0.5)  # same seed, same switches
    assert a != actors(8, 0.5)
    assert 8 <= a.count("learner") <= 32
    assert set(actors(7, 0.0)) == {"expert"}


# -- error-intervention switching ------------------------------------------------------------------------------
def test_error_intervention_takeovers(tmp_path: Path) -> None:
    expert, learner = Scripted(waits(30, 1), "expert"), Scripted(waits(30, 2), "learner")
    monitor = ScriptedMonitor(deviate_at={2, 7})
    ctrl = ErrorIntervention(expert, learner, monitor, min_expert_steps=3, max_interventions=2)
    out = play(tmp_path, ctrl, 15)
    actors = [s.actor for s in out.steps]
    # 0-1 learner; deviation seen before step 2 → expert 2-4; learner 5-6; deviation before 7 →
    # expert from 7 on, for good (the second and last intervention).
    assert actors == ["learner"] * 2 + ["expert"] * 3 + ["learner"] * 2 + ["expert"] * 8
    assert [s.index for s in out.steps if s.intervention] == [2, 7]
    # The monitor was asked before every learner step after the first, and only then.
    assert [v.current.index for v in monitor.views] == [1, 2, 5, 6, 7]
    assert [s.index for s in out.steps if s.monitor is not None] == [1, 2, 5, 6, 7]
    assert out.steps[2].monitor.deviated and not out.steps[1].monitor.deviated
    assert "m2" in out.steps[2].call_ids
    # What the monitor saw: the instruction, the history, the last two screens.
    v = monitor.views[1]
    assert v.task.instruction == "Turn on airplane mode"
    assert v.history == tuple(s.summary for s in out.steps[:2])
    assert (v.previous.index, v.current.index) == (1, 2)
    # The expert taking over was handed the monitor's reason — on the intervention step only.
    guided = [view for view in expert.views if view.guidance]
    assert [view.observation.index for view in guided] == [2, 7]
    assert guided[0].guidance == "off track at 2" and guided[0].guidance_summary == "progress so far"


def test_error_intervention_without_deviation_is_learner_only(tmp_path: Path) -> None:
    expert, learner = Scripted(waits(10, 1), "expert"), Scripted(waits(10, 2), "learner")
    ctrl = ErrorIntervention(expert, learner, ScriptedMonitor(set()), min_expert_steps=3, max_interventions=2)
    out = play(tmp_path, ctrl, 6)
    assert {s.actor for s in out.steps} == {"learner"} and not expert.views
    assert all(s.monitor is not None and not s.monitor.deviated for s in out.steps[1:])


def test_error_intervention_with_more_interventions_hands_back_each_time(tmp_path: Path) -> None:
    expert, learner = Scripted(waits(30, 1), "expert"), Scripted(waits(30, 2), "learner")
    ctrl = ErrorIntervention(
        expert, learner, ScriptedMonitor({1, 3, 5, 7}), min_expert_steps=1, max_interventions=3
    )
    out = play(tmp_path, ctrl, 10)
    assert [s.actor[0] for s in out.steps] == list("leleleeeee")
    assert sum(s.intervention for s in out.steps) == 3
