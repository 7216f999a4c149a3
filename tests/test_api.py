"""The Python API (wavegrity.api, the top-level names), the case-keys page, power-matrix flags."""

import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import wavegrity
from wavegrity.cli import main
from wavegrity.errors import InputError
from wavegrity.io import read_netcdf

ROOT = Path(__file__).resolve().parents[1]
OLD_NAMES = {"mean_power", "mean_power_per_period", "electrical_power", "power_pto", "power_dissipated"}


def test_version_and_light_import():
    import importlib.metadata

    assert wavegrity.__version__ == importlib.metadata.version("wavegrity")
    # `import wavegrity` must not pull in numpy, xarray or the integrator (wavegrity --help < 0.5 s).
    code = "import sys, wavegrity; print(sorted(m for m in ('numpy', 'xarray', 'numba') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "wavegrity", "--help"], capture_output=True, check=True)
    assert time.perf_counter() - start < 2.0  # < 0.5 s on an idle machine; margin for a shared one
    assert {"load_case", "simulate", "sweep", "optimize_pto", "power_matrix", "reproduce"} <= set(dir(wavegrity))
    with pytest.raises(AttributeError):
        wavegrity.no_such_name


def test_load_case_from_file_dict_and_example():
    from_file = wavegrity.load_case(ROOT / "examples" / "thesis_heave.toml")
    from_example = wavegrity.load_case("thesis_heave")
    assert from_file.data == from_example.data
    raw = {
        "case": {"system": "heave"},
        "wave": {"height": 0.6, "period": 6.0, "depth": 30.0},
        "float": {"length": 2.0, "beam": 1.0, "height": 0.5, "draft": 0.25},
    }
    c = wavegrity.load_case(raw, {"pto.damping": 1500.0})
    assert c["pto"]["damping"] == 1500.0 and c["wave"]["rho"] == 1030.0
    with pytest.raises(InputError, match="wave.depth"):
        wavegrity.load_case({**raw, "wave": {"height": 0.6, "period": 6.0}})


