"""Real hydrodynamics in the equations of motion: BEM coefficients, coupled dofs, the Cummins
equation, the frequency domain and the physical limits (independent methods, not self-checks)."""

import json
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from wavegrity.cases import load_case
from wavegrity.cli import main
from wavegrity.dynamics.frequency_domain import complex_conjugate_power, linear_system, optimal_linear_pto, response
from wavegrity.dynamics.hydrodynamics import case_hydro_dataset
from wavegrity.dynamics.integrators import integrate_batch
from wavegrity.dynamics.model import initial_state, system_parameters
from wavegrity.dynamics.run import NotSettledWarning, simulate, time_grid
from wavegrity.harvest.bounds import budal_upper_bound, point_absorber_limit
from wavegrity.hydro.dataset import model_matrices
from wavegrity.hydro.radiation import impulse_response
from wavegrity.waves import RegularWave, wave_power

BEM_HEAVE = "examples/bem_heave.toml"
BEM_TENS = "examples/bem_tensegrity.toml"
REF = json.loads(Path("tests/data/thesis_reference_v0.1.json").read_text())


def quiet(fn, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", NotSettledWarning)
        return fn(*args, **kwargs)


@pytest.mark.parametrize("key", sorted(REF))
def test_thesis_model_through_the_new_path_reproduces_v0_1(key):
    # Values recorded with wavegrity 0.1 (tests/data/make_thesis_reference.py), before the
    # hydrodynamics became a dataset and the kernel was unified.
    name = key.split("{")[0]
    over = json.loads(key[len(name) :])
    # v0.1 integrated with fixed-step RK4: a tolerance loose enough that the step control accepts
    # every full output step is that scheme exactly (1e-9); the default tolerance takes substeps
    # where its error estimate asks for them and stays within 1e-5 of it.
    case = load_case(f"examples/{name}.toml", over).with_overrides(
        {"simulation.duration": 60.0 if "irregular" not in name else 200.0}
    )
    ref = REF[key]
    # The irregular sea: v0.1 normalised JONSWAP by Goda's C(γ) = 1 − 0.287 ln γ, now by quadrature
    # (exact H_m0; wavegrity.waves.spectra): at γ = 3.3 the spectrum's energy differs by 0.26 %,
    # so that case is compared at that level.
    exact = 1e-9 if "irregular" not in name else 5e-3
    ds = quiet(simulate, case.with_overrides({"simulation.tolerance": 1e-2, "simulation.energy_tolerance": 1.0}))
    assert (
        float(ds.tolerance) == 1e-2
        and int(ds.rejected_steps) == 0
        and float(ds.min_step) == pytest.approx(float(ds.attrs["time_step"]), rel=1e-12)
    )
    assert float(ds.mean_excitation_power) == pytest.approx(ref["mean_power"], rel=exact)
    assert float(ds.mean_absorbed_power) == pytest.approx(ref["mean_absorbed_power"], rel=exact, abs=1e-12)
    assert np.allclose(
        ds.position.isel(time=-1).values, ref["position_end"], rtol=exact, atol=1e-12 if exact < 1e-6 else 5e-3
    )
    if exact < 1e-6:
        assert np.allclose(ds.mean_excitation_power_per_period.values, ref["per_period"], rtol=exact)
    ds = quiet(simulate, case)
    assert float(ds.mean_excitation_power) == pytest.approx(ref["mean_power"], rel=max(exact, 1e-5))
    assert float(ds.mean_absorbed_power) == pytest.approx(ref["mean_absorbed_power"], rel=max(exact, 1e-5), abs=1e-9)


def test_thesis_dataset_holds_the_coefficients_the_model_uses():
    case = load_case("examples/thesis_tensegrity.toml", {"coefficients.viscous_damping_heave": None})
    p = system_parameters(case)
    ds = case_hydro_dataset(case, [p.wave.angular_frequency])
    mm = model_matrices(ds, p.wave.angular_frequency)
    c = p.coefficients
    assert mm.added_mass[1, 1] == pytest.approx(c["added_mass_heave"], rel=1e-12)
    assert mm.added_mass[2, 2] == pytest.approx(c["added_inertia_pitch"], rel=1e-12)
    assert mm.damping[1, 1] == pytest.approx(c["radiation_damping_heave"], rel=1e-12)
    assert mm.damping[2, 2] == pytest.approx(c["radiation_damping_pitch"], rel=1e-12)
    assert mm.stiffness[2, 2] == pytest.approx(c["restoring_pitch"], rel=1e-12)
    amp = 0.5 * p.wave.height
    assert abs(mm.excitation[1]) * amp == pytest.approx(c["heave_force_amplitude"], rel=1e-12)
    assert mm.excitation[2] * amp == pytest.approx(1j * c["pitch_moment_amplitude"], rel=1e-12)  # M_θo sin ωt


def test_frequency_domain_heave_equals_the_thesis_steady_state():
    # (2-67) solved by brentq in wavegrity.dynamics.heave_steady_state, against the linear solve.
    from wavegrity.dynamics.heave_steady_state import heave_steady_state
    from wavegrity.hydro import RectangularFloat, float_coefficients

    case = load_case("examples/thesis_heave.toml", {"pto.damping": 1500.0})
    fc = float_coefficients(
        RectangularFloat(2, 1, 0.5, 0.25), RegularWave(0.6, 6.0, 30.0), km=case["float"]["km"], ki=case["float"]["ki"]
    )
    fd = heave_steady_state(fc, 0.6, 30.0, 1.0, pto_damping=1500.0)
    r = response(case)
    assert abs(complex(r.motion.values[0, 0])) == pytest.approx(fd.amplitude, rel=1e-9)


def test_cummins_regular_wave_settles_to_the_rao_and_its_power():
    case = load_case(
        BEM_HEAVE,
        {
            "pto.damping": 800.0,
            "simulation.duration": 180.0,
            "simulation.time_step": 0.02,
            "hydro.memory_tolerance": 0.005,
        },
    )
    p = system_parameters(case)
    assert p.memory and p.modes.shape[0] >= 1
    ds = quiet(simulate, case)
    fd = response(case)
    xi = complex(fd.motion.values[0, 0])
    t = ds.time.values
    last = t >= t[-1] - 6.0 * 5
    z = ds.position.sel(dof="heave").values[last]
    # Amplitude and phase by projection on cos and sin over whole periods.
    w = p.wave.angular_frequency
    tt = t[last]
    a = 2 * np.trapezoid(z * np.cos(w * tt), tt) / (tt[-1] - tt[0])
    b = 2 * np.trapezoid(z * np.sin(w * tt), tt) / (tt[-1] - tt[0])
    td = complex(a, b)  # z = Re(td e^{-iωt}) = a cos ωt + b sin ωt
    assert abs(td) == pytest.approx(abs(xi), rel=0.01)
    assert abs(np.angle(td / xi)) < 0.01 * 2 * math.pi
    assert float(ds.mean_absorbed_power) == pytest.approx(float(fd.mean_absorbed_power[0]), rel=0.01)


def test_cummins_free_decay_matches_direct_convolution_of_the_impulse_response():
    # Kernel with fitted modes vs an independent scheme: velocity Verlet with the convolution
    # integral of K(t) (from B(ω) by impulse_response) summed directly over the history.
    case = load_case(BEM_HEAVE, {"coefficients.heave_force_amplitude": 0.0, "hydro.memory_tolerance": 0.01})
    p = system_parameters(case)
    n = p.kernel
    y0 = initial_state(p)
    y0[1] = 0.1
    dt, spp, steps = time_grid(6.0, 0.005, 20.0)
    out = integrate_batch("heave", y0[None], p.vector[None], p.harmonics[None], p.modes[None], dt, steps, 1, spp)
    z_kernel = out["traj"][0, :, 1]
    ds = case_hydro_dataset(case)
    t = np.arange(steps + 1) * dt
    k = impulse_response(ds.omega.values, ds.radiation_damping.values[:, 1, 1], t)
    k = k.reshape(t.size, -1)[:, 0]
    m, c, bv = n.mass[1, 1], n.stiffness[1, 1], n.damping[1, 1]
    z = np.zeros(t.size)
    v = np.zeros(t.size)
    z[0] = 0.1
    acc = -c * z[0] / m
    for i in range(steps):
        vh = v[i] + 0.5 * dt * acc
        z[i + 1] = z[i] + dt * vh
        # μ_{i+1} = dt Σ' K(t_{i+1} − τ) v(τ): the history part plus ½ dt K(0) v_{i+1}
        hist = dt * (np.dot(k[i + 1 : 0 : -1], v[: i + 1]) - 0.5 * k[i + 1] * v[0])
        # m a = −c z − hist − (½ dt K0 + bv) v_{i+1}, v_{i+1} = vh + ½ dt a
        g = 0.5 * dt * k[0] + bv
        acc = (-c * z[i + 1] - hist - g * vh) / (m + 0.5 * dt * g)
        v[i + 1] = vh + 0.5 * dt * acc
    assert np.max(np.abs(z_kernel - z)) < 0.02 * 0.1
    assert np.max(np.abs(z_kernel)) == pytest.approx(0.1, rel=1e-12)


def test_cummins_energy_balance():
    for path, over in ((BEM_HEAVE, {"pto.damping": 600.0}), (BEM_TENS, {"pto.damping": 400.0})):
        ds = quiet(simulate, load_case(path, {**over, "simulation.duration": 60.0, "simulation.time_step": 0.02}))
        scale = float(np.nanmax(np.abs(ds.work.values)))
        assert float(ds.radiated[-1]) > 0  # the memory radiates energy away
        assert float(np.nanmax(np.abs(ds.energy_balance_error.values))) <= 1e-6 * scale


def test_bem_tensegrity_is_coupled_and_forced_in_surge():
    case = load_case(BEM_TENS, {"simulation.duration": 60.0})
    p = system_parameters(case)
    mm = p.matrices
    assert abs(mm.excitation[0]) > 0.02 * abs(mm.excitation[1])  # surge excitation exists
    assert abs(mm.added_mass[0, 2]) > 0 and mm.added_mass[0, 2] == pytest.approx(
        mm.added_mass[2, 0], rel=0.1
    )  # symmetric to the BEM's discretisation
    inv = p.kernel.inverse_mass
    assert abs(inv[0, 2]) > 0  # surge-pitch coupling in the inverse mass matrix
    ds = quiet(simulate, case)
    assert np.all(np.isfinite(ds.position.values))
    surge = ds.position.sel(dof="surge").values
    assert np.ptp(surge) > 0.01


def test_tensegrity_bem_time_domain_near_its_linearisation():
    case = load_case(BEM_TENS, {"pto.damping": 2000.0, "simulation.duration": 240.0})
    ds = quiet(simulate, case)
    fd = response(case)
    assert float(ds.mean_absorbed_power) == pytest.approx(float(fd.mean_absorbed_power[0]), rel=0.05)


@pytest.mark.parametrize("period", [4.0, 6.0, 8.0])
def test_optimal_powers_on_bem_respect_the_physical_limits(period):
    case = load_case(BEM_HEAVE, {"wave.period": period})
    w = RegularWave(0.6, period, 30.0)
    j = float(wave_power(0.6, period, 30.0))
    budal = budal_upper_bound(0.6, period, 2.0 * 1.0 * 0.5)
    opt = optimal_linear_pto(case)
    assert 0 < opt.mean_absorbed_power <= budal
    assert opt.mean_absorbed_power <= point_absorber_limit(j, w.wavelength, "heave")
    assert opt.mean_absorbed_power <= opt.complex_conjugate_power * (1 + 1e-9)
    # The same optimum from the thesis's formulas breaks Budal's bound at 6 s (docs/thesis-audit.md).
    if period == 6.0:
        thesis = optimal_linear_pto(load_case("examples/thesis_heave.toml"))
        assert thesis.mean_absorbed_power > budal > opt.mean_absorbed_power


def test_complex_conjugate_optimum_tends_to_the_point_absorber_limit():
    # A 2 m body in a 156 m wave: in heave alone, |X|²/(8B) → J λ / 2π (Haskind, small body).
    case = load_case(
        BEM_HEAVE,
        {"wave.period": 10.0, "coefficients.viscous_damping_heave": 0.0, "coefficients.viscous_damping_surge": 0.0},
    )
    ls = linear_system(case)
    pcc = float(complex_conjugate_power(ls)[0])
    w = RegularWave(0.6, 10.0, 30.0)
    limit = point_absorber_limit(float(wave_power(0.6, 10.0, 30.0)), w.wavelength, "heave")
    assert pcc == pytest.approx(limit, rel=0.03)


def test_hydro_command_json(capsys):
    assert main(["hydro", BEM_HEAVE, "--periods", "3,4,5,6,8,10", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["model"] == "capytaine" and data["period"] == [3.0, 4.0, 5.0, 6.0, 8.0, 10.0]
    for key in (
        "added_mass_surge",
        "added_mass_heave",
        "added_inertia_pitch",
        "added_mass_surge_pitch",
        "radiation_damping_surge",
        "radiation_damping_heave",
        "radiation_damping_pitch",
        "excitation_surge",
        "excitation_heave",
        "excitation_pitch",
    ):
        assert len(data[key]) == 6 and all(np.isfinite(data[key]))
    assert main(["hydro", "examples/thesis_heave.toml", "--periods", "3,4,5,6,8,10", "--json"]) == 0
    thesis = json.loads(capsys.readouterr().out)
    ratio = np.array(thesis["excitation_heave"]) / np.array(data["excitation_heave"])
    assert np.all((ratio > 1.8) & (ratio < 3.2))  # (2-63) doubles the Froude-Krylov force
    assert data["excitation_surge"][3] > 0 and thesis["excitation_surge"][3] == 0


def test_hydro_out_and_file_model_round_trip(tmp_path, capsys):
    out = tmp_path / "float.nc"
    assert main(["hydro", BEM_HEAVE, "--out", str(out)]) == 0
    capsys.readouterr()
    case = tmp_path / "from_file.toml"
    text = Path(BEM_HEAVE).read_text().replace('model = "capytaine"', f'model = "file"\nfile = "{out}"')
    case.write_text(text)
    assert main(["hydro", BEM_HEAVE, "--json"]) == 0
    direct = json.loads(capsys.readouterr().out)
    assert main(["hydro", str(case), "--json"]) == 0
    read = json.loads(capsys.readouterr().out)
    assert read["model"] == "capytaine"  # the producer is kept in the file
    for key in (
        "added_mass_heave",
        "radiation_damping_heave",
        "excitation_heave",
        "excitation_phase_pitch",
        "added_mass_surge_pitch",
    ):
        assert np.allclose(read[key], direct[key], rtol=1e-12, atol=0)
    # Off the file's grid the file model interpolates (PCHIP); the BEM model solves at the wave's ω.
    a = optimal_linear_pto(load_case(BEM_HEAVE))
    b = optimal_linear_pto(load_case(case))
    assert b.mean_absorbed_power == pytest.approx(a.mean_absorbed_power, rel=2e-3)


def test_bad_hydro_inputs(tmp_path, capsys):
    assert main(["simulate", "examples/thesis_heave.toml", "--set", "hydro.memory=cummins"]) == 2
    assert "hydro.memory" in capsys.readouterr().err
    assert main(["simulate", "examples/thesis_heave.toml", "--set", "hydro.model=file"]) == 2
    assert "hydro.file" in capsys.readouterr().err
    bad = tmp_path / "bad.nc"
    bad.write_text("not a netcdf file")
    assert (
        main(
            [
                "simulate",
                "examples/thesis_heave.toml",
                "--set",
                "hydro.model=file",
                "--set",
                f"hydro.file={json.dumps(str(bad))}",
            ]
        )
        == 2
    )
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "bad.nc" in err
