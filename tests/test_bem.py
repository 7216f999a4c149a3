"""The Capytaine BEM producer (wavegrity.hydro.bem) and the reader of Capytaine files.

Each check is independent of the code it checks: the Haskind relation, the
long-wave limit, Capytaine's own hydrostatics, mesh convergence, the cache's
behaviour, a raw Capytaine file, and the old thesis producer. Coarse meshes
(4-5 panels per metre) and few frequencies keep the file under a minute.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
import xarray as xr
from scipy.optimize import brentq

from wavegrity.errors import InputError
from wavegrity.hydro import bem
from wavegrity.hydro.bem import bem_dataset, box_mesh
from wavegrity.hydro.dataset import DOFS, box_hydrostatics, read_hydro_file, thesis_dataset

cpt = pytest.importorskip("capytaine")

L, B, Z, D = 2.0, 1.0, 0.5, 0.25  # the thesis float [m]
H = 30.0  # depth [m]
RHO, G = 1030.0, 9.8
COARSE = 5.0  # panels per metre


def _k(omega, depth, g=G):
    """Wavenumber by bracketing ω² = g k tanh(kh), independent of wavegrity's solver."""
    if math.isinf(depth):
        return omega**2 / g
    return brentq(
        lambda k: g * k * math.tanh(k * depth) - omega**2, 1e-12, 10 * omega**2 / g + 10.0, xtol=1e-15, rtol=1e-14
    )


def _body(resolution=COARSE, center_x=0.0, lid=True):
    hull, lid_mesh = box_mesh(L, B, D, center_x, resolution, lid=lid)
    return cpt.FloatingBody(
        mesh=hull,
        lid_mesh=lid_mesh,
        dofs=cpt.rigid_body_dofs(only=list(DOFS), rotation_center=(0, 0, 0)),
        center_of_mass=(center_x, 0, 0),
        mass=RHO * L * B * D,
    )


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("bem_cache")


# ---------------------------------------------------------------- mesh


def test_box_mesh_panels_and_lid():
    hull, lid = box_mesh(L, B, D, 0.3, 10.0)
    # 20 x 10 bottom + 2 x (20 x 3) + 2 x (10 x 3) sides; lid 20 x 10 on the waterplane
    assert hull.nb_faces == 380 and lid.nb_faces == 200
    v = hull.vertices
    assert v[:, 2].min() == pytest.approx(-D) and v[:, 2].max() == pytest.approx(0.0, abs=1e-12)
    assert v[:, 0].min() == pytest.approx(0.3 - L / 2) and v[:, 0].max() == pytest.approx(0.3 + L / 2)
    assert v[:, 1].min() == pytest.approx(-B / 2) and v[:, 1].max() == pytest.approx(B / 2)
    assert np.allclose(lid.faces_normals, [0, 0, -1])
    assert lid.faces_areas.sum() == pytest.approx(L * B)
    assert hull.faces_areas.sum() == pytest.approx(L * B + 2 * (L + B) * D)
    # no panel centre above the waterline, a row of nodes on it
    assert np.all(hull.faces_centers[:, 2] < 0)
    assert box_mesh(L, B, D, lid=False)[1] is None


# ---------------------------------------------------------------- Haskind


