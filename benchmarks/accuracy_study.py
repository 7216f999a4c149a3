"""Accuracy study of the fixed-step RK4 integrator against solve_ivp at tight tolerance.

For the thesis cases (heave, tensegrity), 120 s from rest, and a spread of tie
stiffnesses for the tensegrity, compares with solve_ivp(DOP853, rtol=1e-10,
atol=1e-12): the mean power of the last full wave period (4-2), every
per-period mean power, and the state at the end of the run; for several steps.
Prints a table (copied into docs/integrators.md with its date).

Run: .venv/bin/python benchmarks/accuracy_study.py
"""

from __future__ import annotations

import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _machine import describe  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def main(steps=(0.005, 0.01, 0.02, 0.05, 0.1), duration=120.0):
    from wavegrity.cases import load_case
    from wavegrity.dynamics import kernel_interface as ki
    from wavegrity.dynamics.integrators import integrate_batch, reference_solution
    from wavegrity.dynamics.model import initial_state, system_parameters
    from wavegrity.dynamics.run import time_grid

    warnings.simplefilter("ignore")
    print(f"machine: {describe()}")
    print(f"date: {time.strftime('%Y-%m-%d')}")
    configs = [("heave", "thesis_heave.toml", {})] + [
        (f"tensegrity k={k:g}", "thesis_tensegrity.toml", {"ties.stiffness": k}) for k in (200.0, 800.0, 2000.0)
    ]
    print(
        f"{'configuration':<22} {'dt (s)':>7} {'last-period power err':>22} {'worst per-period err':>21} {'end-state err':>14}"
    )
    for label, fname, over in configs:
        case = load_case(ROOT / "examples" / fname, {"simulation.duration": duration, **over})
        params = system_parameters(case)
        y0 = initial_state(params)
        T = params.wave.period
        act = list(params.model.active)
        cols = [ki.STATE_POSITION + i for i in act] + [ki.STATE_VELOCITY + i for i in act]
        n_periods = int(np.floor(duration / T + 1e-9))
        t_b = np.arange(n_periods + 1) * T
        ref = reference_solution(
            params.system,
            y0,
            params.vector,
            params.harmonics,
            params.modes,
            n_periods * T,
            t_eval=t_b,
            rtol=1e-10,
            atol=1e-12,
        )
        ref_pp = np.diff(ki.ENERGIES.view(ref.y[-ki.N_ENERGY :].T).wave_work) / T
        for h in steps:
            dt, spp, _ = time_grid(T, h, duration)
            n = n_periods * spp
            out = integrate_batch(
                params.system,
                y0[None],
                params.vector[None],
                params.harmonics[None],
                params.modes[None],
                dt,
                n,
                n,
                spp,
                store=True,
            )
            pp = np.diff(ki.ENERGIES.view(out["boundaries"][0]).wave_work) / T
            rel = np.abs(pp - ref_pp) / np.abs(ref_pp)
            end = np.max(np.abs(out["traj"][0, -1, cols] - ref.y[cols, -1]))
            print(f"{label:<22} {dt:>7.4f} {rel[-1]:>22.2e} {rel.max():>21.2e} {end:>14.2e}")


if __name__ == "__main__":
    main()
