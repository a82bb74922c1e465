"""Offline heuristic judges: task scoring from the wording, success from how the episode ended and the final tree."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET

from openmobile_core.llm.prompts.success_judge import JudgeInput, Judgement
from openmobile_core.llm.prompts.task_scoring import ScoringInput, TaskScores

_QUOTED = re.compile(r"'([^']{1,80})'|\"([^\"]{1,80})\"|‘([^’]{1,80})’|“([^”]{1,80})”")
_NUMBER = re.compile(r"\b\d+(?:[.:]\d+)?\b")
_CLAUSE = re.compile(r",\s*(?:and|then)\s|\s(?:and|then)\s|;|,\s", re.I)
_VAGUE = re.compile(
    r"\b(manage|something|somewhere|etc|if necessary|if needed|as needed|stuff|things|maybe|whatever)\b", re.I
)
_ONLINE = re.compile(
    r"\b(internet|online|log ?in|sign ?in|sign up|download|website|browser|web page|wi-?fi password)\b", re.I
)
_STEPWISE = re.compile(
    r"\b(then (tap|click|press|select|scroll)|click on|tap on|tap the|press the|scroll down)\b", re.I
)
_TEMPORARY = re.compile(r"\b(popup|pop-up|dialog|toast|notification shade)\b", re.I)
_QUESTION = re.compile(r"\?|^(how many|what|which|who|when|where|is there|are there)\b", re.I)
_FORMAT_HINT = re.compile(r"\banswer (with|in)\b|\bseparated by\b|\bsingle number\b|\bonly\b", re.I)


def _clamp(value: int) -> int:
    return max(1, min(5, value))


def quoted_values(text: str) -> list[str]:
    return [next(g for g in m.groups() if g) for m in _QUOTED.finditer(text)]


def score_task(inputs: ScoringInput) -> TaskScores:
    """Scores from the instruction's wording (concrete values, clauses, length, vagueness, offline
    feasibility) and, when the stage knows it, the goal: its state checks count as steps, and a goal
    the phone can check makes the end state clear."""
    task = inputs.task.strip()
    words = task.split()
    specifics = len(quoted_values(task)) + len(_NUMBER.findall(task))
    clauses = 1 + len(_CLAUSE.findall(task))
    # Each state check of the goal is a change the executor must bring about: a step of the task.
    steps = max(clauses, inputs.goal_checks)
    complexity = _clamp(1 + (steps >= 2) + (steps >= 3) + (len(words) >= 12) + (specifics >= 2))
    reasons = []
    clarity = 5 if specifics >= 2 else 4 if specifics == 1 else 3
    if inputs.goal_checkable is True and specifics < 2:
        clarity += 1  # the end state is defined (the phone checks it) even where the wording is terse
        reasons.append("checkable goal")
    elif inputs.goal_checkable is False:
        reasons.append("goal not machine-checkable")
    if _VAGUE.search(task):
        clarity -= 2
        reasons.append("vague wording")
    if _QUESTION.search(task) and not _FORMAT_HINT.search(task):
        clarity -= 1
        reasons.append("question without an answer format")
    reasonableness = 5
    if _ONLINE.search(task):
        reasonableness -= 3
        reasons.append("needs network or login")
    if _STEPWISE.search(task):
        reasonableness -= 2
        reasons.append("step-by-step instructions")
    if _TEMPORARY.search(task):
        reasonableness -= 1
        reasons.append("bound to a temporary state")
    if len(words) < 4:
        reasonableness -= 2
        reasons.append("too short to be a task")
    reason = "offline heuristic: " + (
        ", ".join(reasons) if reasons else f"{specifics} concrete values, {clauses} clauses"
    )
    return TaskScores(complexity, _clamp(clarity), _clamp(reasonableness), reason)


def _screen_texts(xml: str) -> str:
    if not xml.strip():
        return ""
    try:
        root = ET.fromstring(xml)
    except ET.ParseError:
        return ""
    parts = []
    for node in root.iter("node"):
        parts.extend(v for v in (node.get("text", ""), node.get("content-desc", "")) if v)
    return "\n".join(parts).lower()


def judge_success(inputs: JudgeInput) -> Judgement:
    """Success only when the episode claimed it and the evidence available offline does not contradict it."""
    ended = inputs.ended_with.strip().lower()
    if not ended or "failure" in ended or "max_steps" in ended or "error" in ended:
        return Judgement(False, f"offline heuristic: the episode ended with {ended or 'no terminal action'}")
    if len(inputs.history) >= 3 and len(set(inputs.history[-3:])) == 1:
        return Judgement(False, "offline heuristic: the last three actions were identical (stuck in a loop)")
    if ended.startswith("answer"):
        answer = (inputs.answer or "").strip()
        if not answer:
            return Judgement(False, "offline heuristic: a question-answering episode ended without an answer")
        if re.search(r"\bhow many\b|\bnumber\b", inputs.instruction, re.I) and not re.search(r"\d", answer):
            return Judgement(False, "offline heuristic: the task asks for a number but the answer has none")
        return Judgement(True, "offline heuristic: the agent answered in a plausible form (not checked)")
    values = quoted_values(inputs.instruction)
    screen = _screen_texts(inputs.final_hierarchy_xml)
    if values and screen:
        found = [v for v in values if v.lower() in screen]
        if len(found) * 2 < len(values):
            missing = ", ".join(repr(v) for v in values if v not in found)
            return Judgement(
                False, f"offline heuristic: values from the instruction not on the final screen: {missing}"
            )
        return Judgement(
            True, f"offline heuristic: claimed success and {len(found)}/{len(values)} values are on screen"
        )
    return Judgement(True, "offline heuristic: the agent claimed success; nothing offline contradicts it")


class HeuristicTaskScorer:
    """The offline ``task_scoring``."""

    prompt_id = "task_scoring"
    name = "offline:heuristic-judge"

    def run(self, inputs: ScoringInput) -> TaskScores:
        return score_task(inputs)


class HeuristicSuccessJudge:
    """The offline ``success_judge``."""

    prompt_id = "success_judge"
    name = "offline:heuristic-judge"

    def run(self, inputs: JudgeInput) -> Judgement:
        return judge_success(inputs)
