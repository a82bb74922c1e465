"""The offline backend: model-free implementations behind the same prompts (the default of every role).

To add one (the generator, planner expert, noisy learner, monitor …): write a class with
``prompt_id``, ``name`` and ``run(inputs) -> output record`` in a module here and list it in
``default_offline_backend``; or, when it needs stage state such as the transition graph,
``client.offline.register(MyImpl(graph))`` at the stage.
"""

from __future__ import annotations

from openmobile_core.llm.offline.annotator import TreeAnnotator, annotate_tree
from openmobile_core.llm.offline.base import OfflineBackend, OfflineRole
from openmobile_core.llm.offline.decomposer import RuleDecomposer
from openmobile_core.llm.offline.generator import ComposerGenerator
from openmobile_core.llm.offline.goal import OfflineGoal
from openmobile_core.llm.offline.judge import HeuristicSuccessJudge, HeuristicTaskScorer
from openmobile_core.llm.offline.reverse import ReverseTemplater
from openmobile_core.llm.offline.rewriter import TemplateRewriter
from openmobile_core.llm.offline.text_input import HintTextInput, choose_text
from openmobile_core.llm.prompts.ping import PingInput, Pong


class OfflinePing:
    """``llm check`` on an offline role: answers without a model."""

    prompt_id = "ping"
    name = "offline"

    def run(self, inputs: PingInput) -> Pong:
        return Pong(True)


def default_offline_backend() -> OfflineBackend:
    return OfflineBackend(
        [
            TreeAnnotator(),
            HintTextInput(),
            HeuristicTaskScorer(),
            HeuristicSuccessJudge(),
            ReverseTemplater(),
            ComposerGenerator(),
            OfflineGoal(),
            TemplateRewriter(),
            OfflinePing(),
            RuleDecomposer(),
        ]
    )


__all__ = [
    "ComposerGenerator",
    "HeuristicSuccessJudge",
    "HeuristicTaskScorer",
    "HintTextInput",
    "OfflineBackend",
    "OfflineGoal",
    "OfflinePing",
    "OfflineRole",
    "ReverseTemplater",
    "RuleDecomposer",
    "TemplateRewriter",
    "TreeAnnotator",
    "annotate_tree",
    "choose_text",
    "default_offline_backend",
]
