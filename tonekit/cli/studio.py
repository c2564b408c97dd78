"""``tonekit studio``: the local authoring web app (``pip install 'tonekit[studio]'``).

Starts :func:`tonekit.studio.app.create_app` under uvicorn and prints its URL. Binds
127.0.0.1 unless ``--host`` says otherwise; reads and writes only inside ``--workspace``
(and the shipped presets and models).
"""

from __future__ import annotations

import importlib.util
import threading
import webbrowser
from pathlib import Path

import click

from tonekit import budget
from tonekit.studio.hosts import StudioConfigError, allowed_hosts
from tonekit.studio.workspace import Workspace
from tonekit.three_cache import ThreeError, three_dir

from ._common import OneLineCommand
from ._options import max_memory_option

#: The modules the studio needs, all in the ``studio`` extra.
NEEDS = ("starlette", "uvicorn")
INSTALL = "pip install 'tonekit[studio]'"


def missing_modules() -> list[str]:
    """The modules of :data:`NEEDS` that cannot be imported."""
    return [m for m in NEEDS if importlib.util.find_spec(m) is None]


def _check_allowed_hosts(ctx, param, values):
    """Each ``--allowed-host`` a host name or an IP address (a usage error otherwise)."""
    try:
        allowed_hosts("127.0.0.1", values)
    except StudioConfigError as exc:
        raise click.BadParameter(str(exc).removeprefix("--allowed-host: ")) from None
    return values


@click.command(cls=OneLineCommand)
@click.option(
    "--workspace",
    type=click.Path(file_okay=False),
    default=".",
    show_default=True,
    help="Folder the studio reads models and presets from and saves presets to "
    "(presets/NAME.toml; its own files go to .studio/).",
)
@click.option(
    "--host",
    default="127.0.0.1",
    show_default=True,
    help="Address to bind; 0.0.0.0 (or ::) serves every network interface (anyone who can "
    "reach this machine can then use the studio).",
)
@click.option(
    "--allowed-host",
    "allowed_hosts",
    multiple=True,
    metavar="NAME",
    callback=_check_allowed_hosts,
    help="A name the studio answers besides loopback (localhost, 127.0.0.1, ::1) and the "
    "--host address; repeatable. Requests whose Host header names anything else are "
    "refused (400), so a web page cannot reach the studio by DNS rebinding: with --host "
    "0.0.0.0 or ::, list the names users type (--allowed-host studio.lan).",
)
@click.option("--port", type=click.IntRange(1, 65535), default=8765, show_default=True)
@click.option("--open", "open_browser", is_flag=True, help="Open the page in a web browser.")
@max_memory_option
def studio(workspace, host, allowed_hosts, port, open_browser, max_memory):
    """Start the studio: author a texture, see it on a model, check it, save a preset.

    Prints the URL; stop it with Ctrl-C.
    """
    missing = missing_modules()
    if missing:
        raise click.ClickException(f"tonekit studio needs {', '.join(missing)}: {INSTALL}")
    import uvicorn  # the studio extra: checked above

    from tonekit.studio.app import create_app  # Starlette, of the same extra

    limit = budget.max_memory(max_memory)
    ws = Workspace(Path(workspace))
    try:
        three_dir()  # the 3D view needs it; installed once, with npm, on first use
    except ThreeError as exc:
        click.echo(f"warning: the 3D view is off: {exc}", err=True)
    app = create_app(ws, max_memory=limit, host=host, allowed_hosts=allowed_hosts)
    config = uvicorn.Config(app, host=host, port=port, log_level="warning", lifespan="on")
    server = uvicorn.Server(config)
    shown = f"[{host}]" if ":" in host else host
    url = f"http://{'127.0.0.1' if host in ('0.0.0.0', '::') else shown}:{port}/"
    click.echo(f"tonekit studio: {url} (workspace {ws.root}; Ctrl-C stops it)")
    if open_browser:
        threading.Timer(1.0, webbrowser.open, args=(url,)).start()
    server.run()
