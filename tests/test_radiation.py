"""Radiation memory (wavegrity.hydro.radiation): impulse response, Kramers–Kronig, modal fit.

Independent references: a kernel built from known modes (so B(ω), A(ω) − A∞
and K(t) are closed-form), numerical Fourier integrals, an RK4 integration of
the mode states against a direct convolution, and a Capytaine BEM run whose
A(ω) is solved directly (not derived from B).
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from wavegrity.errors import InputError
from wavegrity.hydro import radiation as rad

# ---------------------------------------------------------------- analytic case


def _designed_modes(l1: complex, l2: complex, k0: float, im_r1: float):
    """Residues of K = Re(r1 e^{l1 t}) + Re(r2 e^{l2 t}) with K(0) = k0, K'(0) = 0 (B ~ ω⁻⁴)
    and ∫K dt = 0 (B(0) = 0), Im r1 given."""
    cs = [(1, 1), (l1, l2), (-1 / l1, -1 / l2)]  # Re(r·c) rows
    m = np.zeros((3, 3))
    rhs = np.array([k0, 0.0, 0.0])
    for k, (c1, c2) in enumerate(cs):
        c1, c2 = complex(c1), complex(c2)
        m[k] = [c1.real, c2.real, -c2.imag]
        rhs[k] += im_r1 * c1.imag
    x = np.linalg.solve(m, rhs)
    return np.array([l1, l2]), np.array([x[0] + 1j * im_r1, x[1] + 1j * x[2]])


def _z_exact(lam, r, w):
    s = 1j * np.asarray(w)[:, None]
    return (0.5 * (r / (s - lam) + np.conj(r) / (s - np.conj(lam)))).sum(axis=1)


def _k_exact(lam, r, t):
    return np.real(r[None] * np.exp(lam[None] * np.asarray(t)[:, None])).sum(axis=1)


# Two dofs, coupled; each kernel two damped oscillations (4 real states).
PAIRS = {
    (0, 0): _designed_modes(-0.6 + 2.0j, -1.3 + 4.5j, 2000.0, 0.38 * 2000.0),
    (1, 1): _designed_modes(-0.9 + 3.0j, -2.0 + 6.0j, 800.0, 0.45 * 800.0),
    (0, 1): _designed_modes(-0.8 + 2.5j, -1.5 + 5.0j, 150.0, 0.47 * 150.0),
}
PAIRS[(1, 0)] = PAIRS[(0, 1)]
A_INF = np.array([[900.0, 40.0], [40.0, 300.0]])


def _analytic(w, t=None):
    n = 2
    z = np.zeros((w.size, n, n), complex)
    k = None if t is None else np.zeros((t.size, n, n))
    for (i, j), (lam, r) in PAIRS.items():
        z[:, i, j] = _z_exact(lam, r, w)
        if t is not None:
            k[:, i, j] = _k_exact(lam, r, t)
    b = z.real
    with np.errstate(divide="ignore", invalid="ignore"):
        a = A_INF[None] + z.imag / w[:, None, None]
    return b, a, k


W_AN = np.linspace(0.05, 20.0, 200)  # Δω = 0.1 rad/s, B(20) ≈ 5e-5 of its peak
T_AN = np.arange(0.0, 15.0, 0.02)


def test_analytic_case_is_physical():
    """The designed kernels are a passive radiation: B_ii ≥ 0, B(0) = 0."""
    w = np.linspace(0.0, 100.0, 20001)
    b, _, _ = _analytic(w)
    for i in range(2):
        assert b[:, i, i].min() >= -1e-9 * b[:, i, i].max()
        assert abs(b[0, i, i]) < 1e-9 * b[:, i, i].max()
    # positive semi-definite, so the coupling is admissible
    assert np.linalg.eigvalsh(b).min() >= -1e-9 * b.max()


def test_impulse_response_recovers_analytic_kernel():
    b, _, k_true = _analytic(W_AN, T_AN)
    k = rad.impulse_response(W_AN, b, T_AN)
    assert k.shape == (T_AN.size, 2, 2)
    for i, j in PAIRS:
        err = np.max(np.abs(k[:, i, j] - k_true[:, i, j])) / np.max(np.abs(k_true[:, i, j]))
        assert err < 0.01, (i, j, err)
    # one-dof shape in, (n_t, 1, 1) out
    k1 = rad.impulse_response(W_AN, b[:, 0, 0], T_AN)
    assert k1.shape == (T_AN.size, 1, 1)
    np.testing.assert_allclose(k1[:, 0, 0], k[:, 0, 0])


def test_impulse_response_no_aliasing_on_a_coarse_grid():
    """Δω = 0.4 rad/s: the plain trapezoid sum Σ B cos(ωt) Δω repeats with period
    2π/Δω ≈ 15.7 s; the exact integration of the linear B does not."""
    w = np.arange(0.2, 12.01, 0.4)
    b, _, _ = _analytic(w)
    t = np.array([2 * np.pi / 0.4])
    k = rad.impulse_response(w, b[:, 0, 0], t)[0, 0, 0]
    k0 = rad.impulse_response(w, b[:, 0, 0], [0.0])[0, 0, 0]
    k_true = _k_exact(*PAIRS[(0, 0)], t)[0]
    assert abs(k - k_true) < 0.01 * k0
    naive = (2 / np.pi) * np.trapezoid(b[:, 0, 0] * np.cos(w * t[0]), w)
    assert abs(naive - k_true) > 0.3 * k0  # the aliased sum is far off: the test can tell


def test_truncation_rules_closed_form():
    """B = 1 given on [1, 2] rad/s: linear from 0 at ω = 0 to the first point, 0 above the last, so
    K(t) = (2/π)[sin 2t / t + (cos t − 1)/t²] (K(0) = 3/π); the same when (0, 0) is given."""
    t = np.array([0.0, 0.3, 1.0, 4.0, 25.0])
    with np.errstate(divide="ignore", invalid="ignore"):
        ref = (2 / np.pi) * (np.sin(2 * t) / t + (np.cos(t) - 1) / t**2)
    ref[0] = 3 / np.pi
    k = rad.impulse_response([1.0, 2.0], [1.0, 1.0], t)[:, 0, 0]
    np.testing.assert_allclose(k, ref, rtol=1e-12, atol=1e-14)
    k0 = rad.impulse_response([0.0, 1.0, 2.0], [0.0, 1.0, 1.0], t)[:, 0, 0]
    np.testing.assert_allclose(k0, ref, rtol=1e-12, atol=1e-14)
    # the taper takes B smoothly to 0 at ω_max: the 1/t ringing of the jump is gone
    w = np.linspace(0.01, 2.0, 200)
    b = 1 - np.cos(np.pi * w / 2)  # smooth, B(0) = B'(0) = 0, B(ω_max) = 2
    late = np.linspace(40, 60, 201)
    k_jump = rad.impulse_response(w, b, late)[:, 0, 0]
    k_tap = rad.impulse_response(w, b, late, taper=0.3)[:, 0, 0]
    assert np.max(np.abs(k_tap)) < 0.05 * np.max(np.abs(k_jump))


def test_kramers_kronig_recovers_analytic_added_mass():
    b, a, _ = _analytic(W_AN)
    t = rad.default_time_grid(W_AN, b)
    k = rad.impulse_response(W_AN, b, t)
    a_kk = rad.added_mass_from_impulse(k, t, W_AN, A_INF)
    assert a_kk.shape == (W_AN.size, 2, 2)
    for i, j in PAIRS:
        ref = a[:, i, j] - A_INF[i, j]
        err = np.max(np.abs(a_kk[:, i, j] - a[:, i, j])) / np.max(np.abs(ref))
        assert err < 0.03, (i, j, err)
    est = rad.infinite_frequency_added_mass(W_AN, a, b, t)
    np.testing.assert_allclose(est.value, A_INF, rtol=0, atol=0.02 * np.max(np.abs(a - A_INF)))
    assert np.all(est.relative_spread < 0.01)


def test_fit_recovers_analytic_poles_kernel_and_impedance():
    b, a, _ = _analytic(W_AN)
    modes = rad.fit_radiation_modes(W_AN, b, a, A_INF, tol=0.005)
    assert modes.n_dof == 2
    assert np.all(modes.poles.real < 0)
    assert np.all(modes.fit_error < 0.005)
    assert np.all(modes.impedance_error < 0.02), modes.impedance_error
    for (i, j), (lam, r) in PAIRS.items():
        sel = (modes.influenced == i) & (modes.radiating == j)
        got = modes.poles[sel]
        for ll in lam:  # every true pole has a fitted one nearby
            assert np.min(np.abs(got - ll)) < 0.02 * abs(ll), (i, j, ll, got)
    t = np.linspace(0, 12, 601)
    _, _, k_true = _analytic(W_AN, t)
    k_fit = modes.kernel(t)
    for i, j in PAIRS:
        assert np.linalg.norm(k_fit[:, i, j] - k_true[:, i, j]) / np.linalg.norm(k_true[:, i, j]) < 0.01
    z_true = b + 1j * W_AN[:, None, None] * (a - A_INF)
    z_fit = modes.impedance(W_AN)
    for i, j in PAIRS:
        assert np.linalg.norm(z_fit[:, i, j] - z_true[:, i, j]) / np.linalg.norm(z_true[:, i, j]) < 0.02
    assert modes.passivity_margin(W_AN) > -1e-3


def test_impedance_is_the_fourier_transform_of_the_kernel():
    """RadiationModes.impedance against a numerical ∫₀^∞ K e^{−iωt} dt of RadiationModes.kernel."""
    lam = np.array([-0.7 + 2.2j, -1.5 + 0.0j, -0.4 + 5.0j])
    r = np.array([3.0 - 1.0j, -2.0 + 0.0j, 0.5 + 0.8j])
    m = rad.RadiationModes(
        poles=lam,
        residues=r,
        influenced=np.array([0, 1, 1]),
        radiating=np.array([1, 1, 1]),
        n_dof=2,
        fit_error=np.zeros((2, 2)),
        impedance_error=np.zeros((2, 2)),
        order=np.zeros((2, 2), int),
        omega=np.zeros(0),
        t=np.zeros(0),
    )
    t = np.linspace(0, 40, 400001)
    k = m.kernel(t)
    assert np.all(k[:, 0, 0] == 0) and np.all(k[:, 1, 0] == 0)
    w = np.array([0.3, 1.0, 2.2, 5.0, 9.0])
    z = m.impedance(w)
    for q, ww in enumerate(w):
        for i, j in [(0, 1), (1, 1)]:
            ref = np.trapezoid(k[:, i, j] * np.exp(-1j * ww * t), t)
            assert abs(z[q, i, j] - ref) < 1e-5 * (1 + abs(ref))
    arr = m.as_arrays()
    assert arr.shape == (3, 6) and arr.dtype == float
    np.testing.assert_array_equal(arr[:, 0] + 1j * arr[:, 1], lam)
    np.testing.assert_array_equal(arr[:, 2] + 1j * arr[:, 3], r)
    np.testing.assert_array_equal(arr[:, 4:], [[0, 1], [1, 1], [1, 1]])


def _rk4_memory(modes, t, v_of_t):
    """μ(t) from the mode states ż_k = λ_k z_k + v_{j_k}(t), μ_i = Σ Re(r_k z_k), RK4 at the grid step."""
    lam, r = modes.poles, modes.residues
    j = modes.radiating
    z = np.zeros(lam.size, complex)
    mu = np.zeros((t.size, modes.n_dof))
    dt = t[1] - t[0]

    def f(tt, zz):
        return lam * zz + v_of_t(tt)[j]

    for q in range(1, t.size):
        t0 = t[q - 1]
        k1 = f(t0, z)
        k2 = f(t0 + dt / 2, z + dt / 2 * k1)
        k3 = f(t0 + dt / 2, z + dt / 2 * k2)
        k4 = f(t0 + dt, z + dt * k3)
        z = z + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        np.add.at(mu[q], modes.influenced, np.real(r * z))
    return mu


def test_mode_states_reproduce_the_convolution():
    b, a, _ = _analytic(W_AN)
    modes = rad.fit_radiation_modes(W_AN, b, a, A_INF)
    t = np.arange(0.0, 20.0, 0.01)

    def v_of_t(tt):
        ramp = 0.5 * (1 - np.cos(np.pi * min(tt, 2.0) / 2.0))
        return ramp * np.array([np.sin(1.3 * tt) + 0.5 * np.sin(3.1 * tt + 0.4), 0.7 * np.cos(2.2 * tt)])

    v = np.array([v_of_t(tt) for tt in t])
    _, _, k_true = _analytic(W_AN, t)
    mu_ref = rad.convolution_reference(k_true, t, v)  # the exact kernel, not the fit
    mu = _rk4_memory(modes, t, v_of_t)
    for i in range(2):
        err = np.max(np.abs(mu[:, i] - mu_ref[:, i])) / np.max(np.abs(mu_ref[:, i]))
        assert err < 0.01, (i, err)


def test_unstable_discrete_poles_are_reflected_and_nyquist_ones_dropped():
    dt = 0.1
    z = np.array([1.05 * np.exp(0.3j), 1.05 * np.exp(-0.3j), -0.5, 0.9, 1.2])
    lam = rad._modes_from_z(z, dt)
    assert lam.size == 3  # the conjugate and the negative real z are not modes
    assert np.all(lam.real < 0)
    np.testing.assert_allclose(lam, [-np.log(1.05) / dt + 3.0j, np.log(0.9) / dt, -np.log(1.2) / dt])


def test_convolution_reference_closed_form():
    """K = e^{−t}, v = 1: μ = 1 − e^{−t}."""
    t = np.linspace(0, 5, 501)
    mu = rad.convolution_reference(np.exp(-t), t, np.ones_like(t))
    np.testing.assert_allclose(mu[:, 0], 1 - np.exp(-t), atol=2e-5)


def test_unfitted_pairs_and_pairs_argument():
    w = W_AN
    b, _, _ = _analytic(w)
    b[:, 0, 1] = b[:, 1, 0] = 0.0
    modes = rad.fit_radiation_modes(w, b)
    assert modes.order[0, 1] == 0 and modes.order[1, 0] == 0
    assert not np.any((modes.influenced == 0) & (modes.radiating == 1))
    assert modes.fit_error[0, 1] == 0.0
    only = rad.fit_radiation_modes(w, b, pairs=[(1, 1)])
    assert set(zip(only.influenced, only.radiating)) == {(1, 1)}
    assert only.fit_error[0, 0] == pytest.approx(1.0)  # ‖K_00‖ / √(‖K_00‖‖K_00‖): all of it neglected


def test_default_time_grid_rule():
    b, _, _ = _analytic(W_AN)
    t = rad.default_time_grid(W_AN, b)
    assert t[0] == 0 and np.allclose(np.diff(t), np.pi / (4 * W_AN[-1]))
    # slowest mode e^{−0.6 t}: K below 1e-3 of its peak after ≈ 10 s, well inside π/Δω = 31 s
    assert 8.0 < t[-1] < 16.0


# ---------------------------------------------------------------- bad input


def test_bad_input_names_the_parameter():
    b, a, _ = _analytic(W_AN)
    t = np.linspace(0, 10, 201)
    with pytest.raises(InputError, match="omega"):
        rad.impulse_response(W_AN[::-1], b, t)
    w2 = W_AN.copy()
    w2[[10, 11]] = w2[[11, 10]]
    with pytest.raises(InputError, match="omega.*increasing"):
        rad.fit_radiation_modes(w2, b)
    bneg = b.copy()
    bneg[50, 1, 1] = -0.05 * b[:, 1, 1].max()
    with pytest.raises(InputError, match=r"damping\[:, 1, 1\]"):
        rad.impulse_response(W_AN, bneg, t)
    with pytest.raises(InputError, match=r"damping\[:, 1, 1\]"):
        rad.fit_radiation_modes(W_AN, bneg)
    bnoise = b.copy()
    bnoise[-1, 1, 1] = -1e-6 * b[:, 1, 1].max()  # noise is accepted
    rad.impulse_response(W_AN, bnoise, t)
    with pytest.raises(InputError, match="damping"):
        rad.impulse_response(W_AN, b[:-1], t)
    with pytest.raises(InputError, match="damping"):
        rad.impulse_response(W_AN, b[:, :, :1], t)
    with pytest.raises(InputError, match="added_mass"):
        rad.fit_radiation_modes(W_AN, b, added_mass=a[:, :1, :1])
    with pytest.raises(InputError, match="added_mass_inf"):
        rad.fit_radiation_modes(W_AN, b, added_mass=a, added_mass_inf=np.eye(3))
    k = rad.impulse_response(W_AN, b, t)
    with pytest.raises(InputError, match="K"):
        rad.added_mass_from_impulse(k[:-1], t, W_AN, A_INF)
    with pytest.raises(InputError, match="added_mass_inf"):
        rad.added_mass_from_impulse(k, t, W_AN, A_INF[:1])
    with pytest.raises(InputError, match="t must"):
        rad.impulse_response(W_AN, b, t[::-1])
    with pytest.raises(InputError, match="v must"):
        rad.convolution_reference(k, t, np.zeros(t.size))
    with pytest.raises(InputError, match="pairs"):
        rad.fit_radiation_modes(W_AN, b, pairs=[(0, 2)])
    with pytest.raises(InputError, match="tol"):
        rad.fit_radiation_modes(W_AN, b, tol=0)


# ---------------------------------------------------------------- Capytaine box

DOFS = ["Surge", "Heave", "Pitch"]


@pytest.fixture(scope="module")
def box():
    """2 m × 1 m box, draft 0.25 m, 30 m depth, 224 hull + lid panels; 25 frequencies 0.2–10 rad/s
    and ω = ∞; surge, heave, pitch about the waterplane centre."""
    cpt = pytest.importorskip("capytaine")
    xr = pytest.importorskip("xarray")
    t0 = time.perf_counter()
    mesh = cpt.mesh_parallelepiped(
        size=(2.0, 1.0, 0.25), center=(0, 0, -0.125), resolution=(16, 8, 2), missing_sides={"top"}
    )
    body = cpt.FloatingBody(
        mesh=mesh,
        lid_mesh=mesh.generate_lid(z=0.0),
        dofs=cpt.rigid_body_dofs(only=DOFS, rotation_center=(0, 0, 0)),
        center_of_mass=(0, 0, 0),
    )
    omega = np.concatenate([np.linspace(0.2, 10.0, 25), [np.inf]])
    test = xr.Dataset(coords={"omega": omega, "radiating_dof": DOFS, "water_depth": [30.0], "rho": [1025.0]})
    ds = cpt.BEMSolver().fill_dataset(test, body, progress_bar=False)
    dims = ("omega", "influenced_dof", "radiating_dof")
    order = {"influenced_dof": DOFS, "radiating_dof": DOFS}
    a = ds.added_mass.transpose(*dims).sel(order).values
    b = ds.radiation_damping.transpose(*dims).sel(order).values
    print(f"capytaine: {time.perf_counter() - t0:.1f} s")
    return {"omega": omega[:-1], "A": a[:-1], "B": b[:-1], "A_inf": a[-1]}


def test_capytaine_kramers_kronig(box):
    w, a, b, a_inf = box["omega"], box["A"], box["B"], box["A_inf"]
    t = rad.default_time_grid(w, b)
    k = rad.impulse_response(w, b, t)
    a_kk = rad.added_mass_from_impulse(k, t, w, a_inf)  # Capytaine's own A∞ (ω = ∞ solve)
    mid = (w >= 0.5) & (w <= 8.0)
    for i in (1, 2):  # heave, pitch: B(ω_max) ≤ 0.09 of the peak
        rel = np.abs(a_kk[mid, i, i] - a[mid, i, i]) / np.abs(a[mid, i, i])
        assert rel.max() < 0.03, (DOFS[i], rel.max())
    # surge: B(10 rad/s) is half its peak, the truncation costs ≈ 5 % of A at low ω and more above
    rel0 = np.abs(a_kk[mid, 0, 0] - a[mid, 0, 0]) / np.abs(a[mid, 0, 0])
    assert rel0.max() > 0.03
    est = rad.infinite_frequency_added_mass(w, a, b, t)
    for i in (1, 2):
        assert est.value[i, i] == pytest.approx(a_inf[i, i], rel=0.01)
        assert est.relative_spread[i, i] < 0.01


def test_capytaine_fit(box):
    w, a, b, a_inf = box["omega"], box["A"], box["B"], box["A_inf"]
    t0 = time.perf_counter()
    modes = rad.fit_radiation_modes(w, b, a, a_inf)
    elapsed = time.perf_counter() - t0
    assert elapsed < 2.0
    assert np.all(modes.poles.real < 0)
    assert modes.fit_error[1, 1] < 0.02  # heave
    assert np.all(modes.fit_error[modes.order > 0] < 0.02)
    # symmetric body: surge–heave and heave–pitch kernels vanish and are not fitted
    for i, j in [(0, 1), (1, 0), (1, 2), (2, 1)]:
        assert modes.order[i, j] == 0 and modes.fit_error[i, j] < 1e-6
    assert modes.impedance_error[1, 1] < 0.1 and modes.impedance_error[2, 2] < 0.1
    print(
        "orders",
        modes.order.tolist(),
        "fit",
        modes.fit_error.round(4).tolist(),
        "impedance",
        modes.impedance_error.round(4).tolist(),
        f"{elapsed * 1e3:.0f} ms",
    )
