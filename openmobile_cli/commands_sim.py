"""``openmobile sim``: the embedded simulated phone — its apps, ground-truth catalog, screenshots, gallery.

The run seed is the global ``--seed`` option (accepted anywhere on the line, like ``--data-dir``):
``openmobile sim screenshot --app com.android.settings --out s.png --seed 3``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer
from rich import box
from rich.table import Table

from openmobile_cli.context import JsonOption, console, ctx_of, fail, print_table


def register(app: typer.Typer) -> None:
    sim = typer.Typer(
        help="The simulated phone: list its apps, dump the catalog, take screenshots, render a gallery.",
        no_args_is_help=True,
    )
    app.add_typer(sim, name="sim")
    from openmobile_cli.commands_sim_serve import register_serve

    register_serve(sim)

    @sim.command("apps")
    def apps(
        as_json: JsonOption = False,
    ) -> None:
        """One row per app: package, label, number of screen templates and functionalities."""
        from openmobile_core.sim.catalog import catalog

        rows = [_summary(a) for a in catalog()["apps"]]
        if as_json:
            typer.echo(json.dumps(rows, indent=2))
            return
        table = Table(title="simulated apps", box=box.SIMPLE_HEAD)
        table.add_column("package", no_wrap=True)
        table.add_column("label")
        table.add_column("templates", justify="right")
        table.add_column("functionalities", justify="right")
        for r in rows:
            table.add_row(r["package"], r["label"], str(r["templates"]), str(r["functionalities"]))
        table.add_row(
            "total",
            f"{len(rows)} apps",
            str(sum(r["templates"] for r in rows)),
            str(sum(r["functionalities"] for r in rows)),
            style="bold",
        )
        print_table(table)

    @sim.command("catalog")
    def catalog_cmd(
        as_json: Annotated[bool, typer.Option("--json", help="print the full catalog as JSON")] = False,
    ) -> None:
        """Every app, screen template and functionality, with descriptions (the ground truth)."""
        from openmobile_core.sim.catalog import catalog

        data = catalog()
        if as_json:
            typer.echo(json.dumps(data, indent=2))
            return
        table = Table(title="screen templates", box=box.SIMPLE_HEAD)
        for column in ("template", "kind", "title", "functionalities"):
            table.add_column(column, no_wrap=True)
        for a in data["apps"]:
            for t in a["templates"]:
                table.add_row(t["id"], t["kind"], t["title"], str(len(t["functionalities"])))
        print_table(table)
        rows = [_summary(a) for a in data["apps"]]
        console.print(
            f"{len(rows)} apps, {sum(r['templates'] for r in rows)} templates, "
            f"{sum(r['functionalities'] for r in rows)} functionalities (--json for everything)"
        )

    @sim.command("screenshot")
    def screenshot(
        ctx: typer.Context,
        app_name: Annotated[str, typer.Option("--app", help="package, key or label of the app")],
        out: Annotated[Path, typer.Option("--out", help="PNG file to write")],
    ) -> None:
        """Launch an app on a fresh phone (seeded with --seed) and save its launch screen."""
        from openmobile_core.sim.phone import Phone

        package = _resolve(app_name)
        seed = ctx_of(ctx).settings().seed
        phone = Phone(seed=seed)
        phone.launch(package)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_bytes(phone.screenshot())
        console.print(f"{phone.frame().state_id} (seed {seed}) → {out}")

    @sim.command("gallery")
    def gallery(
        ctx: typer.Context,
        out: Annotated[Path, typer.Option("--out", help="directory for the PNGs and index pages")],
        only: Annotated[
            list[str] | None, typer.Option("--app", help="only this app (package or key); repeatable")
        ] = None,
        strict: Annotated[
            bool, typer.Option("--strict", help="exit 1 when a template could not be rendered")
        ] = False,
    ) -> None:
        """Render every screen template of every app to DIR/<template>.png with index.html/index.md."""
        from openmobile_core.sim.gallery import render_gallery

        seed = ctx_of(ctx).settings().seed
        packages = [_resolve(name) for name in only] if only else None
        with console.status("rendering every screen template…"):
            result = render_gallery(out, seed, apps=packages)
        if result.failures:
            table = Table(title="could not render", title_style="red")
            table.add_column("template", no_wrap=True)
            table.add_column("error")
            for f in result.failures:
                table.add_row(f.template_id, f.error)
            print_table(table)
        console.print(
            f"{len(result)} templates rendered, {len(result.failures)} failed (seed {seed}) → "
            f"{out / 'index.html'}",
            highlight=False,
        )
        if strict and result.failures:
            raise typer.Exit(1)


def _summary(app: dict[str, Any]) -> dict[str, Any]:
    return {
        "package": app["package"],
        "key": app["key"],
        "label": app["label"],
        "templates": len(app["templates"]),
        "functionalities": sum(len(t["functionalities"]) for t in app["templates"]),
    }


def _resolve(name: str) -> str:
    from openmobile_core.sim.apps import all_apps

    wanted = name.strip().lower()
    for a in all_apps():
        if wanted in (a.package.lower(), a.key.lower(), a.label.lower()):
            return a.package
    choices = ", ".join(a.package for a in all_apps())
    raise fail(f"no simulated app {name!r}; choose one of: {choices}", 2)
