"""Verified outcomes: the goal checks decide on the simulated phone, whatever the agent claims; the
answer is compared normalised; the success source follows the configuration."""

from __future__ import annotations

from pathlib import Path

from openmobile_core.config import ModelsConfig, RolloutConfig
from openmobile_core.device.sim import SimDevice
from openmobile_core.llm.client import ModelClient
from openmobile_core.rollout.episode import play_episode
from openmobile_core.rollout.policy import EpisodeTask
from openmobile_core.rollout.strategies import ExpertOnly
from openmobile_core.rollout.verify import checks_verdict, choose_source, normalise_answer, verify
from openmobile_core.store.blobs import BlobStore
from openmobile_core.store.records.tasks import Goal, GoalCheck
from openmobile_core.ui.actions import Action
from tests.unit.test_rollout_episode import AIRPLANE_ON, SETTINGS, Scripted, task


def _verify(device, out, t: EpisodeTask, source: str = "auto"):
    return verify(
        ModelClient(ModelsConfig()),
        device,
        t,
        claimed=out.claimed_success,
        answer=out.answer,
        final_pngs=[out.final.screenshot],
        history=out.history,
        success_source=source,
        ended_with=out.ended_with,
        final_hierarchy_xml=out.final.hierarchy,
    )


def _play(device, tmp_path: Path, actions, t: EpisodeTask | None = None):
    return play_episode(
        device,
        BlobStore(tmp_path / "blobs"),
        t or task(),
        lambda: ExpertOnly(Scripted(actions)),
        trajectory_id="traj-v",
        config=RolloutConfig(),
        stable_timeout=1.0,
    )


def test_a_claimed_success_on_an_unmet_goal_is_verified_as_failed(tmp_path: Path) -> None:
    device = SimDevice()
    # Opens Settings, then claims success without touching airplane mode.
    out = _play(device, tmp_path, [AIRPLANE_ON[0], Action.terminate("success")])
    assert out.claimed_success
    v = _verify(device, out, task())
    assert v.claimed is True and v.verified is False
    assert v.source == "checks" and v.success is False
    assert v.judge_producer.is_offline  # the judge ran too, and says who it is


def test_a_met_goal_is_verified_whatever_the_agent_says(tmp_path: Path) -> None:
    device = SimDevice()
    out = _play(device, tmp_path, [*AIRPLANE_ON, Action.terminate("failure")])
    v = _verify(device, out, task())
    assert v.claimed is False and v.verified is True and v.success is True
    # Asked to trust the claim instead, the claim is the success signal (and verified stays kept).
    v = _verify(device, out, task(), source="claimed")
    assert v.source == "claimed" and v.success is False and v.verified is True


def test_answers_compare_normalised(tmp_path: Path) -> None:
    assert normalise_answer("  Home-Net.  ") == normalise_answer("homenet")
    assert normalise_answer("Ava  Chen!") == "ava chen"
    goal = Goal(answer="Ava Chen", status="valid")
    t = EpisodeTask("q", SETTINGS, "Settings", "Who?", goal, 3)
    device = SimDevice()
    assert checks_verdict(device, goal, "ava chen.") is True
    assert checks_verdict(device, goal, "Bob") is False
    assert checks_verdict(device, goal, None) is False
    out = _play(device, tmp_path, [Action.answer("AVA CHEN")], t)
    assert _verify(device, out, t).success is True


def test_without_checks_the_judge_decides() -> None:
    goal = Goal((GoalCheck(SETTINGS, "airplane_is", (True,)),), status="unverifiable")
    assert checks_verdict(SimDevice(), goal, None) is None
    assert choose_source("auto", False) == "judge" and choose_source("auto", True) == "checks"
    assert choose_source("checks", False) == "judge" and choose_source("judge", True) == "judge"
