"""The official OpenMobile files both ways: rollout folders and converter output out, rollout folders
in (from a fixture written here from the documented shape), and the round trip keeping every step."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from openmobile_core.device.sim import SimDevice
from openmobile_core.export.official import import_official
from openmobile_core.export.options import ExportOptions
from openmobile_core.export.run import export_run
from openmobile_core.store.db import Store
from openmobile_core.store.rollout import TrajectoryRepo
from tests.unit.export_helpers import build_run


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    store = Store(tmp_path_factory.mktemp("data"))
    played = build_run(store)
    yield store, played
    store.close()


def _samples(out: Path) -> list[dict]:
    info = json.loads((out / "dataset_info.json").read_text())
    samples = []
    for entry in info.values():
        samples += json.loads((out / entry["file_name"]).read_text())
    return samples


def test_official_export_writes_rollout_folders_and_converter_samples(run, tmp_path):
    store, _ = run
    out = tmp_path / "official"
    summary = export_run(store, "r1", ExportOptions(out=out, format="official"))
    folders = sorted((out / "rollouts").iterdir())
    assert len(folders) == summary.trajectories == 4
    for folder in folders:
        result = json.loads((folder / "result.json").read_text())
        meta = json.loads((folder / "metadata.json").read_text())
        steps = result["trajectory"]
        assert result["goal"] and len(steps) == len(meta["steps"])
        for k, step in enumerate(steps):
            assert step["step"] == k and (folder / f"screenshot_step{k}.png").is_file()
            assert {
                "response",
                "step_history",
                "done",
                "policy_source",
                "monitor_output",
                "intervention_triggered",
            } <= set(step)
            assert step["policy_source"] in ("strong", "weak")
            assert step["step_history"].count("Step ") == k + 1
            assert step["done"] == (k == len(steps) - 1)
            assert "<tool_call>" in step["response"]
    samples = json.loads((out / "train.json").read_text())
    assert len(samples) == summary.samples == 11
    info = json.loads((out / "dataset_info.json").read_text())
    assert info["openmobile_official"]["file_name"] == "train.json"
    assert info["openmobile_official"]["tags"]["role_tag"] == "role"
    for s in samples:
        assert [m["role"] for m in s["messages"]] == ["system", "user", "assistant"]
        assert s["messages"][1]["content"].count("<image>") == len(s["images"]) == 1
        assert (out / s["images"][0]).is_file() and s["bbox"] == []


def test_round_trip_official_export_import_llamafactory_keeps_every_step_and_sample(run, tmp_path):
    store, _ = run
    out = tmp_path / "official"
    export_run(store, "r1", ExportOptions(out=out, format="official", min_success="any"))
    with Store(tmp_path / "other") as other:
        summary = import_official(other, out, "imp")
        assert summary.trajectories == 5 and summary.skipped == {}
        repo, theirs = TrajectoryRepo(store), TrajectoryRepo(other)
        originals = [t for t in repo.trajectories("r1") if t.strategy != "random_switch"]
        imported = theirs.trajectories("imp")
        assert [(t.app, t.strategy, t.task_id, t.instruction) for t in imported] == [
            (t.app, t.strategy, t.task_id, t.instruction) for t in originals
        ]
        assert summary.steps == sum(t.steps for t in originals)
        for a, b in zip(originals, imported, strict=True):
            assert b.success_source == "claimed" and b.success == a.agent_claimed_success
            assert b.verified_success is None
            mine, back = repo.steps(a.id), theirs.steps(b.id)
            assert [
                (s.index, s.actor, s.action, s.thought, s.summary, s.screenshot_sha, s.screen_size)
                for s in back
            ] == [
                (s.index, s.actor, s.action, s.thought, s.summary, s.screenshot_sha, s.screen_size)
                for s in mine
            ]
            assert [(s.rewritten_thought, s.intervention) for s in back] == [
                (s.rewritten_thought, s.intervention) for s in mine
            ]
            assert [s.monitor.deviated if s.monitor else None for s in back] == [
                s.monitor.deviated if s.monitor else None for s in mine
            ]
        # and the training samples of both runs are the same, message for message, image for image
        export_run(store, "r1", ExportOptions(out=tmp_path / "a", validation_fraction=0))
        export_run(other, "imp", ExportOptions(out=tmp_path / "b", validation_fraction=0))
        direct, again = _samples(tmp_path / "a"), _samples(tmp_path / "b")
        assert len(direct) == len(again) == 11
        assert [(s["messages"], s["images"]) for s in direct] == [(s["messages"], s["images"]) for s in again]
        # a re-import replaces, never duplicates
        import_official(other, out, "imp")
        assert other.count("steps", "run_id = ?", ["imp"]) == summary.steps


def _write_official(root: Path) -> None:
    """Three folders as the official code writes them (one per episode) and three broken ones."""
    device = SimDevice(seed=7)
    device.phone.launch("com.android.settings")
    png = device.screenshot()

    def response(thought: str, summary: str, args: dict) -> str:
        call = json.dumps({"name": "mobile_use", "arguments": args})
        return f'Thought: {thought}\nAction: "{summary}"\n<tool_call>\n{call}\n</tool_call>'

    good = root / "0_SystemWifiTurnOn"
    good.mkdir(parents=True)
    steps = [
        (
            "weak",
            response("Open network settings.", "Tap Network", {"action": "click", "coordinate": [500, 300]}),
            None,
            False,
        ),
        (
            "weak",
            response("Go back.", "Press Back", {"action": "system_button", "button": "Back"}),
            "The agent is on track.",
            False,
        ),
        (
            "strong",
            response("Wrong screen; open Wi-Fi.", "Tap Wi-Fi", {"action": "click", "coordinate": [480, 210]}),
            "Deviated: left the settings list.",
            True,
        ),
        (
            "strong",
            response("Wi-Fi is on.", "Finish", {"action": "terminate", "status": "success"}),
            None,
            False,
        ),
    ]
    history = ""
    result = {"goal": "Turn on Wi-Fi", "trajectory": []}
    for k, (source, text, monitor, intervention) in enumerate(steps):
        history += f"Step {k + 1}: {json.loads(text.split(chr(10))[1][8:])}; "
        result["trajectory"].append(
            {
                "step": k,
                "response": text,
                "step_history": history,
                "done": k == len(steps) - 1,
                "policy_source": source,
                "monitor_output": monitor,
                "intervention_triggered": intervention,
            }
        )
        (good / f"screenshot_step{k}.png").write_bytes(png)
    (good / "result.json").write_text(json.dumps(result))
    (good / "metadata.json").write_text(
        json.dumps(
            {"steps": [{"step": k, "logical_screen_size": [1080, 2400], "ui_elements": []} for k in range(4)]}
        )
    )
    # the Qwen2.5-VL reply form, results.json spelling, an answer: a claimed success, expert only
    qa = root / "1_ClockQuestion"
    qa.mkdir()
    text = '<thinking>\nThe snooze is shown.\n</thinking>\n<tool_call>\n{"name": "mobile_use", "arguments": {"action": "answer", "text": "10 minutes"}}\n</tool_call>\n<conclusion>\n"Answer the question"\n</conclusion>'
    (qa / "results.json").write_text(
        json.dumps(
            {
                "goal": "How long is the snooze?",
                "trajectory": [{"step": 0, "response": text, "policy_source": "strong"}],
            }
        )
    )
    (qa / "screenshot_step0.png").write_bytes(png)
    # a run that gave up: claimed failure
    gave_up = root / "2_Failed"
    gave_up.mkdir()
    (gave_up / "result.json").write_text(
        json.dumps(
            {
                "goal": "Do the impossible",
                "trajectory": [
                    {
                        "step": 0,
                        "response": response(
                            "No way.", "Give up", {"action": "terminate", "status": "failure"}
                        ),
                        "policy_source": "strong",
                    }
                ],
            }
        )
    )
    (gave_up / "screenshot_step0.png").write_bytes(png)
    # broken: a missing screenshot, a reply with no tool call, no result file at all
    for name, body in (
        (
            "3_NoShot",
            {"goal": "x", "trajectory": [{"step": 0, "response": response("t", "s", {"action": "wait"})}]},
        ),
        ("4_Garbled", {"goal": "y", "trajectory": [{"step": 0, "response": "I think I will click."}]}),
    ):
        (root / name).mkdir()
        (root / name / "result.json").write_text(json.dumps(body))
    (root / "4_Garbled" / "screenshot_step0.png").write_bytes(png)
    (root / "5_Empty").mkdir()


def test_import_reads_official_folders_and_skips_broken_ones_by_reason(tmp_path):
    _write_official(tmp_path / "runs")
    with Store(tmp_path / "data") as store:
        summary = import_official(store, tmp_path / "runs", "official")
        assert summary.skipped == {"bad_screenshot": 1, "unparseable_response": 1, "no_result_json": 1}
        assert any("4_Garbled" in p for p in summary.problems)
        assert summary.trajectories == 3 and summary.steps == 6 and summary.images == 1
        repo = TrajectoryRepo(store)
        by_goal = {t.instruction: t for t in repo.trajectories("official")}
        wifi = by_goal["Turn on Wi-Fi"]
        assert wifi.strategy == "error_intervention" and wifi.interventions == 1
        assert (wifi.success, wifi.success_source, wifi.verified_success) == (True, "claimed", None)
        assert (wifi.expert_steps, wifi.learner_steps) == (2, 2)
        steps = repo.steps(wifi.id)
        assert [s.actor for s in steps] == ["learner", "learner", "expert", "expert"]
        assert steps[2].action.coordinate == (480, 210) and steps[2].intervention
        assert steps[2].monitor.reason.startswith("Deviated") and steps[0].monitor is None
        assert steps[1].summary == "Press Back" and steps[0].thought == "Open network settings."
        assert steps[0].screen_size == (1080, 2400) and store.blobs.exists(steps[0].screenshot_sha)
        assert steps[0].producer.model == "official:weak"
        qa = by_goal["How long is the snooze?"]
        assert (qa.strategy, qa.end_reason, qa.answer, qa.success) == (
            "expert",
            "answered",
            "10 minutes",
            True,
        )
        assert repo.steps(qa.id)[0].summary == "Answer the question"
        failed = by_goal["Do the impossible"]
        assert failed.success is False and failed.agent_claimed_success is False
        # and the imported run exports: the claimed successes with an expert step
        out = export_run(store, "official", ExportOptions(out=tmp_path / "out"))
        assert out.trajectories == 2 and out.samples == 3
        assert out.dropped["trajectory:not_successful_configured"] == 1
