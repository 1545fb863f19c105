"""The validation checks and the report writer.

Part 1 runs every registered check through the same functions and tolerances
as ``marineopt validate`` (one report is produced, in one test, and every
check's outcome is asserted from it), so the report and the suite cannot
disagree. Part 2 tests the framework itself with trivial checks whose outcomes
are known by construction.
"""

from __future__ import annotations

import base64
import json
import math
import re
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest

from marineopt._io import OutputExistsError
from marineopt.validation import Registry, load_checks, run_validation
from marineopt.validation._registry import CHECK_MODULES, KINDS, CheckResult
from marineopt.validation._util import half_last_digit, printed_table
from marineopt.validation.report import format_value, kind_counts, summary_records

ALL_CHECKS = load_checks().names()


class _Images(HTMLParser):
    """Collects every <img src> and every <a href="#..."> anchor target and id of a page."""

    def __init__(self):
        super().__init__()
        self.images: list[str] = []
        self.links: list[str] = []
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "img":
            self.images.append(a.get("src", ""))
        if tag == "a" and a.get("href", "").startswith("#"):
            self.links.append(a["href"][1:])
        if "id" in a:
            self.ids.add(a["id"])


# --------------------------------------------------------------------------------------
# Part 1: every check, same functions and tolerances as the report
# --------------------------------------------------------------------------------------

def test_registry_lists_every_check_once():
    assert len(ALL_CHECKS) >= 1
    assert len(set(ALL_CHECKS)) == len(ALL_CHECKS)
    assert len(CHECK_MODULES) == len(set(CHECK_MODULES))
    for check in load_checks():
        assert check.reference and check.title


def test_every_check_is_labelled_with_its_kind():
    unlabelled = [c.name for c in load_checks() if c.kind not in KINDS]
    assert not unlabelled, f"checks without kind=validation|identity|regression: {unlabelled}"
    # the formula-against-itself checks must never count as validations
    assert load_checks()["transport_eq6_eq7"].kind == "regression"
    assert load_checks()["fresnel_identities"].kind == "identity"


def test_kind_counts_and_the_report_table(tmp_path):
    reg = Registry()
    for name, kind in (("v", "validation"), ("i", "identity"), ("r", "regression")):
        reg.register(name, reference="arithmetic", kind=kind)(
            lambda ctx: ctx.result(metric="m", value=0.0, tolerance=1.0, paragraph="p"))
    with pytest.raises(ValueError, match="kind 'proof'"):
        reg.register("x", reference="y", kind="proof")
    rep = run_validation(tmp_path / "r", registry=reg)
    counts = kind_counts(rep.results)
    assert counts["validation"] == {"total": 1, "pass": 1}
    assert counts["identity"]["total"] == 1 and counts["regression"]["total"] == 1
    doc = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert [r["kind"] for r in doc["checks"]] == ["validation", "identity", "regression"]
    # counts per kind in summary.json; only the validation counts as a validation
    assert doc["counts_by_kind"] == {"validation": {"total": 1, "pass": 1},
                                     "identity": {"total": 1, "pass": 1},
                                     "regression": {"total": 1, "pass": 1}}
    assert doc["validations"] == 1
    page = (tmp_path / "r" / "report.html").read_text()
    assert "1 validations (1 pass); 1 identities (1 pass); 1 regressions (1 pass)" in page
    # the per-kind table of the page and of report.md
    assert "<h2>Checks by kind</h2>" in page
    assert re.search(r"<tr><td>identity</td><td class=\"num\">1</td>", page)
    md = (tmp_path / "r" / "report.md").read_text()
    assert "| validation | 1 | 1 | 0 | 0 | 0 | 0 | 0 |" in md


