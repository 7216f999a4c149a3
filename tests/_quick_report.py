"""One `wavegrity reproduce --quick` per test session, shared by test_reproduce.py and test_report.py."""

from __future__ import annotations

_BUILT: dict = {}


def quick_report(tmp_path_factory):
    """The folder of a quick report, built on first use (about 30 s) and reused by every test module."""
    if "path" not in _BUILT:
        from wavegrity.cli import main

        out = tmp_path_factory.mktemp("reproduction")
        assert main(["reproduce", "--quick", "--out", str(out)]) == 0
        _BUILT["path"] = out
    return _BUILT["path"]
