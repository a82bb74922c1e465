"""``openmobile store verify``: every blob file checked against its content hash; the bad ones listed."""

from __future__ import annotations

import json

import typer

from openmobile_cli.context import JsonOption, console, ctx_of, require_data
from openmobile_core.store.blobs import BlobStore

store_app = typer.Typer(help="Check the data dir's store.", no_args_is_help=True)


@store_app.command("verify")
def verify(ctx: typer.Context, as_json: JsonOption = False) -> None:
    """Hash every blob and list those whose bytes do not match their name (changed on disk), stray
    files and left-over partial writes; exit 1 when there is any. Repair: delete the listed files and
    re-explore (or re-run the stage of) the app whose rows name them: blobs are written again, same names."""
    settings = ctx_of(ctx).settings()
    require_data(settings)  # only reads: a mistyped --data-dir is an error, not a new data dir
    root = settings.data_dir / "blobs"
    bad = list(BlobStore(root).verify())
    checked = sum(1 for p in root.rglob("*") if p.is_file()) if root.is_dir() else 0
    if as_json:
        typer.echo(
            json.dumps(
                {"checked": checked, "bad": [{"path": str(b.path), "problem": b.problem} for b in bad]}
            )
        )
    else:
        for b in bad:
            console.print(f"[red]bad[/red] {b.path}: {b.problem}", highlight=False, soft_wrap=True)
        console.print(
            f"{checked} blob files checked in {root}, {len(bad)} bad", highlight=False, soft_wrap=True
        )
    if bad:
        raise typer.Exit(1)


def register(app: typer.Typer) -> None:
    app.add_typer(store_app, name="store")
