"""The offline ``task_goal``: it cannot read a free-form instruction, so it honestly says unverifiable."""

from __future__ import annotations

from openmobile_core.llm.prompts.task_goal import GoalInput, ProposedGoal


class OfflineGoal:
    """Goals for model-written tasks need a model; the offline generator attaches its own goals instead."""

    prompt_id = "task_goal"
    name = "offline"

    def run(self, inputs: GoalInput) -> ProposedGoal:
        return ProposedGoal(
            unverifiable=True, reason="offline: the offline backend does not read free-form instructions"
        )
