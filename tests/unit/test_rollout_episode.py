"""The episode loop on the simulated phone with scripted policies: steps recorded from the reset home
screen, the guards (repeat, system dialogs, step limit), replays after transient device errors, and
policy errors recorded as failed episodes."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from openmobile_core.config import RolloutConfig, SimConfig
from openmobile_core.device.sim import SimDevice
from openmobile_core.errors import (
    AppCrashedError,
    AppNotRespondingError,
    DeviceDisconnectedError,
    ModelOutputError,
    ModelServerError,
)
from openmobile_core.rollout.episode import DIALOG_LIMIT, on_system_dialog, play_episode
from openmobile_core.rollout.policy import EpisodeTask, Proposal, StepView
from openmobile_core.rollout.strategies import ExpertOnly, LearnerOnly
from openmobile_core.store.blobs import BlobStore
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.tasks import Goal, GoalCheck
from openmobile_core.ui.actions import Action

SETTINGS = "com.android.settings"
SIZE = (1080, 2400)
SCRIPTED = Producer("offline", "scripted", "test", "1")


def px(x: int, y: int) -> Action:
    return Action.from_pixels("click", SIZE, xy=(x, y))


# Home → Settings → Network & internet → the Airplane mode switch.
AIRPLANE_ON = [px(135, 565), px(540, 348), px(957, 672)]


def task(seed: int = 3) -> EpisodeTask:
    goal = Goal((GoalCheck(SETTINGS, "airplane_is", (True,)),), status="valid")
    return EpisodeTask("t1", SETTINGS, "Settings", "Turn on airplane mode", goal, seed)


@dataclass
class Scripted:
    """Plays ``actions`` in order (then repeats the last); ``hook(index)`` may raise to inject a failure."""

    actions: Sequence[Action]
    actor: str = "expert"
    model: str = "scripted"
    hook: Callable[[int], None] | None = None
    views: list[StepView] = field(default_factory=list)

    def propose(self, view: StepView) -> Proposal:
        i = len(self.views)
        self.views.append(view)
        if self.hook is not None:
            self.hook(i)
        action = self.actions[min(i, len(self.actions) - 1)]
        return Proposal(action, f"step {i}", f"{self.actor} {action.type} {i}", SCRIPTED, cost=0.001)


def run(device, tmp_path: Path, policy: Scripted, config: RolloutConfig | None = None, distance=None):
    return play_episode(
        device,
        BlobStore(tmp_path / "blobs"),
        task(),
        lambda: ExpertOnly(policy),
        trajectory_id="traj-1",
        config=config or RolloutConfig(),
        stable_timeout=1.0,
        distance=distance,
    )


def test_episode_plays_from_home_records_every_step_and_ends_on_terminate(tmp_path: Path) -> None:
    device = SimDevice(seed=9)
    device.launch_app(SETTINGS)  # the reset must bring it back to the home screen
    policy = Scripted([*AIRPLANE_ON, Action.terminate("success")])
    out = run(device, tmp_path, policy)
    assert out.end_reason == "terminated" and out.status == "done" and out.claimed_success
    assert device.phone.app_state(SETTINGS).airplane is True
    assert [s.index for s in out.steps] == [0, 1, 2, 3]
    assert [s.action for s in out.steps] == policy.actions
    assert policy.views[0].observation.package != SETTINGS  # step 0 saw the launcher
    assert policy.views[3].history == ("expert click 0", "expert click 1", "expert click 2")
    assert policy.views[2].previous == policy.views[1].observation
    blobs = BlobStore(tmp_path / "blobs")
    for s in out.steps:
        assert s.trajectory_id == "traj-1" and s.actor == "expert" and s.producer == SCRIPTED
        assert blobs.get(s.screenshot_sha, "png")[:8] == b"\x89PNG\r\n\x1a\n"
        assert "<hierarchy" in blobs.get(s.hierarchy_sha, "xml").decode()
        assert s.state_id is not None
    assert [s.state_id for s in out.steps] == [
        "launcher.home",
        "settings.main",
        "settings.network",
        "settings.network",
    ]
    assert out.cost == pytest.approx(0.004)
    assert out.final.screenshot_sha == out.steps[-1].screenshot_sha  # terminate leaves the screen


def test_same_episode_twice_gives_identical_steps(tmp_path: Path) -> None:
    a = run(SimDevice(seed=1), tmp_path, Scripted([*AIRPLANE_ON, Action.terminate("success")]))
    b = run(SimDevice(seed=2), tmp_path, Scripted([*AIRPLANE_ON, Action.terminate("success")]))
    assert a.steps == b.steps  # the task seed, not the device's, decides the screens


def test_repeated_action_ends_the_episode(tmp_path: Path) -> None:
    out = run(SimDevice(), tmp_path, Scripted([px(540, 1500)]), RolloutConfig(repeat_limit=4))
    assert out.end_reason == "repeated_action"
    assert len(out.steps) == 4 and not out.claimed_success


def test_step_limit(tmp_path: Path) -> None:
    waits = [Action.wait(1 + i / 10) for i in range(10)]
    out = run(SimDevice(), tmp_path, Scripted(waits), RolloutConfig(max_steps=5))
    assert out.end_reason == "max_steps" and len(out.steps) == 5
    assert len(out.distances) == 6  # one per screen, the final one included


class UnknownDialogs(SimDevice):
    """A phone whose system dialogs are not crash/ANR ones (their title reworded)."""

    def hierarchy(self) -> str:
        return super().hierarchy().replace("keeps stopping", "needs your attention")


def test_an_unknown_system_dialog_is_left_to_the_policy_but_bounded(tmp_path: Path) -> None:
    device = UnknownDialogs(config=SimConfig(crash_rate=1.0))
    # Open Settings (it crashes at once), then tap beside the dialog's buttons.
    policy = Scripted([px(135, 565)] + [Action.wait(1 + i / 10) for i in range(20)])
    out = run(device, tmp_path, policy)
    assert out.end_reason == "left_app_dialog"
    assert on_system_dialog(out.final)
    assert len(out.steps) == 1 + DIALOG_LIMIT


@pytest.mark.parametrize(
    ("faults", "error"),
    [(SimConfig(crash_rate=1.0), AppCrashedError), (SimConfig(anr_rate=1.0), AppNotRespondingError)],
)
def test_crash_and_anr_dialogs_replay_the_episode_then_fail_typed(tmp_path: Path, faults, error) -> None:
    plays: list[Scripted] = []

    def controller():
        plays.append(Scripted([px(135, 565), Action.terminate("success")]))
        return ExpertOnly(plays[-1])

    blobs = BlobStore(tmp_path / "blobs")
    with pytest.raises(error) as caught:
        play_episode(
            SimDevice(config=faults),
            blobs,
            task(),
            controller,
            trajectory_id="traj-1",
            config=RolloutConfig(episode_attempts=2),
            stable_timeout=1.0,
        )
    assert caught.value.transient and len(plays) == 2  # every play met the dialog: replayed, then raised
    # The dialog screen itself was never stored (only the home screen each play started from).
    assert len(list((tmp_path / "blobs").rglob("*.png"))) == 1


def test_answer_ends_the_episode_with_the_answer(tmp_path: Path) -> None:
    out = run(SimDevice(), tmp_path, Scripted([px(135, 565), Action.answer("HomeNet")]))
    assert out.end_reason == "answered" and out.answer == "HomeNet" and out.claimed_success


def test_transient_device_error_replays_the_episode_from_its_start(tmp_path: Path) -> None:
    clean = run(SimDevice(), tmp_path, Scripted([*AIRPLANE_ON, Action.terminate("success")]))
    plays = {"n": 0}

    def lose_device_once(i: int) -> None:
        if i == 2 and plays["n"] == 0:
            plays["n"] += 1
            raise DeviceDisconnectedError("adb lost")

    policies: list[Scripted] = []

    def controller():
        policies.append(Scripted([*AIRPLANE_ON, Action.terminate("success")], hook=lose_device_once))
        return ExpertOnly(policies[-1])

    out = play_episode(
        SimDevice(),
        BlobStore(tmp_path / "blobs"),
        task(),
        controller,
        trajectory_id="traj-1",
        config=RolloutConfig(),
        stable_timeout=1.0,
    )
    assert out.attempts == 2 and len(policies) == 2
    assert out.steps == clean.steps  # never half-recorded: the replay's steps only


def test_device_lost_on_every_attempt_raises(tmp_path: Path) -> None:
    calls = []

    def always(i: int) -> None:
        calls.append(i)
        raise DeviceDisconnectedError("gone")

    with pytest.raises(DeviceDisconnectedError):
        run(SimDevice(), tmp_path, Scripted([px(1, 1)], hook=always), RolloutConfig(episode_attempts=3))
    # A fresh controller per play, not shared: each play asks its own policy once.
    assert len(calls) == 3


def test_policy_output_error_is_a_recorded_failure(tmp_path: Path) -> None:
    def bad_reply(i: int) -> None:
        if i == 2:
            raise ModelOutputError("no tool call after 2 re-asks")

    out = run(SimDevice(), tmp_path, Scripted(AIRPLANE_ON, hook=bad_reply))
    assert out.status == "failed" and out.end_reason == "policy_error"
    assert "no tool call" in (out.error or "")
    assert len(out.steps) == 2  # the steps played before the bad reply are kept


def test_transient_model_error_propagates(tmp_path: Path) -> None:
    def overloaded(i: int) -> None:
        raise ModelServerError("503 through every retry")

    with pytest.raises(ModelServerError):
        run(SimDevice(), tmp_path, Scripted(AIRPLANE_ON, hook=overloaded))


def test_distances_and_error_recovery_flags_come_from_the_distance_function(tmp_path: Path) -> None:
    # A stand-in for the goal oracle: distance = the number of the script's clicks still to do, but
    # a detour (Back after opening Settings) costs one more.
    seen = []

    def distance(device: SimDevice) -> int:
        seen.append(device.phone.frame().state_id)
        return [3, 2, 3, 2, 1, 0][min(len(seen) - 1, 5)]

    script = [px(135, 565), Action.system_button("Back"), px(135, 565), px(540, 348), px(957, 672)]
    out = play_episode(
        SimDevice(),
        BlobStore(tmp_path / "blobs"),
        task(),
        lambda: LearnerOnly(Scripted([*script, Action.terminate("success")], actor="learner")),
        trajectory_id="traj-1",
        config=RolloutConfig(),
        stable_timeout=1.0,
        distance=distance,
    )
    assert [s.distance for s in out.steps] == [3, 2, 3, 2, 1, 0]
    # Step 1 (Back) increased the distance; step 2 started to undo it.
    assert [s.error_recovery for s in out.steps] == [False, False, True, False, False, False]
    assert all(s.actor == "learner" for s in out.steps)
