"""Offline functionality extraction: F(s) read from the accessibility tree instead of a VLM.

Each interactive node becomes a ``functionality`` whose description names the app, the screen's
breadcrumb and what the control does on the device; user content (texts in lists and on detail
screens) becomes ``data``. It is a baseline — it knows only what the tree says.
"""

from __future__ import annotations

import re

from openmobile_core.llm.prompts.functionality_extraction import (
    AnnotationInput,
    ElementType,
    ExtractedFunctionality,
)
from openmobile_core.ui.element import UIElement
from openmobile_core.ui.hierarchy import parse_hierarchy

_CHROME_ID = re.compile(r"toolbar|action_?bar|app_?bar|title_?bar|status_?bar|navigation_?bar", re.I)
_SYSTEM_PACKAGES = ("com.android.systemui",)
_LIST_CLASS = re.compile(r"RecyclerView|ListView|GridView|ScrollView")
# Ids that framework and settings-style rows give their static captions.
_CAPTION_ID = re.compile(r"^(title|summary|text1|text2|label|header|subtitle|alerttitle|message|row)$", re.I)
# Text whose form says it is user data: times, dates, amounts, emails, phone numbers.
_CONTENT_TEXT = re.compile(
    r"\b\d{1,2}:\d{2}\b|\b\d{4}-\d{2}-\d{2}\b|\b\d{1,2}/\d{1,2}(/\d{2,4})?\b|[$€£]\s?\d|\d+[.,]\d{2}\b"
    r"|@[\w-]+\.\w|\+?\d[\d ()-]{6,}\d"
)
_MAX_LABEL = 80

# (pattern over the label, what pressing it does); first match wins.
_EFFECTS: tuple[tuple[re.Pattern[str], str], ...] = tuple(
    (re.compile(p, re.I), e)
    for p, e in (
        (r"^(navigate up|back|up)$", "returns to the previous screen of the app"),
        (r"more options|overflow|^menu$", "opens the overflow menu with further actions for this screen"),
        (
            r"\b(add|new|create|compose)\b|^\+$",
            "starts creating a new item, opening an empty form to fill in",
        ),
        (r"\bsearch\b", "opens search so the user can find items by typing a query"),
        (r"\b(delete|remove|trash|discard)\b", "deletes the current item or selection from the app's data"),
        (r"\b(save|done|ok|confirm|apply|set)\b", "confirms the entered values and saves them"),
        (r"\b(cancel|close|dismiss)\b", "closes this view without keeping the changes"),
        (r"\bedit\b", "opens the item for editing"),
        (r"\bshare\b", "shares the item with another app"),
        (r"\bsort\b", "changes the order in which items are listed"),
        (r"\bfilter\b", "limits the list to items that match a condition"),
        (r"\bsettings\b", "opens the app's settings"),
        (r"\bsend\b", "sends the composed message"),
        (r"\b(call|dial)\b", "starts a phone call"),
    )
)


def _short_class(element: UIElement) -> str:
    return element.class_name.rsplit(".", 1)[-1]


def _kind(element: UIElement, in_list: bool) -> str:
    name = _short_class(element)
    if element.is_editable:
        return "text field"
    if "Switch" in name or "Toggle" in name:
        return "toggle"
    if "CheckBox" in name:
        return "checkbox"
    if "RadioButton" in name:
        return "option button"
    if "Tab" in name:
        return "tab"
    if "SeekBar" in name or "Slider" in name:
        return "slider"
    if "Spinner" in name:
        return "drop-down"
    if "Button" in name or "ImageView" in name:
        return "button"
    if element.checkable:
        return "toggle"
    return "list entry" if in_list else "entry"


def _is_content(e: UIElement, listed: bool, has_owner: bool) -> bool:
    """User content (``data``) rather than a UI caption: by the text's form, else by where it sits."""
    if _CONTENT_TEXT.search(e.text):
        return True
    rid = e.resource_id.rsplit("/", 1)[-1]
    if _CAPTION_ID.match(rid):
        return False  # "title"/"summary" of a settings-style row: the control's caption
    if listed:
        return True  # texts of list rows with content ids (event_title, city_row …) or none
    # Outside lists: a detail screen's fields (an id naming them) are content; a button's caption is not.
    return bool(rid) and not has_owner


class _Tree:
    """Parent/child relations of a parsed dump, from the element paths ("0/2/1")."""

    def __init__(self, elements: list[UIElement]) -> None:
        self.elements = elements
        self.by_path = {e.path: e for e in elements}

    def ancestors(self, element: UIElement) -> list[UIElement]:
        found, path = [], element.path
        while "/" in path:
            path = path.rsplit("/", 1)[0]
            parent = self.by_path.get(path)
            if parent is not None:
                found.append(parent)
        return found

    def descendants(self, element: UIElement) -> list[UIElement]:
        prefix = element.path + "/"
        return [e for e in self.elements if e.path.startswith(prefix)]


def _clip(text: str) -> str:
    text = " ".join(text.split())
    return text if len(text) <= _MAX_LABEL else text[: _MAX_LABEL - 1] + "…"


