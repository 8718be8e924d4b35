"""Ensembles: the runs of a case over a set of overrides, in parallel over threads (the runs
release the GIL) or processes; each run is the one ``tlsph.run`` gives (docs/python.md)."""

from __future__ import annotations

import concurrent.futures as futures
import itertools
import multiprocessing
import os
import sys
import time
from pathlib import Path
from typing import Any, List, Mapping, Optional, Sequence, Union

from . import _tlsph
from ._case import Case, PathLike
from ._errors import UnstableError
from ._run import Run, run


def combinations(values: Union[Mapping[str, Sequence[Any]], Sequence[Mapping[str, Any]]]
                 ) -> List[dict]:
    """The overrides of each run: of ``{"key": [v1, v2], ...}`` every combination (the last
    key varying fastest, as ``itertools.product``), of a list of ``{key: value}`` dicts each
    dict."""
    if isinstance(values, Mapping):
        keys = list(values)
        for key in keys:
            if isinstance(values[key], (str, bytes)) or not hasattr(values[key], "__iter__"):
                raise TypeError(f"ensemble: `{key}` needs a list of values, "
                                f"got {values[key]!r}")
        return [dict(zip(keys, combo)) for combo in itertools.product(*values.values())]
    return [dict(v) for v in values]


def _one(case: Case, threads: int, out: Optional[str], plots: bool, stop: Any) -> Run:
    """One run of the ensemble; a run that became unstable is returned as it stopped."""
    try:
        return run(case, threads=threads, out=out, progress=False, plots=plots, _stop=stop)
    except UnstableError as e:
        return e.run


def _in_process(case: Case, threads: int, out: Optional[str], plots: bool) -> Run:
    """:func:`_one` in a worker process (which takes Ctrl-C itself)."""
    return _one(case, threads, out, plots, None)


def ensemble(case: Case,
             values: Union[Mapping[str, Sequence[Any]], Sequence[Mapping[str, Any]]],
             workers: Optional[int] = None, *, threads: Optional[int] = None,
             backend: str = "threads", out: Optional[PathLike] = None, plots: bool = False,
             progress: bool = False) -> List[Run]:
    """Runs ``case`` with each set of overrides of ``values`` and returns the runs in that
    order.

    ``values``: ``{"key": [v1, v2], ...}`` runs every combination of the values (the last key
    varying fastest), a list of ``{key: value}`` dicts runs each (a one-at-a-time study); the
    values are those of :meth:`Case.with_set`, and every case is checked before any runs.
    ``workers``: runs at once (default: as many as cores, at most the runs); ``threads``:
    worker threads of each run (default: the cores shared among the workers, at least one).
    ``backend``: ``"threads"`` (the runs release the GIL while they step) or ``"processes"``
    (spawned worker processes). ``out``: a directory, into which run ``k`` writes what ``tlsph
    run`` writes, in ``out/NNN`` (``000``, ``001``, ...; ``plots``: with the figures); without it
    nothing is written. ``progress``: one line on stderr per finished run.

    Each run is deterministic: it equals the run of ``tlsph.run`` on the same case, whatever the
    workers and threads. A run that becomes unstable is returned with ``status`` ``"unstable"``.
    Ctrl-C stops every run as it stops one (outputs so far kept) and raises
    ``KeyboardInterrupt``, whose ``runs`` holds the runs that ended (finished or stopped).
    """
    sets = combinations(values)
    cases = [case.with_set(s) for s in sets]
    if not cases:
        return []
    cores = os.cpu_count() or 1
    workers = max(1, min(workers or cores, len(cases)))
    threads = threads or max(1, cores // workers)
    dirs = [None if out is None else str(Path(os.fspath(out)) / f"{k:03d}")
            for k in range(len(cases))]
    started = time.perf_counter()

    def report(k: int, r: Run) -> None:
        if progress:
            what = ", ".join(f"{key}={value}" for key, value in sets[k].items()) or "as given"
            print(f"tlsph.ensemble: run {k + 1}/{len(cases)} {r.status} ({what}) at "
                  f"{time.perf_counter() - started:.1f} s", file=sys.stderr, flush=True)

    if backend == "threads":
        stop = _tlsph.StopFlag()
        pool: futures.Executor = futures.ThreadPoolExecutor(max_workers=workers)
        submit = [pool.submit(_one, c, threads, d, plots, stop) for c, d in zip(cases, dirs)]
    elif backend == "processes":
        stop = None
        context = multiprocessing.get_context("spawn")
        pool = futures.ProcessPoolExecutor(max_workers=workers, mp_context=context)
        submit = [pool.submit(_in_process, c, threads, d, plots) for c, d in zip(cases, dirs)]
    else:
        raise ValueError(f"ensemble: backend is \"threads\" or \"processes\", got {backend!r}")
    runs: List[Run] = []
    try:
        for k, f in enumerate(submit):
            runs.append(f.result())
            report(k, runs[-1])
    except KeyboardInterrupt as e:
        if stop is not None:
            stop.set()
        for f in submit:
            f.cancel()
        futures.wait(submit)
        ended = []
        for f in submit:
            if f.cancelled():
                continue
            error = f.exception()
            r = getattr(error, "run", None) if error is not None else f.result()
            if r is not None:
                ended.append(r)
        interrupt = KeyboardInterrupt(f"ensemble interrupted: {len(ended)} of {len(cases)} "
                                      f"runs ended (finished or stopped)")
        interrupt.runs = ended
        raise interrupt from e
    except BaseException:
        # Another failure: the runs still going stop, as on Ctrl-C, and it is raised.
        if stop is not None:
            stop.set()
        for f in submit:
            f.cancel()
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    return runs
