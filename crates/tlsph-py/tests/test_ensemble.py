"""Ensembles: the runs of ``tlsph.ensemble`` are the runs of a loop of ``tlsph.run``, over
threads and over processes; Ctrl-C stops them all."""

import numpy as np
import pytest

import tlsph
from conftest import CANONICAL, ctrl_c_after, untimed

COARSE = {"discretisation.spacing": "2e-5", "time.end": "3e-6"}
VALUES = {"material.copper.damage.spall_strength": [1.3e9, 1.5e9],
          "body.flyer.velocity": [[300.0], [308.0]]}


def assert_same_run(a, b):
    """The same outputs, every array to the bit, the same summary but for its timing and its
    threads."""
    for name in ["gauges", "energy", "final", "faces", "cracks", "xt_stress", "xt_damage"]:
        x, y = getattr(a, name), getattr(b, name)
        assert x.keys() == y.keys(), name
        for k in x:
            np.testing.assert_array_equal(x[k], y[k], err_msg=f"{name}.{k}")
    drop = lambda s: {k: v for k, v in untimed(s).items() if k != "threads"}
    assert drop(a.summary) == drop(b.summary)


@pytest.fixture(scope="module")
def case():
    return tlsph.Case.load(CANONICAL).with_set(COARSE)


@pytest.fixture(scope="module")
def loop(case):
    """The runs of the combinations, one after the other."""
    return [tlsph.run(case.with_set({"material.copper.damage.spall_strength": s,
                                     "body.flyer.velocity": v}), progress=False)
            for s in [1.3e9, 1.5e9] for v in [[300.0], [308.0]]]


def test_the_ensemble_over_threads_is_the_loop(case, loop):
    runs = tlsph.ensemble(case, VALUES, workers=2)
    assert len(runs) == 4
    assert [r.case.given[-2:] for r in runs] == [r.case.given[-2:] for r in loop]
    for a, b in zip(runs, loop):
        assert_same_run(a, b)
    # The combinations differ: the faster flyer has the higher peak.
    assert runs[1].gauges["gauge"].min() < runs[0].gauges["gauge"].min()


def test_the_ensemble_over_processes_is_the_loop(case, loop):
    runs = tlsph.ensemble(case, [{"material.copper.damage.spall_strength": 1.5e9,
                                  "body.flyer.velocity": [308.0]},
                                 {"material.copper.damage.spall_strength": 1.3e9,
                                  "body.flyer.velocity": [300.0]}],
                          workers=2, backend="processes")
    assert_same_run(runs[0], loop[3])
    assert_same_run(runs[1], loop[0])


def test_every_case_of_the_ensemble_is_checked_before_any_runs(case):
    with pytest.raises(tlsph.CaseError, match="did you mean `spall_strength`"):
        tlsph.ensemble(case, {"material.copper.damage.spall_strenght": [1e9, 2e9]})


def test_ctrl_c_stops_every_run_of_the_ensemble(tmp_path):
    case = tlsph.Case.load(CANONICAL).with_set({"discretisation.spacing": "1e-5"})
    interrupted = pytest.raises(KeyboardInterrupt, match="ensemble interrupted")
    with ctrl_c_after(1.0), interrupted as e:
        tlsph.ensemble(case, {"body.flyer.velocity": [[300.0], [304.0], [308.0]]}, workers=2,
                       out=tmp_path)
    stopped = [r for r in e.value.runs if r.status == "interrupted"]
    assert len(stopped) == 2
    for r in stopped:
        assert (r.out / "checkpoint.bin").is_file()
    assert not (tmp_path / "002").exists()
