"""The official OpenMobile code's files, both ways.

Export (``--format official``) writes its rollout folders — ``rollouts/<dir>/result.json`` (``goal``,
``trajectory[{step, response, step_history, done, policy_source, monitor_output,
intervention_triggered}]``, plus ``conclusion``/``thinking_refine`` for rewritten steps),
``screenshot_step{k}.png`` and ``metadata.json`` — and its converter's training file (``messages`` +
``images`` per sample step) with a ``dataset_info.json``. Import reads such folders into
``trajectories``/``steps``; the official code keeps no verified outcome, so an imported trajectory's
success is its own claim (the last action is ``terminate(success)`` or ``answer``), marked
``success_source="claimed"``.
"""

from __future__ import annotations

import json
import re
from collections import Counter
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from openmobile_core.errors import ActionError, ExportError, ImageDecodeError
from openmobile_core.export.images import ImageSink
from openmobile_core.export.select import Selected
from openmobile_core.export.sharegpt import build_sample
from openmobile_core.llm.prompts.mobile_use_step import assistant_text, describe_action, parse_step
from openmobile_core.llm.structured import OutputInvalid
from openmobile_core.store.db import Store
from openmobile_core.store.ids import stable_id
from openmobile_core.store.records.producer import Producer
from openmobile_core.store.records.rollout import (
    STRATEGIES,
    MonitorRecord,
    StepRecord,
    TrajectoryRecord,
    trajectory_id,
)
from openmobile_core.store.rollout import TrajectoryRepo
from openmobile_core.store.runs import RunRepo
from openmobile_core.ui.actions import Action, parse_tool_call
from openmobile_core.ui.png import check_png

ROLLOUTS = "rollouts"
TRAIN_FILE = "train.json"
POLICY_SOURCE = {"expert": "strong", "learner": "weak"}
ACTOR = {"strong": "expert", "weak": "learner"}


# export ----------------------------------------------------------------------------------------------
def folder_name(t: TrajectoryRecord) -> str:
    return f"{t.app}_{t.id}"


def _history(lines: list[str]) -> str:
    return "".join(f"Step {i}: {line}; " for i, line in enumerate(lines, 1))


def write_rollout(sel: Selected, root: Path, sink: ImageSink) -> list[str]:
    """One trajectory's folder under ``root/rollouts``; returns the per-step screenshot paths
    relative to ``root``."""
    t = sel.trajectory
    folder = root / ROLLOUTS / folder_name(t)
    folder.mkdir(parents=True)
    steps, meta, images, done = [], [], [], []
    for s in sel.steps:
        name = f"screenshot_step{s.index}.png"
        sink.place(s.screenshot_sha, folder / name)
        images.append(f"{ROLLOUTS}/{folder.name}/{name}")
        done.append(s.summary)
        row: dict[str, Any] = {
            "step": s.index,
            "response": assistant_text(s.thought, s.summary, s.action),
            "step_history": _history(done),
            "done": s.index == len(sel.steps) - 1,
            "policy_source": POLICY_SOURCE[s.actor],
            "monitor_output": (
                {"deviated": s.monitor.deviated, "reason": s.monitor.reason, "summary": s.monitor.summary}
                if s.monitor is not None
                else None
            ),
            "intervention_triggered": s.intervention,
        }
        if s.rewritten_thought is not None:
            row["thinking_refine"] = s.rewritten_thought
            row["conclusion"] = s.rewritten_conclusion if s.rewritten_conclusion is not None else s.summary
        steps.append(row)
        meta.append({"step": s.index, "logical_screen_size": list(s.screen_size), "ui_elements": []})
    result = {
        "goal": t.instruction,
        "task_id": t.task_id,
        "app": t.app,
        "strategy": t.strategy,
        "round": t.round,
        "expert_model": t.expert_model,
        "learner_model": t.learner_model,
        "trajectory": steps,
    }
    _dump(folder / "result.json", result)
    _dump(folder / "metadata.json", {"app": t.app, "steps": meta})
    return images


def converter_samples(sel: Selected, images: list[str], model_format: str, use_rewritten: bool) -> list[dict]:
    """The official converter's samples (``id``, ``messages``, ``images``, ``bbox``) for ``sel``."""
    out = []
    for i in sel.samples:
        sample = build_sample(sel, i, [images[i]], model_format=model_format, use_rewritten=use_rewritten)
        sample["id"] = f"{folder_name(sel.trajectory)}_step{i}"
        sample["bbox"] = []
        out.append(sample)
    return out


