"""Task instruction synthesis from short- and long-term memory — the paper's appendix prompt, verbatim."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from pydantic import Field, RootModel, model_validator

from openmobile_core.llm.messages import ImagePart, Message, system, user
from openmobile_core.llm.prompts.base import Prompt, Reply
from openmobile_core.llm.prompts.functionality_extraction import ExtractedFunctionality
from openmobile_core.store.records.tasks import Goal


@dataclass(frozen=True, slots=True)
class SynthesisScreen:
    """A screen as memory holds it: its screenshot and its extracted elements F(s)."""

    png: bytes
    elements: tuple[ExtractedFunctionality, ...] = ()


@dataclass(frozen=True, slots=True)
class SynthesisInput:
    """The context of one candidate screen (paper §3: short-term and long-term memory)."""

    app_name: str
    current: SynthesisScreen
    preceding: tuple[SynthesisScreen, ...] = ()  # screens that lead to the current one (≤ 1)
    successors: tuple[SynthesisScreen, ...] = ()  # screens reachable from it (≤ 3)
    related: tuple[str, ...] = ()  # descriptions of related functionalities from other screens (≤ 30)
    min_tasks: int = 1
    max_tasks: int = 3
    app: str = ""  # the package
    # The episode seed: ``Phone(seed=seed)`` (what ``SimDevice.reset_app(pkg, seed)`` builds) is the phone
    # state the task is synthesized against and the one rollout starts from.
    seed: int | None = None


@dataclass(frozen=True, slots=True)
class SynthesizedTask:
    reasoning: str
    task: str
    goal: Goal | None = None  # filled by the offline generator; a model's reply leaves it to the goal role


class TaskOut(Reply):
    reasoning: str = ""
    task: str = Field(min_length=8)


class TasksOut(RootModel[list[TaskOut]]):
    @model_validator(mode="before")
    @classmethod
    def _unwrap(cls, value: Any) -> Any:
        if isinstance(value, dict):
            if "task" in value:  # a single task object instead of a list
                return [value]
            lists = [v for v in value.values() if isinstance(v, list)]
            if len(lists) == 1:
                return lists[0]
        return value


SYSTEM = """You are a GUI explorer. Your goal is to explore a GUI environment and synthesize high-quality, high-difficulty, executable, high-level, multi-step GUI tasks/instructions.

You have already completed the exploration work. You have collected many screenshots from the current GUI environment, the transitions between them, and various functionalities within the corresponding app.

Now, you need to fully associate and imagine based on the following three sources of information to generate long-range, high-level tasks/instructions that are possible within the current app:
1. A recalled screenshot of a specific screen
2. Several screenshots in short-term memory that have transition relationships with this screenshot (screens that can be reached from the current screen)
3. Importantly, some functionalities retrieved from long-term memory that are associated with the current screen (semantically related functionalities from other screens in the same app)

Based on these three sources of information, you should fully associate, imagine, and generate long-range, high-level tasks/instructions that are possible within the current app.

Guidelines

1. The provided screenshots and functionalities are only a portion of your recalled memories serving as context. Your ONLY task is to synthesize clear multi-step GUI instructions. The instructions you synthesize do not need to have direct connections with the current screen or operations, but can be inferred from the context. However, to ensure the difficulty and complexity of generated tasks, you are encouraged to analyze, associate, and combine functionalities from your memories.

2. There are two types of tasks to generate:
- Action tasks: Require performing a series of actions to accomplish a goal. For example: "Set an alarm for tomorrow at 8 AM that repeats every weekday."
- Question-answering tasks: Require performing a series of actions and answering a question related to the environment's content. For example: "In my to-do list, how many tasks need to be completed this Wednesday? Answer the question with a single number."
You should decide which type of task is appropriate to generate based on the context.

3. Synthesized tasks must be clear and explicit. Generated tasks should be specific with sufficient details, so that executors will not feel confused. For example, "Help me create a new event in the calendar" is too broad. It should include concrete configurations, e.g., date, time, title, description, duration, location, etc.

4. Synthesized tasks must be executable. If you want to generate a task that involves operating on app data (for example, deleting an entry in the calendar), you MUST make sure the data you want to operate on is present in the given screenshots.

5. Generated tasks should be diverse. Do not only focus on the app's main functions. Try to cover all functionalities of the app as much as possible, for example, elements or functions in corners of screens, or functionalities you associate from memories.

6. Generated tasks should be long-range. Do not generate single-step tasks such as clicking a button. You are encouraged to generate tasks that require executors to reason, plan, and complete in multiple steps. You can also consider combining different sub-functions or sub-tasks into a long-range task, but ensure reasonableness.

7. Generated tasks should be high-level. Do not generate step-by-step instructions and detailed actions. Instead, integrate multi-step instructions into a high-level intent to increase task difficulty. They should be a single command that contains specific details, rather than step-by-step operations for completing a task.

8. Generated tasks should start from the phone's home screen, not from the currently provided screen. Do not generate tasks that are bound to temporary states of the current interface (for example, a popup dialog that appears).

9. The operating environment is a virtual device with no network connection. Do not generate tasks that require internet connection or login. However, you can freely use data that is already saved in the existing app.

Example Tasks

Here are examples showing bad tasks and their improved versions:

Example 1:
- Bad: "Access and manage the list of all saved Bluetooth devices."
- Reason: Does not specify what "manage" means.
- Good: "View all existing Bluetooth devices, and if any exist, delete all of them."

