"""``openmobile llm check`` (one tiny call to a role's model) and ``openmobile costs`` (the spend ledger)."""

from __future__ import annotations

import json
import os
from typing import Annotated

import typer
from rich.table import Table

from openmobile_cli.context import JsonOption, RunOption, console, ctx_of, fail, open_store, print_table
from openmobile_core.config import ROLES
from openmobile_core.errors import ConfigError, OpenMobileError
from openmobile_core.llm import ModelClient, resolve_api_keys
from openmobile_core.llm.prompts.ping import PING, PingInput
from openmobile_core.llm.retry import RetryPolicy
from openmobile_core.store.llm_calls import CostRow, LlmCallRepo


def _money(cost: float | None) -> str:
    if cost is None:
        return "unknown"
    return "$0" if cost == 0 else f"${cost:.6f}" if cost < 0.01 else f"${cost:.4f}"


def _cost_json(row: CostRow) -> dict:
    return {
        "role": row.role,
        "model": row.model,
        "calls": row.calls,
        "failed": row.failed,
        "tokens_in": row.tokens_in,
        "tokens_out": row.tokens_out,
        "cost_usd": row.cost,
        "unpriced_calls": row.unpriced_calls,
        "attempts": row.attempts,
        "latency_s": round(row.latency_s, 3),
    }


def register(app: typer.Typer) -> None:
    llm_app = typer.Typer(help="Check the model configured for a role.", no_args_is_help=True)
    app.add_typer(llm_app, name="llm")

    @llm_app.command("check")
    def check(
        ctx: typer.Context,
        role: Annotated[str, typer.Option("--role", "-r", help=f"one of: {', '.join(ROLES)}")] = "judge",
        as_json: JsonOption = False,
    ) -> None:
        """Send one tiny JSON request to the role's model (bypassing the cache); print model, latency, cost."""
        settings = ctx_of(ctx).settings()
        if role not in ROLES:
            raise fail(f"unknown role {role!r}; roles are {', '.join(ROLES)}", 2)
        try:
            # The entry point is where keys come from the environment; the core only receives them.
            keys = resolve_api_keys(settings.models, os.environ, roles=[role])
        except ConfigError as exc:
            raise fail(exc, 2) from None
        from flows.entry import configure_process

        configure_process(settings)
        # No store: a check must work while a flow holds the database, and it caches nothing.
        client = ModelClient(
            settings.models, api_keys=keys, retry=RetryPolicy(**settings.models.retry.model_dump())
        )
        try:
            result = client.run_detailed(PING, PingInput(), role=role, use_cache=False)
        except OpenMobileError as exc:
            raise fail(f"role {role} ({client.describe(role)}): {exc}") from None
        info = result.info
        if as_json:
            payload = {
                "role": role,
                "model": info.model,
                "api_base": settings.models.role(role).api_base,
                "ok": result.value.ok,
                "latency_s": round(info.latency_s, 4),
                "tokens_in": info.tokens_in,
                "tokens_out": info.tokens_out,
                "cost_usd": info.cost,
                "attempts": info.attempts,
            }
            typer.echo(json.dumps(payload))
            return
        console.print(
            f"[green]ok[/green] role [bold]{role}[/bold] → {client.describe(role)} (answered as {info.model})"
        )
        console.print(
            f"latency {info.latency_s * 1000:.0f} ms · tokens {info.tokens_in} in / {info.tokens_out} out · "
            f"cost {_money(info.cost)}"
            + ("" if info.cost is not None else " (model not in litellm's cost map)")
            + (f" · {info.attempts} attempts" if info.attempts > 1 else "")
        )

    @app.command()
    def costs(
        ctx: typer.Context,
        run: RunOption = None,
        as_json: JsonOption = False,
    ) -> None:
        """Tokens and cost per role and model, from the llm_calls ledger (cache hits cost nothing)."""
        with open_store(ctx) as store:
            rows = LlmCallRepo(store).costs(run)
        known = [r.cost for r in rows if r.cost is not None]
        total = sum(known) if known else (0.0 if rows and all(r.unpriced_calls == 0 for r in rows) else None)
        if as_json:
            typer.echo(
                json.dumps(
                    {
                        "run": run,
                        "rows": [_cost_json(r) for r in rows],
                        "total_cost_usd": total,
                        "unpriced_calls": sum(r.unpriced_calls for r in rows),
                    }
                )
            )
            return
        if not rows:
            console.print("no model calls recorded" + (f" for run {run!r}" if run else ""))
            return
        table = Table(title="model costs" + (f" — run {run}" if run else " — all runs"))
        for column in ("role", "model", "calls", "failed", "tokens in", "tokens out", "cost"):
            text = column in ("role", "model")
            table.add_column(column, justify="left" if text else "right", no_wrap=text)
        for r in rows:
            cost = _money(r.cost)
            if r.unpriced_calls and r.cost is not None:
                cost += f" (+{r.unpriced_calls} unpriced)"
            table.add_row(
                r.role,
                r.model,
                str(r.calls),
                f"[red]{r.failed}[/]" if r.failed else "0",
                f"{r.tokens_in:,}",
                f"{r.tokens_out:,}",
                cost,
            )
        table.add_section()
        table.add_row(
            "total",
            "",
            str(sum(r.calls for r in rows)),
            str(sum(r.failed for r in rows)),
            f"{sum(r.tokens_in for r in rows):,}",
            f"{sum(r.tokens_out for r in rows):,}",
            _money(total),
        )
        print_table(table)
