"""The offline backend: annotation from the tree, hint-based text input, heuristic judges, and plugging in more."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from openmobile_core.config import ModelsConfig
from openmobile_core.device.sim import SimDevice
from openmobile_core.errors import ConfigError, HierarchyParseError
from openmobile_core.llm import ModelClient
from openmobile_core.llm.offline import annotate_tree, choose_text
from openmobile_core.llm.offline.judge import judge_success, score_task
from openmobile_core.llm.prompts.functionality_extraction import FUNCTIONALITY_EXTRACTION, AnnotationInput
from openmobile_core.llm.prompts.monitor import MONITOR, MonitorInput, MonitorVerdict
from openmobile_core.llm.prompts.success_judge import SUCCESS_JUDGE, JudgeInput
from openmobile_core.llm.prompts.task_scoring import TASK_SCORING, ScoringInput
from openmobile_core.llm.prompts.text_input import TEXT_INPUT, TextInputRequest
from openmobile_core.store import Store
from openmobile_core.store.llm_calls import LlmCallRepo
from openmobile_core.ui.hierarchy import parse_hierarchy


def _node(text="", rid="", cls="android.widget.TextView", bounds="[0,0][10,10]", **flags: str) -> str:
    attrs = {"clickable": "false", "checkable": "false", "checked": "false", "scrollable": "false",
             "long-clickable": "false", "enabled": "true"}  # fmt: skip
    attrs.update({k.replace("_", "-"): v for k, v in flags.items()})
    flag_text = " ".join(f'{k}="{v}"' for k, v in attrs.items())
    return (
        f'<node index="0" text="{text}" resource-id="{rid}" class="{cls}" package="com.example.contacts" '
        f'content-desc="{flags.get("desc", "")}" {flag_text} bounds="{bounds}"'
    )


CONTACTS_XML = f"""<?xml version='1.0' encoding='UTF-8' standalone='yes' ?>
<hierarchy rotation="0">
  {_node(cls="android.widget.FrameLayout", bounds="[0,0][1080,2400]")}>
    {_node(rid="com.example.contacts:id/toolbar", cls="android.view.ViewGroup", bounds="[0,96][1080,264]")}>
      {_node(text="Contacts", rid="com.example.contacts:id/title", bounds="[48,96][700,264]")} />
      {_node(cls="android.widget.ImageButton", desc="Search contacts", clickable="true", bounds="[948,120][1068,240]")} />
    </node>
    {_node(rid="com.example.contacts:id/list", cls="androidx.recyclerview.widget.RecyclerView", scrollable="true", bounds="[0,264][1080,2200]")}>
      {_node(rid="com.example.contacts:id/contact_row", cls="android.widget.LinearLayout", clickable="true", long_clickable="true", bounds="[0,264][1080,432]")}>
        {_node(text="Alice Baker", rid="com.example.contacts:id/name", bounds="[180,284][1032,360]")} />
        {_node(text="+1 555-0134", rid="com.example.contacts:id/phone", bounds="[180,356][1032,420]")} />
      </node>
    </node>
    {_node(cls="android.widget.ImageButton", desc="Add contact", clickable="true", bounds="[900,2220][1060,2380]")} />
    {_node(text="", rid="com.example.contacts:id/search_box", cls="android.widget.EditText", clickable="true", bounds="[0,2200][800,2300]")} />
    {_node(cls="android.widget.Switch", desc="Favorites only", checkable="true", checked="true", clickable="true", bounds="[820,2200][900,2300]")} />
  </node>