def test_overrides_that_do_not_apply_to_the_system_are_refused(capsys):
    with pytest.raises(InputError, match="does not apply to a heave case"):
        wavegrity.load_case("thesis_heave", {"ties.stiffness": 500.0})
    with pytest.raises(InputError, match="pto.damping_2 does not apply to a heave case"):
        wavegrity.load_case("thesis_heave", {"pto.damping_2": 500.0})
    with pytest.raises(InputError, match="mooring.lines does not apply to a tensegrity case"):
        wavegrity.load_case("thesis_tensegrity", {"mooring.lines": 2})
    assert wavegrity.load_case("thesis_tensegrity", {"ties.stiffness": 500.0})["ties"]["stiffness"] == 500.0
    assert main(["simulate", "examples/thesis_heave.toml", "--set", "ties.stiffness=500"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "heave" in err and "ties.stiffness" in err


def test_simulate_api_vocabulary_and_flags(tmp_path):
    ds = wavegrity.simulate("thesis_heave", {"pto.damping": 18000.0}, duration=30.0)
    assert not OLD_NAMES & set(ds.variables)
    p = {
        k: float(ds[k])
        for k in ("mean_excitation_power", "mean_dissipated_power", "mean_absorbed_power", "mean_electrical_power")
    }
    assert p["mean_excitation_power"] == pytest.approx(p["mean_dissipated_power"] + p["mean_absorbed_power"], rel=1e-3)
    assert p["mean_electrical_power"] == pytest.approx(0.8 * p["mean_absorbed_power"])
    assert float(ds.capture_width) == pytest.approx(p["mean_absorbed_power"] / float(ds.wave_power))
    codes = ds.attrs["flag_codes"].split()
    assert codes == ["above_budal_bound", "leaves_water_and_submerged"]
    assert int(ds.flags) == 8 | 16 | 32 and ds.flags.attrs["flag_meanings"].split()[3] == "above_budal_bound"
    ds.to_netcdf(tmp_path / "r.nc", engine="scipy")  # CF flag attributes survive netCDF3


def test_sweep_api_matches_single_runs_and_chunks_move():
    calls = []
    sw = wavegrity.sweep(
        "thesis_heave",
        {"pto.damping": [0.0, 9000.0, 18000.0], "wave.height": [0.4, 0.6]},
        duration=30.0,
        progress=lambda d, n: calls.append((d, n)),
    )
    assert sw.mean_absorbed_power.dims == ("pto.damping", "wave.height") and not OLD_NAMES & set(sw.variables)
    assert len(calls) == 3 and calls[-1] == (6, 6) and [d for d, _ in calls] == sorted(d for d, _ in calls)
    one = wavegrity.simulate("thesis_heave", {"pto.damping": 9000.0, "wave.height": 0.6}, duration=30.0)
    got = sw.sel({"pto.damping": 9000.0, "wave.height": 0.6})
    for k in ("mean_excitation_power", "mean_absorbed_power", "mean_electrical_power", "capture_width"):
        assert float(got[k]) == pytest.approx(float(one[k]), rel=1e-9), k
    flags = wavegrity.flag_lists(sw)
    assert len(flags) == 6 and all(f["code"] != "above_budal_bound" for f in flags[0])  # no PTO: nothing absorbed
    assert {f["code"] for f in flags[5]} == set(one.attrs["flag_codes"].split())


#: `power-matrix` of the irregular heave example with 150-s runs; the scatter file follows.
PM_150 = "power-matrix examples/irregular_heave.toml --set simulation.duration=150 --scatter"


def test_power_matrix_bins_carry_flags_and_powers(tmp_path):
    sc = tmp_path / "sc.csv"
    sc.write_text("hm0,5.5,7.5\n0.1,1,0\n1.1,1,1\n")
    calls = []
    ds = wavegrity.power_matrix(
        "irregular_heave", sc, {"simulation.duration": 150.0}, progress=lambda d, n: calls.append(d)
    )
    assert calls[-1] == 3
    assert not OLD_NAMES & set(ds.variables)
    fl = wavegrity.flag_lists(ds)  # C order over (hm0, te)
    assert fl[1] == []  # a bin that does not occur: not run, no flags
    big = {f["code"] for f in fl[2]}
    assert "above_budal_bound" in big and int(ds.flags.values[1, 0]) & 8
    assert (
        np.isnan(ds.mean_absorbed_power.values[0, 1])
        and ds.mean_absorbed_power.values[1, 0] > ds.mean_absorbed_power.values[0, 0]
    )
    code = main(f"{PM_150} {sc} --out {tmp_path / 'pm.nc'}".split())
    assert code == 0
    pm = read_netcdf(tmp_path / "pm.nc")
    assert pm.flags.attrs["flag_meanings"].split()[0] == "diverged" and int(pm.flags.values[1, 0]) == int(
        ds.flags.values[1, 0]
    )


def test_power_matrix_json_flags(capsys, tmp_path):
    sc = tmp_path / "sc.csv"
    sc.write_text("hm0,5.5\n1.1,1\n")
    code = main(f"{PM_150} {sc} --json".split())
    d = json.loads(capsys.readouterr().out)
    assert code == 0 and not OLD_NAMES & d.keys()
    assert {
        "mean_excitation_power",
        "mean_dissipated_power",
        "mean_absorbed_power",
        "mean_electrical_power",
        "capture_width",
        "flags",
    } <= d.keys()
    assert any(f["code"] == "above_budal_bound" and "Budal" in f["message"] for f in d["flags"][0][0])
    codes = [f["code"] for f in d["flags"][0][0]]
    assert len(codes) == len(set(codes))


def test_case_keys_page_in_sync_with_schema():
    sys.path.insert(0, str(ROOT / "docs"))
    try:
        import make_case_keys
    finally:
        sys.path.pop(0)
    page = (ROOT / "docs" / "case-keys.md").read_text()
    assert page == make_case_keys.markdown(), "docs/case-keys.md is out of date: run python docs/make_case_keys.py"
    from wavegrity.cases import SCHEMA

    for section, keys in SCHEMA.items():
        for key in keys:
            assert f"| `{key}` |" in page.split(f"## [{section}]")[1].split("\n## ")[0]
