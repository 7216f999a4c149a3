"""Tutorial 1: the thesis case end to end, from the case file to the power and its flags.

Run it from anywhere (it uses the examples bundled with the package)::

    python docs/tutorials/thesis_case.py            # 120-s runs, as the thesis's steady state
    WAVEGRITY_TUTORIAL_QUICK=1 python docs/tutorials/thesis_case.py   # 30-s runs (the test suite)

It writes its files into ``tutorial-thesis/`` in the current folder (or the folder given as
the first argument). Every number is SI: m, s, kg, N, W.
"""

import os
import sys
from pathlib import Path

import wavegrity

QUICK = os.environ.get("WAVEGRITY_TUTORIAL_QUICK") == "1"
DURATION = 30.0 if QUICK else 120.0
OUT = Path(sys.argv[1] if len(sys.argv) > 1 else "tutorial-thesis")
OUT.mkdir(parents=True, exist_ok=True)
print(f"wavegrity {wavegrity.__version__}, runs of {DURATION:g} s")

# --- 1. The case -------------------------------------------------------------------------
# A case is a TOML file validated key by key (docs/case-keys.md lists every key). The thesis's
# tensegrity harvester ships with the package: a 2 m x 1 m x 0.5 m float on the X-frame, in a
# regular wave H = 0.6 m, T = 6 s, h = 30 m (thesis §4.4). Overrides use "section.key".
case = wavegrity.load_case("thesis_tensegrity", {"simulation.duration": DURATION})
print("system:", case.system, "| wave:", case["wave"]["height"], "m,", case["wave"]["period"], "s")

# --- 2. One run --------------------------------------------------------------------------
# simulate() integrates the equations of motion (3-55) and returns an xarray Dataset: time
# series (position, velocity, wave_force, power, tie tensions, generator strokes, ...) and the
# mean powers over the last full wave period, named as everywhere in wavegrity:
#   mean_excitation_power  the wave forces' power (4-2)
#   mean_dissipated_power  radiation and viscous damping
#   mean_absorbed_power    the PTO (zero here: the thesis's tensegrity has no damper)
#   mean_electrical_power  pto.efficiency x absorbed
import warnings  # noqa: E402  (the thesis case never settles: docs/tensegrity-settling.md)

with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    run = wavegrity.simulate(case)
for w in caught:
    print("warning:", w.message)
for name in ("mean_excitation_power", "mean_dissipated_power", "mean_absorbed_power", "mean_electrical_power"):
    print(f"  {name:<24} {float(run[name]):10.2f} {run[name].attrs['units']}")
print(f"  incident wave power      {float(run.wave_power):10.2f} W/m")

# In steady state the wave forces' power is what radiation and viscous damping dissipate plus
# what the PTO absorbs; the energy integrals close to round-off at every time step.
balance = float(run.mean_excitation_power - run.mean_dissipated_power - run.mean_absorbed_power)
print(f"  excitation - dissipated - absorbed = {balance:.3g} W over the last period")
assert float(abs(run.energy_balance_error).max()) < 1e-3 * float(run.work[-1])

# --- 3. The flags ------------------------------------------------------------------------
# Every power comes with validity flags (codes in docs/conventions.md): here the float leaves
# the water and goes under in each wave (outside linear theory), and the run has not settled.
print("flags:", run.attrs["flag_codes"] or "none")
for message in filter(None, run.attrs["flag_messages"].split(" | ")):
    print("  -", message)
assert "leaves_water_and_submerged" in run.attrs["flag_codes"].split()

# --- 4. The heaving float in the same sea ------------------------------------------------
# The thesis compares the tensegrity with the float heaving alone (§4.3, Table 4-1).
heave = wavegrity.simulate("thesis_heave", duration=DURATION)
print(
    f"heaving float: mean_excitation_power {float(heave.mean_excitation_power):.2f} W, settled {'yes' if bool(heave.settled) else 'no'}"
)

# --- 5. Files and figures ----------------------------------------------------------------
# The Dataset writes to NetCDF as the CLI's --out does; `wavegrity plot run.nc` draws the
# thesis's Figures 4-5 to 4-8 from it.
from wavegrity.io import write_netcdf  # noqa: E402
from wavegrity.plots import save_figure  # noqa: E402
from wavegrity.plots.dynamics import run_figures  # noqa: E402

write_netcdf(run, OUT / "run.nc")
written = []
for name, fig in run_figures(run, 12.0).items():
    written += save_figure(fig, OUT, name)
print(f"wrote {OUT / 'run.nc'} and {len(written)} figure files")
