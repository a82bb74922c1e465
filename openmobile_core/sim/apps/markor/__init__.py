"""Markor (``net.gsantner.markor``): a markdown notes app over a folder tree of .md and .txt files.

File browser (folders first, then files), editor with a multiline field, rendered view mode, create /
rename / move / delete / share dialogs, search by name, sort order and settings. ``state`` holds the
records and helpers, ``seed`` the initial notes, ``screens_*`` one function per screen, ``checks`` the
checkers.
"""

from __future__ import annotations

from openmobile_core.sim.app import App
from openmobile_core.sim.apps.markor import (
    screens_dialogs,
    screens_document,
    screens_files,
    screens_settings,
)
from openmobile_core.sim.apps.markor.checks import CHECKERS, ENTITIES
from openmobile_core.sim.apps.markor.seed import seed_state
from openmobile_core.sim.apps.markor.state import MarkorState, MdFile

__all__ = ["MarkorApp", "MarkorState", "MdFile"]


class MarkorApp(App):
    SCREENS = (
        screens_files.main,
        screens_files.menu,
        screens_document.editor,
        screens_document.viewer,
        screens_files.search,
        screens_settings.settings,
        screens_dialogs.new_file,
        screens_dialogs.new_folder,
        screens_dialogs.file_menu,
        screens_dialogs.rename,
        screens_dialogs.delete,
        screens_dialogs.move,
        screens_dialogs.share,
        screens_settings.sort,
        screens_settings.default_ext,
    )
    seed_state = seed_state
    CHECKERS = CHECKERS
    ENTITIES = ENTITIES
