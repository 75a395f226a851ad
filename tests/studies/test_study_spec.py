"""Tests of lfckit.studies.spec: the study spec, its errors, the study file."""

from __future__ import annotations

import datetime
import math
import textwrap
from pathlib import Path

import pytest
from study_toys import small_spec

import lfckit.config.case  # noqa: F401  (registers the union tags of case files)
from lfckit.errors import ConfigError
from lfckit.studies import StudySpec, load_study

# ---------------------------------------------------------------------------- spec


@pytest.mark.parametrize(
    ("change", "field", "words"),
    [
        ({"runs": 0}, "study.runs", "greater than or equal to 1"),
        ({"runs": "3"}, "study.runs", "valid integer"),
        ({"runs": 2.0}, "study.runs", "valid integer"),
        ({"pop": True}, "study.pop", "valid integer"),
        ({"seed": -1}, "study.seed", "greater than or equal to 0"),
        ({"iters": 0}, "study.iters", "greater than or equal to 1"),
        ({"optimizers": []}, "study.optimizers", "at least 1"),
        ({"optimizers": ["ga", "ga"]}, "study.optimizers[2]", "listed twice"),
        ({"optimizers": ["g a"]}, "study.optimizers[1]", "not a valid optimizer name"),
        ({"optimizers": "ga"}, "study.optimizers", "valid tuple"),
        ({"options": {"de": {}}}, "study.options.de", "not one of the optimizers"),
        ({"options": {"ga": {"x": math.inf}}}, "study.options.ga.x", "finite"),
        ({"grid": []}, "study.grid", "empty"),
        ({"grid": [{"when": datetime.date(2024, 1, 1)}]}, "study.grid[1].when", "JSON value"),
        ({"name": ""}, "study.name", "at least 1"),
        ({"bogus": 1}, "study.bogus", "unknown key 'bogus'"),
    ],
)
def test_spec_errors_name_the_field(change, field, words):
    with pytest.raises(ConfigError) as info:
        small_spec(**change)
    assert info.value.field == field
    assert words in str(info.value)


def test_spec_missing_key_named():
    with pytest.raises(ConfigError) as info:
        StudySpec(name="x", case="c", optimizers=["ga"], runs=1, seed=0, pop=1)
    assert info.value.field == "study.iters"
    assert "missing" in str(info.value)


def test_spec_is_frozen():
    spec = small_spec()
    with pytest.raises(Exception, match="frozen"):
        spec.runs = 5


def write_study_file(folder: Path, body: str, case: str = "cases/case1.toml") -> Path:
    (folder / "cases").mkdir(exist_ok=True)
    (folder / "cases" / "case1.toml").write_text("[tune]\n")
    path = folder / "study.toml"
    path.write_text(
        textwrap.dedent(f"""\
        [study]
        name = "case1"
        case = "{case}"
        optimizers = ["ga", "pso", "wca"]
        runs = 10
        seed = 2024
        pop = 50
        iters = 50
        """)
        + textwrap.dedent(body)
    )
    return path


def test_load_study_resolves_case_against_study_file(tmp_path, monkeypatch):
    path = write_study_file(
        tmp_path,
        """
        [study.options.wca]
        n_sr = 4

        [[study.grid]]
        load = 0.01

        [[study.grid]]
        load = 0.02
        """,
    )
    monkeypatch.chdir("/")
    spec = load_study(path)
    assert spec.case == "cases/case1.toml"  # kept as given
    assert spec.case_path() == (tmp_path / "cases" / "case1.toml").resolve()
    assert spec.options == {"wca": {"n_sr": 4}}
    assert spec.grid == ({"load": 0.01}, {"load": 0.02})
    assert spec.n_tasks() == 60
    assert spec.source == path.resolve()


@pytest.mark.parametrize(
    ("body", "field", "words"),
    [
        ("bogus = 1\n", "study.bogus", "unknown key 'bogus'"),
        ("[other]\nx = 1\n", "other", "unknown key 'other'"),
        ("[study.options.ga]\nwhen = 2024-01-01\n", "study.options.ga.when", "JSON value"),
    ],
)
def test_load_study_errors(tmp_path, body, field, words):
    path = write_study_file(tmp_path, body)
    with pytest.raises(ConfigError) as info:
        load_study(path)
    assert info.value.field == field
    assert words in str(info.value)
    assert str(path) in str(info.value)


