"""`wavegrity animate RUN.nc`: a GIF of a run, its frames and size read back with Pillow; bad inputs
exit 2 with one line; heave runs draw the float and the surface only; MP4 through ffmpeg."""

from __future__ import annotations

import shutil
import warnings
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from wavegrity.cases import load_case
from wavegrity.cli import main
from wavegrity.dynamics.run import simulate
from wavegrity.errors import InputError
from wavegrity.io import write_netcdf
from wavegrity.plots.animation import animate_run, ffmpeg_executable, frame_times

ROOT = Path(__file__).resolve().parents[1]


def _case_path(name: str) -> Path:
    for folder in (ROOT / "src" / "wavegrity" / "examples", ROOT / "examples"):
        if (folder / f"{name}.toml").exists():
            return folder / f"{name}.toml"
    raise FileNotFoundError(name)


def _run(tmp_path_factory, name: str, duration: float):
    case = load_case(_case_path(name), {"simulation.duration": duration})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a short run has not settled, and says so
        ds = simulate(case)
    path = tmp_path_factory.mktemp(name) / "run.nc"
    write_netcdf(ds, path)
    return path, ds, case


@pytest.fixture(scope="module")
def tensegrity(tmp_path_factory):
    return _run(
        tmp_path_factory, "thesis_tensegrity", 12.0
    )  # two wave periods: a shorter run has no full period to measure


@pytest.fixture(scope="module")
def heave(tmp_path_factory):
    return _run(tmp_path_factory, "thesis_heave", 12.0)


def _gif(path: Path):
    with Image.open(path) as im:
        frames, size, duration = im.n_frames, im.size, im.info.get("duration")
        im.seek(frames // 2)
        middle = np.asarray(im.convert("RGB"))
    return frames, size, duration, middle


def _animate(run, case_name, out, options: str) -> list[str]:
    """The command line `animate RUN --case <bundled case> --out OUT` plus ``options``."""
    return ["animate", str(run), "--case", str(_case_path(case_name)), "--out", str(out), *options.split()]


def test_gif_frames_and_size(tensegrity, tmp_path, capsys):
    run, ds, case = tensegrity
    out = tmp_path / "run.gif"
    rc = main(_animate(run, "thesis_tensegrity", out, "--fps 5 --t-start 1 --t-end 3 --dpi 50 --json"))
    assert rc == 0
    frames, (w, h), duration, middle = _gif(out)
    assert frames == 11  # 1 to 3 s at 5 frames/s, both ends
    assert w == 350  # 7 in at 50 dpi
    assert 150 <= h <= 280
    assert duration == 200  # ms: plays in real time
    assert middle.std() > 10  # something is drawn
    assert '"frames": 11' in capsys.readouterr().out


def test_case_from_the_run_attribute(tensegrity, tmp_path, monkeypatch):
    """Without --case, the run's `case` attribute names the file, found beside the run if not from here."""
    run, ds, case = tensegrity
    moved = ds.copy()
    moved.attrs["case"] = "my_case.toml"
    write_netcdf(moved, tmp_path / "r.nc")
    shutil.copy(_case_path("thesis_tensegrity"), tmp_path / "my_case.toml")
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path / "elsewhere")
    assert main(["animate", str(tmp_path / "r.nc"), "--out", "a.gif", "--fps", "1", "--dpi", "30"]) == 0
    assert _gif(tmp_path / "elsewhere" / "a.gif")[0] == 13  # the whole run, 0 to 12 s, at 1 frame/s


def _render(anim, path: Path) -> None:
    from matplotlib.animation import PillowWriter

    anim.save(str(path), writer=PillowWriter(fps=2), dpi=20)  # draws every frame; the artists keep the last


