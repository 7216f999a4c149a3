"""Regenerate docs/figures/morphology_<name>.png and the table of docs/morphologies.md.

    python docs/make_morphology_figures.py [OUT_DIR]

Each shipped morphology is drawn at its still-water equilibrium; the table gives its natural
periods and its linear response in the regular wave H = 0.6 m, T = 6 s with its own PTO.
"""

import sys
from pathlib import Path

from wavegrity.dynamics.morphology import load_morphology
from wavegrity.harvest.morphology import analyse
from wavegrity.io import write_figure
from wavegrity.mechanism.morphology.drawing import draw_morphology

SHIPPED = ["xframe", "three_tether", "prism3", "float_and_plate", "two_tether"]


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    print("| morphology | coordinates | natural periods [s] | absorbed at H = 0.6 m, T = 6 s [W] | flags |")
    print("|---|---|---|---|---|")
    for name in SHIPPED:
        morph = load_morphology(name)
        res = analyse(morph, height=0.6, period=6.0)
        ax = draw_morphology(morph, res.equilibrium.q, title=f"{name}: {morph.description}")
        write_figure(ax.figure, out / f"morphology_{name}.png")
        periods = ", ".join(f"{t:.3g}" for t in res.modes.period)
        codes = ", ".join(sorted({f["code"] for f in res.flags})) or "none"
        p = float(res.response.absorbed_power[0])
        print(f"| `{name}` | {morph.n_coordinates} | {periods} | {p:.4g} | {codes} |")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent / "figures")
