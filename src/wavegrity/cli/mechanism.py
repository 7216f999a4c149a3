"""`wavegrity xframe …`: position and velocity analysis at the command line.

Angles in degrees here, radians in the API; φ from +x toward +z (thesis §3.2).
"""

from __future__ import annotations

import math
from pathlib import Path

import click

from ..mechanism.position import forward_position, reverse_position
from ..mechanism.velocity import forward_velocity, joint_state_from_joints, reverse_velocity
from ..mechanism.xframe import XFrame
from ._common import emit, json_option, out_dir_option

UNITS = {
    "s2": "m",
    "s5": "m",
    "theta1": "deg",
    "theta3": "deg",
    "theta4": "deg",
    "theta6": "deg",
    "la": "m",
    "lb": "m",
    "x": "m",
    "z": "m",
    "phi": "deg",
    "v2": "m/s",
    "v5": "m/s",
    "omega1": "rad/s",
    "omega3": "rad/s",
    "omega4": "rad/s",
    "omega6": "rad/s",
    "xdot": "m/s",
    "zdot": "m/s",
    "phidot": "rad/s",
    "branch": "",
}


def frame_options(f):
    f = click.option(
        "--point-offset",
        type=float,
        required=True,
        help="Lpxz, distance from the platform joint P1 to point p [m], 0 < Lpxz < L.",
    )(f)
    f = click.option("--base-length", type=float, required=True, help="a6 = L0, base length [m].")(f)
    f = click.option("--platform-length", type=float, required=True, help="a3 = L, platform length [m].")(f)
    return f


def pose_options(f):
    f = click.option("--phi", type=float, required=True, help="Platform orientation φ [deg], from +x toward +z.")(f)
    f = click.option("--z", "z", type=float, required=True, help="zm of point p [m].")(f)
    f = click.option("--x", "x", type=float, required=True, help="xm of point p [m].")(f)
    return f


def joint_options(f):
    f = click.option(
        "--branch",
        type=click.Choice(["1", "-1"]),
        default="1",
        show_default=True,
        help="Assembly branch: 1 is the thesis's (δ3 > 0), -1 the mirror.",
    )(f)
    f = click.option("--theta1", type=float, required=True, help="0θ1, angle of generator 1S2 from +x [deg].")(f)
    f = click.option("--s5", type=float, required=True, help="Generator length 4S5 [m].")(f)
    f = click.option("--s2", type=float, required=True, help="Generator length 1S2 [m].")(f)
    return f


def _deg(a: float) -> float:
    return math.degrees(float(a))


@click.group()
def xframe():
    """The X-frame tensegrity mechanism (thesis chapter 3): position and velocity analysis.

    Lengths in m, angles in degrees, rates in m/s and rad/s. The origin is
    the left base joint, x runs along the base, z up.
    """


@xframe.command()
@frame_options
@pose_options
@json_option
def reverse(platform_length, base_length, point_offset, x, z, phi, as_json):
    """Reverse position analysis: pose (x, z, φ) → 1S2, 4S5, 0θ1, tie lengths (3-10 to 3-15)."""
    frame = XFrame(platform_length, base_length, point_offset)
    st = reverse_position(frame, x, z, math.radians(phi))
    emit(
        {
            "s2": st.s2,
            "s5": st.s5,
            "theta1": _deg(st.theta1),
            "theta3": _deg(st.theta3),
            "theta4": _deg(st.theta4),
            "theta6": _deg(st.theta6),
            "la": st.la,
            "lb": st.lb,
            "branch": int(st.branch),
        },
        as_json,
        UNITS,
        finite=True,
    )


@xframe.command()
@frame_options
@joint_options
@json_option
def forward(platform_length, base_length, point_offset, s2, s5, theta1, branch, as_json):
    """Forward position analysis: 1S2, 4S5, 0θ1 → pose (x, z, φ) (3-1 to 3-9)."""
    frame = XFrame(platform_length, base_length, point_offset)
    pose = forward_position(frame, s2, s5, math.radians(theta1), int(branch))
    emit({"x": pose.x, "z": pose.z, "phi": _deg(pose.phi)}, as_json, UNITS, finite=True)


@xframe.command("reverse-velocity")
@frame_options
@pose_options
@click.option("--xdot", type=float, required=True, help="ẋm of point p [m/s].")
@click.option("--zdot", type=float, required=True, help="żm of point p [m/s].")
@click.option("--phidot", type=float, required=True, help="φ̇ [rad/s].")
@json_option
def reverse_velocity_cmd(platform_length, base_length, point_offset, x, z, phi, xdot, zdot, phidot, as_json):
    """Reverse velocity analysis: platform rates → joint rates 1v2, 4v5, 0ω1 (3-29 to 3-32)."""
    frame = XFrame(platform_length, base_length, point_offset)
    st = reverse_position(frame, x, z, math.radians(phi))
    jr = reverse_velocity(frame, st, xdot, zdot, phidot)
    emit(
        {"v2": jr.v2, "v5": jr.v5, "omega1": jr.omega1, "omega3": jr.omega3, "omega4": jr.omega4, "omega6": jr.omega6},
        as_json,
        UNITS,
        finite=True,
    )


@xframe.command("forward-velocity")
@frame_options
@joint_options
@click.option("--v2", type=float, required=True, help="1v2, rate of generator 1S2 [m/s].")
@click.option("--v5", type=float, required=True, help="4v5, rate of generator 4S5 [m/s].")
@click.option("--omega1", type=float, required=True, help="0ω1 [rad/s].")
@json_option
def forward_velocity_cmd(platform_length, base_length, point_offset, s2, s5, theta1, branch, v2, v5, omega1, as_json):
    """Forward velocity analysis: joint rates → platform rates ẋm, żm, φ̇ (3-24 to 3-28)."""
    frame = XFrame(platform_length, base_length, point_offset)
    st = joint_state_from_joints(frame, s2, s5, math.radians(theta1), int(branch))
    pv, _ = forward_velocity(frame, st, v2, v5, omega1)
    emit({"xdot": pv.xdot, "zdot": pv.zdot, "phidot": pv.phidot}, as_json, UNITS, finite=True)


@xframe.command()
@out_dir_option("xframe-examples")
def examples(out_dir):
    """Write the ch. 3 examples: Table 3-2 (CSV, NetCDF), the §3.3.3 circle (NetCDF) and Figures 3-4, 3-5, 3-6 (PNG, SVG)."""
    # heavy optional dependencies: matplotlib (the figures) and xarray (the files), for `xframe examples`
    # only; the position and velocity commands start without them.
    from ..io import check_output_dir, write_dataframe_csv, write_netcdf
    from ..plots import save_figure
    from ..plots.mechanism import figure_3_4, figure_3_5, figure_3_6
    from ..studies.mechanism_examples import TABLE_3_2_FRAME, circle_example, table_3_2_data

    out = check_output_dir(Path(out_dir))  # before computing
    table = table_3_2_data()
    circle = circle_example()
    write_dataframe_csv(table.to_dataframe(), out / "table_3-2.csv")
    write_netcdf(table, out / "table_3-2.nc")
    write_netcdf(circle, out / "section_3-3-3_circle.nc")
    written = [out / "table_3-2.csv", out / "table_3-2.nc", out / "section_3-3-3_circle.nc"]
    written += save_figure(figure_3_4(table, TABLE_3_2_FRAME), out, "figure_3-4")
    written += save_figure(figure_3_5(circle, TABLE_3_2_FRAME), out, "figure_3-5")
    written += save_figure(figure_3_6(circle), out, "figure_3-6")
    for path in written:
        click.echo(str(path))
