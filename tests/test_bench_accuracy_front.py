"""Tests for the accuracy study's helpers (benchmarks/accuracy_cost.py, benchmarks/_results.py).

The Pareto rule with the timing spread (stated in the study's docstring and in
benchmarks/RESULTS.md): B is on the front only when it is faster than every setting
at least as accurate by more than their combined IQR; dominated when such a setting is
faster than B by more than that; tied otherwise. The expected statuses below follow
from that rule by hand for made-up timings; nothing here runs a render.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import _results  # noqa: E402
import accuracy_cost as ac  # noqa: E402


def _row(name: str, error: float, median: float, iqr: float) -> ac.Row:
    t = ac.Timing(median, median - iqr, median - iqr / 2, median + iqr / 2, median + iqr, 5)
    return ac.Row("knob", name, error, t)


def test_timing_quantiles_of_five_runs():
    t = ac.Timing.of([5.0, 1.0, 2.0, 4.0, 3.0])
    assert (t.minimum, t.q25, t.median, t.q75, t.maximum, t.n) == (1.0, 2.0, 3.0, 4.0, 5.0, 5)
    assert t.spread == 2.0


def test_a_less_accurate_setting_within_the_spread_is_tied_not_on_the_front():
    # After the case ("balanced" 2.62 in 0.237 s, "reference" 2.53 in 0.236 s),
    # with balanced 1 ms faster: a lead the timing noise can explain.
    fast = _row("balanced", 2.62, 0.235, 0.004)
    acc = _row("reference", 2.53, 0.236, 0.004)
    st = dict(zip(("balanced", "reference"), ac.front_status([fast, acc])))
    assert st["reference"] == (ac.FRONT, None)
    # 0.001 s faster is within the 0.008 s combined IQR: no measurable lead, so tied
    assert st["balanced"] == (ac.TIED, acc)


def test_a_lead_beyond_the_combined_spread_is_on_the_front():
    cheap = _row("cheap", 3.0, 0.10, 0.01)
    good = _row("good", 1.0, 0.13, 0.01)  # 0.03 s slower > 0.02 s combined IQR
    assert [s for s, _ in ac.front_status([cheap, good])] == [ac.FRONT, ac.FRONT]
    assert ac.pareto([good, cheap]) == [cheap, good]
    close = _row("close", 1.0, 0.115, 0.01)  # 0.015 s slower < 0.02 s
    assert ac.front_status([cheap, close])[0] == (ac.TIED, close)


def test_slower_and_less_accurate_beyond_the_spread_is_dominated():
    good = _row("good", 1.0, 0.10, 0.01)
    bad = _row("bad", 2.0, 0.20, 0.01)
    assert ac.front_status([good, bad]) == [(ac.FRONT, None), (ac.DOMINATED, good)]


def test_equal_error_the_faster_one_dominates_only_beyond_the_spread():
    a = _row("a", 1.0, 0.10, 0.001)
    b = _row("b", 1.0, 0.20, 0.001)
    assert ac.front_status([a, b]) == [(ac.FRONT, None), (ac.DOMINATED, a)]


def test_readme_section_must_exist_when_not_appending(tmp_path):
    path = tmp_path / "README.md"
    path.write_text("# x\n\ntext\n", encoding="utf-8")
    begin, end = _results.section_markers("s")
    with pytest.raises(ValueError, match="no section"):
        _results.record_section("s", f"{begin}\nnew\n{end}", path, append=False)
    assert path.read_text(encoding="utf-8") == "# x\n\ntext\n"
    path.write_text(f"# x\n\n{begin}\nold\n{end}\n\ntext\n", encoding="utf-8")
    _results.record_section("s", f"{begin}\nnew\n{end}", path, append=False)
    assert path.read_text(encoding="utf-8") == f"# x\n\n{begin}\nnew\n{end}\n\ntext\n"


def test_rows_of_different_scenes_do_not_compete():
    # The in-water model table holds every preset: a paper row of one preset must not be
    # tied with or dominated by the rte row of another (each scene has its own front).
    t = lambda m: ac.Timing(m, m - 0.002, m - 0.001, m + 0.001, m + 0.002, 5)  # noqa: E731
    rows = [ac.Row("in-water model", "rte (ocean)", 0.0, t(0.25), scene="ocean"),
            ac.Row("in-water model", "paper (ocean)", 0.13, t(0.22), scene="ocean"),
            ac.Row("in-water model", "rte (coastal)", 0.0, t(0.10), scene="coastal"),
            ac.Row("in-water model", "paper (coastal)", 0.9, t(0.30), scene="coastal")]
    st = ac.front_status(rows)
    # ocean: paper is 0.03 s faster than rte (> 0.004 s combined IQR): both on its front
    assert st[0] == (ac.FRONT, None) and st[1] == (ac.FRONT, None)
    # coastal: paper is slower and less accurate than coastal's rte, dominated by it alone
    assert st[2] == (ac.FRONT, None) and st[3] == (ac.DOMINATED, rows[2])
    # without the scene, the ocean rows would compete with coastal's faster exact rte row
    flat = ac.front_status([r._replace(scene="") for r in rows])
    assert flat[0][0] == ac.DOMINATED


def test_record_only_replaces_one_knobs_table():
    # --record --only: the knob's table is replaced in place (and its note with it on a
    # second run), every other line of the section is kept
    t = ac.Timing(0.2, 0.19, 0.195, 0.205, 0.21, 5)
    section = "\n".join([ac.BEGIN, "header", "", "**other knob** — error: x.", "",
                         "| a |", "|:-|", "| 1 |", "", "**in-water model** — error: old.", "",
                         "| setting |", "|:---|", "| old row |", "", "tail", ac.END])
    rows = [ac.Row("in-water model", "rte (ocean)", 0.0, t, "ref", scene="ocean")]
    once = ac.replace_group_tables(section, rows, "*Re-measured alone on D1.*")
    twice = ac.replace_group_tables(once, rows, "*Re-measured alone on D2.*")
    for text, note in ((once, "D1"), (twice, "D2")):
        assert "old row" not in text and "| rte (ocean) | 0 |" in text
        assert f"*Re-measured alone on {note}.*" in text
        assert text.count("**in-water model**") == 1 and text.count("Re-measured") == 1
        assert "| 1 |" in text and "header" in text and text.endswith("tail\n" + ac.END)
