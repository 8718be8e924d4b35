"""Cases: loading, the overrides of ``--set`` and their errors, the check, each against what
the ``tlsph`` command says of the same case."""

import pickle

import pytest

import tlsph
from conftest import CANONICAL, CASES


def cli_message(done) -> str:
    """The error the command printed, without its ``tlsph: `` prefix."""
    lines = [l for l in done.stderr.splitlines() if l.startswith("tlsph: ")
             and not l.startswith("tlsph: warning: ")]
    assert done.returncode == 1 and len(lines) == 1, done.stderr
    return lines[0][len("tlsph: "):]


def test_a_case_loads_with_its_title_dimension_and_table():
    case = tlsph.Case.load(CANONICAL)
    assert case.dimension == 1
    assert case.title.startswith("Cu flyer at 304 m/s")
    assert case.table["discretisation"]["spacing"] == 5e-6
    assert case.overrides == () and case.warnings == []
    same = tlsph.Case.from_toml(CANONICAL.read_text(), str(CANONICAL))
    assert same == case and hash(same) == hash(case)


def test_with_set_takes_the_values_of_set_and_returns_a_new_case():
    case = tlsph.Case.load(CANONICAL)
    changed = case.with_set({"discretisation.spacing": 1e-5, "body.flyer.velocity": [250.0],
                             "discretisation.kernel": "wendland_c2"})
    assert changed.given == ("discretisation.spacing=1e-05", "body.flyer.velocity=[250.0]",
                             "discretisation.kernel=wendland_c2")
    assert changed.table["discretisation"]["spacing"] == 1e-5
    assert changed.table["discretisation"]["kernel"] == "wendland_c2"
    assert changed.table["body"][0]["velocity"] == [250.0]
    assert case.table["discretisation"]["spacing"] == 5e-6
    # A string is the text of the command line, as `--set KEY=VALUE` takes it.
    text = case.with_set({"body.flyer.velocity": "[250.0]"})
    assert text.table["body"][0]["velocity"] == [250.0]
    assert pickle.loads(pickle.dumps(changed)) == changed


@pytest.mark.parametrize("key, value, cli_value", [
    ("discretisation.spacng", 1e-5, "1e-5"),
    ("time.end", "6us", "6us"),
    ("body.nobody.velocity", [1.0], "[1.0]"),
    ("body.velocity", [1.0], "[1.0]"),
    ("material.copper.damage.spall_strength", -1.0, "-1.0"),
    ("material.copper.preset", "unobtainium", "unobtainium"),
])
def test_a_bad_override_raises_the_message_of_the_command(cli, key, value, cli_value):
    with pytest.raises(tlsph.CaseError) as e:
        tlsph.Case.load(CANONICAL).with_set({key: value})
    done = cli("check", CANONICAL, "--set", f"{key}={cli_value}", check=False)
    assert str(e.value) == cli_message(done)
    assert isinstance(e.value, ValueError)


def test_a_case_error_names_its_key():
    with pytest.raises(tlsph.CaseError) as e:
        tlsph.Case.load(CANONICAL).with_set({"discretisation.spacng": 1e-5})
    assert e.value.key == "discretisation.spacng"
    assert "did you mean `spacing`" in str(e.value)


def test_a_syntax_error_and_a_missing_file_raise_the_message_of_the_command(cli, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(CANONICAL.read_text().replace("end = 6.0e-6", "end = = 6.0e-6"))
    with pytest.raises(tlsph.CaseError) as e:
        tlsph.Case.load(bad)
    assert str(e.value) == cli_message(cli("check", bad, check=False))
    assert "line 5" in str(e.value)
    missing = tmp_path / "missing.toml"
    with pytest.raises(tlsph.Error) as e:
        tlsph.Case.load(missing)
    assert str(e.value) == cli_message(cli("check", missing, check=False))


def test_a_value_python_cannot_write_as_toml_names_its_key():
    with pytest.raises(TypeError, match="--set time.end"):
        tlsph.Case.load(CANONICAL).with_set({"time.end": {"a": 1}})


@pytest.mark.parametrize("name", ["plate_impact_1d", "plate_impact_1d_seed_literal",
                                  "plate_impact_2d_turned"])
def test_check_is_what_tlsph_check_prints(cli, name):
    path = CASES / f"{name}.toml"
    got = tlsph.Case.load(path).check(memory_limit="64GB")
    printed = cli("check", path, "--memory-limit", "64GB").stdout
    assert printed == got["text"] + f"  outputs would go to {got['output_directory']}\n"
    assert got["particles"] == sum(b["particles"] for b in got["bodies"])
    assert got["memory"]["available_bytes"] == 64_000_000_000
    # The estimate counts the particles from the geometry alone (a turned lattice's within one).
    assert abs(got["memory"]["particles"] - got["particles"]) <= 1
    assert got["memory"]["description"] in got["text"]
    assert got["first_time_step"] * got["steps"] >= got["end_time"]


def test_a_case_too_large_for_the_memory_is_refused_as_the_command_refuses_it(cli):
    case = tlsph.Case.load(CANONICAL).with_set({"discretisation.spacing": 1e-9})
    with pytest.raises(tlsph.CaseError) as e:
        case.check(memory_limit=1_000_000)
    done = cli("check", CANONICAL, "--set", "discretisation.spacing=1e-9",
               "--memory-limit", "1000000", check=False)
    assert str(e.value) == cli_message(done)
    assert e.value.key == "discretisation.spacing"
