"""Rows comparing a published number with a computed one.

A row has the columns ``quantity, symbol, unit, published, computed,
relative_difference, status, note``. ``status`` is ``match`` when the
computed value rounds to the published one at the published precision
(half a unit of its last digit), else ``differs``; a differing row must carry
a note saying why.
"""

from __future__ import annotations

from decimal import Decimal

__all__ = ["published_tolerance", "compare", "COLUMNS"]

COLUMNS = ("quantity", "symbol", "unit", "published", "computed", "relative_difference", "status", "note")


def published_tolerance(published: str) -> float:
    """Half a unit in the last digit of a number as printed: '14.0367' -> 5e-5, '1.09e3' -> 5.0."""
    exponent = Decimal(published).as_tuple().exponent
    return 0.5 * 10.0 ** int(exponent)


def compare(quantity: str, symbol: str, unit: str, published: str | None, computed: float, note: str = "") -> dict:
    """One comparison row. ``published`` is the number as the thesis prints it (a string)."""
    computed = float(computed)
    if published is None:
        return dict(
            quantity=quantity,
            symbol=symbol,
            unit=unit,
            published=None,
            computed=computed,
            relative_difference=None,
            status="computed",
            note=note,
        )
    value = float(published)
    tol = published_tolerance(published)
    status = "match" if abs(computed - value) <= tol * (1 + 1e-12) else "differs"
    rel = (computed - value) / value if value != 0 else None
    if status == "differs" and not note:
        raise ValueError(f"row {quantity!r} differs from the thesis and has no note")
    return dict(
        quantity=quantity,
        symbol=symbol,
        unit=unit,
        published=value,
        computed=computed,
        relative_difference=rel,
        status=status,
        note=note,
    )
