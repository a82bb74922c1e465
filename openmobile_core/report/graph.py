"""An app's transition graph as a picture: screens laid out in BFS layers from the first screen, as
thumbnails (small graphs) or numbered nodes (large ones), successor edges as arrows."""

from __future__ import annotations

import io
from collections import deque
from collections.abc import Callable, Sequence
from pathlib import Path

from matplotlib.figure import Figure
from matplotlib.offsetbox import AnnotationBbox, OffsetImage
from PIL import Image

from openmobile_core.store.records.memory import Neighbor, ScreenRecord

MAX_THUMBNAIL_NODES = 30


def layers(screens: Sequence[ScreenRecord], edges: Sequence[tuple[str, str]]) -> dict[str, tuple[int, int]]:
    """Screen id → (layer, position in layer): BFS from the lowest ordinal over successor edges;
    screens it does not reach start new searches in ordinal order, so every screen is placed."""
    out_edges: dict[str, list[str]] = {s.id: [] for s in screens}
    for a, b in edges:
        if a in out_edges and b in out_edges:
            out_edges[a].append(b)
    depth: dict[str, int] = {}
    base = 0
    for root in sorted(screens, key=lambda s: s.ordinal):
        if root.id in depth:
            continue
        depth[root.id] = base
        queue = deque([root.id])
        while queue:
            node = queue.popleft()
            for nxt in sorted(out_edges[node]):
                if nxt not in depth:
                    depth[nxt] = depth[node] + 1
                    queue.append(nxt)
        base = max(depth.values()) + 1
    per_layer: dict[int, int] = {}
    place: dict[str, tuple[int, int]] = {}
    for s in sorted(screens, key=lambda s: (depth[s.id], s.ordinal)):
        place[s.id] = (depth[s.id], per_layer.get(depth[s.id], 0))
        per_layer[depth[s.id]] = place[s.id][1] + 1
    return place


def draw_graph(
    screens: Sequence[ScreenRecord],
    neighbors: Sequence[Neighbor],
    path: Path,
    thumbnail: Callable[[ScreenRecord], bytes | None],
    *,
    title: str = "",
) -> Path:
    """Write the graph picture to ``path`` (PNG). ``thumbnail`` gives a screen's JPEG/PNG bytes."""
    edges = sorted({(n.screen_id, n.neighbor_id) for n in neighbors if n.direction == "successor"})
    place = layers(screens, edges)
    n_layers = 1 + max((p[0] for p in place.values()), default=0)
    widest = 1 + max((p[1] for p in place.values()), default=0)
    fig = Figure(figsize=(min(40, 1.4 * widest + 2), min(60, 2.2 * n_layers + 1)), dpi=80)
    ax = fig.add_subplot()
    ax.set_axis_off()
    ax.set_title(title, fontsize=10)
    pos = {sid: (col, -row) for sid, (row, col) in place.items()}
    for a, b in edges:
        (x1, y1), (x2, y2) = pos[a], pos[b]
        ax.annotate(
            "", xy=(x2, y2), xytext=(x1, y1),
            arrowprops={"arrowstyle": "->", "color": "#888888", "lw": 0.8, "shrinkA": 14, "shrinkB": 14,
                        "connectionstyle": "arc3,rad=0.15"},
        )  # fmt: skip
    thumbs = len(screens) <= MAX_THUMBNAIL_NODES
    for s in screens:
        x, y = pos[s.id]
        data = thumbnail(s) if thumbs else None
        if data is not None:
            image = Image.open(io.BytesIO(data)).convert("RGB")
            image.thumbnail((48, 100))
            ax.add_artist(AnnotationBbox(OffsetImage(image), (x, y), frameon=True, pad=0.1))
            ax.text(x, y - 0.42, f"#{s.ordinal}", ha="center", va="top", fontsize=7)
        else:
            ax.scatter([x], [y], s=260, color="#4C72B0", zorder=3)
            ax.text(x, y, str(s.ordinal), ha="center", va="center", fontsize=7, color="white", zorder=4)
    ax.set_xlim(-0.7, widest - 0.3)
    ax.set_ylim(-n_layers + 0.3, 0.7)
    fig.tight_layout()
    fig.savefig(path, format="png")
    return path
