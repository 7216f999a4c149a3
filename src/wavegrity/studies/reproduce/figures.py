"""The report's figures as the templates show them: a caption for each, the image embedded as a data URI."""

from __future__ import annotations

import base64
from pathlib import Path

__all__ = ["FIGURE_CAPTIONS", "figure_view"]


#: Each figure of the report: (label, caption). The caption says what the figure shows and which
#: figure of the thesis it corresponds to; the label is the thesis's number where there is one.
FIGURE_CAPTIONS = {
    "figure_2-4": (
        "Figure 2-4.",
        "Water particles of the §2.5 wave (H = 2 m, T = 3 s, h = 10 m) displaced from their rest positions at t = 0 by (2-36), and the closed orbit of one surface particle. The thesis's Figure 2-4, 'example water particles motion'.",
    ),
    "figure_4-2": (
        "Figure 4-2.",
        "Wave power per metre of crest (2-48) over wave heights 0.4–0.6 m and periods 4–6 s at the Isla Fuerte site (9.408° N, 76.180° W, h = 30 m). The thesis's Figure 4-2.",
    ),
    "figure_3-4": (
        "Figure 3-4.",
        "The X-frame (L = 3 m, L0 = 4.5 m, Lpxz = 1.5 m) in the last pose of the straight path of Table 3-2, with the desired path and the points the forward analysis returns from the reverse analysis's joint variables. The thesis's Figure 3-4.",
    ),
    "figure_3-5": (
        "Figure 3-5.",
        "The circle of §3.3.3 (radius 0.5 m about (2.5, 3) m, travelled in 5 s at φ = 190°): (A) the mechanism and the path of p; (B) the position and velocity of p along x and z. The thesis's Figure 3-5.",
    ),
    "figure_3-6": (
        "Figure 3-6.",
        "Along the same circle, the joint variables from the reverse position and screw-theory velocity analyses: (A) the generator lengths 1S2, 4S5 and their rates; (B) the angle 0θ1 and its rate 0ω1. The thesis's Figure 3-6.",
    ),
    "figure_4-3": (
        "Figure 4-3.",
        "Heaving float, first 12 s: the wave-induced heave force F_z(t) (2-62). The thesis's Figure 4-3.",
    ),
    "figure_4-4": (
        "Figure 4-4.",
        "Heaving float, first 12 s from rest: (A) heave displacement and velocity; (B) instantaneous power of the wave force (4-1). The thesis's Figure 4-4.",
    ),
    "figure_4-5": (
        "Figure 4-5.",
        "Tensegrity, first 12 s: the wave-induced heave force F_z(t) and pitch moment M_θ(t) (2-62, 2-64). The thesis's Figure 4-5.",
    ),
    "figure_4-6": (
        "Figure 4-6.",
        "Tensegrity, first 12 s from the rest pose: (A) surge, (B) heave and (C) pitch of the float, with their rates. The thesis's Figure 4-6.",
    ),
    "figure_4-7": (
        "Figure 4-7.",
        "Tensegrity, first 12 s: the instantaneous power of the wave forces (4-1), which the thesis calls 'instant dissipated power'. The thesis's Figure 4-7.",
    ),
    "figure_4-8": (
        "Figure 4-8.",
        "Tensegrity, first 12 s: (A) the generator lengths 1S2, 4S5 and their rates; (B) the tie lengths LA, LB with their free lengths LA0, LB0 (dashed); a tie shorter than its free length is slack. The thesis's Figure 4-8, 'motion in generators and springs'.",
    ),
    "figure_4-9A": (
        "Figure 4-9A.",
        "Mean power of the wave forces as a share of the wave power against the base length L0, over the thesis's 12-s window and after 120 s, with the range of the thesis's axis shaded. The thesis's Figure 4-9A.",
    ),
    "figure_4-9B": ("Figure 4-9B.", "The same share against the tie stiffness kA = kB. The thesis's Figure 4-9B."),
    "audit_settling": (
        "Audit figure.",
        "Per-period mean power of the wave forces (4-2) as a share of the wave power, heaving float and tensegrity, with the published viscous damping and with quadratic drag in both: whether and when each run settles. No counterpart in the thesis.",
    ),
    "absorbed_power_vs_damping": (
        "Absorbed-power figure.",
        "Mean power absorbed by the PTO against its damping (one damping on both generators for the tensegrity), in the same quadratic-drag hydrodynamics, with each optimum marked on its curve and Budal's upper bound. No counterpart in the thesis (§4.5 compares dissipated powers).",
    ),
    "thesis_vs_bem_coefficients": (
        "BEM figure.",
        "The thesis's hydrodynamic coefficients of the float (§2.6, §3.4) against a Capytaine boundary-element solution of the same box, over wave periods 3–10 s. No counterpart in the thesis.",
    ),
    "animation_tensegrity": (
        "Animation.",
        "The thesis's tensegrity harvester over one wave period, 6–12 s after starting from rest: the X-frame (base, generators 1S2 and 4S5 as prismatic joints, platform), the float, the free surface of the incident wave and the ties (dashed red when slack), with the time and the instantaneous power of the wave forces. Made by `wavegrity animate`; no counterpart in the thesis.",
    ),
}


def _image_size(path: Path) -> tuple[int, int] | None:
    """Width and height [px] of a PNG or GIF, from its header."""
    head = path.read_bytes()[:24]
    if head[:8] == b"\x89PNG\r\n\x1a\n":
        return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")
    if head[:6] in (b"GIF87a", b"GIF89a"):
        return int.from_bytes(head[6:8], "little"), int.from_bytes(head[8:10], "little")
    return None


def figure_view(out: Path, name: str) -> dict:
    """A figure of the report as the templates show it, its image embedded.

    Parameters
    ----------
    out : pathlib.Path
        The report's folder.
    name : str
        The figure's file name without extension (``name.png``, else ``name.gif``).

    Returns
    -------
    dict
        ``id``, ``file``, ``label`` and ``caption`` (from :data:`FIGURE_CAPTIONS`), ``alt``,
        ``src`` (a base64 data URI), ``width`` and ``height`` [px] (``None`` if unknown).

    Raises
    ------
    FileNotFoundError
        When neither file was written.
    """
    path = next((out / f"{name}.{ext}" for ext in ("png", "gif") if (out / f"{name}.{ext}").exists()), None)
    if path is None:
        raise FileNotFoundError(f"figure {name} was not written to {out}")
    label, caption = FIGURE_CAPTIONS.get(name, (name.replace("_", " ") + ".", ""))
    mime = "image/gif" if path.suffix == ".gif" else "image/png"
    size = _image_size(path)
    return {
        "id": name,
        "file": path.name,
        "label": label,
        "caption": caption,
        "alt": f"{label} {caption.split(': ')[0].split('. ')[0]}",
        "src": f"data:{mime};base64," + base64.b64encode(path.read_bytes()).decode("ascii"),
        "width": size[0] if size else None,
        "height": size[1] if size else None,
    }
