"""Tutorial 2: a PTO design study — which damping should the heaving float's generator have?

Run it from anywhere (it uses the examples bundled with the package)::

    python docs/tutorials/pto_design.py                     # 120-s runs
    WAVEGRITY_TUTORIAL_QUICK=1 python docs/tutorials/pto_design.py   # 60-s runs (the test suite)

Every number is SI: damping in N·s/m, powers in W, capture width in m.
"""

import os
import warnings

import numpy as np

import wavegrity

QUICK = os.environ.get("WAVEGRITY_TUTORIAL_QUICK") == "1"
DURATION = 60.0 if QUICK else 120.0

# --- 1. The case, built from a dict -------------------------------------------------------
# A case can come from a file, from a bundled example, or from a dict of the TOML's tables
# (docs/case-keys.md). Here: the thesis's float (§4.3) heaving alone in H = 0.6 m, T = 6 s,
# h = 30 m. Its viscous damping is linearised by (2-61) at the amplitude of each run, and the
# closed-form optimum iterates that linearisation to consistency (harvest.optimal).
case = wavegrity.load_case(
    {
        "case": {"system": "heave", "name": "PTO design study"},
        "wave": {"height": 0.6, "period": 6.0, "depth": 30.0},
        "float": {"length": 2.0, "beam": 1.0, "height": 0.5, "draft": 0.25, "km": 0.6737},
        "pto": {"efficiency": 0.8},
        "simulation": {"duration": DURATION, "time_step": 0.01},
    }
)

# --- 2. A sweep of the damping --------------------------------------------------------------
# sweep() runs every value as one compiled batch (in chunks, so a progress callback moves)
# and reports, per configuration, the four mean powers, the capture width and the flags.
dampings = np.geomspace(1e3, 1e5, 9)
done = []
sw = wavegrity.sweep(case, {"pto.damping": dampings}, progress=lambda i, n: done.append(i))
print(f"sweep: {done[-1]} configurations in {len(done)} batches")
print(f"  {'damping [N·s/m]':>16} {'absorbed [W]':>13} {'width [m]':>10}  flags")
for b, p, cw, flags in zip(dampings, sw.mean_absorbed_power.values, sw.capture_width.values, wavegrity.flag_lists(sw)):
    print(f"  {b:16.4g} {p:13.2f} {cw:10.3f}  {', '.join(f['code'] for f in flags) or 'none'}")
best = float(dampings[int(np.nanargmax(sw.mean_absorbed_power.values))])
print(f"best of the grid: {best:.4g} N·s/m")

# --- 3. The optimum -------------------------------------------------------------------------
# optimize_pto() refines the grid's best by a bounded search, each evaluation a full time-domain
# run, and compares it with the impedance match b_pz = |Z_i| of the linear oscillator.
with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # the runs at the grid points are checked by the flags below
    opt = wavegrity.optimize_pto(case)
print(
    f"optimal damping {opt.optimal_damping:.5g} N·s/m (closed form {opt.closed_form_damping:.5g}),"
    f" mean_absorbed_power {opt.mean_absorbed_power:.2f} W (closed form {opt.closed_form_power:.2f} W),"
    f" mean_electrical_power {opt.mean_electrical_power:.2f} W"
)
assert abs(opt.mean_absorbed_power / opt.closed_form_power - 1) < 1e-2

# --- 4. Can we trust it? --------------------------------------------------------------------
# The optimum absorbs more than Budal's upper bound allows a body of this volume, and the float
# leaves the water: the thesis's strip-theory coefficients overestimate the heave excitation
# (docs/thesis-audit.md). The flags say so; a real design needs BEM coefficients
# (hydro.model = "capytaine") and the body-exact hydrostatics (docs/large-motions.md).
for f in opt.flag_list():
    print(f"  [{f['code']}] {f['message']}")
print(
    f"capture width {opt.bounds.capture_width:.3f} m for a {case['float']['beam']:g}-m float;"
    f" Budal's bound {opt.bounds.budal:.1f} W"
)
assert "above_budal_bound" in {f["code"] for f in opt.flag_list()}
