"""`wavegrity explore [CASE] [--port N]`."""

from __future__ import annotations

import click

from ..explore.server import serve


@click.command()
@click.argument("case_path", metavar="[CASE.toml]", required=False, type=click.Path(dir_okay=False))
@click.option(
    "--port", type=click.IntRange(0, 65535), default=0, show_default=True, help="Port on 127.0.0.1 (0: a free port)."
)
def explore(case_path, port):
    """Explore a case in the browser: move a parameter, watch the mechanism and its power respond.

    Starts a local web application (Panel on a Bokeh server) on 127.0.0.1,
    prints its URL and opens nothing; open the URL in a browser. Without
    CASE it opens the thesis tensegrity case (examples/thesis_tensegrity.toml).
    Stop it with Ctrl-C. Works offline: every resource is served locally.
    """

    serve(case_path, port=port, echo=lambda msg: click.echo(msg))
