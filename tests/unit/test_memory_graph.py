"""Transition graph: counts per screen pair, same app only, no self-loops; GraphML that parses."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest

from openmobile_core.memory.graph import (
    Edge,
    Neighbor,
    TransitionRecord,
    build_edges,
    build_neighbors,
    to_graphml,
    write_graphml,
)

SCREEN_OF = {"a1": "A", "a2": "A", "b1": "B", "b2": "B", "c1": "C", "z1": "Z"}
APP_OF = {"A": "app", "B": "app", "C": "app", "Z": "other"}


def _t(a: str, b: str, action: str = "click") -> TransitionRecord:
    return TransitionRecord(a, b, action)


TRANSITIONS = [
    _t("a1", "b1"),
    _t("a2", "b2", "long_press"),
    _t("a1", "b2"),  # A → B three times in all
    _t("a1", "c1"),  # A → C once
    _t("b1", "a2", "back"),  # B → A once
    _t("a1", "a2", "scroll"),  # same screen: not a neighbor relation
    _t("a1", "z1"),  # into another app: dropped
    _t("a1", "unknown"),  # an observation dedup never saw: dropped
]


def test_edges_count_transitions_between_screens():
    edges = build_edges(TRANSITIONS, SCREEN_OF, APP_OF)
    assert [(e.source, e.target, e.count) for e in edges] == [("A", "B", 3), ("A", "C", 1), ("B", "A", 1)]
    assert edges[0].action_types == (("click", 2), ("long_press", 1))


def test_neighbors_in_both_directions_most_frequent_first():
    rows = build_neighbors(TRANSITIONS, SCREEN_OF, APP_OF)
    of_a = [(n.direction, n.neighbor_id, n.transition_count) for n in rows if n.screen_id == "A"]
    assert of_a == [("predecessor", "B", 1), ("successor", "B", 3), ("successor", "C", 1)]
    of_b = [(n.direction, n.neighbor_id, n.transition_count) for n in rows if n.screen_id == "B"]
    assert of_b == [("predecessor", "A", 3), ("successor", "A", 1)]
    assert Neighbor("C", "A", "predecessor", 1) in rows
    assert not any("Z" in (n.screen_id, n.neighbor_id) for n in rows)
    # every successor edge has its mirrored predecessor with the same count
    succ = {(n.screen_id, n.neighbor_id, n.transition_count) for n in rows if n.direction == "successor"}
    pred = {(n.neighbor_id, n.screen_id, n.transition_count) for n in rows if n.direction == "predecessor"}
    assert succ == pred


def test_graphml_parses_with_typed_attributes(tmp_path):
    nodes = {
        "A": {"app": "app", "member_count": 3, "purity": 1.0, "annotated": True, "gt_state_id": None},
        "B": {"app": "app", "member_count": 1, "purity": 0.5, "annotated": False, "gt_state_id": "s.b"},
        "C": {"app": "app", "member_count": 2, "purity": 1.0, "annotated": False, "gt_state_id": "s.c"},
    }
    edges = build_edges(TRANSITIONS, SCREEN_OF, APP_OF)
    path = write_graphml(tmp_path / "g" / "app.graphml", nodes, edges)
    root = ET.parse(path).getroot()
    ns = {"g": "http://graphml.graphdrawing.org/xmlns"}
    keys = {k.get("attr.name"): k.get("attr.type") for k in root.findall("g:key", ns)}
    assert keys == {
        "annotated": "boolean",
        "app": "string",
        "gt_state_id": "string",
        "member_count": "long",
        "purity": "double",
        "count": "long",
        "action_types": "string",
    }
    assert len(root.findall("g:graph/g:node", ns)) == 3
    assert len(root.findall("g:graph/g:edge", ns)) == 3
    nx = pytest.importorskip("networkx")
    graph = nx.read_graphml(path)
    assert graph.is_directed()
    assert graph.edges["A", "B"]["count"] == 3
    assert graph.edges["A", "B"]["action_types"] == "click:2,long_press:1"
    assert graph.nodes["A"]["member_count"] == 3 and graph.nodes["A"]["annotated"] is True
    assert "gt_state_id" not in graph.nodes["A"]  # None is left out


def test_graphml_rejects_edges_to_unknown_nodes():
    with pytest.raises(ValueError, match="not a node"):
        to_graphml({"A": {}}, [Edge("A", "B", 1, ())])