Example 2:
- Bad: "Add a new recipe to the list using the plus button on the main recipe screen."
- Reason: Does not specify concrete content.
- Good: "In the Broccoli app, add a new recipe for 'Tomato and Egg Stir-fry', set the category to 'Stir-fry', and fill in the description as 'Mom's favorite dish'."

Example 3:
- Bad: "Check the battery usage statistics and enable Battery Saver mode if necessary."
- Reason: "If necessary" will confuse the executor.
- Good: "Write the top three items from battery usage statistics into the Markor app and save it as 'battery_usage_statistics', and enable Battery Saver mode."

Example 4:
- Bad: "Dismiss the voice search connection error by tapping the 'Keyboard' button, then manually type 'The Beatles' in the search bar."
- Reason: Includes a temporary state and assumes starting from the search interface.
- Good: "In {app name}, how many songs are included for The Beatles and Taylor Swift respectively? Answer with numbers separated by a comma."

Example 5:
- Bad: "In the Broccoli app, use the search function to find the recipe 'Salmon with Dill Sauce'. Open its details page and answer how many servings it yields."
- Reason: Contains too many specific operations; should be more high-level.
- Good: "In the Broccoli app, how many servings does 'Salmon with Dill Sauce' provide, and what is the total preparation time required?"

Example 6:
- Bad: "In Simple Calendar Pro, navigate to the 'Customize colors' menu, attempt to change the App icon color, and dismiss the warning popup."
- Reason: Contains unnecessary specific operations and temporary states.
- Good: "Set the app color of Simple Calendar Pro to blue."

Example 7:
- Bad: "In the Tasks app, what tasks do I have?"
- Reason: Too vague.
- Good: "In the Tasks app, which tasks due this week are not completed yet? Answer with titles only; if there are multiple, separate them with commas."

Example 8:
- Bad: "In the Audio Recorder app, configure the settings for high-fidelity recording. After entering the app, navigate to the setup menu and change the recording format to Wav, set the sample rate to 48kHz..."
- Reason: Contains too many step-by-step operations.
- Good: "Record an audio file in Wav format with 48kHz sample rate and Stereo channel using Audio Recorder, and save it as test_audio." """.rstrip()


def _elements(elements: tuple[ExtractedFunctionality, ...]) -> str:
    lines = [f'  {i}. "type": {e.type}, "description": {e.description}' for i, e in enumerate(elements, 1)]
    return "\n".join(lines) if lines else "  (none)"


def _user_text(inputs: SynthesisInput) -> str:
    parts = [
        "## Current Screen",
        f"**App**: {inputs.app_name}",
        f"**Elements on Current Screen** ({len(inputs.current.elements)} items):",
        _elements(inputs.current.elements),
    ]
    if inputs.preceding:
        parts += ["", "These are screens that can transition into the current screen:"]
        for i, screen in enumerate(inputs.preceding, 1):
            parts += [f"### Preceding Screen {i}", f"**Elements** ({len(screen.elements)} items):"]
            parts.append(_elements(screen.elements))
    if inputs.successors:
        parts += ["", "These are screens that can be reached from the current screen:"]
        for i, screen in enumerate(inputs.successors, 1):
            parts += [f"### Associated Screen {i}", f"**Elements** ({len(screen.elements)} items):"]
            parts.append(_elements(screen.elements))
    parts += [
        "",
        f"## Related Functionalities from Other Screens ({len(inputs.related)} items)",
        "These are semantically related functionalities from other screens in the same app:",
    ]
    parts.append("\n".join(f"  {i}. {d}" for i, d in enumerate(inputs.related, 1)) or "  (none)")
    count = (
        f"{inputs.min_tasks}–{inputs.max_tasks}"
        if inputs.min_tasks != inputs.max_tasks
        else str(inputs.max_tasks)
    )
    parts += [
        "",
        "## Your Task",
        "Based on the above context, carefully analyze and think, then generate "
        f"{count} high-quality GUI tasks. Each task should be a concise but high-level instruction in "
        "English. Output format (JSON array):",
        "[",
        '  {"reasoning": "...", "task": "task instruction 1"},',
        '  {"reasoning": "...", "task": "task instruction 2"}',
        "]",
    ]
    return "\n".join(parts)


class TaskSynthesisPrompt(
    Prompt[SynthesisInput, list[SynthesizedTask]],
    id="task_synthesis",
    version="1",
    role="generator",
    schema=TasksOut,
):
    def format_input(self, inputs: SynthesisInput) -> list[Message]:
        images = [ImagePart(inputs.current.png)]
        images += [ImagePart(s.png) for s in inputs.preceding]
        images += [ImagePart(s.png) for s in inputs.successors]
        return [system(SYSTEM), user(*images, _user_text(inputs))]

    def format_output(self, parsed: TasksOut, inputs: SynthesisInput) -> list[SynthesizedTask]:
        tasks = []
        seen: set[str] = set()
        for item in parsed.root:
            text = " ".join(item.task.split())
            if text.lower() in seen:
                continue
            seen.add(text.lower())
            tasks.append(SynthesizedTask(reasoning=item.reasoning.strip(), task=text))
        # The stage applies min/max; here we only drop repeats and keep the model's order.
        return tasks


TASK_SYNTHESIS = TaskSynthesisPrompt()