def _dump(path: Path, data: Any) -> None:
    path.write_text(json.dumps(data, ensure_ascii=False, indent=2, sort_keys=True) + "\n", encoding="utf-8")


# import ----------------------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class ImportSummary:
    run_id: str
    source: str
    trajectories: int
    steps: int
    images: int
    skipped: dict[str, int] = field(default_factory=dict)
    problems: tuple[str, ...] = ()  # the first problem of each skip reason, for the user

    def as_dict(self) -> dict[str, Any]:
        return {
            "run_id": self.run_id,
            "source": self.source,
            "trajectories": self.trajectories,
            "steps": self.steps,
            "images": self.images,
            "skipped": dict(self.skipped),
            "problems": list(self.problems),
        }

    def line(self) -> str:
        skipped = ", ".join(f"{k} {v}" for k, v in sorted(self.skipped.items())) or "none"
        return (
            f"imported {self.trajectories} trajectories ({self.steps} steps, {self.images} images) from "
            f"{self.source} into run {self.run_id}; skipped: {skipped}"
        )


class _Skip(Exception):
    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(detail)
        self.reason = reason


def episode_dirs(root: Path) -> list[Path]:
    """The rollout folders under ``root``: ``root`` itself, ``root/rollouts/*`` or ``root/*``."""
    if not root.is_dir():
        raise ExportError(f"{root} is not a folder of official OpenMobile rollouts")
    if _result_file(root) is not None:
        return [root]
    base = root / ROLLOUTS if (root / ROLLOUTS).is_dir() else root
    return sorted(p for p in base.iterdir() if p.is_dir())


def _result_file(folder: Path) -> Path | None:
    for name in ("result.json", "results.json"):  # the official code writes either
        if (folder / name).is_file():
            return folder / name
    return None


def _load_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise _Skip("bad_json", f"{path}: {exc}") from None


def _strategy(result: dict[str, Any], sources: list[str], interventions: int) -> str:
    given = result.get("strategy")
    if given in STRATEGIES:
        return given
    if set(sources) == {"strong"}:
        return "expert"
    if set(sources) == {"weak"}:
        return "self_evolution"
    return "error_intervention" if interventions else "random_switch"


def _monitor(value: Any) -> MonitorRecord | None:
    if value is None or value == "":
        return None
    if isinstance(value, dict):
        return MonitorRecord(
            bool(value.get("deviated")), str(value.get("reason", "")), str(value.get("summary", ""))
        )
    # The official monitor keeps its reply text: a verdict we cannot read, kept as the reason.
    return MonitorRecord(False, str(value))


_THINKING = re.compile(r"<thinking>\s*(.*?)\s*</thinking>", re.S | re.I)
_CONCLUSION = re.compile(r"<conclusion>\s*(.*?)\s*</conclusion>", re.S | re.I)


def parse_response(text: str) -> tuple[str, str, Action]:
    """(thought, summary, action) of an official reply: the Qwen3-VL ``Thought:/Action:`` form, or
    the Qwen2.5-VL ``<thinking>…</thinking><tool_call>…<conclusion>…`` one its converter also reads."""
    try:
        return parse_step(text)
    except OutputInvalid as first:
        try:
            action = parse_tool_call(text)
        except ActionError:
            raise first from None
        thinking = _THINKING.search(text)
        if thinking is None:
            raise first from None
        conclusion = _CONCLUSION.search(text)
        summary = conclusion.group(1).strip().strip('"') if conclusion else ""
        return " ".join(thinking.group(1).split()), summary or describe_action(action), action


