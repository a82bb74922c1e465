"""Functionality coverage: the offline decomposer (honestly labelled), coverage against a reference,
and curves that never go down as instructions are added, per strategy and per app."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from openmobile_core.analysis.coverage import coverage, coverage_matrix, curve, write_coverage
from openmobile_core.analysis.instructions import Instruction, default_benchmark_path, read_instructions
from openmobile_core.config import ModelsConfig
from openmobile_core.llm import ModelClient
from openmobile_core.llm.offline.decomposer import decompose
from openmobile_core.llm.prompts.functionality_decompose import FUNCTIONALITY_DECOMPOSE, DecomposeInput
from openmobile_core.memory.embed import make_embedder


@pytest.fixture(scope="module")
def embedder():
    return make_embedder()


def test_rule_decomposer_on_the_paper_example() -> None:
    d = decompose("Create a calendar event titled 'Team sync' for tomorrow at 10am")
    assert d.app == "calendar"
    assert d.functionalities == (
        "create calendar event",
        "set event title",
        "set event date",
        "set event start time",
    )
    sms = decompose("Send a text message using Simple SMS Messenger to +15039078312 with message: hi")
    assert sms.app == "sms" and {"send message", "set message text", "set message recipient"} <= set(
        sms.functionalities
    )
    assert decompose("Turn wifi off.").functionalities == ("turn off wifi",)
    question = decompose("What tasks do I have due October 21 2023 in Tasks app?")
    assert question.app == "tasks" and question.functionalities[0] == "view task details"
    # the package hint wins over words in the text
    assert decompose("Add 'Milk' to the list", "org.tasks").app == "tasks"


def test_offline_decomposer_is_labelled_as_rules() -> None:
    client = ModelClient(ModelsConfig())
    producer = client.producer(FUNCTIONALITY_DECOMPOSE)
    assert producer.backend == "offline" and producer.model == "offline:rules"
    out = client.run(FUNCTIONALITY_DECOMPOSE, DecomposeInput("Delete all my notes in Markor."))
    assert out.app == "markor" and out.functionalities == ("delete note",)


def test_matrix_against_a_reference(embedder) -> None:
    bench = ["create calendar event", "turn off wifi", "delete note"]
    syn = [("create event",), ("turn off bluetooth", "delete note"), ()]
    got = coverage_matrix(embedder, bench, syn, 0.6)
    e_b = embedder.embed(bench)
    for i, fs in enumerate(syn):
        for j in range(len(bench)):
            want = any(float(embedder.embed([f])[0] @ e_b[j]) >= 0.6 for f in fs)
            assert got[i, j] == want
    assert got[1, 2] and not got[2].any()


def test_curve_is_monotone_and_reaches_the_union() -> None:
    rng = np.random.default_rng(0)
    covers = rng.random((40, 25)) < 0.08
    columns = np.ones(25, dtype=bool)
    points = curve(covers, columns, points=12, repeats=4, seed=3)
    ys = [y for _, y in points]
    assert all(b >= a for a, b in itertools.pairwise(ys))
    assert points[-1] == (40, pytest.approx(covers.any(axis=0).mean()))
    assert points == curve(covers, columns, points=12, repeats=4, seed=3)  # seeded: reproducible


def test_coverage_per_strategy_and_app(embedder, tmp_path) -> None:
    benchmark = read_instructions(default_benchmark_path())
    texts = {
        "memory": ["Turn wifi off.", "Turn bluetooth on.", "Delete the newest note in Markor.",
                   "Create a new note in Markor named todo.md with the following text: buy milk"],
        "coupled": ["In Simple Calendar Pro, create a calendar event for tomorrow at 10h with the title 'Gym'"],
        "reverse": ["Open the Clock app", "Send a text message to +15551234567 with message: hi"],
    }  # fmt: skip
    synthetic = [Instruction(f"{s}{i}", t, "", s) for s, ts in texts.items() for i, t in enumerate(ts)]
    client = ModelClient(ModelsConfig())
    result = coverage(synthetic, benchmark, client, embedder, threshold=0.8, points=7, repeats=3, seed=1)
    assert result.decomposer.startswith("offline:rules")
    assert {"all", "strategy:memory", "strategy:coupled", "strategy:reverse"} <= set(result.curves)
    assert "app:calendar" in result.curves and "app:settings" in result.curves
    for label, points in result.curves.items():
        ys = [y for _, y in points]
        assert all(b >= a for a, b in itertools.pairwise(ys)), label
    assert result.curves["all"][-1][0] == len(synthetic)
    assert "turn off wifi" in result.covered  # the verbatim benchmark task covers its own functionality
    assert result.final["app:settings"] > 0
    assert 0 < result.final["all"] < 1
    assert len(result.covered) + len(result.uncovered) == len(result.benchmark_functionalities)
    paths = write_coverage(result, tmp_path)
    assert paths["plot"].read_bytes()[:4] == b"\x89PNG" and paths["apps_plot"].is_file()


def test_model_decomposer_over_the_wire(embedder) -> None:
    """The decomposer role on a model (the fake OpenAI-compatible server through litellm): replies are
    validated, the model is named as the decomposer, and an instruction whose reply never validates
    is counted as failed instead of sinking the analysis."""
    import json
    import re

    from tests.fakes.llm import FAST_RETRY, fake_models
    from tests.fakes.openai_server import FakeOpenAIServer

    def reply(request) -> str:
        text = re.search(r"Instruction: (.*)", request.text()).group(1)
        if "garbled" in text:
            return "I would rather not."
        phrase = "turn off wifi" if "wifi" in text.lower() else "create calendar event"
        return json.dumps(
            {"app": "settings" if "wifi" in text.lower() else "calendar", "functionalities": [phrase]}
        )

    benchmark = [Instruction("b1", "Turn wifi off."), Instruction("b2", "Create an event in the calendar")]
    synthetic = [Instruction("s1", "Switch the wifi off please", "com.android.settings", "memory"),
                 Instruction("s2", "garbled request", "", "memory")]  # fmt: skip
    with FakeOpenAIServer(reply) as server:
        client = ModelClient(
            fake_models(server.base_url, roles=("decomposer",), model="openai/fake-decomposer", reasks=1),
            retry=FAST_RETRY,
        )
        result = coverage(synthetic, benchmark, client, embedder, threshold=0.9, points=2, repeats=1)
    assert result.decomposer.startswith("openai/fake-decomposer")
    assert result.benchmark_functionalities == ("turn off wifi", "create calendar event")
    assert result.covered == ("turn off wifi",) and result.synthetic_failed == 1
    assert result.final["all"] == 0.5