def _check_problems(report) -> list[str]:
    """Every way a check's outcome can be wrong, as readable lines (empty: all good)."""
    bad = []
    for res in report.results:
        if res.status == "skipped":
            # every physics module exists now: a skipped check is a broken import
            bad.append(f"{res.name}: skipped ({res.problem})")
            continue
        if not res.ok:
            bad.append(f"{res.name}: {res.metric} = {format_value(res.value)} {res.unit}, "
                       f"tolerance {format_value(res.tolerance)} -> {res.status} {res.problem}")
            continue
        if res.value is None or not math.isfinite(res.value):
            bad.append(f"{res.name}: value is not a finite number")
        if res.tolerance is None or not (math.isfinite(res.tolerance) and res.tolerance >= 0):
            bad.append(f"{res.name}: tolerance {res.tolerance!r} is not a finite number >= 0")
        if res.figure_path is None or not Path(res.figure_path).is_file():
            bad.append(f"{res.name}: no figure")
        elif Path(res.figure_path).read_bytes()[:8] != b"\x89PNG\r\n\x1a\n":
            bad.append(f"{res.name}: figure is not a PNG")
        if not res.paragraph.strip():
            bad.append(f"{res.name}: no paragraph")
    return bad


def test_every_check_and_the_report(tmp_path):
    """All checks, run once exactly as ``marineopt validate`` runs them, and the files.

    One test (not one per check) so that the whole report is computed once even when
    pytest-xdist spreads the suite over several workers.
    """
    report = run_validation(tmp_path / "report")
    out = report.out_dir

    # 1. every check passes, or shows its documented known deviation (a strict xfail)
    problems = _check_problems(report)
    assert not problems, "\n".join(problems)

    # 2. report.html: every figure is embedded (data: URI of the PNG beside the page, so the
    #    page can be mailed alone); every link resolves
    page = (out / "report.html").read_text(encoding="utf-8")
    parser = _Images()
    parser.feed(page)
    drew = [Path(r.figure_path) for r in report.results if r.figure_path]
    embedded = [base64.b64decode(src.split(",", 1)[1]) for src in parser.images
                if src.startswith("data:image/png;base64,")]
    assert len(embedded) == len(parser.images)  # no image is referenced by a file name
    figures = {p.read_bytes() for p in drew}
    assert figures <= set(embedded)
    # only the recorded benchmarks (the accuracy-vs-time study, the Monte Carlo comparison)
    # may be added
    from marineopt.validation.report import benchmark_appendices

    assert len(embedded) - len(figures) <= len(benchmark_appendices())
    assert set(parser.links) <= parser.ids
    assert set(parser.links) == {r.name for r in report.results}
    assert not re.search(r"\bnan\b", page, flags=re.IGNORECASE)  # '-' is written instead

    # 3. summary.json lists every check, never NaN; report.md has every section
    text = (out / "summary.json").read_text()
    assert "NaN" not in text and "Infinity" not in text
    records = json.loads(text)["checks"]
    assert [r["name"] for r in records] == ALL_CHECKS
    for r in records:
        assert {"name", "reference", "metric", "value", "tolerance", "passed", "kind"} <= set(r)
    md = (out / "report.md").read_text()
    for name in ALL_CHECKS:
        assert f"## {name}" in md


# --------------------------------------------------------------------------------------
# Part 2: the framework, with trivial checks whose outcome is known by construction
# --------------------------------------------------------------------------------------

def _trivial_registry() -> Registry:
    reg = Registry()

    @reg.register("sum_of_halves", reference="arithmetic")
    def _ok(ctx):
        fig, ax = ctx.figure()
        ax.plot([0, 1], [0, 1])
        err = abs(0.5 + 0.5 - 1.0)  # exact in binary floating point
        return ctx.result(metric="|0.5 + 0.5 - 1|", value=err, tolerance=0.0,
                          paragraph="Exact.", figure=fig)

    @reg.register("wrong_on_purpose", reference="arithmetic")
    def _bad(ctx):
        fig, ax = ctx.figure()
        ax.plot([0, 1], [1, 0])
        return ctx.result(metric="|1 - 2|", value=1.0, tolerance=0.5, paragraph="Fails.",
                          figure=fig)

    @reg.register("not_a_number", reference="arithmetic")
    def _nan(ctx):
        return ctx.result(metric="undefined", value=float("nan"), tolerance=1.0,
                          paragraph="Not a number.")

    @reg.register("shortcut", reference="arithmetic", known_deviation="pi is not 3")
    def _dev(ctx):
        return ctx.result(metric="|pi - 3|", value=abs(math.pi - 3), tolerance=1e-3,
                          paragraph="Known.")

    @reg.register("raises", reference="arithmetic")
    def _raise(ctx):
        raise RuntimeError("broken check")

    @reg.register("needs_missing_module", reference="arithmetic",
                  requires=("marineopt.this_module_does_not_exist",))
    def _skip(ctx):  # pragma: no cover - never called
        raise AssertionError

    return reg