def read_episode(folder: Path, run_id: str) -> tuple[TrajectoryRecord, list[StepRecord], list[bytes]]:
    """One rollout folder as records and its screenshots; ``_Skip`` names what is wrong with it."""
    result_path = _result_file(folder)
    if result_path is None:
        raise _Skip("no_result_json", f"{folder}: no result.json")
    result = _load_json(result_path)
    if not isinstance(result, dict) or not isinstance(result.get("trajectory"), list):
        raise _Skip("bad_result_json", f"{result_path}: no 'trajectory' list")
    goal = str(result.get("goal") or result.get("instruction") or "").strip()
    if not goal:
        raise _Skip("no_goal", f"{result_path}: no 'goal'")
    raw_steps = sorted(result["trajectory"], key=lambda s: int(s.get("step", 0)))
    if not raw_steps:
        raise _Skip("no_steps", f"{result_path}: an empty trajectory")
    meta_path = folder / "metadata.json"
    metadata = _load_json(meta_path) if meta_path.is_file() else {}
    app = str(result.get("app") or (metadata or {}).get("app") or "unknown")
    task_id = str(result.get("task_id") or stable_id("official-task", folder.name, goal))
    sources = [str(s.get("policy_source", "strong")) for s in raw_steps]
    interventions = sum(1 for s in raw_steps if s.get("intervention_triggered"))
    strategy = _strategy(result, sources, interventions)
    round_ = int(result.get("round") or 0)
    tid = trajectory_id(run_id, task_id, strategy, round_)
    models = {"expert": result.get("expert_model"), "learner": result.get("learner_model")}
    steps, pngs = [], []
    for index, raw in enumerate(raw_steps):
        number = int(raw.get("step", index))
        shot = folder / f"screenshot_step{number}.png"
        try:
            png = shot.read_bytes()
            size = check_png(png, str(shot))  # whole: a truncated or corrupt file is skipped, never stored
        except (OSError, ImageDecodeError) as exc:
            raise _Skip("bad_screenshot", f"{shot}: {exc}") from None
        try:
            thought, summary, action = parse_response(str(raw.get("response", "")))
        except OutputInvalid as exc:
            raise _Skip("unparseable_response", f"{result_path} step {number}: {exc}") from None
        source = sources[index]
        if source not in ACTOR:
            raise _Skip("unknown_policy_source", f"{result_path} step {number}: policy_source {source!r}")
        actor = ACTOR[source]
        refined = raw.get("thinking_refine")
        steps.append(
            StepRecord(
                trajectory_id=tid,
                index=index,
                actor=actor,  # type: ignore[arg-type]
                action=action,
                thought=thought,
                summary=summary,
                screenshot_sha="",  # set once the blob is stored
                screen_size=size,
                producer=Producer("model", str(models[actor] or f"official:{source}"), "official", "import"),
                monitor=_monitor(raw.get("monitor_output")),
                intervention=bool(raw.get("intervention_triggered")),
                raw_response=str(raw.get("response", "")),
                rewritten_thought=str(refined) if refined is not None else None,
                rewritten_conclusion=str(raw.get("conclusion")) if refined is not None else None,
            )
        )
        pngs.append(png)
    last = steps[-1].action
    claimed = last.type == "answer" or (last.type == "terminate" and last.status == "success")
    trajectory = TrajectoryRecord(
        id=tid,
        run_id=run_id,
        task_id=task_id,
        app=app,
        strategy=strategy,  # type: ignore[arg-type]
        round=round_,
        status="done",
        instruction=goal,
        seed=None,
        steps=len(steps),
        end_reason="answered"
        if last.type == "answer"
        else "terminated"
        if last.type == "terminate"
        else "max_steps",
        expert_model=str(models["expert"] or "official:strong"),
        learner_model=str(models["learner"]) if models["learner"] else None,
        agent_claimed_success=claimed,
        success_source="claimed",
        success=claimed,
        answer=last.text if last.type == "answer" else None,
        interventions=interventions,
        expert_steps=sum(1 for s in steps if s.actor == "expert"),
        learner_steps=sum(1 for s in steps if s.actor == "learner"),
    )
    return trajectory, steps, pngs


def import_official(store: Store, root: Path, run_id: str) -> ImportSummary:
    """Read every rollout folder under ``root`` into run ``run_id`` (created when new). A folder that
    cannot be read is skipped whole and counted by reason; each trajectory is written atomically, and
    a re-import replaces the earlier rows (same ids)."""
    runs = RunRepo(store)
    if runs.get_run(run_id) is None:
        runs.ensure_run(run_id, {"imported_from": "official", "source": str(root)}, 0)
    repo = TrajectoryRepo(store)
    skipped: Counter[str] = Counter()
    problems: dict[str, str] = {}
    n_traj = n_steps = 0
    shas: set[str] = set()
    for folder in episode_dirs(root):
        try:
            trajectory, steps, pngs = read_episode(folder, run_id)
        except _Skip as skip:
            skipped[skip.reason] += 1
            problems.setdefault(skip.reason, str(skip))
            continue
        stored = []
        for step, png in zip(steps, pngs, strict=True):
            sha = store.blobs.put(png)
            shas.add(sha)
            stored.append(replace(step, screenshot_sha=sha))
        repo.replace(trajectory, stored)
        n_traj += 1
        n_steps += len(stored)
    return ImportSummary(
        run_id, str(root), n_traj, n_steps, len(shas), dict(skipped), tuple(problems.values())
    )
