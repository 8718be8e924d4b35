"""tlsph from Python: cases as objects, runs whose outputs are numpy arrays, ensembles in a few
lines (docs/python.md).

    import tlsph
    case = tlsph.Case.load("cases/plate_impact_1d.toml")
    runs = [tlsph.run(case.with_set({"material.copper.damage.spall_strength": s}))
            for s in (1.3e9, 1.4e9, 1.5e9)]
    plt.plot(runs[0].gauges["time"], runs[0].gauges["gauge"])

The concepts and names are those of the ``tlsph`` command (README.md): a case file and its
``--set`` overrides (:class:`Case`), ``tlsph check`` (:meth:`Case.check`), ``tlsph run``
(:func:`run`, :class:`Run`), ``tlsph materials`` (:func:`materials`) and ``tlsph spall``
(:func:`spall`); :func:`ensemble` runs many at once, and :func:`gauge_features` reads a
gauge trace as docs/validation.md does.
"""

from ._errors import CaseError, Error, UnstableError
from ._case import Case
from ._run import Progress, Run, run
from ._ensemble import ensemble
from ._analysis import gauge_features, materials, spall

__all__ = [
    "Case",
    "CaseError",
    "Error",
    "Progress",
    "Run",
    "UnstableError",
    "ensemble",
    "gauge_features",
    "materials",
    "run",
    "spall",
]
