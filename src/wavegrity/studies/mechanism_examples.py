"""The numerical examples of thesis ch. 3, as data (xarray) and comparison rows.

§3.2.3 / Table 3-2: the straight path, reverse then forward position analysis.
§3.3.3 / Figures 3-5, 3-6: the circular path travelled in 5 s at φ = 190°.
Orchestration only; the mechanics is in :mod:`wavegrity.mechanism`.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..mechanism import XFrame, forward_position, reverse_position, reverse_velocity
from .comparison import compare

__all__ = ["TABLE_3_2_FRAME", "TABLE_3_2_PATH", "TABLE_3_2_PUBLISHED", "table_3_2_data", "table_3_2", "circle_example"]

#: L = 3 m, L0 = 4.5 m, Lpxz = 1.5 m (§3.2.3, §3.3.3).
TABLE_3_2_FRAME = XFrame(platform_length=3.0, base_length=4.5, point_offset=1.5)
#: The desired path of Table 3-2: (xm [m], zm [m], φ [deg]).
TABLE_3_2_PATH = (
    (1.50, 2.00, 170.0),
    (1.75, 2.25, 175.0),
    (2.00, 2.50, 180.0),
    (2.25, 2.75, 185.0),
    (2.50, 3.00, 190.0),
)
#: Table 3-2 as printed: 1S2 [m], 4S5 [m], 0θ1 [deg]; the forward columns equal the path to 4 decimals.
TABLE_3_2_PUBLISHED = (
    ("3.4482", "5.0155", "30.2969"),
    ("3.8751", "4.8664", "33.1537"),
    ("4.3012", "4.7170", "35.5377"),
    ("4.7242", "4.5695", "37.5735"),
    ("5.1428", "4.4267", "39.3445"),
)


def table_3_2_data(frame: XFrame = TABLE_3_2_FRAME) -> xr.Dataset:
    """Table 3-2 recomputed: reverse then forward position analysis along the path."""
    path = np.array(TABLE_3_2_PATH)
    x, z, phi = path[:, 0], path[:, 1], np.radians(path[:, 2])
    st = reverse_position(frame, x, z, phi)
    back = forward_position(frame, st.s2, st.s5, st.theta1)
    point = np.arange(len(x))

    def var(data, units, name):
        return ("point", np.asarray(data), {"units": units, "long_name": name})

    return xr.Dataset(
        {
            "x_desired": var(x, "m", "desired xm"),
            "z_desired": var(z, "m", "desired zm"),
            "phi_desired": var(path[:, 2], "deg", "desired phi"),
            "s2": var(st.s2, "m", "generator 1S2 (reverse)"),
            "s5": var(st.s5, "m", "generator 4S5 (reverse)"),
            "theta1": var(np.degrees(st.theta1), "deg", "0theta1 (reverse)"),
            "la": var(st.la, "m", "tie length LA"),
            "lb": var(st.lb, "m", "tie length LB"),
            "x": var(back.x, "m", "xm (forward)"),
            "z": var(back.z, "m", "zm (forward)"),
            "phi": var(np.degrees(back.phi), "deg", "phi (forward)"),
        },
        coords={"point": point},
        attrs={
            "source": "thesis §3.2.3, Table 3-2",
            "platform_length": frame.platform_length,
            "base_length": frame.base_length,
            "point_offset": frame.point_offset,
        },
    )


def table_3_2() -> list[dict]:
    """Comparison rows for Table 3-2 (reverse columns, and forward = path)."""
    ds = table_3_2_data()
    rows = []
    for i, (s2, s5, th) in enumerate(TABLE_3_2_PUBLISHED):
        tag = f"point {i + 1}"
        rows.append(compare(f"{tag}: generator 1S2", "1S2", "m", s2, float(ds.s2[i])))
        rows.append(compare(f"{tag}: generator 4S5", "4S5", "m", s5, float(ds.s5[i])))
        rows.append(compare(f"{tag}: angle 0θ1", "0θ1", "deg", th, float(ds.theta1[i])))
        xd, zd, phid = TABLE_3_2_PATH[i]
        rows.append(compare(f"{tag}: forward xm", "xm", "m", f"{xd:.4f}", float(ds.x[i])))
        rows.append(compare(f"{tag}: forward zm", "zm", "m", f"{zd:.4f}", float(ds.z[i])))
        rows.append(compare(f"{tag}: forward φ", "φ", "deg", f"{phid:.4f}", float(ds.phi[i])))
    return rows


def circle_example(
    n_samples: int = 201,
    frame: XFrame = TABLE_3_2_FRAME,
    centre=(2.5, 3.0),
    radius: float = 0.5,
    duration: float = 5.0,
    phi_deg: float = 190.0,
) -> xr.Dataset:
    """§3.3.3: the circle (3-33) at constant speed, fixed φ; reverse position and velocity analyses.

    Returns a Dataset over ``time`` [s] with the path of p and its velocity (Figure 3-5B),
    the generators 1S2, 4S5 and their rates, 0θ1 and 0ω1 (Figure 3-6).
    """
    t = np.linspace(0.0, duration, n_samples)
    rate = 2 * np.pi / duration  # constant celerity: t0 = 2π t / T
    t0 = rate * t
    x = centre[0] + radius * np.cos(t0)  # (3-33)
    z = centre[1] + radius * np.sin(t0)
    xdot = -radius * rate * np.sin(t0)  # d/dt of (3-33)
    zdot = radius * rate * np.cos(t0)
    phi = np.full_like(t, np.radians(phi_deg))
    st = reverse_position(frame, x, z, phi)
    jr = reverse_velocity(frame, st, xdot, zdot, 0.0)

    def var(data, units, name):
        return ("time", np.asarray(data), {"units": units, "long_name": name})

    return xr.Dataset(
        {
            "x": var(x, "m", "xm of point p"),
            "z": var(z, "m", "zm of point p"),
            "xdot": var(xdot, "m/s", "velocity of p along x"),
            "zdot": var(zdot, "m/s", "velocity of p along z"),
            "s2": var(st.s2, "m", "generator 1S2"),
            "s5": var(st.s5, "m", "generator 4S5"),
            "theta1": var(np.degrees(st.theta1), "deg", "0theta1"),
            "v2": var(jr.v2, "m/s", "generator rate 1v2"),
            "v5": var(jr.v5, "m/s", "generator rate 4v5"),
            "omega1": var(jr.omega1, "rad/s", "joint rate 0omega1"),
        },
        coords={"time": ("time", t, {"units": "s", "long_name": "time"})},
        attrs={
            "source": "thesis §3.3.3, Figures 3-5 and 3-6",
            "phi_deg": phi_deg,
            "radius": radius,
            "duration": duration,
        },
    )