def test_slack_ties_drawn_dashed_red(tmp_path):
    """A tie shorter than its free length is drawn as a dashed red line, a taut one as a spring."""
    case = load_case(
        _case_path("thesis_tensegrity"),
        {"simulation.duration": 12.0, "ties.free_length_a": 9.0, "ties.free_length_b": 3.0},
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ds = simulate(case)
    fig, anim, n = animate_run(ds, case, fps=1)
    _render(anim, tmp_path / "slack.gif")
    lines = {ln.get_label(): ln for ln in fig.axes[0].get_lines()}
    a, b = lines["tie A"], lines["tie B"]
    assert float(ds.la.max()) < 9.0 and float(ds.lb.isel(time=-1)) > 3.0  # A slack throughout, B taut at the end
    assert a.get_linestyle() == "--" and a.get_color() == "red" and len(a.get_xdata()) == 2
    assert b.get_linestyle() == "-" and len(b.get_xdata()) > 10
    assert "slack: tie A" in fig.texts[0].get_text()


def test_heave_run_draws_float_and_surface_only(heave, tmp_path):
    run, ds, case = heave
    out = tmp_path / "heave.gif"
    assert main(_animate(run, "thesis_heave", out, "--fps 4 --t-end 3 --dpi 40")) == 0
    frames, (w, h), _, _ = _gif(out)
    assert frames == 13 and w == 280
    fig, anim, n = animate_run(ds, case, t_end=3.0, fps=4)
    _render(anim, tmp_path / "again.gif")
    labels = {ln.get_label() for ln in fig.axes[0].get_lines()} | {p.get_label() for p in fig.axes[0].patches}
    assert "free surface" in labels and "float" in labels
    assert not any(k in labels for k in ("tie A", "platform", "base"))


def test_frame_times_window():
    import xarray as xr

    ds = xr.Dataset(coords={"time": np.linspace(0, 10, 201)})
    assert np.allclose(frame_times(ds, 2, 4, 10), np.linspace(2, 4, 21))
    assert len(frame_times(ds, None, None, 1)) == 11


@pytest.mark.parametrize(
    "args, words",
    [
        (["--t-start", "-1"], "t_start must lie inside the run"),
        (["--t-end", "99"], "t_end must lie inside the run"),
        (["--t-start", "5", "--t-end", "12.5"], "t_end must lie inside the run"),
        (["--t-start", "3", "--t-end", "2"], "must not be empty"),
        (["--t-start", "2", "--t-end", "2"], "must not be empty"),
        (["--fps", "0"], "fps must be > 0"),
        (["--dpi", "-5"], "dpi must be > 0"),
        (["--out", "run.avi"], "out must end in .gif or .mp4"),
    ],
)
def test_bad_inputs_exit_2_with_one_line(tensegrity, tmp_path, capsys, args, words):
    run, ds, case = tensegrity
    base = ["animate", str(run), "--case", str(_case_path("thesis_tensegrity")), "--out", str(tmp_path / "x.gif")]
    rc = main(base + args)
    err = capsys.readouterr().err
    assert rc == 2
    assert err.count("\n") == 1 and err.startswith("wavegrity: error: ") and words in err, err
    assert not (tmp_path / "x.gif").exists()


def test_wrong_case_and_wrong_files_exit_2(tensegrity, heave, tmp_path, capsys):
    run, ds, case = tensegrity
    other = tmp_path / "other.toml"
    other.write_text(_case_path("thesis_tensegrity").read_text().replace("base_length = 6.0", "base_length = 6.5"))
    cases = [
        (["animate", str(run), "--case", str(other), "--out", str(tmp_path / "x.gif")], "does not match its case"),
        (
            ["animate", str(run), "--case", str(_case_path("thesis_heave")), "--out", str(tmp_path / "x.gif")],
            "is a tensegrity run but its case",
        ),
        (["animate", str(tmp_path / "missing.nc"), "--out", str(tmp_path / "x.gif")], "file not found"),
    ]
    not_nc = tmp_path / "not.nc"
    not_nc.write_text("hello")
    cases.append((["animate", str(not_nc), "--out", str(tmp_path / "x.gif")], "cannot read"))
    for argv, words in cases:
        rc = main(argv)
        err = capsys.readouterr().err
        assert rc == 2 and err.count("\n") == 1 and words in err, (argv, err)


def test_mp4(heave, tmp_path, capsys):
    run, ds, case = heave
    out = tmp_path / "heave.mp4"
    argv = _animate(run, "thesis_heave", out, "--fps 4 --t-end 3 --dpi 41")
    if ffmpeg_executable() is None:
        assert main(argv) == 2
        assert "needs ffmpeg" in capsys.readouterr().err
        return
    assert main(argv) == 0
    data = out.read_bytes()
    assert len(data) > 1000 and data[4:8] == b"ftyp"  # an MP4 container


def test_help_stays_fast():
    """`wavegrity --help` lists animate without importing matplotlib's animation machinery."""
    import subprocess
    import sys

    code = "import sys; from wavegrity.cli import main; main(['--help']); print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert "animate" in out and out.strip().endswith("False")


def test_too_many_frames_are_refused_before_drawing(heave):
    _, ds, _ = heave
    with pytest.raises(InputError, match=r"fps = 1e\+09 frames/s over the .* more than 20000; lower --fps"):
        frame_times(ds, fps=1e9)