def annotate_tree(xml: str, app_name: str, breadcrumb: str = "") -> list[ExtractedFunctionality]:
    """F(s) from a hierarchy dump; malformed XML raises ``HierarchyParseError``."""
    elements = [e for e in parse_hierarchy(xml) if e.package not in _SYSTEM_PACKAGES]
    tree = _Tree(elements)
    chrome = {e.path for e in elements if _CHROME_ID.search(e.resource_id)}
    in_chrome = {
        e.path for e in elements if e.path in chrome or any(a.path in chrome for a in tree.ancestors(e))
    }
    lists = {e.path for e in elements if e.scrollable or _LIST_CLASS.search(e.class_name)}

    def in_list(e: UIElement) -> bool:
        return any(a.path in lists for a in tree.ancestors(e))

    title = next((e.text for e in elements if e.path in in_chrome and e.text and not e.is_interactable), "")
    where = breadcrumb or title or "main"
    interactive = [e for e in elements if e.is_interactable]
    interactive_paths = {e.path for e in interactive}

    # A control inside a clickable row with no caption of its own, or the row's caption (the Switch
    # of a settings row), is the row's control: fold it in so the screen does not list it twice.
    def caption(e: UIElement) -> str:
        own = e.text or e.content_desc
        return own or next(
            (d.text for d in tree.descendants(e) if d.text and d.path not in interactive_paths), ""
        )

    folded: dict[str, UIElement] = {}
    for e in interactive:
        owner = next((a for a in tree.ancestors(e) if a.path in interactive_paths), None)
        own = e.text or e.content_desc
        if owner is not None and (not own or own == caption(owner)):
            folded[e.path] = owner

    out: list[ExtractedFunctionality] = []
    seen: set[tuple[str, str]] = set()
    used_as_label: set[str] = set()

    def emit(etype: ElementType, label: str, description: str, element: UIElement) -> None:
        key = (etype, label.lower())
        if label and key not in seen:
            seen.add(key)
            out.append(ExtractedFunctionality(etype, label, description, element.bounds))

    for e in interactive:
        if e.path in folded:
            continue
        inner = [d for d in tree.descendants(e) if folded.get(d.path) is e]
        texts = [d for d in tree.descendants(e) if d.text and d.path not in interactive_paths]
        label = e.text or e.content_desc
        detail = ""
        if not label and texts:
            label = texts[0].text
            used_as_label.add(texts[0].path)
            detail = texts[1].text if len(texts) > 1 else ""
        if not label and e.resource_id:
            label = e.resource_id.rsplit("/", 1)[-1].replace("_", " ")
        if not label:
            label = f"unlabeled {_short_class(e) or 'control'}"
        label = _clip(label)
        control = inner[0] if inner else e
        kind = _kind(control, in_list(e))
        emit("functionality", label, _describe(kind, label, detail, control, e, app_name, where), e)

    for e in elements:
        if not e.text or e.path in interactive_paths or e.path in in_chrome:
            continue
        listed = in_list(e)
        owner = next((a for a in tree.ancestors(e) if a.path in interactive_paths), None)
        if not _is_content(e, listed, owner is not None):
            continue
        text = _clip(e.text)
        place = "as an entry in the list" if listed else "on the screen"
        row = ""
        if owner is not None and e.path not in used_as_label:
            row_label = next((t.text for t in tree.descendants(owner) if t.path in used_as_label), "")
            row = f" (part of the entry '{_clip(row_label)}')" if row_label else ""
        emit(
            "data",
            text,
            f"In the {app_name} app, on the {where} screen, '{text}' is content shown {place}{row}: "
            "information stored in or displayed by the app, not a control.",
            e,
        )
    return out


def _describe(
    kind: str, label: str, detail: str, control: UIElement, row: UIElement, app: str, where: str
) -> str:
    start = f"In the {app} app, on the {where} screen, this {kind} labelled '{label}'"
    if kind == "toggle":
        state = "on" if control.checked else "off"
        text = f"{start} switches the '{label}' setting on or off for the device or app (it is currently {state})"
    elif kind == "checkbox":
        state = "checked" if control.checked else "unchecked"
        text = f"{start} marks '{label}' as selected or not (it is currently {state})"
    elif kind == "option button":
        text = f"{start} selects '{label}' among the mutually exclusive choices shown"
    elif kind == "text field":
        text = f"{start} is where the user types a value for '{control.text or label}'; the value is kept when the form is saved"
    elif kind == "slider":
        text = f"{start} adjusts the '{label}' level by dragging"
    elif kind == "drop-down":
        text = f"{start} opens a list of choices for '{label}'"
    elif kind == "tab":
        text = f"{start} switches the view to the '{label}' section of the app"
    else:
        effect = next((e for p, e in _EFFECTS if p.search(label)), None)
        if effect is None:
            effect = f"opens '{label}'" + (f" (shown with '{_clip(detail)}')" if detail else "")
            effect += ", showing its details or its own settings page"
        text = f"{start} {effect}"
    if row.long_clickable:
        text += "; long-pressing it offers further actions such as selecting or deleting it"
    return text + "."


class TreeAnnotator:
    """The offline ``functionality_extraction``: ``annotate_tree`` over the input's hierarchy."""

    prompt_id = "functionality_extraction"
    name = "offline:tree-annotator"

    def run(self, inputs: AnnotationInput) -> list[ExtractedFunctionality]:
        return annotate_tree(inputs.hierarchy_xml, inputs.app_name, inputs.breadcrumb)