def test_outcomes_of_trivial_checks(tmp_path):
    rep = run_validation(tmp_path / "r", registry=_trivial_registry())
    status = {r.name: r.status for r in rep.results}
    assert status == {
        "sum_of_halves": "pass",
        "wrong_on_purpose": "fail",
        "not_a_number": "fail",
        "shortcut": "known deviation",
        "raises": "error",
        "needs_missing_module": "skipped",
    }
    assert not rep.ok
    by = {r.name: r for r in rep.results}
    assert by["not_a_number"].value is None  # never NaN in a result
    assert "broken check" in by["raises"].problem
    assert sorted(p.name for p in (tmp_path / "r").iterdir()) == sorted(
        ["sum_of_halves.png", "wrong_on_purpose.png", "report.html", "report.md",
         "summary.json"])
    text = (tmp_path / "r" / "summary.json").read_text()
    assert "NaN" not in text
    rec = {r["name"]: r for r in json.loads(text)["checks"]}
    assert rec["not_a_number"]["value"] is None and rec["not_a_number"]["passed"] is False
    assert rec["needs_missing_module"]["passed"] is None
    page = (tmp_path / "r" / "report.html").read_text()
    assert not re.search(r"\bnan\b", page, flags=re.IGNORECASE)
    # no staging directory is left behind
    assert not [p for p in (tmp_path / "r").iterdir() if p.name.startswith(".")]


def test_unexpected_pass_of_a_known_deviation_fails(tmp_path):
    reg = Registry()

    @reg.register("too_good", reference="x", known_deviation="expected to miss")
    def _good(ctx):
        return ctx.result(metric="m", value=0.0, tolerance=1.0, paragraph="p")

    rep = run_validation(tmp_path / "r", registry=reg)
    assert rep.results[0].status == "unexpected pass"
    assert not rep.ok


def test_only_selects_and_unknown_names_are_refused(tmp_path):
    reg = _trivial_registry()
    rep = run_validation(tmp_path / "r", registry=reg, only=["sum_of_halves"])
    assert [r.name for r in rep.results] == ["sum_of_halves"]
    assert rep.ok
    with pytest.raises(ValueError, match="unknown check 'nope'"):
        run_validation(tmp_path / "s", registry=reg, only=["nope"])


def test_existing_report_is_never_overwritten_without_permission(tmp_path):
    reg = _trivial_registry()
    out = tmp_path / "r"
    run_validation(out, registry=reg, only=["sum_of_halves"])
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    with pytest.raises(OutputExistsError):
        run_validation(out, registry=reg, only=["sum_of_halves"])
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    run_validation(out, registry=reg, only=["sum_of_halves"], overwrite=True)
    assert (out / "report.html").is_file()


def test_an_unrelated_file_in_the_directory_is_left_alone(tmp_path):
    out = tmp_path / "r"
    out.mkdir()
    (out / "notes.txt").write_text("mine")
    run_validation(out, registry=_trivial_registry(), only=["sum_of_halves"])
    assert (out / "notes.txt").read_text() == "mine"


def test_format_value_never_prints_nan():
    assert format_value(float("nan")) == "-"
    assert format_value(None) == "-"
    assert format_value(float("inf")) == "-"
    assert format_value(0.0) == "0"
    assert format_value(1.5e-9) == "1.500e-09"
    rec = summary_records([CheckResult("n", "r", "m", None, None, None, None, "p")])
    assert rec[0]["value"] is None and rec[0]["passed"] is None


