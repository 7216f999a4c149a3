"""The report's footer: how it was made (version, commit, date, machine, run time, input cases)."""

from __future__ import annotations

import hashlib
import importlib.metadata
import os
import platform
import subprocess
import time
from pathlib import Path

from .common import examples_dir

__all__ = ["INPUT_CASES", "footer_items"]


#: The shipped cases the report is computed from.
INPUT_CASES = ("thesis_heave", "thesis_tensegrity", "bem_heave", "bem_tensegrity")


def _git_commit() -> str:
    """The commit of the checkout wavegrity runs from, or 'unknown' (an installed wheel, no git)."""
    here = Path(__file__).resolve().parent
    try:
        sha = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "--short=12", "HEAD"], capture_output=True, text=True, timeout=10
        )
        if sha.returncode != 0 or not sha.stdout.strip():
            return "unknown"
        dirty = subprocess.run(
            ["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            timeout=10,
        )
        return sha.stdout.strip() + (
            " (with uncommitted changes)" if dirty.returncode == 0 and dirty.stdout.strip() else ""
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def footer_items(elapsed: float, quick: bool) -> list[tuple[str, str]]:
    """The footer's items: version, commit, date, machine, run time and the input cases (with digests).

    Parameters
    ----------
    elapsed : float
        The run time of the report [s].
    quick : bool
        Whether this is the quick version (said after the run time).

    Returns
    -------
    list of tuple of str
        ``(name, value)`` pairs, in the order of the footer.
    """
    try:
        version = importlib.metadata.version("wavegrity")
    except importlib.metadata.PackageNotFoundError:
        version = "unknown"
    cases = []
    for name in INPUT_CASES:
        path = examples_dir() / f"{name}.toml"
        digest = hashlib.sha256(path.read_bytes()).hexdigest()[:12] if path.exists() else "missing"
        cases.append(f"{path.name} (sha256 {digest})")
    machine = (
        f"{platform.node() or 'unknown host'}: {platform.system()} {platform.release()} {platform.machine()}, "
        f"{os.cpu_count()} CPUs, Python {platform.python_version()}"
    )
    return [
        ("wavegrity", version),
        ("commit", _git_commit()),
        ("date", time.strftime("%Y-%m-%d %H:%M %Z")),
        ("machine", machine),
        ("run time", f"{elapsed:.1f} s" + (" (quick: coarser sweeps, shorter audit runs)" if quick else "")),
        ("input cases", ", ".join(cases) + f", in {examples_dir()}"),
    ]
