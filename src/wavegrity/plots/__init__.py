"""Figures (matplotlib, object-oriented API: no pyplot state, no display needed)."""

from __future__ import annotations

from pathlib import Path

from ..io import write_figure

__all__ = ["save_figure"]


def save_figure(fig, out_dir, name: str, formats=("png", "svg")) -> list[Path]:
    """Save ``fig`` as ``out_dir/name.<fmt>`` for each format; return the paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for fmt in formats:
        path = out / f"{name}.{fmt}"
        write_figure(fig, path, fmt)  # atomic: an existing figure is replaced only when complete
        paths.append(path)
    return paths
