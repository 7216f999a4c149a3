"""Progress bars that move with the work (issue 12, item 6): on a terminal, `sweep` advances per
chunk of configurations and `simulate` per stage; with stderr not a terminal, nothing is drawn."""

import fcntl
import os
import pty
import struct
import subprocess
import sys
import termios
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXE = Path(sys.executable).with_name("wavegrity")


def on_a_terminal(args):
    """Run ``wavegrity args`` with stderr on a pseudo-terminal; return (exit code, what stderr showed)."""
    master, slave = pty.openpty()
    # a real terminal has a size; a fresh pty has 0 columns, in which tqdm draws nothing
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 120, 0, 0))
    proc = subprocess.Popen([str(EXE), *args], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:  # the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    return proc.wait(timeout=300), b"".join(chunks).decode(errors="replace")


def test_sweep_bar_moves_per_chunk():
    code, err = on_a_terminal(
        ["sweep", "examples/thesis_heave.toml", "--vary", "pto.damping=100:5000:60", "--duration", "12"]
    )
    assert code == 0
    counts = {int(part.split("/")[0].split()[-1]) for part in err.split("\r") if "sweep" in part and "/60" in part}
    assert 60 in counts and len(counts - {0, 60}) >= 2, err  # intermediate positions, not 0 then 100 %


def test_simulate_bar_moves_per_stage(tmp_path):
    code, err = on_a_terminal(
        ["simulate", "examples/thesis_heave.toml", "--duration", "12", "--out", str(tmp_path / "r.nc")]
    )
    assert code == 0
    assert (
        "simulate" in err
        and "stage" in err
        and "integrate and check" in err
        and "flags and bounds" in err
        and "write" in err
    )


def test_no_bar_without_a_terminal():
    out = subprocess.run(
        [str(EXE), "sweep", "examples/thesis_heave.toml", "--vary", "pto.damping=100:5000:4", "--duration", "12"],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0 and "config/s" not in out.stderr and "%|" not in out.stderr
