"""Clock's world-clock screens: the add-city search and removing a world clock."""

from __future__ import annotations

import openmobile_core.sim.apps.clock.state as D
from openmobile_core.sim.app import App, Ctx
from openmobile_core.sim.apps.clock.state import ClockState
from openmobile_core.sim.patterns import confirm_dialog, search_screen


def city_search(app: App) -> None:
    search_screen(
        app,
        "city_search",
        title="Add city",
        funcs=[
            ("query", "Search field", "Type a city or country to filter the list"),
            ("result", "City", "Add this city's world clock", "data"),
            ("clear", "Clear", "Clear the search text"),
        ],
        state_key=lambda c: "query" if c.form("query").strip() else "",
        bar_title="Add city",
        clear="Clear query",
        label="Search",
        hint="Search for a city",
        hits=_city_hits,
        row=_city_row,
        no_hits="No matching cities",
        list_rid="city_results",
    )


def city_remove(app: App) -> None:
    confirm_dialog(
        app,
        "city_remove",
        title="Remove world clock",
        confirm_id="remove",
        confirm_label="Remove",
        confirm="Remove this city's world clock",
        cancel="Keep the world clock",
        subject=("which", "City", "The time difference of the city about to be removed"),
        heading=lambda c: f"Remove {c.arg('city', '')}?",
        message=lambda c: D.city_summary(c.now(), c.state.device_city, c.arg("city", "")),
        on_confirm=_remove_city,
    )


def _city_hits(c: Ctx) -> list[tuple[str, str, int]]:
    s: ClockState = c.state
    q = c.form("query").strip().lower()
    return [
        city
        for city in D.CITIES
        if city[0] not in s.cities and (not q or q in city[0].lower() or q in city[1].lower())
    ]


def _city_row(c: Ctx, city: tuple[str, str, int]) -> None:
    s: ClockState = c.state
    name, country, offset = city

    def add() -> None:
        if name not in s.cities:
            s.cities.append(name)
        c.pop()

    there = D.city_time(c.now(), s.device_city, name)
    c.ui.row(
        name,
        f"{country} · {D.fmt_offset(offset)}",
        on_click=add,
        func=c.f("result"),
        rid="city_result",
        meta=D.fmt_time(there.hour, there.minute, s.use_24h),
    )


def _remove_city(c: Ctx) -> None:
    city = c.arg("city", "")
    if city in c.state.cities:
        c.state.cities.remove(city)
