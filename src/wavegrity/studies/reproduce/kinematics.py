"""Chapter 3 of the report: position and velocity analysis of the X-frame (Table 3-2, §3.3.3, Figures 3-4 to 3-6)."""

from __future__ import annotations

from pathlib import Path

from ...plots import save_figure
from ...plots.mechanism import figure_3_4, figure_3_5, figure_3_6
from ..comparison import compare
from ..mechanism_examples import (
    TABLE_3_2_FRAME,
    TABLE_3_2_PATH,
    TABLE_3_2_PUBLISHED,
    circle_example,
    table_3_2,
    table_3_2_data,
)
from .common import Section

__all__ = ["chapter_3"]


def chapter_3(out: Path) -> Section:
    """The report's chapter 3: Table 3-2 and the circle of §3.3.3, with Figures 3-4 to 3-6.

    Parameters
    ----------
    out : pathlib.Path
        The report's folder; ``figure_3-4.png``, ``figure_3-5.png`` and ``figure_3-6.png`` are
        written there.

    Returns
    -------
    Section
        Key ``table_3_2``: the comparison rows of Table 3-2 (1S2, 4S5, xm, zm [m]; 0θ1, φ [deg]),
        written to its CSV and shown as the thesis's matrix.
    """
    circle = circle_example()
    save_figure(figure_3_4(table_3_2_data(), TABLE_3_2_FRAME), out, "figure_3-4", ("png",))
    save_figure(figure_3_5(circle, TABLE_3_2_FRAME), out, "figure_3-5", ("png",))
    save_figure(figure_3_6(circle), out, "figure_3-6", ("png",))
    text = (
        "L = 3 m, L0 = 4.5 m, Lpxz = 1.5 m. Reverse position analysis (3-12 to 3-15) along the path, then forward (3-1 to 3-9). "
        f"Figures 3-5 and 3-6: the circle of §3.3.3 (radius 0.5 m about (2.5, 3) m in 5 s, φ = 190°) by the reverse position and screw-theory velocity analyses: "
        f"1S2 spans {float(circle.s2.min()):.3f}–{float(circle.s2.max()):.3f} m, 4S5 {float(circle.s5.min()):.3f}–{float(circle.s5.max()):.3f} m, "
        f"0θ1 {float(circle.theta1.min()):.2f}°–{float(circle.theta1.max()):.2f}°, |0ω1| ≤ {float(abs(circle.omega1).max()):.3f} rad/s. "
        "The axis ticks of the thesis's Figure 3-6 (3.5–5.5 m, 35°–50°) suggest a slightly different range for 1S2 and 0θ1; without the figure's data we cannot say more."
    )
    return Section(
        "table_3_2",
        "Table 3-2 and §3.3.3: position and velocity analysis of the X-frame",
        text,
        table_3_2(),
        ["figure_3-4", "figure_3-5", "figure_3-6"],
        matrix=_table_3_2_matrix(),
        show_rows=False,
    )


def _table_3_2_matrix() -> dict:
    """Table 3-2 laid out as in the thesis: one row per point of the path, with the original
    path, the reverse kinematics (1S2, 4S5, 0θ1) and the forward kinematics (xm, zm, φ)."""
    ds = table_3_2_data()
    groups = [
        {"title": "Original path", "span": 3},
        {"title": "Reverse kinematics", "span": 3},
        {"title": "Forward kinematics", "span": 3},
    ]
    columns = ["xmd (m)", "zmd (m)", "φd (deg)", "1S2 (m)", "4S5 (m)", "0θ1 (deg)", "xm (m)", "zm (m)", "φ (deg)"]
    rows, md_rows, n_diff = [], [], 0
    for i, (xd, zd, phid) in enumerate(TABLE_3_2_PATH):
        cells = [
            {"text": f"{xd:.2f}", "status": "", "title": "", "published": ""},
            {"text": f"{zd:.2f}", "status": "", "title": "", "published": ""},
            {"text": f"{phid:.0f}", "status": "", "title": "", "published": ""},
        ]
        published = [*TABLE_3_2_PUBLISHED[i], f"{xd:.4f}", f"{zd:.4f}", f"{phid:.4f}"]
        computed = [
            float(ds.s2[i]),
            float(ds.s5[i]),
            float(ds.theta1[i]),
            float(ds.x[i]),
            float(ds.z[i]),
            float(ds.phi[i]),
        ]
        for pub, val in zip(published, computed):
            status = compare("Table 3-2 cell", "", "", pub, val, "see table_3_2.csv")["status"]
            n_diff += status == "differs"
            cells.append(
                {
                    "text": f"{val:.4f}",
                    "status": status,
                    "title": f"thesis: {pub}",
                    "published": pub if status == "differs" else "",
                }
            )
        rows.append(cells)
        md_rows.append(
            "| "
            + " | ".join(c["text"] + (f" (thesis {c['published']})" if c["published"] else "") for c in cells)
            + " |"
        )
    note = (
        "Every computed value equals the thesis's at its printed precision (four decimals)."
        if n_diff == 0
        else f"{n_diff} computed values differ from the thesis's at its printed precision; the thesis's value is given with each."
    )
    head = [
        f"{g['title']}: {c}" if j == 0 else c
        for k, g in enumerate(groups)
        for j, c in enumerate(columns[3 * k : 3 * k + 3])
    ]
    caption = "Table 3-2. Position analysis numerical example results, computed"
    markdown = (
        f"{caption}.\n\n| "
        + " | ".join(head)
        + " |\n|"
        + "---:|" * len(columns)
        + "\n"
        + "\n".join(md_rows)
        + f"\n\n{note}"
    )
    return {
        "caption": caption + " (hover a cell for the thesis's value)",
        "groups": groups,
        "columns": columns,
        "rows": rows,
        "note": note,
        "markdown": markdown,
    }
