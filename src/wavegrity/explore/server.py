"""Serve the explorer: a Bokeh server (through Panel) on 127.0.0.1, a free port, no browser opened.

Everything the page loads comes from this server: Bokeh's and Panel's
JavaScript and CSS are served from the installed packages
(``BOKEH_RESOURCES=server``, Panel's default resource mode "server"), the page
uses no template, font or CDN, so it works without a network.
"""

from __future__ import annotations

import errno
import logging
import os
import socket
import sys
import warnings
from pathlib import Path

from ..cases import EXAMPLES
from ..errors import InputError
from ..harvest.evaluation import evaluate_batch
from .compute import simulate_views
from .state import case_of, load_raw

__all__ = ["serve", "default_case_path", "free_port", "warm_up"]


def default_case_path() -> Path:
    """The thesis tensegrity case shipped with the package (:data:`wavegrity.cases.EXAMPLES`)."""

    path = EXAMPLES / "thesis_tensegrity.toml"
    if not path.exists():
        raise InputError(f"the thesis tensegrity case is not found at {path}; give a CASE file")
    return path


def free_port(address: str = "127.0.0.1") -> int:
    """A port free on ``address`` now (the OS's choice)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((address, 0))
        return int(s.getsockname()[1])


def _available(address: str, port: int) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as the server binds
        try:
            s.bind((address, port))
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                return False
            raise
    return True


def warm_up(raw: dict, source: str) -> None:
    """Run the case once with a 2-configuration batch: loads the compiled kernels before the first page."""

    case = case_of(raw, source)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            simulate_views(case)
            evaluate_batch([case, case])
        except Exception:  # the page shows any error of the case itself
            pass


def serve(
    case_path: str | Path | None = None,
    port: int = 0,
    address: str = "127.0.0.1",
    echo=print,
    ready=None,
    warm: bool = True,
) -> None:
    """Serve the explorer of ``case_path`` (default: the thesis tensegrity case) until interrupted.

    ``port`` 0 picks a free port. Prints ``wavegrity explore: serving <case> at <url>``
    (through ``echo``) once the server listens; ``ready(url)`` is called then too.
    Raises InputError for a bad case or a port in use.
    """
    os.environ.setdefault("BOKEH_RESOURCES", "server")

    path = Path(case_path) if case_path is not None else default_case_path()
    raw, source = load_raw(path)
    # heavy optional dependency: panel and bokeh, imported after BOKEH_RESOURCES is set above
    import panel as pn

    from .app import Explorer

    pn.config.inline = False
    logging.getLogger("bokeh").setLevel(logging.WARNING)
    logging.getLogger("tornado.access").setLevel(logging.WARNING)
    if warm:
        warm_up(raw, source)

    def app():
        doc = pn.state.curdoc
        ex = Explorer(raw, source, doc=doc)
        pn.state.on_session_destroyed(lambda _ctx: ex.close())
        pn.state.onload(ex.submit)  # once the page is connected, so that every update reaches it in order
        return ex.view

    chosen = port
    if chosen and not _available(address, chosen):
        raise InputError(f"--port {chosen} is in use on {address}; give another port, or none to pick a free one")
    for attempt in range(5):
        use = chosen or free_port(address)
        origins = [f"{address}:{use}", f"localhost:{use}"]
        try:
            server = pn.serve(
                {"/": app},
                port=use,
                address=address,
                websocket_origin=origins,
                show=False,
                start=False,
                title="wavegrity explore",
                verbose=False,
                check_unused_sessions=2000,
                unused_session_lifetime=10000,
            )
            break
        except OSError as exc:
            if exc.errno != errno.EADDRINUSE:
                raise
            if chosen:
                raise InputError(
                    f"--port {chosen} is in use on {address}; give another port, or none to pick a free one"
                ) from None
    else:  # pragma: no cover
        raise InputError(f"no free port found on {address}")
    url = f"http://{address}:{server.port}/"
    echo(f"wavegrity explore: serving {path} at {url}")
    sys.stdout.flush()
    if ready:
        ready(url)
    try:
        server.io_loop.start()
    except KeyboardInterrupt:
        pass
    finally:
        server.stop()
