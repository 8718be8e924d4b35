"""Runs: the canonical case run from Python writes what ``tlsph run`` writes, to the byte; a
run without an output directory writes nothing and holds the same values; the progress
callback, Ctrl-C, an instability and the GIL."""

import filecmp
import threading
import time

import numpy as np
import pytest

import tlsph
from conftest import CANONICAL, ctrl_c_after, read_csv, summary_of, untimed

#: The canonical case at 10 um: a few seconds, long enough to be stopped.
AT_10_UM = {"discretisation.spacing": "1e-5"}
#: The canonical case at 20 um: about a second.
AT_20_UM = {"discretisation.spacing": "2e-5"}


def files(directory):
    """Every file under ``directory``, relative to it."""
    return sorted(str(p.relative_to(directory)) for p in directory.rglob("*") if p.is_file())


def assert_same_outputs(a, b):
    """The two output directories hold the same files, each the same to the byte, and the same
    summary but for its timing fields."""
    assert files(a) == files(b)
    for f in files(a):
        if f != "summary.json":
            assert filecmp.cmp(a / f, b / f, shallow=False), f
    assert untimed(summary_of(a)) == untimed(summary_of(b))


@pytest.fixture(scope="module")
def canonical_cli(cli, tmp_path_factory):
    """The canonical case run by ``tlsph run`` as the README runs it."""
    out = tmp_path_factory.mktemp("cli") / "plate_impact_1d"
    cli("run", CANONICAL, "--out", out, "--quiet")
    return out


def test_the_canonical_case_from_python_writes_the_files_of_tlsph_run(canonical_cli, tmp_path):
    out = tmp_path / "plate_impact_1d"
    run = tlsph.run(tlsph.Case.load(CANONICAL), out=out, progress=False)
    assert run.status == "completed" and run.out == out
    assert len(files(out)) > 60
    assert_same_outputs(canonical_cli, out)
    # The arrays are the files' values: in full where the file holds them in full.
    gauges = read_csv(out / "gauges.csv")
    assert gauges.keys() == run.gauges.keys()
    for k in gauges:
        np.testing.assert_array_equal(run.gauges[k], gauges[k])
    xt = read_csv(out / "xt_stress.csv")
    stress = np.column_stack([xt[k] for k in list(xt)[1:]])
    np.testing.assert_allclose(run.xt_stress["stress"], stress, rtol=5e-6)
    np.testing.assert_array_equal(run.xt_stress["x"], [float(k) for k in list(xt)[1:]])
    assert untimed(run.summary) == untimed(summary_of(out))
    # The spall analysis of the window gauge, and the two cuts of the README.
    assert abs(run.spall["spall_strength"] / 1.4e9 - 1) < 0.05
    np.testing.assert_allclose(run.cuts()["X"], [2.565e-3, 2.345e-3], atol=1e-9)


def test_a_run_without_out_writes_nothing_and_holds_what_the_files_hold(cli, tmp_path,
                                                                         monkeypatch):
    case = tlsph.Case.load(CANONICAL).with_set(AT_20_UM)
    here = tmp_path / "cwd"
    here.mkdir()
    monkeypatch.chdir(here)
    run = tlsph.run(case, progress=False)
    assert files(here) == [] and run.out is None
    out = tmp_path / "cli"
    cli("run", CANONICAL, "--set", "discretisation.spacing=2e-5", "--out", out, "--quiet")
    for name, table in [("gauges", run.gauges), ("energy", run.energy), ("faces", run.faces)]:
        for k, column in read_csv(out / f"{name}.csv").items():
            np.testing.assert_array_equal(table[k], column, err_msg=f"{name}.{k}")
    with open(out / "final.csv") as f:
        header = f.readline().strip().split(",")
        rows = [line.strip().split(",") for line in f]
    assert list(run.final) == header
    assert list(run.final["body"]) == [r[1] for r in rows]
    np.testing.assert_array_equal(run.final["damage"], [float(r[-1]) for r in rows])
    assert run.final["id"].dtype == np.int64 and run.faces["cut"].dtype == np.int64
    summary = untimed(summary_of(out))
    assert {k: v for k, v in untimed(run.summary).items() if k != "checkpoint"} == \
        {k: v for k, v in summary.items() if k != "checkpoint"}
    assert run.summary["checkpoint"] == "none"


