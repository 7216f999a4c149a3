"""A wheel built from the sources installs and runs outside the checkout, with its bundled examples.

The wheel is built from a copy of the sources (so the checkout's build/ and egg-info stay
untouched), with pip's ordinary build isolation (it needs setuptools >= 77: pip's cache or
PyPI). It is installed with --no-deps into a fresh virtual environment that has no access to
the checkout and gets the dependencies from this environment's site-packages through a .pth
line (a .pth line adds a folder without running the .pth files in it, so the checkout's
editable install stays inactive there). The checks run from a temporary folder.
"""

import json
import os
import shutil
import site
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    base = tmp_path_factory.mktemp("wheel")
    src = base / "src"
    shutil.copytree(
        ROOT / "src", src / "src", ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"), symlinks=False
    )
    for name in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy(ROOT / name, src / name)
    dist = base / "dist"
    r = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(dist), str(src)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    if r.returncode != 0 and (
        "setuptools" in r.stderr and ("network" in r.stderr.lower() or "No matching distribution" in r.stderr)
    ):
        pytest.skip(f"cannot build the wheel here (setuptools >= 77 unavailable offline): {r.stderr[-300:]}")
    assert r.returncode == 0, r.stderr[-2000:]
    wheel = next(dist.glob("wavegrity-*.whl"))
    env_dir = base / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(env_dir)], check=True)
    py = env_dir / "bin" / "python"
    target = Path(
        subprocess.run(
            [str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    )
    deps = [p for p in site.getsitepackages() if Path(p).is_dir()] or [sysconfig.get_paths()["purelib"]]
    (target / "_wavegrity_test_deps.pth").write_text("\n".join(deps) + "\n")
    r = subprocess.run(
        [sys.executable, "-m", "pip", "--python", str(py), "install", "--no-deps", "--no-index", "-q", str(wheel)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    work = base / "elsewhere"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["PATH"] = f"{env_dir / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    env["MPLBACKEND"] = "Agg"
    return {"py": py, "bin": env_dir / "bin", "cwd": work, "env": env}


def run(inst, *args, timeout=600):
    return subprocess.run(
        list(map(str, args)), cwd=inst["cwd"], env=inst["env"], capture_output=True, text=True, timeout=timeout
    )


def test_the_wheel_is_the_package_imported(installed):
    r = run(
        installed,
        installed["py"],
        "-c",
        "import wavegrity, wavegrity.api as a; print(wavegrity.__file__); print(a.example_path('thesis_heave'))",
    )
    assert r.returncode == 0, r.stderr
    module, example = r.stdout.split()
    assert str(ROOT) not in module and str(ROOT) not in example  # not the checkout
    assert Path(example).is_file() and Path(example).name == "thesis_heave.toml"


def test_commands_run_outside_the_checkout(installed):
    """The installed command runs a bundled example. Its kernel runs as plain Python
    (NUMBA_DISABLE_JIT=1, 3 s): compiling the wheel's own copy would cost another ~3 min of a
    core beside the checkout's (docs/performance.md), and the compiled kernel is the checkout's
    tests' (tests/test_kernel_cache.py shows the plain and the compiled kernel agree)."""
    wg = installed["bin"] / "wavegrity"
    r = run(installed, wg, "reproduce", "--help")
    assert r.returncode == 0 and "--quick" in r.stdout, r.stderr
    example = run(
        installed, installed["py"], "-c", "import wavegrity; print(wavegrity.example_path('thesis_tensegrity'))"
    ).stdout.strip()
    plain = {**installed, "env": {**installed["env"], "NUMBA_DISABLE_JIT": "1"}}
    r = run(plain, wg, "simulate", example, "--duration", "12", "--json")
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout)
    assert out["mean_excitation_power"] > 0 and out["mean_dissipated_power"] > 0