@pytest.mark.parametrize("depth, omega", [(H, (0.5, 1.2)), (math.inf, (1.2, 2.0))])
def test_haskind_heave_damping(depth, omega, cache):
    """B33 = k / (8 π ρ g c_g) ∫₀^{2π} |X3(β)|² dβ (Newman 1962), c_g = (ω/2k)(1 + 2kh/sinh 2kh).

    Derivation: a body absorbs at most |X|²/(8 B) from a wave of unit amplitude; for a
    heaving axisymmetric body that maximum is J/k, J = ρ g c_g / 2, which fixes the
    constant; the general (non-axisymmetric) form averages |X3(β)|² over the
    directions β. Here X3(β) is computed by Capytaine on 24 directions (the
    trapezoidal rule is spectrally accurate for this smooth periodic integrand)
    and B33 is read from bem_dataset on the same mesh, the default one (on the
    coarse 5 /m mesh the two differ by 2 %). At 30 m and ω = 0.5 rad/s, kh = 1.0
    and c_g is 1.18 times the deep-water g/(2ω): the finite-depth factor is tested.
    """
    omega = np.array(omega)
    res = bem.DEFAULT_RESOLUTION
    ds = bem_dataset(L, B, Z, D, omega, depth, resolution=res, cache_dir=cache)
    beta = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    test = xr.Dataset(coords={"omega": omega, "wave_direction": beta, "water_depth": [depth], "rho": [RHO], "g": [G]})
    run = cpt.BEMSolver().fill_dataset(test, _body(resolution=res), progress_bar=False, hydrostatics=False)
    x3 = run.excitation_force.sel(influenced_dof="Heave").squeeze(drop=True).transpose("omega", "wave_direction").values
    for i, w in enumerate(omega):
        k = _k(w, depth)
        n = 0.5 if math.isinf(depth) else 0.5 * (1 + 2 * k * depth / math.sinh(2 * k * depth))
        cg = n * w / k
        integral = np.sum(np.abs(x3[i]) ** 2) * (2 * np.pi / beta.size)
        b33_haskind = k / (8 * np.pi * RHO * G * cg) * integral
        b33 = float(ds.radiation_damping.sel(omega=w, radiating_dof="Heave", influenced_dof="Heave"))
        assert b33_haskind == pytest.approx(b33, rel=0.01), (w, b33_haskind, b33)
    # wave direction 0 of bem_dataset is the β = 0 of the directional run
    assert ds.excitation_force.values[:, 0, 1] == pytest.approx(x3[:, 0], rel=1e-5)


# ---------------------------------------------------------------- long waves


def test_long_wave_heave_excitation(cache):
    """|X3| → ρ g A_wp as ω → 0 (the wave only lifts the float hydrostatically)."""
    omega = 2 * np.pi / np.array([30.0, 10.0])
    ds = bem_dataset(L, B, Z, D, omega, H, resolution=COARSE, cache_dir=cache)
    x3 = np.abs(ds.excitation_force.values[:, 0, 1])
    static = RHO * G * L * B
    assert x3[0] == pytest.approx(static, rel=0.02)
    assert abs(x3[0] - static) < abs(x3[1] - static)  # closer at 30 s than at 10 s
    # the long-wave heave force is in phase with the crest over the origin
    assert abs(np.angle(ds.excitation_force.values[0, 0, 1])) < 0.05


# ---------------------------------------------------------------- hydrostatics


def test_box_hydrostatics_against_capytaine():
    """C and M of box_hydrostatics against Capytaine on a closed box mesh, off-centre
    (x_c = 0.3 m) with z_G ≠ 0, so that the heave-pitch coupling and −m g z_G count."""
    height, xc = 0.6, 0.3
    zg = height / 2 - D  # the centre of a uniform box: 0.05 m
    m = RHO * L * B * D
    ig = m * (L**2 + height**2) / 12
    mesh = cpt.mesh_parallelepiped(size=(L, B, height), center=(xc, 0, zg), resolution=(40, 20, 12))
    body = cpt.FloatingBody(
        mesh=mesh,
        dofs=cpt.rigid_body_dofs(only=list(DOFS), rotation_center=(0, 0, 0)),
        center_of_mass=(xc, 0, zg),
        mass=m,
    )
    c_cpt = (
        body.compute_hydrostatic_stiffness(rho=RHO, g=G).sel(influenced_dof=list(DOFS), radiating_dof=list(DOFS)).values
    )
    m_cpt = body.compute_rigid_body_inertia(rho=RHO).sel(influenced_dof=list(DOFS), radiating_dof=list(DOFS)).values
    c, mm = box_hydrostatics(L, B, D, m, ig, zg, xc, RHO, G)
    for i, j in [(1, 1), (1, 2), (2, 1)]:
        assert c[i, j] == pytest.approx(c_cpt[i, j], rel=1e-9), (i, j)
    # Capytaine integrates (x − x_r)² over the waterplane at the panel centres: the
    # midpoint rule misses h²/12 per unit area (h = L/40 the panel length along x)
    h = L / 40
    assert c[2, 2] - RHO * G * B * L * h**2 / 12 == pytest.approx(c_cpt[2, 2], rel=1e-9)
    assert c[0, :] == pytest.approx(0.0) and c_cpt[0, :] == pytest.approx(0.0, abs=1e-6)
    assert c[1, 2] == pytest.approx(-RHO * G * L * B * xc)  # the coupling is really there
    # Capytaine 3.0.0's rigid-body inertia of a hull with a dry part comes out scaled by
    # V_disp/V (density m/V times the *displaced* volume): undo that factor, then its
    # face-centre quadrature of the second moments is good to O(h²)
    scale = float(body.volume / body.disp_volume)
    assert m_cpt[0, 0] * scale == pytest.approx(m, rel=1e-9)
    assert mm == pytest.approx(m_cpt * scale, rel=2e-3, abs=1e-6 * m)
    assert mm[0, 2] == pytest.approx(m * zg) and mm[1, 2] == pytest.approx(-m * xc)


