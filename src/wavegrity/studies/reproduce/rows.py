"""The report's rows and tables: CSV files, Markdown tables, and the cells the HTML template shows."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from ...io import write_text
from ..comparison import COLUMNS

__all__ = ["write_csv", "rows_markdown", "row_view", "table_view"]


def write_csv(path: Path, rows: list[dict], columns=None) -> None:
    """Write ``rows`` as CSV atomically (a temporary file renamed over ``path``).

    Parameters
    ----------
    path : pathlib.Path
        The CSV file.
    rows : list of dict
        The rows; ``None`` is written as an empty cell.
    columns : sequence of str, optional
        The columns, in order; by default those of a comparison row
        (:data:`wavegrity.studies.comparison.COLUMNS`).
    """
    columns = list(columns or COLUMNS)
    buf = io.StringIO(newline="")
    w = csv.DictWriter(buf, fieldnames=columns)
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r[k] is None else r[k]) for k in columns})
    write_text(path, buf.getvalue())


def _cell(v) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def _rel(r) -> str:
    return "" if r["relative_difference"] is None else f"{r['relative_difference']:+.2%}"


def row_view(r: dict) -> dict:
    """A comparison row as the HTML template shows it.

    Parameters
    ----------
    r : dict
        A row of :func:`wavegrity.studies.comparison.compare`.

    Returns
    -------
    dict
        ``quantity``, ``symbol``, ``unit``, ``published``, ``computed`` (to six significant
        digits), ``rel`` (the relative difference in per cent, signed), ``status``, ``note``:
        all strings.
    """
    return dict(
        quantity=r["quantity"],
        symbol=r["symbol"],
        unit=r["unit"],
        published=_cell(r["published"]),
        computed=_cell(r["computed"]),
        rel=_rel(r),
        status=r["status"],
        note=r["note"] or "",
    )


def rows_markdown(rows: list[dict]) -> str:
    """Comparison rows as a Markdown pipe table (the columns of the HTML table).

    Parameters
    ----------
    rows : list of dict
        Rows of :func:`wavegrity.studies.comparison.compare`.

    Returns
    -------
    str
        The table, ending in a newline.
    """
    head = "| quantity | symbol | unit | published | computed | rel. diff. | status | note |\n|---|---|---|---|---|---|---|---|\n"
    body = []
    for r in rows:
        rel = "" if r["relative_difference"] is None else f"{r['relative_difference']:+.2%}"
        note = (r["note"] or "").replace("|", "/")
        body.append(
            f"| {r['quantity']} | {r['symbol']} | {r['unit']} | {_cell(r['published'])} | {_cell(r['computed'])} | {rel} | {r['status']} | {note} |"
        )
    return head + "\n".join(body) + "\n"


def _fmt(v) -> str:
    if isinstance(v, float):
        return "" if not np.isfinite(v) else f"{v:.4g}"
    return str(v)


def _table_markdown(rows: list[dict]) -> str:
    cols = list(rows[0])
    return (
        "| "
        + " | ".join(cols)
        + " |\n|"
        + "---|" * len(cols)
        + "\n"
        + "\n".join("| " + " | ".join(_fmt(r[c]).replace("|", "/") for c in cols) + " |" for r in rows)
        + "\n"
    )


def table_view(table: list[dict]) -> dict:
    """A free-form table (any columns) as the templates show it.

    Parameters
    ----------
    table : list of dict
        One dict per row, all with the columns of the first; floats are shown to four
        significant digits, a non-finite one as an empty cell.

    Returns
    -------
    dict
        ``columns`` (the names), ``rows`` (the formatted cells, row by row) and ``markdown``
        (the table as a Markdown pipe table).
    """
    cols = list(table[0])
    return {
        "columns": cols,
        "rows": [[_fmt(r[c]) for c in cols] for r in table],
        "markdown": _table_markdown(table),
    }
