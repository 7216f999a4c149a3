import os

from hypothesis import settings

settings.register_profile("ci", max_examples=200, deadline=None)
settings.register_profile("dev", max_examples=100, deadline=None)
settings.load_profile("ci" if os.environ.get("CI") else "dev")


def pytest_configure(config):
    """One BEM cache for the whole run, outside the user's home (tests that need another set their own).

    A run started in the background inherits SIGINT ignored (POSIX shells ignore it for background
    jobs), and an ignored signal stays ignored across exec: every child would then ignore the Ctrl-C
    of the interrupt tests. A handler here is reset to the default in the children instead.
    """
    import signal
    import tempfile

    if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)

    if "WAVEGRITY_CACHE_DIR" not in os.environ:
        os.environ["WAVEGRITY_CACHE_DIR"] = tempfile.mkdtemp(prefix="wavegrity-test-cache-")