def test_bem_dataset_carries_box_hydrostatics(cache):
    ds = bem_dataset(L, B, Z, D, [1.0], H, resolution=4, center_x=0.3, cog_z=0.02, cache_dir=cache)
    m = RHO * L * B * D
    c, mm = box_hydrostatics(L, B, D, m, m * (L**2 + Z**2) / 12, 0.02, 0.3, RHO, G)
    assert ds.hydrostatic_stiffness.values == pytest.approx(c)
    assert ds.inertia_matrix.values == pytest.approx(mm)
    # the BEM coupling follows the shifted waterplane: A35 ≈ −x_c A33
    a = ds.added_mass.values[0]
    assert a[1, 2] == pytest.approx(-0.3 * a[1, 1], rel=0.01)
    assert ds.attrs["center_of_mass"] == pytest.approx([0.3, 0.0, 0.02])


# ---------------------------------------------------------------- convergence


def test_mesh_convergence(cache):
    """Coefficients at 4, 8 and 16 panels per metre: the change halves (or better) with
    the panel size and is below 2 % (heave, pitch) / 5 % (surge) from 8 to 16."""
    omega = np.array([1.0, 2.0])
    runs = [bem_dataset(L, B, Z, D, omega, math.inf, resolution=r, cache_dir=cache) for r in (4.0, 8.0, 16.0)]
    assert [r.attrs["n_panels"] for r in runs] == [56, 224, 896]

    def coef(ds):
        a = np.einsum("wii->wi", ds.added_mass.values)
        b = np.einsum("wii->wi", ds.radiation_damping.values)
        x = np.abs(ds.excitation_force.values[:, 0, :])
        return np.concatenate([a, b, x, np.diag(ds.infinite_frequency_added_mass.values)[None, :]], axis=0)

    c = [coef(r) for r in runs]
    scale = np.abs(c[2]).max(axis=0)
    d1 = np.abs(c[1] - c[0]).max(axis=0) / scale
    d2 = np.abs(c[2] - c[1]).max(axis=0) / scale
    assert np.all(d2 < 0.75 * d1 + 1e-4), (d1, d2)
    assert d2[1] < 0.02 and d2[2] < 0.02 and d2[0] < 0.05, d2


# ---------------------------------------------------------------- cache


def test_cache_hit_miss_and_corruption(tmp_path, monkeypatch):
    omega = [0.8, 1.6]
    first = bem_dataset(L, B, Z, D, omega, H, resolution=4, cache_dir=tmp_path)
    assert first.attrs["cache"] == "miss"
    files = list(tmp_path.glob("*.nc"))
    assert [f.name for f in files] == [first.attrs["cache_key"] + ".nc"]
    assert not list(tmp_path.glob("*.tmp"))

    calls = []
    real_solve = bem._solve
    solved = real_solve(*box_mesh(L, B, D, 0.0, 4), np.array(omega), H, RHO, G, (0.0, 0.0, 0.0), RHO * L * B * D)

    def spy(*args, **kwargs):  # counts the solver calls; returns a real solution without re-solving
        calls.append(1)
        return solved

    monkeypatch.setattr(bem, "_solve", spy)
    t0 = time.perf_counter()
    second = bem_dataset(L, B, Z, D, omega, H, resolution=4, cache_dir=tmp_path)
    elapsed = time.perf_counter() - t0
    assert second.attrs["cache"] == "hit" and not calls
    assert elapsed < 1.0
    assert second.attrs["cache_key"] == first.attrs["cache_key"]
    for name in first.data_vars:
        assert second[name].dims == first[name].dims
        np.testing.assert_array_equal(second[name].values, first[name].values)
    assert {k: v for k, v in second.attrs.items() if k != "cache"} == {
        k: v for k, v in first.attrs.items() if k != "cache"
    }

    # any input that fixes the result changes the key
    for change in ({"rho": 1025.0}, {"resolution": 4.5}, {"center_x": 0.1}, {"mass": 500.0}, {"lid": False}):
        kw = {"resolution": 4, **change}
        ds = bem_dataset(L, B, Z, D, omega, H, cache_dir=tmp_path, **kw)
        assert ds.attrs["cache"] == "miss" and ds.attrs["cache_key"] != first.attrs["cache_key"], change
    assert bem_dataset(L, B, Z, D, [0.8, 1.7], H, resolution=4, cache_dir=tmp_path).attrs["cache"] == "miss"
    n_calls = len(calls)

    # a corrupted file is ignored, recomputed and replaced
    files[0].write_bytes(b"not a netcdf file")
    again = bem_dataset(L, B, Z, D, omega, H, resolution=4, cache_dir=tmp_path)
    assert again.attrs["cache"] == "miss" and len(calls) == n_calls + 1
    assert bem_dataset(L, B, Z, D, omega, H, resolution=4, cache_dir=tmp_path).attrs["cache"] == "hit"

    # use_cache=False neither reads nor writes
    before = sorted(p.name for p in tmp_path.iterdir())
    assert bem_dataset(L, B, Z, D, omega, H, resolution=4, cache_dir=tmp_path, use_cache=False).attrs["cache"] == "miss"
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_cache_dir_from_environment(tmp_path, monkeypatch):
    monkeypatch.setenv("WAVEGRITY_CACHE_DIR", str(tmp_path / "env"))
    ds = bem_dataset(L, B, Z, D, [1.0], H, resolution=4)
    assert (tmp_path / "env" / (ds.attrs["cache_key"] + ".nc")).exists()


