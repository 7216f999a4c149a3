"""`wavegrity explore`: an interactive explorer of a case in the browser (Panel on a Bokeh server).

- :mod:`.controls`: the controls, derived from the case schema;
- :mod:`.state`: the page's state ↔ a case TOML;
- :mod:`.compute`: what a change computes (simulation views, the live sweep);
- :mod:`.app`: the Panel application (one :class:`~.app.Explorer` per session);
- :mod:`.server`: :func:`~.server.serve`, on 127.0.0.1, local resources only;
- the ``wavegrity explore`` command is in :mod:`wavegrity.cli.explore`.

Panel and Bokeh are imported only by :mod:`.app` and :mod:`.server`.
"""

__all__ = ["serve"]


def serve(*args, **kwargs):
    """See :func:`wavegrity.explore.server.serve`."""
    from .server import serve as _serve  # heavy optional dependency: panel and bokeh, only to serve

    return _serve(*args, **kwargs)
