"""What the tests of the Python module share: the repository, its cases, and the ``tlsph``
command they compare with (``$TLSPH``, else ``target/release/tlsph`` of the checkout, built by
``cargo build --release -p tlsph-cli``)."""

import contextlib
import json
import os
import signal
import subprocess
import threading
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]
CASES = ROOT / "cases"
CANONICAL = CASES / "plate_impact_1d.toml"

#: The fields of summary.json that time the run or the process; the rest must be equal.
TIMING = {"wall_time_s", "wall_time_total_s", "particle_steps_per_s", "peak_memory_bytes"}


@pytest.fixture(scope="session")
def tlsph_bin() -> Path:
    """The ``tlsph`` command of the checkout."""
    path = Path(os.environ.get("TLSPH", ROOT / "target" / "release" / "tlsph"))
    if not path.is_file():
        pytest.fail(f"no tlsph command at {path}: build it with `cargo build --release -p "
                    f"tlsph-cli` or name it in $TLSPH")
    return path


@pytest.fixture(scope="session")
def cli(tlsph_bin):
    """Runs ``tlsph ARGS`` in the repository; returns the completed process (text)."""
    def run(*args, check=True):
        done = subprocess.run([str(tlsph_bin), *map(str, args)], cwd=ROOT, text=True,
                              capture_output=True)
        if check and done.returncode != 0:
            pytest.fail(f"tlsph {' '.join(map(str, args))}: {done.stderr}")
        return done
    return run


def untimed(summary: dict) -> dict:
    """A summary without its timing fields."""
    return {k: v for k, v in summary.items() if k not in TIMING}


def read_csv(path: Path) -> dict:
    """A numeric CSV file of a run as ``{column: array}``."""
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, k] for k, name in enumerate(header)}


def summary_of(directory: Path) -> dict:
    """The run's summary.json."""
    return json.loads((directory / "summary.json").read_text())


@contextlib.contextmanager
def ctrl_c_after(seconds: float):
    """Sends this process SIGINT after ``seconds``, as Ctrl-C at a terminal does, with
    Python's own handler installed for it (a process started in the background by a shell
    script starts with SIGINT ignored, and Python then installs none)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(seconds, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    try:
        yield
    finally:
        timer.cancel()
        signal.signal(signal.SIGINT, previous)
