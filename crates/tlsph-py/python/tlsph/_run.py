"""Runs: ``tlsph.run(case)`` steps a case as ``tlsph run`` does and returns its outputs as
numpy arrays (docs/python.md)."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Callable, NamedTuple, Optional, Union

from . import _tlsph
from ._case import Case, PathLike, memory_bytes


class Progress(NamedTuple):
    """How far a run is, as a progress callback sees it."""

    #: Simulated time (s).
    time: float
    #: End time of the run (s).
    end_time: float
    #: Steps so far.
    steps: int


class Run:
    """The outputs of one run, in memory, with the values of the files ``tlsph run`` writes.

    The histories are sampled every ``output.history_interval``; the tables are those of the
    end of the run (or of where it stopped). Every array is a numpy array, in SI units, tension
    positive.
    """

    def __init__(self, case: Case, out: Optional[Path], data: dict):
        #: The case that ran.
        self.case: Case = case
        #: The output directory, or ``None`` where nothing was written.
        self.out: Optional[Path] = out
        #: ``gauges.csv``: ``"time"`` and each gauge by its name.
        self.gauges: dict = data["gauges"]
        #: ``energy.csv``: ``"time"``, ``"kinetic"``, ``"internal"``, ``"total"`` (J per unit
        #: area in 1D, per unit length in 2D).
        self.energy: dict = data["energy"]
        #: ``xt_stress.csv``: ``"time"`` (n,), ``"x"`` (m,), the reference position of each
        #: column of lattice layers, and ``"stress"`` (n, m), their mean ``sigma_xx``, in full
        #: precision (the file holds six significant digits).
        self.xt_stress: dict = data["xt_stress"]
        #: ``xt_damage.csv``: ``"time"``, ``"x"`` and ``"damage"`` (n, m), the largest damage of
        #: each column.
        self.xt_damage: dict = data["xt_damage"]
        #: ``final.csv``: one entry per particle, ``"id"``, ``"body"`` (names), ``"X"`` ...,
        #: ``"x"`` ..., ``"vx"`` ..., ``"stress_xx"``, ``"pressure"``, ``"plastic_strain"``,
        #: ``"damage"``.
        self.final: dict = data["final"]
        #: ``faces.csv``: every cell face with damage, ``"face"``, the reference centre
        #: ``"X"`` ..., the face normal ``"Nx"`` ..., the opening direction ``"nx"`` ...,
        #: ``"opening"``, ``"damage"``, ``"cut"`` (0/1), ``"cut_time"``; ``None`` where the run
        #: has no cell faces.
        self.faces: Optional[dict] = data["faces"]
        #: ``cracks.csv``: the lattice planes with damage, ``"plane"``, ``"X"``, ``"opening"``,
        #: ``"damage"``, ``"cut"``, ``"cut_time"``.
        self.cracks: dict = data["cracks"]
        #: ``summary.json``: status, particles, bonds, steps, wall time, energy error, the spall
        #: analysis, ...
        self.summary: dict = data["summary"]

    @property
    def spall(self) -> Optional[dict]:
        """The spall analysis of the run (``summary.json``'s ``spall`` block,
        docs/spall-analysis.md): ``spall_strength`` (Pa), ``peak``, ``pullback_minimum``, their
        times, ...; ``None`` where the run shows no spall (``summary["spall_note"]`` says
        why)."""
        return self.summary.get("spall")

    @property
    def status(self) -> str:
        """``"completed"``, ``"unstable"`` or ``"interrupted"``."""
        return self.summary["status"]

    def cuts(self) -> dict:
        """The cut cell faces (the rows of ``faces.csv`` with ``cut = 1``), or where the run
        has no faces the cut lattice planes of ``cracks.csv``, in the order they were cut:
        the columns of the table, each an array."""
        table = self.faces if self.faces is not None else self.cracks
        keep = table["cut"] == 1
        order = table["cut_time"][keep].argsort(kind="stable")
        return {k: v[keep][order] for k, v in table.items()}

    def __repr__(self) -> str:
        s = self.summary
        return (f"<tlsph.Run {self.case.origin} {s['status']}: {s['particles']} particles, "
                f"{s['steps']} steps, {s['wall_time_s']:.2f} s>")


def run(case: Case, threads: Optional[int] = None, out: Optional[PathLike] = None,
        progress: Union[bool, Callable[[Progress], Any]] = True, *, plots: bool = True,
        keep_checkpoint: bool = False, memory_limit: Union[None, int, str] = None,
        _stop: Optional[Any] = None) -> Run:
    """Runs ``case`` to its end time and returns its outputs (:class:`Run`).

    ``threads``: worker threads (default: one per 1,500 bonds, at most the cores, as
    ``tlsph run``; the results do not depend on it). ``out``: an output directory, into which
    the run writes what ``tlsph run --out OUT`` writes, the same files to the byte (``plots``:
    the figures too; ``keep_checkpoint``: as ``--keep-checkpoint``); without it nothing is
    written to disk. ``progress``: ``True`` shows the ``tlsph`` command's progress bar where
    stderr is a terminal, ``False`` nothing, and a callable is called with a :class:`Progress`
    ten times a second and at the end. ``memory_limit``: as ``--memory-limit`` (bytes or
    ``"64GB"``).

    The GIL is released while the run steps. Ctrl-C stops the run as it stops ``tlsph run``:
    the outputs so far are written and completed (with ``out``, and a checkpoint for ``tlsph
    run --restart OUT``), and ``KeyboardInterrupt`` is raised, its ``run`` holding them. A run
    that becomes unstable raises :class:`tlsph.UnstableError`, an exception of the callback
    stops the run and is raised again, each with ``run``. A case error raises
    :class:`tlsph.CaseError` before anything runs.
    """
    if not isinstance(case, Case):
        raise TypeError(f"run: a tlsph.Case is needed, got {type(case).__name__}")
    out_dir = None if out is None else Path(os.fspath(out))
    callback = None
    if callable(progress):
        def callback(time: float, end_time: float, steps: int) -> None:
            progress(Progress(time, end_time, steps))
    data = _tlsph.run(case.text, case.origin, list(case.given), threads,
                      None if out_dir is None else str(out_dir), progress is True, callback,
                      _stop, plots, keep_checkpoint, memory_bytes(memory_limit))
    result = Run(case, out_dir, data)
    stopped = data["raise"]
    if stopped is not None:
        stopped.run = result
        raise stopped
    return result
