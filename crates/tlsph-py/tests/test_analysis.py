"""The materials library and the spall analysis of a measured trace, against ``tlsph
materials`` and ``tlsph spall``."""

import re

import numpy as np
import pytest

import tlsph
from conftest import CASES


def test_materials_are_those_tlsph_materials_prints(cli):
    library = tlsph.materials()
    printed = cli("materials").stdout
    assert "copper_ofhc" in library and "pmma" in library
    for name, m in library.items():
        assert m["text"] in printed, name
        assert m["name"] == name and m["sources"]
    copper = library["copper_ofhc"]
    assert copper["parameters"]["density"] == pytest.approx(8930.0)
    low, high = copper["typical_spall"]["strength"]
    assert 0 < low < high


def free_surface_trace():
    """A free-surface velocity record of the case with a free surface (dx = 20 um)."""
    case = tlsph.Case.load(CASES / "plate_impact_1d_free_surface.toml").with_set(
        {"discretisation.spacing": "2e-5"})
    run = tlsph.run(case, progress=False)
    name = next(k for k in run.gauges if k != "time")
    return run.gauges["time"], run.gauges[name], run


def test_spall_of_a_trace_is_what_tlsph_spall_prints(cli, tmp_path):
    time, velocity, run = free_surface_trace()
    got = tlsph.spall(time, velocity, material="copper_ofhc", scab_thickness=2.4e-3)
    trace = tmp_path / "shot.csv"
    np.savetxt(trace, np.column_stack([time * 1e6, velocity]), delimiter=",",
               header="time_us,velocity", comments="")
    printed = cli("spall", trace, "--material", "copper_ofhc", "--scab-thickness",
                  "2.4e-3").stdout
    strengths = [float(s) for s in re.findall(r"spall strength ([0-9.]+) GPa", printed)]
    assert strengths == [round(got["spall_strength"] * 1e-9, 3),
                         round(got["spall_strength_kanel"] * 1e-9, 3)]
    assert f"u_max       {got['peak']:.2f} m/s" in printed
    # The run's own analysis reads the same gauge with the same formulas.
    own = tlsph.spall(time, velocity, density=run.spall["density"],
                      sound_speed=run.spall["bulk_sound_speed"])
    assert own["spall_strength"] == pytest.approx(run.spall["spall_strength"], rel=1e-12)


def test_spall_names_what_it_lacks(cli, tmp_path):
    t = np.linspace(0, 1e-6, 50)
    with pytest.raises(tlsph.CaseError, match="the sample's material is needed"):
        tlsph.spall(t, np.sin(t * 1e7))
    with pytest.raises(tlsph.CaseError) as e:
        tlsph.spall(t, np.sin(t * 1e7), material="copper")
    trace = tmp_path / "shot.csv"
    trace.write_text("0,0\n1,1\n2,0\n")
    done = cli("spall", trace, "--material", "copper", check=False)
    assert done.stderr.strip() == f"tlsph: --{e.value}"
    with pytest.raises(tlsph.CaseError, match="density must be a positive number, got -1"):
        tlsph.spall(t, np.sin(t * 1e7), density=-1.0, sound_speed=3940.0)
    with pytest.raises(tlsph.Error, match="needs at least 3 samples"):
        tlsph.spall(t[:2], t[:2], material="copper_ofhc")