# ---------------------------------------------------------------- mesh file


def _write_gdf(path, mesh):
    faces = mesh.vertices[mesh.faces]  # (n, 4, 3)
    lines = ["wavegrity test box", f"1.0 {G}", "0 0", f"{len(faces)}"]
    lines += [" ".join(f"{c:.17g}" for c in p) for face in faces for p in face]
    path.write_text("\n".join(lines) + "\n")


def test_mesh_file_matches_box_mesh(tmp_path, cache):
    hull, _ = box_mesh(L, B, D, 0.0, 4.0)
    path = tmp_path / "box.gdf"
    _write_gdf(path, hull)
    omega = [1.0, 2.0]
    # deep water: at finite depth Capytaine 3.0.0 is reproducible to ~1e-6 only (below)
    from_file = bem_dataset(L, B, Z, D, omega, math.inf, mesh_file=path, lid=False, cache_dir=cache)
    from_box = bem_dataset(L, B, Z, D, omega, math.inf, resolution=4, lid=False, cache_dir=cache)
    assert from_file.attrs["n_panels"] == from_box.attrs["n_panels"] == hull.nb_faces
    assert math.isnan(from_file.attrs["resolution"])
    for name in ("added_mass", "radiation_damping", "excitation_force", "infinite_frequency_added_mass"):
        np.testing.assert_allclose(
            from_file[name].values,
            from_box[name].values,
            rtol=1e-8,
            atol=1e-8 * float(np.abs(from_box[name].values).max()),
        )
    # the key follows the content of the file, not its name
    path.write_text(path.read_text().replace("wavegrity test box", "same panels, other title"))
    assert bem_dataset(L, B, Z, D, omega, math.inf, mesh_file=path, lid=False, cache_dir=cache).attrs["cache"] == "miss"
    # with a lid generated by Capytaine
    lidded = bem_dataset(L, B, Z, D, omega, math.inf, mesh_file=path, cache_dir=cache)
    assert lidded.attrs["lid"] == 1 and lidded.attrs["n_lid_panels"] > 0


# ---------------------------------------------------------------- file round trip