def test_the_progress_callback_sees_the_run_to_its_end():
    seen = []
    tlsph.run(tlsph.Case.load(CANONICAL).with_set(AT_20_UM), progress=seen.append)
    assert seen and all(isinstance(p, tlsph.Progress) for p in seen)
    assert [p.steps for p in seen] == sorted(p.steps for p in seen)
    assert seen[-1].time == pytest.approx(seen[-1].end_time) == 6e-6


def test_an_exception_of_the_callback_stops_the_run_and_is_raised_with_it(tmp_path):
    def stop_at_1_us(p):
        if p.time > 1e-6:
            raise RuntimeError("enough")
    with pytest.raises(RuntimeError, match="enough") as e:
        tlsph.run(tlsph.Case.load(CANONICAL).with_set(AT_10_UM), out=tmp_path,
                  progress=stop_at_1_us)
    assert e.value.run.status == "interrupted"
    assert summary_of(tmp_path)["status"] == "interrupted"
    assert 1e-6 < e.value.run.gauges["time"][-1] < 6e-6


def test_ctrl_c_stops_the_run_keeps_its_outputs_and_tlsph_continues_it(cli, tmp_path):
    case = tlsph.Case.load(CANONICAL).with_set(AT_10_UM)
    out = tmp_path / "stopped"
    started = time.perf_counter()
    with ctrl_c_after(1.0), pytest.raises(KeyboardInterrupt) as e:
        tlsph.run(case, out=out, progress=False)
    assert time.perf_counter() - started < 3.0
    message = str(e.value)
    assert message.startswith(f"outputs so far are in {out}; continue the run with "
                              f"`tlsph run --restart {out}`: run interrupted at step ")
    stopped = e.value.run
    assert stopped.status == "interrupted" and summary_of(out)["status"] == "interrupted"
    assert (out / "checkpoint.bin").is_file()
    assert 0 < stopped.gauges["time"][-1] < 6e-6
    np.testing.assert_array_equal(stopped.gauges["time"], read_csv(out / "gauges.csv")["time"])
    # The checkpoint the Python run wrote continues in `tlsph run --restart`, to the same
    # results as the run never stopped.
    cli("run", "--restart", out, "--quiet")
    whole = tmp_path / "whole"
    cli("run", CANONICAL, "--set", "discretisation.spacing=1e-5", "--out", whole, "--quiet")
    for f in ["gauges.csv", "energy.csv", "final.csv", "faces.csv", "xt_stress.csv"]:
        assert filecmp.cmp(out / f, whole / f, shallow=False), f


def test_ctrl_c_in_memory_raises_keyboard_interrupt_with_the_run_so_far():
    case = tlsph.Case.load(CANONICAL).with_set(AT_10_UM)
    with ctrl_c_after(1.0), pytest.raises(KeyboardInterrupt, match="interrupted at step") as e:
        tlsph.run(case, progress=False)
    assert e.value.run.status == "interrupted" and e.value.run.out is None
    assert len(e.value.run.final["id"]) == 1950


def test_an_unstable_run_raises_with_its_outputs(cli, tmp_path):
    case = tlsph.Case.load(CANONICAL).with_set({**AT_20_UM, "body.flyer.velocity": [3e4]})
    with pytest.raises(tlsph.UnstableError) as e:
        tlsph.run(case, out=tmp_path / "py", progress=False)
    done = cli("run", CANONICAL, "--set", "discretisation.spacing=2e-5", "--set",
               "body.flyer.velocity=[3e4]", "--out", tmp_path / "py", "--quiet", check=False)
    assert done.stderr.strip() == f"tlsph: {e.value}"
    assert "(the particle has inverted)" in str(e.value)
    assert e.value.run.status == "unstable"


def test_the_run_releases_the_gil_while_it_steps():
    case = tlsph.Case.load(CANONICAL).with_set(AT_10_UM)
    worker = threading.Thread(target=tlsph.run, args=(case,), kwargs={"progress": False})
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.01)
    worker.join()
    # This thread went on every 10 ms while the other ran, seconds long.
    assert ticks[-1] - ticks[0] > 1.0
    assert np.diff(ticks).max() < 0.5


def test_threads_must_be_at_least_one():
    with pytest.raises(ValueError, match="threads must be at least 1"):
        tlsph.run(tlsph.Case.load(CANONICAL), threads=0)
