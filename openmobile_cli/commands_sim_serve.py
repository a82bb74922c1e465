"""``openmobile sim serve``: simulated phones behind a fake adb server, for uiautomator2 and adbutils.

Wired by the ``sim`` sub-command group: ``register_serve(sim_app)``. Also runnable on its own:
``python -m openmobile_cli.commands_sim_serve --adb-port 5037 --devices 2``.
"""

from __future__ import annotations

import signal
import sys
import threading
from typing import Annotated

import typer

from openmobile_cli.context import console, fail


def register_serve(sim_app: typer.Typer) -> None:
    @sim_app.command("serve")
    def serve(
        ctx: typer.Context,
        adb_port: Annotated[int, typer.Option("--adb-port", help="port to listen on (adb's is 5037)")] = 5037,
        devices: Annotated[int, typer.Option("--devices", min=1, max=64, help="how many phones")] = 1,
        seed: Annotated[
            int | None, typer.Option("--seed", help="phone data seed (default: the run seed)")
        ] = None,
        host: Annotated[str, typer.Option("--host", help="address to bind")] = "127.0.0.1",
    ) -> None:
        """Serve N simulated phones as emulator-5554, emulator-5556, … on a fake adb server.

        Point clients at it with ANDROID_ADB_SERVER_PORT=PORT: adbutils and uiautomator2 then see
        the phones as emulators (u2.connect("emulator-5554")). Stops on Ctrl-C or `adb kill-server`.
        """
        from openmobile_core.sim.adb.server import FakeAdbServer, sim_androids

        run_seed = seed if seed is not None else _run_seed(ctx)
        try:
            server = FakeAdbServer(sim_androids(devices, seed=run_seed), host=host, port=adb_port).start()
        except OSError as exc:
            raise fail(f"cannot listen on {host}:{adb_port}: {exc}") from None
        serials = ", ".join(server.devices)
        console.print(
            f"fake adb server listening on {host}:{server.port} with {devices} simulated "
            f"phone(s): {serials} (seed {run_seed})",
            highlight=False,
        )
        console.print(f"export ANDROID_ADB_SERVER_PORT={server.port}", highlight=False)
        _serve_until_stopped(server)
        console.print("fake adb server stopped")


def _run_seed(ctx: typer.Context) -> int:
    try:
        from openmobile_cli.context import ctx_of

        return ctx_of(ctx).settings().seed
    except RuntimeError:  # run outside the openmobile root command
        return 0


def _serve_until_stopped(server) -> None:
    stop = threading.Event()

    def on_signal(signum, frame) -> None:
        stop.set()

    previous = {}
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGINT, signal.SIGTERM):
            previous[sig] = signal.signal(sig, on_signal)
    try:
        while not stop.is_set() and not server.wait(0.2):
            pass
    finally:
        server.stop()
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def _standalone() -> typer.Typer:
    sim_app = typer.Typer(add_completion=False, pretty_exceptions_enable=False)
    register_serve(sim_app)

    @sim_app.callback()
    def _root() -> None:
        """Simulated phones."""

    return sim_app


if __name__ == "__main__":
    _standalone()(["serve", *sys.argv[1:]])
