"""Added-mass coefficients Km(B/d) and KI(L/d) of a rectangular float (thesis Figure 2-8).

The thesis (after McCormick) gives the heave added mass and the pitch added
moment of inertia of a rectangular float as

    a_wz = Km · π ρ L B² / 4        (2-56)
    A_w  = KI · π ρ L⁴ B / 16       (2-57)

with Km and KI read off the curves of its Figure 2-8. The text of the thesis we
hold carries no data of those curves (only the axis ticks: Km from 0.5 to 1 over
B/d from 0 to 20; KI from 0.05 to 0.15 over L/d from 2 to 10), so they cannot be
digitised from it.

What we ship instead, and why it is the same physics
----------------------------------------------------
For a body at the free surface in the high-frequency (rigid-lid) limit, the
free surface acts as a mirror: the heave added mass of a float of beam B and
draft d is half that of its "double body", a rectangle B × 2d, moving
broadside in an unbounded fluid; the same holds for pitch, with a rectangle
L × 2d rotating. The classical potential-flow results for rectangles in an
unbounded fluid (Wendel 1956; tabulated in DNV-RP-C205, Table A-1) are

    m_a = C_A ρ π a² / 4   per unit length, a the side across the motion, b along it,
    I_a = β ρ π a⁴ / 16    per unit length (a the side being rotated, here L),

so that Km = C_A(a/b = B/2d) / 2 and KI = β(a/b = L/2d) / 2, which tend to
the flat-plate limits 0.5 and 0.0625 as d → 0.

Source and accuracy
-------------------
The C_A and β values below are those of DNV-RP-C205 (2010) Table A-1 for a
rectangle, entered from that table as we hold it (2-3 significant digits);
they have not been checked against a scan of the standard, nor against
Figure 2-8 itself. They are checked against an independent computation, a
source-panel solution of the double body (:mod:`.panel2d`), which gives
C_A = 2.208, 1.976, 1.695, 1.513, 1.364, 1.218, 1.142 and β = 0.231, 0.147,
0.148, 0.144 at the tabulated ratios: within 1 % and 2.5 % of the table
(tests/test_hydro.py). Interpolation is linear in log(a/b) between the tabulated
ratios and linear in b/a toward the flat-plate limit; no extrapolation. The
check we can make: they give Km(B/d = 4) = 0.680 and KI(L/d = 8) = 0.0750,
against the values the thesis's Tables 4-1 and 4-2 imply, 0.6737 and 0.0743
(both +0.9 %). The rotational table has a steep step between a/b = 1 (0.234)
and 2 (0.150) that a finer table would resolve: expect several per cent of
interpolation error for 2 < L/d < 4. Users with better data pass ``km`` and
``ki`` explicitly, which every function accepts.
"""

from __future__ import annotations

import numpy as np

from .._validation import positive
from ..errors import InputError

__all__ = ["heave_added_mass_coefficient", "pitch_added_inertia_coefficient", "KM_RANGE", "KI_RANGE"]

# DNV-RP-C205 Table A-1, rectangle a × b, translation broadside to a: C_A(a/b).
_CA_RATIO = np.array([0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0])
_CA_VALUE = np.array([2.23, 1.98, 1.70, 1.51, 1.36, 1.21, 1.14])
_CA_FLAT_PLATE = 1.0  # a/b -> infinity

# DNV-RP-C205 Table A-1, rectangle a × b rotating, a/b >= 1: β(a/b).
_BETA_RATIO = np.array([1.0, 2.0, 5.0, 10.0])
_BETA_VALUE = np.array([0.234, 0.15, 0.15, 0.147])
_BETA_FLAT_PLATE = 0.125

#: (min, max) of B/d for which Km is tabulated [-]; B/d -> inf is a flat plate.
KM_RANGE = (0.2, np.inf)
#: (min, max) of L/d for which KI is tabulated [-].
KI_RANGE = (2.0, np.inf)


def _interp(ratio: np.ndarray, table_ratio, table_value, limit_value) -> np.ndarray:
    inside = ratio <= table_ratio[-1]
    log_part = np.interp(np.log(np.where(inside, ratio, table_ratio[-1])), np.log(table_ratio), table_value)
    # Beyond the last tabulated ratio: linear in b/a from the last entry to the flat-plate limit (b/a = 0).
    inv = 1.0 / ratio
    inv_last = 1.0 / table_ratio[-1]
    tail = limit_value + (table_value[-1] - limit_value) * np.minimum(inv, inv_last) / inv_last
    return np.where(inside, log_part, tail)


def _tabulated(name: str, ratio, lowest: float, symbol: str, table_ratio, table_value, limit_value):
    """Shared lookup: check the ratio (body dimension over draft), halve it to the double body's a/b, interpolate."""
    r = np.asarray(positive(name, ratio), float)
    if np.any(r < lowest):
        raise InputError(
            f"{name} must be >= {lowest} for the tabulated {symbol}, got {float(r[r < lowest].flat[0]):.4g}; pass {symbol.lower()} explicitly"
        )
    value = 0.5 * _interp(r / 2.0, table_ratio, table_value, limit_value)  # a/b = (B or L)/(2d); K = coefficient/2
    return float(value) if value.ndim == 0 else value


def heave_added_mass_coefficient(beam_to_draft):
    """Km(B/d) of eq. (2-56), from the double-body rectangle table (see module doc): Km = C_A(B/2d)/2.

    Parameters
    ----------
    beam_to_draft : float or array_like
        B/d [-], at least 0.2 (the table's range; pass ``km`` yourself below it).

    Returns
    -------
    float or ndarray
        Km [-], 0.5 (flat plate) to 1.115.
    """
    return _tabulated("beam_to_draft", beam_to_draft, KM_RANGE[0], "Km", _CA_RATIO, _CA_VALUE, _CA_FLAT_PLATE)


def pitch_added_inertia_coefficient(length_to_draft):
    """KI(L/d) of eq. (2-57), from the double-body rectangle table (see module doc): KI = β(L/2d)/2.

    Parameters
    ----------
    length_to_draft : float or array_like
        L/d [-], at least 2 (the table's range; pass ``ki`` yourself below it).

    Returns
    -------
    float or ndarray
        KI [-], 0.0625 (flat plate) to 0.117.
    """
    return _tabulated("length_to_draft", length_to_draft, KI_RANGE[0], "KI", _BETA_RATIO, _BETA_VALUE, _BETA_FLAT_PLATE)