def test_capytaine_file_round_trip(tmp_path, cache):
    """A raw Capytaine dataset (its own dims order, two wave directions, ω = ∞ in the grid,
    NaN diffraction there) exported by capytaine.io.xarray.export_dataset and read back."""
    from capytaine.io.xarray import export_dataset

    omega = [0.8, 1.6]
    body = _body(resolution=4)
    test = xr.Dataset(
        coords={
            "omega": [*omega, np.inf],
            "radiating_dof": list(DOFS),
            "wave_direction": [np.pi / 2, 0.0],
            "water_depth": [H],
            "rho": [RHO],
            "g": [G],
        }
    )
    raw = cpt.BEMSolver().fill_dataset(test, body, progress_bar=False)
    assert raw.added_mass.dims == ("omega", "influenced_dof", "radiating_dof")  # Capytaine's order
    path = tmp_path / "raw.nc"
    export_dataset(path, raw)
    ds = read_hydro_file(path)

    assert ds.added_mass.dims == ("omega", "radiating_dof", "influenced_dof")
    assert ds.omega.values == pytest.approx(omega)
    assert ds.wave_direction.values.tolist() == [0.0]
    assert float(ds.water_depth) == H and float(ds.rho) == RHO and float(ds.g) == G
    fin = raw.sel(omega=omega)
    for name in ("added_mass", "radiation_damping"):
        for r, rd in enumerate(DOFS):
            for i, inf_ in enumerate(DOFS):
                # positional [omega, radiating, influenced] against Capytaine's labels
                np.testing.assert_allclose(
                    ds[name].values[:, r, i], fin[name].sel(radiating_dof=rd, influenced_dof=inf_).values, rtol=1e-12
                )
    a_inf = raw.added_mass.sel(omega=np.inf)
    assert ds.infinite_frequency_added_mass.values[0, 2] == pytest.approx(
        float(a_inf.sel(radiating_dof="Surge", influenced_dof="Pitch")), rel=1e-12
    )
    assert ds.infinite_frequency_added_mass.values[2, 0] == pytest.approx(
        float(a_inf.sel(radiating_dof="Pitch", influenced_dof="Surge")), rel=1e-12
    )
    x0 = fin.excitation_force.sel(wave_direction=0.0).transpose("omega", "influenced_dof").values
    np.testing.assert_allclose(ds.excitation_force.values[:, 0, :], x0, rtol=1e-12)
    np.testing.assert_allclose(
        ds.Froude_Krylov_force.values[:, 0, :] + ds.diffraction_force.values[:, 0, :], x0, rtol=1e-12
    )
    np.testing.assert_allclose(
        ds.hydrostatic_stiffness.values,
        raw.hydrostatic_stiffness.sel(influenced_dof=list(DOFS), radiating_dof=list(DOFS)).values,
    )
    assert ds.attrs["model"] == "capytaine"
    assert ds.attrs["rotation_center"] == [0.0, 0.0, 0.0]

    # the same mesh through bem_dataset gives the same coefficients, to the ~1e-6 by which
    # Capytaine 3.0.0's finite-depth results vary from run to run (its Prony fit of the
    # bottom term samples randomly jittered points with an unseeded generator)
    ours = bem_dataset(L, B, Z, D, omega, H, resolution=4, cache_dir=cache)
    for name in ("added_mass", "radiation_damping", "excitation_force"):
        np.testing.assert_allclose(
            ours[name].values, ds[name].values, rtol=0, atol=5e-5 * float(np.abs(ds[name].values).max())
        )


def test_read_hydro_file_period_axis(tmp_path):
    """A Capytaine run set up with periods (T = 0 for ω = ∞) has 'period' as its frequency dim."""
    from capytaine.io.xarray import export_dataset

    test = xr.Dataset(
        coords={
            "period": [8.0, 4.0, 0.0],
            "radiating_dof": list(DOFS),
            "wave_direction": [0.0],
            "water_depth": [H],
            "rho": [RHO],
            "g": [G],
        }
    )
    raw = cpt.BEMSolver().fill_dataset(test, _body(resolution=4), progress_bar=False)
    assert "period" in raw.added_mass.dims
    export_dataset(tmp_path / "periods.nc", raw)
    ds = read_hydro_file(tmp_path / "periods.nc")
    assert ds.omega.values == pytest.approx(2 * np.pi / np.array([8.0, 4.0]))  # sorted, ω = ∞ dropped
    assert ds.added_mass.dims == ("omega", "radiating_dof", "influenced_dof")
    a_inf = raw.added_mass.sel(period=0.0)
    assert ds.infinite_frequency_added_mass.values[2, 0] == pytest.approx(
        float(a_inf.sel(radiating_dof="Pitch", influenced_dof="Surge"))
    )


def test_read_hydro_file_without_direction_zero_or_inf(tmp_path):
    from capytaine.io.xarray import export_dataset

    body = _body(resolution=4)
    test = xr.Dataset(
        coords={
            "omega": [1.0],
            "radiating_dof": list(DOFS),
            "wave_direction": [np.pi / 2],
            "water_depth": [H],
            "rho": [RHO],
            "g": [G],
        }
    )
    raw = cpt.BEMSolver().fill_dataset(test, body, progress_bar=False)
    export_dataset(tmp_path / "beam_seas.nc", raw)
    with pytest.raises(InputError, match="wave_direction = 0"):
        read_hydro_file(tmp_path / "beam_seas.nc")
    raw0 = raw.assign_coords(wave_direction=[0.0])
    export_dataset(tmp_path / "no_inf.nc", raw0)
    with pytest.raises(InputError, match="omega = inf"):
        read_hydro_file(tmp_path / "no_inf.nc")


