"""``marineopt validate``: exit codes, files written, --only, --overwrite, --json.

The command is exercised with a registry of trivial checks (monkeypatched in),
so these tests check the command's plumbing; the physics checks themselves are
in tests/test_validation.py.
"""

from __future__ import annotations

import json

import pytest

from marineopt.cli.main import main
from marineopt.validation import Registry
from marineopt.validation import _registry


def _registry_with(fail: bool) -> Registry:
    reg = Registry()

    @reg.register("one_is_one", reference="arithmetic")
    def _ok(ctx):
        fig, ax = ctx.figure()
        ax.plot([0, 1], [0, 1])
        return ctx.result(metric="|1 - 1|", value=0.0, tolerance=0.0, paragraph="ok",
                          figure=fig)

    @reg.register("two_is_one", reference="arithmetic")
    def _maybe(ctx):
        return ctx.result(metric="|x - 1|", value=1.0 if fail else 0.0, tolerance=0.5,
                          paragraph="maybe")

    return reg


@pytest.fixture
def passing(monkeypatch):
    reg = _registry_with(fail=False)
    monkeypatch.setattr(_registry, "load_checks", lambda: reg)
    return reg


@pytest.fixture
def failing(monkeypatch):
    reg = _registry_with(fail=True)
    monkeypatch.setattr(_registry, "load_checks", lambda: reg)
    return reg


def test_writes_the_report_and_exits_zero(runner, tmp_path, passing):
    out = tmp_path / "rep"
    res = runner.invoke(main, ["validate", "--out", str(out)])
    assert res.exit_code == 0, res.output
    for f in ("report.html", "report.md", "summary.json", "one_is_one.png"):
        assert (out / f).is_file(), f
    assert "one_is_one" in res.output and "pass" in res.output
    assert "wrote" in res.output


def test_exit_one_when_a_check_fails(runner, tmp_path, failing):
    res = runner.invoke(main, ["validate", "--out", str(tmp_path / "rep")])
    assert res.exit_code == 1
    assert (tmp_path / "rep" / "report.html").is_file()  # the report is still written


def test_only_runs_a_subset_and_unknown_names_exit_2(runner, tmp_path, failing):
    res = runner.invoke(main, ["validate", "--out", str(tmp_path / "a"), "--only", "one_is_one"])
    assert res.exit_code == 0, res.output
    summary = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert [r["name"] for r in summary["checks"]] == ["one_is_one"]
    res = runner.invoke(main, ["validate", "--out", str(tmp_path / "b"), "--only", "bogus"])
    assert res.exit_code == 2
    assert res.output.splitlines()[0].startswith("Error: --only bogus: not a check, allowed one of")
    assert "one_is_one" in res.output and "Usage:" not in res.output
    assert "Traceback" not in res.output
    assert not (tmp_path / "b").exists()


def test_never_overwrites_without_the_flag(runner, tmp_path, passing):
    out = tmp_path / "rep"
    assert runner.invoke(main, ["validate", "--out", str(out)]).exit_code == 0
    before = (out / "report.html").read_bytes()
    res = runner.invoke(main, ["validate", "--out", str(out)])
    assert res.exit_code == 2
    assert "exists" in res.output and "--overwrite" in res.output
    assert (out / "report.html").read_bytes() == before
    res = runner.invoke(main, ["validate", "--out", str(out), "--overwrite"])
    assert res.exit_code == 0, res.output


def test_json_prints_one_document(runner, tmp_path, passing):
    res = runner.invoke(main, ["validate", "--out", str(tmp_path / "r"), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    assert isinstance(doc, dict) and doc["ok"] is True  # one object (issue 14)
    assert doc["report"].endswith("report.html")
    assert [r["name"] for r in doc["checks"]] == ["one_is_one", "two_is_one"]
    assert {"name", "reference", "metric", "value", "tolerance", "passed"} <= set(doc["checks"][0])
    # the counts per kind, as in summary.json; only kind "validation" counts as validations
    summary = json.loads((tmp_path / "r" / "summary.json").read_text())
    assert doc["counts_by_kind"] == summary["counts_by_kind"]
    kinds = [r["kind"] for r in doc["checks"]]
    assert doc["validations"] == kinds.count("validation")
    for kind in ("validation", "identity", "regression"):
        assert doc["counts_by_kind"][kind]["total"] == kinds.count(kind)


def test_quiet_and_list(runner, tmp_path, passing):
    res = runner.invoke(main, ["validate", "--out", str(tmp_path / "r"), "--quiet"])
    assert res.exit_code == 0
    assert res.output == ""  # --quiet: nothing but errors (README "Validation")
    res = runner.invoke(main, ["validate", "--list"])
    assert res.exit_code == 0 and "two_is_one" in res.output
    doc = json.loads(runner.invoke(main, ["validate", "--list", "--json"]).output)
    assert [c["name"] for c in doc["checks"]] == ["one_is_one", "two_is_one"]  # one object


def test_missing_out_exits_2(runner, passing):
    res = runner.invoke(main, ["validate"])
    assert res.exit_code == 2
    assert "--out" in res.output
