"""View helpers shared by Markor's screens."""

from __future__ import annotations

from collections.abc import Callable

from openmobile_core.sim.app import Ctx
from openmobile_core.sim.apps.markor.state import MdFile


def open_file(c: Ctx, f: MdFile) -> Callable[[], None]:
    return c.go("viewer" if c.state.open_in_view else "editor", file=f.id)
