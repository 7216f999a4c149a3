"""The command-line interface: keys, JSON, exit codes, one-line errors."""

import json
import subprocess
import sys

import pytest

from wavegrity.cli import main

WAVE_KEYS = {
    "wavelength",
    "wavenumber",
    "celerity",
    "angular_frequency",
    "group_velocity",
    "regime",
    "energy",
    "energy_deep",
    "power",
    "power_deep",
}
FLOAT_KEYS = {
    "mass",
    "added_mass_heave",
    "added_inertia_pitch",
    "radiation_damping_heave",
    "radiation_damping_pitch",
    "viscous_damping_heave",
    "heave_force_amplitude",
    "pitch_moment_amplitude",
    "natural_frequency_heave",
    "critical_damping_heave",
    "phase_heave",
    "heave_amplitude",
    "mean_excitation_power",
    "mean_dissipated_power",
    "mean_absorbed_power",
}


def run(capsys, *args):
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def test_wave_json(capsys):
    code, out, err = run(capsys, *"wave --height 2 --period 3 --depth 10 --json".split())
    assert code == 0, err
    data = json.loads(out)
    assert WAVE_KEYS <= data.keys()
    assert data["regime"] == "deep"
    assert data["energy_deep"] == pytest.approx(70847.1, abs=0.1)  # §2.5: 70.8471 kJ
    assert data["power_deep"] == pytest.approx(11807.8, abs=0.1)  # §2.5: 11.8078 kW
    assert data["units"]["power"] == "W/m"


def test_wave_table(capsys):
    code, out, _ = run(capsys, "wave", "--height", "0.6", "--period", "6", "--depth", "30")
    assert code == 0
    assert "wavelength" in out and "56.0159 m" in out


def test_float_json(capsys):
    code, out, err = run(
        capsys,
        *"float --length 2 --beam 1 --height 0.5 --draft 0.25 --wave-height 0.6 --period 6 --depth 30 --km 0.6737044 --json".split(),
    )
    assert code == 0, err
    data = json.loads(out)
    assert FLOAT_KEYS <= data.keys()
    assert data["mass"] == pytest.approx(515)
    assert data["heave_amplitude"] == pytest.approx(0.63916, abs=5e-5)
    assert data["mean_excitation_power"] == pytest.approx(
        data["mean_dissipated_power"] + data["mean_absorbed_power"], rel=1e-12
    )
    assert "mean_power" not in data


def test_float_with_pto(capsys):
    code, out, _ = run(
        capsys,
        *"float --length 2 --beam 1 --height 0.5 --draft 0.25 --wave-height 0.6 --period 6 --depth 30 --pto-damping 4000 --json".split(),
    )
    data = json.loads(out)
    assert code == 0 and data["mean_absorbed_power"] > 0 and data["km"] == pytest.approx(0.68)


@pytest.mark.parametrize(
    "args,needle",
    [
        ("wave --height 2 --period 3 --depth -10".split(), "depth must be > 0 m, got -10"),
        ("wave --height 2 --period 0 --depth 10".split(), "period"),
        ("wave --height 5 --period 3 --depth 10".split(), "steepness"),
        ("wave --height 0.9 --period 20 --depth 1".split(), "0.78"),
        ("wave --height nan --period 3 --depth 10".split(), "height must be finite"),
        ("wave --height x --period 3 --depth 10".split(), "--height"),
        (
            "float --length 2 --beam 1 --height 0.5 --draft 0.6 --wave-height 0.6 --period 6 --depth 30".split(),
            "draft must be <= height",
        ),
    ],
)
def test_bad_input_exit_2_one_line(capsys, args, needle):
    code, out, err = run(capsys, *args)
    assert code == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1
    assert needle in err
    assert "Traceback" not in err


def test_allow_breaking_warns(capsys):
    code, out, err = run(capsys, *"wave --height 5 --period 3 --depth 10 --allow-breaking --json".split())
    assert code == 0 and "warning" in err
    assert json.loads(out)["steepness"] > 1 / 7


@pytest.mark.parametrize("cmd", [[], ["wave"], ["float"], ["demo"]])
def test_help_everywhere(capsys, cmd):
    code, out, _ = run(capsys, *cmd, "--help")
    assert code == 0 and "Usage" in out


def test_console_script_subprocess():
    # The installed entry point, as a user runs it: exit code 2 and one stderr line.
    proc = subprocess.run(
        [sys.executable, "-m", "wavegrity", "wave", "--height", "1", "--period", "-1", "--depth", "5"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == ["wavegrity: error: period must be > 0 s, got -1"]


def test_demo_runs(capsys):
    code, out, _ = run(capsys, "demo", "--json")
    assert code == 0
    data = json.loads(out)
    rows = [r for table in data.values() for r in table]
    assert all(r["status"] in ("match", "differs", "computed") for r in rows)
    assert all(r["note"] for r in rows if r["status"] == "differs")


RESOURCE_SNIPPET = """
import gc
from wavegrity.cli import main
main(["wave", "--height", "2", "--period", "3", "--depth", "10"])
f = open(__import__("os").devnull, "rb")  # dropped unclosed: a ResourceWarning for the GC
del f
gc.collect()
"""


def test_an_unclosed_file_is_not_a_user_warning():
    """The CLI shows warnings once each, but not ResourceWarning (Python ignores it by default): a
    Ctrl-C that interrupts one of xarray's lazy imports during a write leaves an unclosed .pyc file,
    and the user's one line on stderr must stay one line."""
    r = subprocess.run([sys.executable, "-c", RESOURCE_SNIPPET], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "unclosed" not in r.stderr and r.stderr.strip() == "", r.stderr
