"""report.html and report.md from the Jinja2 templates of ``studies/templates/`` (markdown-it-py for the prose)."""

from __future__ import annotations

import re
from pathlib import Path

import jinja2
from markdown_it import MarkdownIt
from markupsafe import Markup

from ...io import write_text
from .common import Section
from .figures import figure_view
from .provenance import footer_items
from .rows import row_view, rows_markdown, table_view, write_csv

__all__ = ["write_report"]


_MARKDOWN = MarkdownIt("commonmark", {"html": False, "typographer": False}).enable("table")


_CSS = """body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;line-height:1.45;color:#222}
table{border-collapse:collapse;font-size:0.85em;margin:1em 0}th,td{border:1px solid #ccc;padding:3px 6px;vertical-align:top}
th{background:#f0f0f0}tr.differs td:nth-child(7){color:#b00;font-weight:bold}tr.match td:nth-child(7){color:#070}
table.matrix td{text-align:right;font-variant-numeric:tabular-nums}table.matrix td.differs{color:#b00}
table.matrix caption{caption-side:top;text-align:left;font-weight:bold;padding-bottom:0.3em}
.scroll{overflow-x:auto}img{max-width:100%;height:auto;border:1px solid #ddd;margin:0.5em 0}figure{margin:1.5em 0}
figcaption{font-size:0.9em;color:#444}figcaption a.file{color:#777;font-size:0.9em}
nav#contents{background:#f7f7f7;border:1px solid #ddd;padding:0.3em 1em}
p.back{font-size:0.8em;text-align:right}p.csv{font-size:0.9em}footer{border-top:1px solid #ccc;margin-top:2em;font-size:0.9em}
footer dt{font-weight:bold;float:left;clear:left;width:9em}footer dd{margin-left:10em;overflow-wrap:anywhere}
@media (max-width:600px){footer dt{float:none;width:auto}footer dd{margin-left:1em}}"""


_ROW_COLUMNS = ("quantity", "symbol", "unit", "published", "computed", "rel. diff.", "status", "note")


def _markdown_html(text: str) -> Markup:
    """Markdown prose to HTML by markdown-it-py (CommonMark; raw HTML in the source is escaped)."""
    return Markup(_MARKDOWN.render(text.strip()))


def write_report(out: Path, sections: list[Section], header: str, elapsed: float, quick: bool = False) -> None:
    """report.html (self-contained: figures embedded) and its twin report.md, from the Jinja2 templates.

    Each section's free-form table is written to ``<key>_table.csv`` on the way.

    Parameters
    ----------
    out : pathlib.Path
        The report's folder, holding the figures the sections name.
    sections : list of Section
        The sections, in order.
    header : str
        The introduction, Markdown.
    elapsed : float
        The run time so far [s], for the footer.
    quick : bool
        Whether this is the quick version (said in the footer).
    """
    views = []
    for s in sections:
        table = None
        if s.table:
            write_csv(out / f"{s.key}_table.csv", s.table, list(s.table[0]))
            table = table_view(s.table)
        views.append(
            {
                "key": s.key,
                "title": s.title,
                "text": s.text.strip(),
                "html": _markdown_html(s.text),
                "rows": [row_view(r) for r in s.rows] if s.rows else None,
                "show_rows": s.show_rows,
                "rows_markdown": rows_markdown(s.rows) if s.rows else "",
                "table": table,
                "matrix": s.matrix,
                "csvs": ([f"{s.key}.csv"] if s.rows else []) + ([f"{s.key}_table.csv"] if s.table else []),
                "figures": [figure_view(out, f) for f in s.figures],
            }
        )
    title = "wavegrity: reproduction of the thesis"
    footer = footer_items(elapsed, quick)
    env = jinja2.Environment(
        loader=jinja2.PackageLoader("wavegrity.studies", "templates"),
        autoescape=jinja2.select_autoescape(["html.j2"]),
        keep_trailing_newline=True,
        trim_blocks=True,
        lstrip_blocks=True,
        undefined=jinja2.StrictUndefined,
    )
    page = env.get_template("report.html.j2").render(
        title=title,
        header_html=_markdown_html(header),
        sections=views,
        footer=footer,
        css=Markup(_CSS),
        row_columns=_ROW_COLUMNS,
    )
    md = env.get_template("report.md.j2").render(title=title, header=header.strip(), sections=views, footer=footer)
    write_text(out / "report.html", page)  # atomic: an interrupted run leaves the previous report whole
    write_text(out / "report.md", re.sub(r"\n{3,}", "\n\n", md))
