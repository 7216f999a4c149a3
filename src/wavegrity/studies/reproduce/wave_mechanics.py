"""Chapter 2 of the report: the wave mechanics example of §2.5 and the Isla Fuerte sea state of §4.2.1."""

from __future__ import annotations

from pathlib import Path

from ...plots import save_figure
from ...plots.waves import figure_2_4, figure_4_2
from ..examples import section_2_5, section_4_2_1
from .common import Section

__all__ = ["chapter_2"]


def chapter_2(out: Path) -> list[Section]:
    """The report's chapter 2: §2.5 and §4.2.1, with Figures 2-4 and 4-2.

    Parameters
    ----------
    out : pathlib.Path
        The report's folder; ``figure_2-4.png`` and ``figure_4-2.png`` are written there.

    Returns
    -------
    list of Section
        ``section_2_5`` (h = 10 m, T = 3 s, H = 2 m) and ``section_4_2_1`` (h = 30 m, T = 6 s,
        H = 0.6 m), with their comparison rows (SI units per row: m, rad/m, m/s, rad/s, kJ/m, kW/m).
    """
    save_figure(figure_2_4(), out, "figure_2-4", ("png",))
    save_figure(figure_4_2(), out, "figure_4-2", ("png",))
    return [
        Section(
            "section_2_5",
            "§2.5 Wave mechanics numerical example",
            "h = 10 m, T = 3 s, H = 2 m; energy and power per metre of crest from (2-43) and (2-48) as the thesis does.",
            section_2_5(),
            ["figure_2-4"],
        ),
        Section(
            "section_4_2_1",
            "§4.2.1 Wave power and kinematic properties at Isla Fuerte",
            "h = 30 m, H = 0.6 m, T = 6 s. Figure 4-2 uses (2-48).",
            section_4_2_1(),
            ["figure_4-2"],
        ),
    ]
