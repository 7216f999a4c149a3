"""Tutorial 3: a spatial harvester from scratch — a buoy on four tether generators.

Run it from anywhere::

    python docs/tutorials/spatial_harvester.py [OUT_DIR]            # 20-period check run
    WAVEGRITY_TUTORIAL_QUICK=1 python docs/tutorials/spatial_harvester.py   # 10 periods (the tests)

Every number is SI: lengths in m, forces in N, damping in N·s/m, powers in W, periods in s.
"""

import math
import os
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from wavegrity.dynamics.morphology import (
    linear_response,
    load_morphology,
    natural_modes,
    still_water_equilibrium,
    water_system,
)
from wavegrity.dynamics.morphology.timedomain import reference_run
from wavegrity.harvest.morphology import analyse, optimal_damping
from wavegrity.io import write_figure
from wavegrity.mechanism.morphology import solve_prestress
from wavegrity.mechanism.morphology.drawing import draw_morphology

QUICK = os.environ.get("WAVEGRITY_TUTORIAL_QUICK") == "1"
OUT = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("spatial_harvester")
OUT.mkdir(parents=True, exist_ok=True)

# --- 1. Bodies, nodes, members -----------------------------------------------------------------
# A 5 m square box buoy, 1.2 m draft, in 40 m of water, held by four tethers that leave its bottom
# corners and run 45° down to anchors on the seabed. The buoy weighs 55 % of what it displaces:
# the rest of its buoyancy will pretension the tethers. Each tether is a generator: a spring
# (its neutral length still unknown) and a damper.
depth, half, draft = 40.0, 2.0, 1.2
bodies = {
    "seabed": {"kind": "ground"},
    "buoy": {
        "kind": "float",
        "dof": "free",
        "hull": {"length": 5.0, "beam": 5.0, "height": 2.4, "draft": draft},
        "mass": 0.55 * 1030.0 * 5.0 * 5.0 * draft,
    },
}
nodes, members, prestress = {}, [], {}
for i, angle in enumerate((45.0, 135.0, 225.0, 315.0)):
    c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
    reach = half * math.sqrt(2) + (depth - draft)  # 45° down from the corner
    nodes[f"corner{i + 1}"] = {"body": "buoy", "at": [half * math.sqrt(2) * c, half * math.sqrt(2) * s, -draft]}
    nodes[f"anchor{i + 1}"] = {"body": "seabed", "at": [reach * c, reach * s, -depth]}
    members.append(
        {
            "name": f"tether{i + 1}",
            "kind": "generator",
            "nodes": [f"anchor{i + 1}", f"corner{i + 1}"],
            "stiffness": 3.0e4,
            "damping": 3.0e4,
        }
    )
    prestress[f"tether{i + 1}"] = "solve"

description = {
    "name": "four_tether",
    "description": "a square buoy on four 45° tether generators",
    "water": {"depth": depth},
    "bodies": bodies,
    "nodes": nodes,
    "members": members,
}

# --- 2. Prestress: which tensions hold the drawn pose? ---------------------------------------
# Four tethers for one net buoyancy: the problem has states of self-stress (any equal pull of
# opposite tethers balances), so the least-squares solution is the minimum-norm one: equal
# tensions, the symmetric design.
raw = load_morphology({**description, "prestress": prestress}, prestress=False)
p = solve_prestress(raw, loads=water_system(raw, None))  # under buoyancy, weight, hydrostatics
print(f"prestress: tensions {[round(t) for t in p.tension.values()]} N, {p.self_stress} state(s) of self-stress")
morph = load_morphology({**description, "prestress": prestress})

# --- 3. Statics, stability and natural periods ---------------------------------------------------
eq = still_water_equilibrium(morph)
print(f"equilibrium offset from the drawn pose: max {np.max(np.abs(eq.q)):.2e} (m or rad); stable: {eq.stable}")
# (surge and sway differ although the buoy is square: the thesis hydro model gives added mass in
# surge, heave and pitch only. In head seas the buoy, symmetric about the x-z plane, does not sway,
# roll or yaw; but the thesis model has no surge force or surge radiation damping either, so the
# wave results below carry the flag incomplete_hydrodynamics. "hydro": "capytaine" in the buoy's
# table gives it BEM coefficients in surge, heave and pitch: a few minutes the first time.)
modes = natural_modes(morph, eq)
for t, d in zip(modes.period, modes.dominant):
    note = "  (without added mass: no coefficients)" if d.split(".")[1] in ("sway", "roll", "yaw") else ""
    print(f"  natural period {t:6.3f} s  ({d}){note}")

# --- 4. Response over periods, in H = 1 m, with the flags of each --------------------------------
periods = np.array([4.0, 5.0, 6.0, 7.0, 8.0, 10.0])
lin = linear_response(morph, eq, 2 * np.pi / periods, 0.5)
for t, pw in zip(periods, lin.absorbed_power):
    codes = ", ".join(f["code"] for f in analyse(morph, height=1.0, period=float(t)).flags) or "none"
    print(f"  T = {t:4.1f} s: linear absorbed power {pw:9.1f} W  flags: {codes}")

# --- 5. The best damping at T = 6 s, with its flags ------------------------------------------
best = optimal_damping(morph, eq, 2 * np.pi / 6.0, 0.5, common=True)
c = best.damping["tether1"]
print(f"optimal damping (one for all tethers): {c:.4g} N·s/m -> {best.absorbed_power:.1f} W")
tuned = morph.with_members(**{m.name: replace(m, damping=c) for m in morph.members})
res = analyse(tuned, height=1.0, period=6.0)
print(f"bounds: point-absorber {res.bounds['point_absorber_limit']:.0f} W, Budal {res.bounds['budal_bound']:.0f} W")
print("flags:", ", ".join(f["code"] for f in res.flags) or "none")

# --- 6. Check it in the time domain -------------------------------------------------------------
n = 10 if QUICK else 20
run = reference_run(tuned, height=1.0, period=6.0, duration=n * 6.0, q0=eq.q, ramp=12.0, periods=4)
print(
    f"time domain: mean_absorbed_power {run.mean_absorbed_power:.1f} W (linear {res.response.absorbed_power[0]:.1f} W); "
    f"energy balance residual {run.relative_residual:.1e} of the wave work; slack: {list(run.slack) or 'none'}"
)

ax = draw_morphology(tuned, eq.q, title="four_tether at its equilibrium")
write_figure(ax.figure, OUT / "four_tether.png")
print(f"figure: {OUT / 'four_tether.png'}")
