"""The report's layout: a table of contents that links in Markdown and HTML, one number
format per table, and one Case 1 seed for the report and the shipped study file."""

from __future__ import annotations

import math
import re
import tomllib
from pathlib import Path
from types import SimpleNamespace

import pytest

from lfckit.experiments import report as R
from lfckit.experiments import report_case1 as RC
from lfckit.experiments import tables as T
from lfckit.experiments.case1 import FULL, SEED, case1_specs
from lfckit.experiments.html import markdown_to_html
from lfckit.experiments.markdown import slug, toc
from lfckit.experiments.model import Reproduction

ROOT = Path(__file__).resolve().parents[2]
_NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:e[+-]?\d+)?")


@pytest.fixture(scope="module")
def md(tmp_path_factory):
    rep = Reproduction(out=tmp_path_factory.mktemp("rep"), cases=(2,), quick=True)
    return R.build_markdown(rep), rep.out


def test_the_report_starts_with_a_table_of_contents(md):
    text, _ = md
    body = text.split("## Contents", 1)[1]
    headings = re.findall(r"^## (.+)$", body, flags=re.M)
    links = re.findall(r"^- \[(.+?)\]\(#(.+?)\)$", body, flags=re.M)
    assert len(headings) >= 4
    assert [h for h, _ in links] == headings
    assert text.index("## Contents") < text.index("## Summary")


def test_every_contents_link_has_its_anchor_in_the_html(md):
    text, base = md
    page = markdown_to_html(text, base)
    ids = set(re.findall(r'<h[23] id="([^"]+)"', page))
    targets = re.findall(r'<a href="#([^"]+)"', page)
    assert targets and set(targets) <= ids


def test_repeated_headings_get_distinct_anchors():
    page = "## Notes\n\n### Notes\n\n## Notes\n"
    links = re.findall(r"\(#(.+?)\)", toc(page))
    assert links == ["notes", "notes-1", "notes-2"]
    assert slug("Table 5: Cases 2–5") == "table-5-cases-25"


def _numbers(line: str) -> list[str]:
    return _NUMBER.findall(line)


def test_a_compared_table_has_one_number_format():
    ours = {
        "GA": {"min": 0.0116012345, "max": 4.17812898, "mean": 2.110134, "std": 2.92458586},
        "PSO": {"min": 0.01161, "max": 1380.1234, "mean": 690.0617, "std": 975.7},
        "WCA": {"min": 0.0116234, "max": 44.6712, "mean": 22.4101, "std": 31.4801},
    }
    rows = [
        line
        for line in T.table_markdown("3", T.table3_cells(ours)).splitlines()
        if line.startswith(("| GA", "| PSO", "| WCA"))
    ]
    assert len(rows) == 3
    for line in rows:
        for tok in _numbers(line):
            assert f"{float(tok):.{T.DIGITS}g}" == tok, (tok, line)


def test_the_tuned_table_has_one_number_format():
    rep = Reproduction(out=Path("."), cases=(1,), quick=False)
    rep.tuned_info = {
        "PID": {"x": {"kp1": 6.66512, "ki1": 5.4721}, "J": 0.0379162, "run": "wca/run_0"},
    }
    row = next(line for line in RC._tuned_md(rep) if line.startswith("| PID"))
    cols = row.split(" | ")
    for tok in _numbers(cols[1]) + [v.split(" = ")[1] for v in cols[3].split(", ")]:
        assert f"{float(tok):.4g}" == tok, tok


def test_the_literal_table_has_one_number_format():
    row = {"amp_df1_last20s": 0.3697, "period_df1_s": 40.3161, "half_periods_200s": ""}
    cells = R._oscillation_cells(row, "amp_df1_last20s", "period_df1_s", None, None)
    assert cells == "0.3697 | 40.32"


def _study_file():
    with (ROOT / "examples" / "paper-case1-study.toml").open("rb") as f:
        return tomllib.load(f)["study"]


def test_the_study_file_has_the_seed_and_budget_of_the_report():
    study = _study_file()
    spec = case1_specs(quick=False)["cdm-opt"]
    assert study["seed"] == spec.seed == SEED
    assert (study["runs"], study["pop"], study["iters"]) == (
        FULL["runs"],
        FULL["pop"],
        FULL["iters"],
    )
    assert sorted(study["optimizers"]) == sorted(spec.optimizers)
    # the same case file, as the study loader resolves it (a built-in example name)
    from lfckit.studies import load_study

    loaded = load_study(ROOT / "examples" / "paper-case1-study.toml")
    assert Path(loaded.case_path()).resolve() == Path(spec.case).resolve()


def test_the_report_states_the_seed_it_ran_with():
    from lfckit.experiments.facts import paper_facts

    facts = paper_facts()
    assert facts.tuning is not None and facts.tuning.seed == _study_file()["seed"]
    case1 = SimpleNamespace(table3=dict, paper_optimum_J=math.nan, studies={})
    rep = Reproduction(out=Path("."), cases=(1,), quick=False, case1=case1, facts=facts)
    assert f"root seed {_study_file()['seed']}" in RC.case1_md(rep, {})
    entry = [v for k, v in R.assumptions(rep) if k.startswith("Case 1")]
    assert entry and f"study seed {_study_file()['seed']}" in entry[0]