</hierarchy>"""


def test_annotation_from_tree_types_controls_and_user_content():
    found = {(f.type, f.label): f for f in annotate_tree(CONTACTS_XML, "Contacts", "Contacts > All contacts")}
    assert ("functionality", "Search contacts") in found
    assert ("functionality", "Alice Baker") in found  # the row, labelled by its first text
    assert ("functionality", "Add contact") in found
    assert ("functionality", "Favorites only") in found
    assert ("data", "+1 555-0134") in found and ("data", "Alice Baker") in found
    assert ("data", "Contacts") not in found  # the app bar title is chrome, not content
    row = found[("functionality", "Alice Baker")]
    assert "Contacts app" in row.description and "Contacts > All contacts" in row.description
    assert "long-press" in row.description and row.bounds is not None
    assert "currently on" in found[("functionality", "Favorites only")].description
    assert "creat" in found[("functionality", "Add contact")].description
    assert found[("data", "+1 555-0134")].description.endswith("not a control.")


def test_annotation_of_the_simulated_settings_app():
    device = SimDevice(seed=3)
    device.phone.launch("com.android.settings")
    xml = device.phone.hierarchy()
    found = annotate_tree(xml, "Settings", "Settings")
    functions = [f for f in found if f.type == "functionality"]
    assert len(functions) == sum(e.is_interactable for e in parse_hierarchy(xml))  # one per control
    assert {"Search settings", "Network & internet", "Battery"} <= {f.label for f in functions}
    element = next(e for e in parse_hierarchy(xml) if e.text == "Network & internet")
    device.phone.tap(*element.bounds.center)
    page = annotate_tree(device.phone.hierarchy(), "Settings", "Settings > Network & internet")
    airplane = [f for f in page if f.label == "Airplane mode"]
    assert len(airplane) == 1 and "toggle" in airplane[0].description  # row and its switch are one function


def test_annotation_of_malformed_xml_is_a_typed_error():
    with pytest.raises(HierarchyParseError):
        annotate_tree("<hierarchy><node", "X")


@pytest.mark.parametrize(
    "hints, pattern",
    [
        (dict(resource_id="com.x:id/email"), r"^[a-z]+\.[a-z]+@example\.com$"),
        (dict(resource_id="com.x:id/phone_number"), r"^\+1 555-01\d\d$"),
        (dict(text="First name"), r"^[A-Z][a-z]+$"),
        (dict(resource_id="com.x:id/contact_name"), r"^[A-Z][a-z]+ [A-Z][a-z]+$"),
        (dict(resource_id="com.x:id/due_date"), r"^2025-\d\d-\d\d$"),
        (dict(text="Date (dd/mm/yyyy)"), r"^\d\d/\d\d/2025$"),
        (dict(content_desc="Alarm time"), r"^\d\d:\d\d$"),
        (dict(resource_id="com.x:id/amount"), r"^\d+\.\d\d$"),
        (dict(nearby_labels=("Price ($)",)), r"^\d+\.\d\d$"),
        (dict(resource_id="com.x:id/note_body"), r"\w+ .*\."),
    ],
)
def test_text_input_fits_the_field(hints, pattern):
    import re

    value = choose_text(TextInputRequest(app_name="App", **hints))
    assert re.search(pattern, value), value


def test_text_input_is_deterministic_per_seed_and_varies_across_seeds():
    base = TextInputRequest(app_name="Contacts", resource_id="com.x:id/name")
    assert choose_text(base) == choose_text(base)
    values = {
        choose_text(TextInputRequest(app_name="Contacts", resource_id="com.x:id/name", seed=s))
        for s in range(20)
    }
    assert len(values) > 5


def test_heuristic_scores_separate_good_from_bad_tasks():
    good = score_task(
        ScoringInput("Clock", "Set an alarm for 7:30 AM labelled 'Gym' that repeats on Monday and Friday")
    )
    vague = score_task(ScoringInput("Clock", "Manage my alarms if necessary"))
    online = score_task(
        ScoringInput("Settings", "Log in to my Google account and download the latest update")
    )
    assert good.clarity >= 4 and good.reasonableness >= 4 and good.complexity >= 3
    assert vague.clarity < 4
    assert online.reasonableness < 4
    assert all(
        1 <= v <= 5 for s in (good, vague, online) for v in (s.complexity, s.clarity, s.reasonableness)
    )


def test_heuristic_success_judge_uses_the_ending_and_the_final_screen():
    task = "Add a contact named 'Alice Baker' with phone '+1 555-0134'"
    ok = judge_success(
        JudgeInput(task, ("click", "type"), final_hierarchy_xml=CONTACTS_XML, ended_with="terminate(success)")
    )
    missing = judge_success(
        JudgeInput(
            "Add a contact named 'Zed Quinn'",
            ("click",),
            final_hierarchy_xml=CONTACTS_XML,
            ended_with="terminate(success)",
        )
    )
    gave_up = judge_success(JudgeInput(task, ("click",), ended_with="terminate(failure)"))
    looped = judge_success(JudgeInput(task, ("back", "back", "back"), ended_with="terminate(success)"))
    no_number = judge_success(
        JudgeInput("How many alarms are set?", ("click",), answer="some", ended_with="answer")
    )
    assert (
        ok.success
        and not missing.success
        and not gave_up.success
        and not looped.success
        and not no_number.success
    )
    assert "Zed Quinn" in missing.reason


def test_offline_roles_run_through_the_client_and_are_recorded_at_zero_cost(data_dir):
    with Store(data_dir) as store:
        client = ModelClient(ModelsConfig(), store=store, run_id="r1")
        elements = client.run(
            FUNCTIONALITY_EXTRACTION, AnnotationInput("Contacts", b"png", CONTACTS_XML, "Contacts")
        )
        text = client.run(TEXT_INPUT, TextInputRequest("Contacts", resource_id="com.x:id/email", seed=4))
        scores = client.map(
            TASK_SCORING, [ScoringInput("Clock", "Set an alarm for 7 AM"), ScoringInput("Clock", "x")]
        )
        verdict = client.run(SUCCESS_JUDGE, JudgeInput("t", ("click",), ended_with="terminate(success)"))
        assert elements and "@" in text.text and all(o.ok for o in scores) and verdict.success
        rows = LlmCallRepo(store).costs("r1")
        models = {(r.role, r.model) for r in rows}
        assert ("annotator", "offline:tree-annotator") in models and (
            "judge",
            "offline:heuristic-judge",
        ) in models
        assert all(r.cost == 0.0 and r.tokens_in == 0 and r.unpriced_calls == 0 for r in rows)
        with pytest.raises(HierarchyParseError):
            client.run(FUNCTIONALITY_EXTRACTION, AnnotationInput("Contacts", b"png", "", "Contacts"))
        assert LlmCallRepo(store).calls(status="error")[0].prompt_id == "functionality_extraction"


def test_a_prompt_without_an_offline_implementation_says_so():
    client = ModelClient(ModelsConfig())
    with pytest.raises(ConfigError, match=r"monitor.*no offline implementation"):
        client.run(MONITOR, MonitorInput("do it", (), b"png"))


@dataclass
class AlwaysOnTrack:
    """What a later issue's offline monitor looks like: state in the constructor, the record out."""

    calls: int = 0
    prompt_id: str = "monitor"
    name: str = "offline:test-monitor"

    def run(self, inputs: MonitorInput) -> MonitorVerdict:
        self.calls += 1
        return MonitorVerdict(False, f"fine after {len(inputs.history)} steps", "")


def test_stages_plug_in_offline_implementations():
    client = ModelClient(ModelsConfig())
    impl = AlwaysOnTrack()
    client.offline.register(impl)
    verdict = client.run(MONITOR, MonitorInput("do it", ("a", "b"), b"png"))
    assert verdict == MonitorVerdict(False, "fine after 2 steps", "") and impl.calls == 1
    assert client.bind(shard_id="s1").run(MONITOR, MonitorInput("x", (), b"png")).deviated is False


def test_heuristic_scores_count_a_checkable_goal():
    """A terse instruction whose goal the phone can check is clear about its end state; each state
    check of the goal counts as a step. On a real device (unknown) the wording alone decides."""
    terse = "Turn off Wi-Fi and enable airplane mode"
    unknown = score_task(ScoringInput("Settings", terse))
    checkable = score_task(ScoringInput("Settings", terse, goal_checkable=True, goal_checks=3))
    not_checkable = score_task(ScoringInput("Settings", terse, goal_checkable=False))
    assert checkable.clarity == unknown.clarity + 1 and "checkable goal" in checkable.reason
    assert checkable.complexity > unknown.complexity
    assert not_checkable.clarity == unknown.clarity and "not machine-checkable" in not_checkable.reason