# ---------------------------------------------------------------- against the thesis


THESIS_PERIODS = np.arange(10.0, 2.5, -1.0)  # 10, 9, ..., 3 s


def test_thesis_against_bem(cache):
    """The strip-theory producer against BEM at T = 3..10 s: its heave excitation is
    2-3 times the BEM one, its heave radiation damping several times larger."""
    omega = 2 * np.pi / THESIS_PERIODS
    b = bem_dataset(L, B, Z, D, omega, H, resolution=COARSE, cache_dir=cache)
    t = thesis_dataset(L, B, Z, D, omega, H, km=0.6737044, ki=0.0743084)
    x_ratio = np.abs(t.excitation_force.values[:, 0, 1]) / np.abs(b.excitation_force.values[:, 0, 1])
    b_ratio = t.radiation_damping.values[:, 1, 1] / b.radiation_damping.values[:, 1, 1]
    assert np.all((x_ratio > 1.8) & (x_ratio < 3.2)), x_ratio
    assert np.all(b_ratio > 3.0), b_ratio
    assert np.all(np.diff(b_ratio[::-1]) > 0)  # the gap widens with the period


# ---------------------------------------------------------------- bad input


GOOD = dict(length=L, beam=B, height=Z, draft=D, omega=[1.0, 2.0], depth=H)


@pytest.mark.parametrize(
    "change, needle",
    [
        ({"length": 0.0}, "length"),
        ({"beam": -1.0}, "beam"),
        ({"height": float("nan")}, "height"),
        ({"draft": 0.5}, "draft"),
        ({"draft": 0.6}, "draft"),
        ({"depth": 0.2, "draft": 0.25}, "draft"),
        ({"depth": -3.0}, "depth"),
        ({"depth": "deep"}, "depth"),
        ({"omega": []}, "omega"),
        ({"omega": [2.0, 1.0]}, "omega"),
        ({"omega": [1.0, 1.0]}, "omega"),
        ({"omega": [0.0, 1.0]}, "omega"),
        ({"omega": [-1.0, 1.0]}, "omega"),
        ({"omega": [1.0, float("inf")]}, "omega"),
        ({"omega": [[1.0, 2.0]]}, "omega"),
        ({"omega": [0.02, 1.0]}, "omega"),  # kh < 0.1 at 30 m
        ({"resolution": 0.0}, "resolution"),
        ({"rho": 0.0}, "rho"),
        ({"mass": -1.0}, "mass"),
        ({"pitch_inertia_cog": 0.0}, "pitch_inertia_cog"),
        ({"cog_z": float("inf")}, "cog_z"),
        ({"center_x": float("nan")}, "center_x"),
    ],
)
def test_bad_input(change, needle, tmp_path):
    kw = {**GOOD, **change}
    with pytest.raises(InputError, match=needle) as err:
        bem_dataset(
            kw.pop("length"),
            kw.pop("beam"),
            kw.pop("height"),
            kw.pop("draft"),
            kw.pop("omega"),
            kw.pop("depth"),
            cache_dir=tmp_path,
            **kw,
        )
    msg, value = str(err.value), change[needle]
    shown = (
        [repr(value)]
        + ([f"{value:g}"] if isinstance(value, float) else [])
        + [repr(v) for v in np.ravel(value).tolist()]
    )
    assert any(s in msg for s in shown), msg  # the message shows the offending value
    assert not list(tmp_path.iterdir())


def test_bad_mesh_file(tmp_path):
    with pytest.raises(InputError, match="mesh_file.*missing.gdf"):
        bem_dataset(L, B, Z, D, [1.0], H, mesh_file=tmp_path / "missing.gdf", cache_dir=tmp_path)
    junk = tmp_path / "junk.gdf"
    junk.write_text("this is not\na mesh\n")
    with pytest.raises(InputError, match="mesh_file.*junk.gdf"):
        bem_dataset(L, B, Z, D, [1.0], H, mesh_file=junk, cache_dir=tmp_path)
    unknown = tmp_path / "box.xyz"
    unknown.write_text("1 2 3\n")
    with pytest.raises(InputError, match="mesh_file.*box.xyz"):
        bem_dataset(L, B, Z, D, [1.0], H, mesh_file=unknown, cache_dir=tmp_path)
