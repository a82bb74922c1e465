"""The transition graph over unique screens: neighbors with transition counts, and GraphML export.

Every exploration transition (observation → observation) is mapped to (screen → screen) through the
dedup assignment. Edges only join screens of the same app; a transition that stays on the same
screen (a no-op, or a change too small to split the cluster) is not a neighbor relation.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections import Counter
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

from openmobile_core.store.records.memory import Neighbor, TransitionRecord

AttrValue = str | int | float | bool

__all__ = ["Edge", "Neighbor", "TransitionRecord", "build_edges", "build_neighbors", "to_graphml"]


@dataclass(frozen=True, slots=True)
class Edge:
    source: str  # screen id
    target: str
    count: int
    action_types: tuple[tuple[str, int], ...]  # most frequent first


def build_edges(
    transitions: Iterable[TransitionRecord],
    screen_of: Mapping[str, str],
    app_of: Mapping[str, str],
) -> list[Edge]:
    """Aggregate transitions into screen edges. ``screen_of``: observation → screen id; ``app_of``:
    screen id → app. Transitions with an unknown end, across apps or onto the same screen are skipped."""
    counts: Counter[tuple[str, str]] = Counter()
    actions: dict[tuple[str, str], Counter[str]] = {}
    for tr in transitions:
        a = screen_of.get(tr.from_observation_id)
        b = screen_of.get(tr.to_observation_id)
        if a is None or b is None or a == b or app_of.get(a) != app_of.get(b):
            continue
        counts[(a, b)] += 1
        actions.setdefault((a, b), Counter())[tr.action_type] += 1
    return [
        Edge(a, b, n, tuple(sorted(actions[(a, b)].items(), key=lambda kv: (-kv[1], kv[0]))))
        for (a, b), n in sorted(counts.items())
    ]


def neighbors_from_edges(edges: Iterable[Edge]) -> list[Neighbor]:
    """Both directions of every edge, per screen most frequent first (ties by neighbor id)."""
    rows = []
    for e in edges:
        rows.append(Neighbor(e.source, e.target, "successor", e.count))
        rows.append(Neighbor(e.target, e.source, "predecessor", e.count))
    rows.sort(key=lambda r: (r.screen_id, r.direction, -r.transition_count, r.neighbor_id))
    return rows


def build_neighbors(
    transitions: Iterable[TransitionRecord],
    screen_of: Mapping[str, str],
    app_of: Mapping[str, str],
) -> list[Neighbor]:
    return neighbors_from_edges(build_edges(transitions, screen_of, app_of))


# --- GraphML ---------------------------------------------------------------------------------------------

_NS = "http://graphml.graphdrawing.org/xmlns"


def _graphml_type(values: Iterable[AttrValue]) -> str:
    kinds = {type(v) for v in values}
    if kinds <= {bool}:
        return "boolean"
    if kinds <= {int}:
        return "long"
    if kinds <= {int, float}:
        return "double"
    return "string"


def _text(value: AttrValue) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def to_graphml(
    nodes: Mapping[str, Mapping[str, AttrValue | None]],
    edges: Iterable[Edge],
    *,
    graph_id: str = "memory",
) -> str:
    """A directed GraphML document: one node per screen with its attributes (None is left out),
    one edge per screen pair with ``count`` and ``action_types`` (``click:3,scroll:1``)."""
    edges = list(edges)
    ET.register_namespace("", _NS)
    root = ET.Element(f"{{{_NS}}}graphml")
    node_keys: dict[str, list[AttrValue]] = {}
    for attrs in nodes.values():
        for k, v in attrs.items():
            if v is not None:
                node_keys.setdefault(k, []).append(v)
    key_ids: dict[str, str] = {}
    for i, (name, values) in enumerate(sorted(node_keys.items())):
        key_ids[name] = f"n{i}"
        ET.SubElement(
            root,
            f"{{{_NS}}}key",
            {"id": f"n{i}", "for": "node", "attr.name": name, "attr.type": _graphml_type(values)},
        )
    ET.SubElement(
        root, f"{{{_NS}}}key", {"id": "e0", "for": "edge", "attr.name": "count", "attr.type": "long"}
    )
    ET.SubElement(
        root,
        f"{{{_NS}}}key",
        {"id": "e1", "for": "edge", "attr.name": "action_types", "attr.type": "string"},
    )
    graph = ET.SubElement(root, f"{{{_NS}}}graph", {"id": graph_id, "edgedefault": "directed"})
    for node_id, attrs in nodes.items():
        node = ET.SubElement(graph, f"{{{_NS}}}node", {"id": node_id})
        for name, value in sorted(attrs.items()):
            if value is not None:
                ET.SubElement(node, f"{{{_NS}}}data", {"key": key_ids[name]}).text = _text(value)
    for i, e in enumerate(edges):
        if e.source not in nodes or e.target not in nodes:
            raise ValueError(f"edge {e.source} → {e.target} names a screen that is not a node")
        edge = ET.SubElement(graph, f"{{{_NS}}}edge", {"id": f"e{i}", "source": e.source, "target": e.target})
        ET.SubElement(edge, f"{{{_NS}}}data", {"key": "e0"}).text = str(e.count)
        ET.SubElement(edge, f"{{{_NS}}}data", {"key": "e1"}).text = ",".join(
            f"{a or 'unknown'}:{n}" for a, n in e.action_types
        )
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def write_graphml(
    path: Path, nodes: Mapping[str, Mapping[str, AttrValue | None]], edges: Iterable[Edge]
) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(to_graphml(nodes, edges), encoding="utf-8")
    tmp.replace(path)
    return path