def test_half_last_digit_is_the_printed_precision():
    # Independent derivation: 0.018 is printed to 3 decimals -> 0.0005; 1.2 -> 0.05; 3 -> 0.5.
    np.testing.assert_allclose(half_last_digit([0.018, 1.2, 3.0, 0.00454]),
                               [0.0005, 0.05, 0.5, 0.000005])
    assert np.isnan(half_last_digit(float("nan")))


def test_half_last_digit_reads_trailing_zeros_from_the_printed_string():
    # "1.00e-4" has three significant digits: half a unit in the third is 5e-7 (a float
    # 1e-4 would look like one digit, 5e-5: a 50 % tolerance instead of 0.5 %).
    np.testing.assert_allclose(half_last_digit(["1.00e-4", "0.0510", "3", "2.8"]),
                               [5e-7, 5e-5, 0.5, 0.05])
    assert np.all(np.isnan(half_last_digit(["", "NA"])))
    # read from a shipped table: Mobley Table 5 prints Ed of problem 1 (albedo 0.9, tau 1)
    # as 3.66e-1 (three digits): 5e-4
    t = printed_table("water/mobley1993_table5_canonical_problems")
    assert t["Ed_W_m2_nm"].iloc[0] == "3.66e-1"
    np.testing.assert_allclose(half_last_digit(t["Ed_W_m2_nm"].iloc[0]), 5e-4)


def test_accuracy_appendix_is_read_from_results_md(tmp_path):
    from marineopt.validation import report as rep

    bench = tmp_path / "benchmarks"
    bench.mkdir()
    assert rep.accuracy_appendix(bench) is None  # nothing there yet
    (bench / "accuracy_cost.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    (bench / "RESULTS.md").write_text(
        "# x\n\n<!-- section: accuracy_cost -->\nDate: 2026-01-01 10:00 UTC. nproc: 2.\n\n"
        "- spectral samples: **draft** uses 8: on the front\n<!-- end: accuracy_cost -->\n")
    app = rep.accuracy_appendix(bench)
    assert app.date == "2026-01-01 10:00 UTC"
    assert app.lines == ["spectral samples: draft uses 8: on the front"]
    page = rep.render_html([], app)
    assert ('src="data:image/png;base64,' + base64.b64encode(b"\x89PNG\r\n\x1a\n").decode()
            in page) and "draft uses 8" in page


def test_monte_carlo_appendix_is_read_from_results_md(tmp_path):
    """The report shows the recorded Mitsuba comparison (figure and per-preset rows) when the
    checkout has it; rows of a model the run could not render are left out."""
    from marineopt.validation import report as rep

    bench = tmp_path / "benchmarks"
    bench.mkdir()
    assert rep.monte_carlo_appendix(bench) is None
    (bench / "mitsuba_water_cmp.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    head = ("| preset | water | model | MC noise dE00 median (p99) | dE00 median | dE00 p99 |\n"
            "|---|---|---|---|---|---|\n")
    (bench / "RESULTS.md").write_text(
        "<!-- section: mitsuba_water -->\nDate 2026-01-02 03:04 UTC; x\n\n" + head
        + "| ocean | IB, deep | `paper` | 3.10 (9.16) | 2.45 | 13.80 |\n"
        + "| ocean | IB, deep | `rte` | 3.10 (9.16) | not available | - |\n"
        + "<!-- end: mitsuba_water -->\n")
    app = rep.monte_carlo_appendix(bench)
    assert app.date == "2026-01-02 03:04 UTC" and app.figure_name == "monte_carlo.png"
    assert len(app.lines) == 1 and "paper" in app.lines[0] and "2.45" in app.lines[0]
    page = rep.render_html([], [app])
    assert "Against a Monte Carlo image" in page and 'src="data:image/png;base64,' in page
    assert "## Against a Monte Carlo image" in rep.render_markdown([], [app])