def test_load_study_missing_case_and_bad_toml(tmp_path):
    path = write_study_file(tmp_path, "", case="nowhere.toml")
    with pytest.raises(ConfigError) as info:
        load_study(path)
    assert info.value.field == "study.case"
    assert "nowhere.toml" in str(info.value)
    bad = tmp_path / "bad.toml"
    bad.write_text("[study\n")
    with pytest.raises(ConfigError, match="invalid TOML"):
        load_study(bad)
    with pytest.raises(ConfigError, match="not found"):
        load_study(tmp_path / "missing.toml")
    empty = tmp_path / "empty.toml"
    empty.write_text("")
    with pytest.raises(ConfigError, match="file is empty"):
        load_study(empty)
    empty.write_text("# no table\n")
    with pytest.raises(ConfigError, match=r"missing \[study\] table") as info:
        load_study(empty)
    assert info.value.field == "study"


def test_load_study_reads_files_like_case_files(tmp_path):
    """One TOML reader (lfckit.config.toml): a folder or bytes that are no UTF-8 are errors."""
    latin = tmp_path / "latin.toml"
    latin.write_bytes('[study]\nname = "caf\xe9"\n'.encode("latin-1"))
    with pytest.raises(ConfigError, match="not UTF-8") as info:
        load_study(latin)
    assert info.value.source == str(latin)
    with pytest.raises(ConfigError, match="directory"):
        load_study(tmp_path)


# ---------------------------------------------------------------------------- list entries from 1


@pytest.mark.parametrize(
    ("change", "field", "words"),
    [
        ({"optimizers": ["ga", 3]}, "study.optimizers[2]", "valid string"),
        ({"optimizers": ["ga", ".x"]}, "study.optimizers[2]", "not a valid optimizer name"),
        ({"grid": [{"a": 1}, {"b": math.nan}]}, "study.grid[2].b", "finite"),
        ({"grid": [{"a": [1.0, math.inf]}]}, "study.grid[1].a[2]", "finite"),
        # a key that is also a union tag of case files ("step") stays in the path
        (
            {"options": {"ga": {"step": [0, {"w": math.inf}]}}},
            "study.options.ga.step[2].w",
            "finite",
        ),
    ],
)
def test_spec_errors_number_list_entries_from_1(change, field, words):
    with pytest.raises(ConfigError) as info:
        small_spec(**change)
    assert info.value.field == field
    assert words in info.value.reason


def test_study_file_error_in_the_second_entry_says_2(tmp_path):
    path = write_study_file(tmp_path, "")
    path.write_text(path.read_text().replace('["ga", "pso", "wca"]', '["ga", "p so", "wca"]'))
    with pytest.raises(ConfigError) as info:
        load_study(path)
    assert info.value.field == "study.optimizers[2]"
    assert str(info.value).startswith(f"{path}: study.optimizers[2]: 'p so' is not a valid")


def test_case_may_be_a_builtin_example_name(tmp_path, monkeypatch):
    # before: "case file 'paper-tune-pid' not found"; `lfckit tune` accepts the name
    from lfckit.examples import example_path

    path = write_study_file(tmp_path, "", case="paper-tune-pid")
    monkeypatch.chdir("/")
    spec = load_study(path)
    assert spec.case == "paper-tune-pid"
    assert spec.case_path() == example_path("paper-tune-pid").resolve()


def test_a_file_next_to_the_study_wins_over_an_example_name(tmp_path):
    (tmp_path / "paper-tune-pid").write_text("[tune]\n")
    path = write_study_file(tmp_path, "", case="paper-tune-pid")
    assert load_study(path).case_path() == (tmp_path / "paper-tune-pid").resolve()


def test_case_that_is_a_folder_says_so(tmp_path):
    path = write_study_file(tmp_path, "", case=".")
    with pytest.raises(ConfigError, match="is a folder, not a case file") as info:
        load_study(path)
    assert info.value.field == "study.case" and "paper-tune-pid" in info.value.reason


def test_name_defaults_to_the_file_stem(tmp_path):
    path = write_study_file(tmp_path, "")
    path.write_text(path.read_text().replace('name = "case1"\n', ""))
    renamed = path.rename(tmp_path / "table-3.toml")
    assert load_study(renamed).name == "table-3"
