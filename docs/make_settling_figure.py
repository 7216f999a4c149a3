"""Regenerate docs/figures/tensegrity_settling.png and print the numbers quoted in docs/tensegrity-settling.md.

Run: .venv/bin/python docs/make_settling_figure.py
"""

import warnings
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from wavegrity.cases import load_case
from wavegrity.dynamics import kernel_interface as ki
from wavegrity.dynamics.equations import gravity_vector
from wavegrity.dynamics.model import system_parameters
from wavegrity.dynamics.run import simulate

warnings.simplefilter("ignore")
root = Path(__file__).resolve().parent.parent
case = load_case(root / "examples" / "thesis_tensegrity.toml", {"simulation.duration": 600.0})
params = system_parameters(case)
n = params.kernel
q0 = np.array([0.5 * n.base_length, n.rest_pose[1], 0.0])
h = 1e-6
k_surge = (
    gravity_vector(ki.SYSTEM_TENSEGRITY, q0 + [h, 0, 0], params.vector)[0]
    - gravity_vector(ki.SYSTEM_TENSEGRITY, q0 - [h, 0, 0], params.vector)[0]
) / (2 * h)
m_surge = n.mass[0, 0]
w_surge = np.sqrt(k_surge / m_surge)
zeta = n.damping[0, 0] / (2 * np.sqrt(k_surge * m_surge))
print(
    f"surge stiffness at rest {k_surge:.1f} N/m, mass {m_surge:.1f} kg, natural period {2 * np.pi / w_surge:.2f} s "
    f"(wave period {params.wave.period:g} s, ratio {2 * np.pi / w_surge / params.wave.period:.3f}), damping ratio {zeta:.4f}"
)
ds = simulate(case)
x = ds.position.sel(dof="surge").values - q0[0]
t = ds.time.values
ex = ds.excursion_per_period.sel(dof="surge").values
periods = (ds.period_index.values + 1) * params.wave.period
growth = np.polyfit(periods[10:60], np.log(ex[10:60]), 1)[0]
print(
    f"surge excursion per period: {ex[1]:.4f} m at {periods[1]:.0f} s, {ex[19]:.4f} m at {periods[19]:.0f} s, {ex[-1]:.3f} m at {periods[-1]:.0f} s; "
    f"growth rate {growth:.4f} 1/s (e-folding {1 / growth:.0f} s)"
)
pp = ds.mean_excitation_power_per_period.values
print(f"per-period mean power: {pp[1]:.1f} W (6-12 s), {pp[19]:.1f} W (114-120 s), {pp[-1]:.1f} W (594-600 s)")
spec = np.abs(np.fft.rfft(x[(t > 300)] - x[(t > 300)].mean()))
freqs = np.fft.rfftfreq(int((t > 300).sum()), d=t[1] - t[0])
print(f"dominant surge frequency after 300 s: {freqs[spec.argmax()]:.4f} Hz (wave {1 / params.wave.period:.4f} Hz)")

fig = Figure(figsize=(11, 7))
a, b, c = fig.subplots(3, 1)
a.plot(t, x)
a.set(ylabel="xm − L0/2 (m)", title="Thesis tensegrity case (§4.4), 600 s from rest")
b.semilogy(periods, ex, "o-", ms=2)
b.set(ylabel="surge p-p (m)")
c.plot(periods, pp, "o-", ms=2)
c.set(xlabel="time (s)", ylabel="power per period (W)")
for ax in (a, b, c):
    ax.grid(True, lw=0.3)
out = root / "docs" / "figures"
out.mkdir(exist_ok=True)
fig.savefig(out / "tensegrity_settling.png", dpi=120, bbox_inches="tight")
print(f"wrote {out / 'tensegrity_settling.png'}")
