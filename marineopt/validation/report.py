"""Run the validation checks and write the report: HTML, Markdown, PNGs, JSON.

Layout of a report directory ``DIR``::

    DIR/report.html    one self-contained page: inline CSS, figures embedded as data: URIs
                       (the page can be mailed alone)
    DIR/report.md      the same content in Markdown
    DIR/summary.json   {counts_by_kind: {kind: {total, <outcome>: n}}, validations: n,
                       checks: [{name, kind, reference, metric, value, tolerance, ...}]}
    DIR/<check>.png    one figure per check

Writing is atomic: everything is produced in a staging directory beside ``DIR``
and each file is then renamed into place, so an interrupted run never leaves a
half-written file. An existing report's files are never replaced unless
``overwrite=True``; that is checked before any work is done.
"""

from __future__ import annotations

import base64
import datetime as _dt
import html
import json
import os
import platform
import shutil
import tempfile
from pathlib import Path
from typing import Callable, Iterable, NamedTuple, Sequence

from marineopt import __version__
from marineopt._io import OutputExistsError, write_bytes_atomic, write_text_atomic
from marineopt.validation._registry import (
    CHECKS,
    FAILING_STATUSES,
    KINDS,
    UNLABELLED,
    CheckResult,
    Registry,
    finite_or_none,
    load_checks,
)

REPORT_FILES = ("report.html", "report.md", "summary.json")

#: The accuracy-versus-time study (benchmarks/accuracy_cost.py) as shown in the report.
ACCURACY_FIGURE = "accuracy_cost.png"


class Appendix(NamedTuple):
    """A benchmark shown after the checks (not a check: no pass or fail), read from a
    source checkout's benchmarks/: its figure, the date of its recorded run and the
    summary lines of its RESULTS.md section."""

    figure: Path
    date: str
    lines: list[str]
    key: str = "accuracy_cost"
    title: str = "What accuracy costs in time"
    source: str = "benchmarks/accuracy_cost.py (make bench)"
    intro: str = ("Each accuracy knob's error, in its own unit, against the CPU time it "
                  "costs, with the Pareto front; the tables are in benchmarks/RESULTS.md. "
                  "Where the renderer's quality presets sit:")

    @property
    def figure_name(self) -> str:
        """The figure's file name in the report folder."""
        return f"{self.key}.png"


def _benchmarks_dir(benchmarks_dir: str | os.PathLike | None) -> Path:
    if benchmarks_dir is None:
        return Path(__file__).resolve().parents[2] / "benchmarks"
    return Path(benchmarks_dir)


def _results_section(bdir: Path, name: str) -> str | None:
    """The text of RESULTS.md's section ``name``, or None if there is none."""
    res = bdir / "RESULTS.md"
    if not res.is_file():
        return None
    text = res.read_text(encoding="utf-8")
    begin, end = f"<!-- section: {name} -->", f"<!-- end: {name} -->"
    if begin not in text or end not in text:
        return None
    return text.split(begin, 1)[1].split(end, 1)[0]


def accuracy_appendix(benchmarks_dir: str | os.PathLike | None = None) -> Appendix | None:
    """The study's figure and its 'where the presets sit' lines, if the checkout has them.

    ``benchmarks/`` is beside the package in a source checkout (not in a wheel); the
    numbers are those of the last ``make bench`` run, shown with its date.
    """
    bdir = _benchmarks_dir(benchmarks_dir)
    fig = bdir / ACCURACY_FIGURE
    sec = _results_section(bdir, "accuracy_cost")
    if sec is None or not fig.is_file():
        return None
    date = next((ln.split(".")[0].removeprefix("Date: ") for ln in sec.splitlines()
                 if ln.startswith("Date: ")), "unknown date")
    lines = [ln[2:].replace("**", "") for ln in sec.splitlines() if ln.startswith("- ")]
    return Appendix(fig, date, lines)


#: The Monte Carlo comparison (benchmarks/bench_mitsuba_water.py, the bench extra's Mitsuba).
MONTE_CARLO_FIGURE = "mitsuba_water_cmp.png"


def monte_carlo_appendix(benchmarks_dir: str | os.PathLike | None = None) -> Appendix | None:
    """marineopt's water against Mitsuba 3's converged Monte Carlo image, if recorded.

    The figure and the per-preset table rows of ``bench_mitsuba_water.py --record`` (it
    needs the ``bench`` extra, Mitsuba); None where that run has not been recorded.
    """
    bdir = _benchmarks_dir(benchmarks_dir)
    fig = bdir / MONTE_CARLO_FIGURE
    sec = _results_section(bdir, "mitsuba_water")
    if sec is None or not fig.is_file():
        return None
    date = next((ln.removeprefix("Date ").split(";")[0] for ln in sec.splitlines()
                 if ln.startswith("Date ")), "unknown date")
    table = [ln for ln in sec.splitlines() if ln.startswith("|")]
    header = [c.strip() for c in table[0].strip("|").split("|")] if table else []
    lines = []
    for row in table[2:]:
        cells = [c.strip() for c in row.strip("|").split("|")]
        if len(cells) != len(header) or "dE00 median" not in header:
            break
        rec = dict(zip(header, cells))
        if rec["dE00 p99"] == "-":  # a model the recorded run could not render
            continue
        lines.append(f"{rec['preset']} ({rec['water']}), model {rec['model'].strip('`')}: "
                     f"median CIEDE2000 {rec['dE00 median']}, p99 {rec['dE00 p99']} against "
                     f"the reference; Monte Carlo noise (seed to seed) "
                     f"{rec['MC noise dE00 median (p99)']}")
    return Appendix(fig, date, lines, key="monte_carlo", title="Against a Monte Carlo image",
                    source="benchmarks/bench_mitsuba_water.py (make bench, the bench extra)",
                    intro="Mitsuba 3 volpath through the same exported surface into a medium "
                          "with the water's spectral a and b and the Petzold + Morel phase "
                          "function, constant sky, no sun; per preset the reference, "
                          "marineopt's image and the CIEDE2000 map. Tables and the equal-error "
                          "speed are in benchmarks/RESULTS.md.")


def benchmark_appendices(benchmarks_dir: str | os.PathLike | None = None) -> list[Appendix]:
    """Every recorded benchmark the report shows (:func:`accuracy_appendix`,
    :func:`monte_carlo_appendix`), in that order."""
    found = (accuracy_appendix(benchmarks_dir), monte_carlo_appendix(benchmarks_dir))
    return [a for a in found if a is not None]


class ValidationReport(NamedTuple):
    """What :func:`run_validation` produced."""

    results: list[CheckResult]
    out_dir: Path
    files: list[Path]

    @property
    def ok(self) -> bool:
        """True when no check failed, errored or passed unexpectedly."""
        return all(r.ok for r in self.results)

    def count(self, status: str) -> int:
        return sum(r.status == status for r in self.results)


def kind_counts(results: Sequence[CheckResult]) -> dict[str, dict[str, int]]:
    """Checks per kind and, within each kind, per outcome: ``{kind: {status: n}}``.

    Only the checks of kind ``"validation"`` compare the library with independent data;
    identities and regressions are listed apart so that they are never counted as such.
    """
    out: dict[str, dict[str, int]] = {}
    for kind in KINDS + (UNLABELLED,):
        sel = [r for r in results if r.kind == kind]
        if sel or kind in KINDS:
            per: dict[str, int] = {"total": len(sel)}
            for r in sel:
                per[r.status] = per.get(r.status, 0) + 1
            out[kind] = per
    return out


def kinds_sentence(results: Sequence[CheckResult]) -> str:
    """E.g. ``"2 validations (1 known deviation, 1 pass); 1 identities (1 pass); ..."``."""
    plural = {"validation": "validations", "identity": "identities",
              "regression": "regressions", UNLABELLED: "unlabelled"}
    parts = []
    for kind, per in kind_counts(results).items():
        detail = ", ".join(f"{n} {k}" for k, n in sorted(per.items()) if k != "total")
        parts.append(f"{per['total']} {plural[kind]}" + (f" ({detail})" if detail else ""))
    return "; ".join(parts)


def format_value(v, digits: int = 4) -> str:
    """A number for a report cell: ``-`` for missing or non-finite values, never NaN."""
    f = finite_or_none(v)
    if f is None:
        return "-"
    if f == 0:
        return "0"
    if 1e-3 <= abs(f) < 1e5:
        return f"{f:.{digits}g}"
    return f"{f:.{digits - 1}e}"


def summary_records(results: Sequence[CheckResult]) -> list[dict]:
    """The JSON summary: one dict per check; NaN never appears (missing -> null)."""
    out = []
    for r in results:
        out.append({
            "name": r.name,
            "reference": r.reference,
            "metric": r.metric,
            "value": finite_or_none(r.value),
            "tolerance": finite_or_none(r.tolerance),
            "passed": r.passed,
            "status": r.status,
            "unit": r.unit,
            "kind": r.kind,
            "known_deviation": r.known_deviation or None,
            "figure": Path(r.figure_path).name if r.figure_path else None,
            "seconds": finite_or_none(r.seconds),
        })
    return out


def summary_document(results: Sequence[CheckResult]) -> dict:
    """``summary.json``: the counts per kind (:func:`kind_counts`), the number of
    validations (only checks of kind ``"validation"``) and the records
    (:func:`summary_records`)."""
    counts = kind_counts(results)
    return {"counts_by_kind": counts, "validations": counts["validation"]["total"],
            "checks": summary_records(results)}


#: Outcome columns of the per-kind table, in order.
_KIND_TABLE_OUTCOMES = ("pass", "known deviation", "fail", "error", "unexpected pass", "skipped")


def kind_table_rows(results: Sequence[CheckResult]) -> list[list[str]]:
    """Rows ``[kind, total, pass, known deviation, fail, error, unexpected pass, skipped]`` of
    the reports' per-kind table (counts as text)."""
    return [[kind, str(per["total"])] + [str(per.get(o, 0)) for o in _KIND_TABLE_OUTCOMES]
            for kind, per in kind_counts(results).items()]


def _header_facts(results: Sequence[CheckResult]) -> list[tuple[str, str]]:
    n = len(results)
    counts = {}
    for r in results:
        counts[r.status] = counts.get(r.status, 0) + 1
    verdict = ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
    return [
        ("marineopt", __version__),
        ("date (UTC)", _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M")),
        ("machine", f"{platform.machine()}, {os.cpu_count()} CPUs, "
                    f"Python {platform.python_version()}"),
        ("checks", f"{n}: {verdict}" if n else "0"),
        ("by kind", kinds_sentence(results) if n else "-"),
    ]


_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Helvetica,Arial,sans-serif;max-width:1100px;
margin:2em auto;padding:0 1em;color:#1b1b1b;line-height:1.45}
table{border-collapse:collapse;width:100%;font-size:0.92em}
th,td{border:1px solid #ccc;padding:4px 7px;text-align:left;vertical-align:top}
th{background:#f0f3f6} td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
.pass{color:#116611;font-weight:600}.fail,.error,.unexpected{color:#b00020;font-weight:700}
.known{color:#8a5a00;font-weight:600}.skipped{color:#666}
section.check{border-top:2px solid #dde3ea;margin-top:2em;padding-top:0.5em}
figure{margin:0.5em 0} img{max-width:100%;height:auto;border:1px solid #eee}
p.meta{color:#444;font-size:0.9em} code{background:#f4f4f4;padding:0 3px}
"""


def _png_data_uri(path: Path) -> str:
    """A PNG file as a ``data:image/png;base64,...`` URI (the page then needs no other file)."""
    return "data:image/png;base64," + base64.b64encode(Path(path).read_bytes()).decode("ascii")


_STATUS_CLASS = {"pass": "pass", "fail": "fail", "error": "error", "unexpected pass": "unexpected",
                 "known deviation": "known", "skipped": "skipped"}


def render_html(results: Sequence[CheckResult],
                appendix: Appendix | Sequence[Appendix] | None = None) -> str:
    """The report page: summary table, then each figure with its paragraph, then the
    recorded benchmarks (``appendix``: one or several :class:`Appendix`)."""
    e = html.escape
    out = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
           "<title>marineopt validation report</title>", f"<style>{_CSS}</style></head><body>",
           "<h1>marineopt validation report</h1>"]
    out.append("<p class=\"meta\">" + " &middot; ".join(
        f"{e(k)}: {e(v)}" for k, v in _header_facts(results)) + "</p>")
    out.append(
        "<p>Each check compares the library with one published table or relation at a stated "
        "tolerance. Every metric is an error (smaller is better); a check passes when "
        "value &le; tolerance. A <span class=\"known\">known deviation</span> is a comparison of "
        "one of the paper's simplifications with independent data that the simplification is "
        "known not to reproduce: its failure is the finding, and is explained beside its figure. "
        "The test suite runs these same check functions with these same tolerances.</p>")
    out.append(
        "<p>Kinds: a <b>validation</b> compares with independent data or a solver nobody here "
        "wrote; an <b>identity</b> is a property that must hold whatever the model (R + T = 1, "
        "a normalisation); a <b>regression</b> compares the library with a second copy of its "
        "own formula or with numbers derived from the same source, so it catches slips but can "
        "never show that the model is right. Only validations count as validations.</p>")
    out.append("<h2>Checks by kind</h2><table><thead><tr><th>kind</th><th>checks</th>"
               + "".join(f"<th>{e(o)}</th>" for o in _KIND_TABLE_OUTCOMES)
               + "</tr></thead><tbody>")
    for row in kind_table_rows(results):
        out.append(f"<tr><td>{e(row[0])}</td>"
                   + "".join(f'<td class="num">{e(c)}</td>' for c in row[1:]) + "</tr>")
    out.append("</tbody></table>")
    out.append("<h2>Summary</h2><table><thead><tr><th>check</th><th>kind</th><th>reference</th>"
               "<th>metric</th><th>value</th><th>tolerance</th><th>unit</th><th>outcome</th>"
               "</tr></thead><tbody>")
    for r in results:
        cls = _STATUS_CLASS.get(r.status, "")
        out.append(
            f'<tr><td><a href="#{e(r.name)}">{e(r.name)}</a></td><td>{e(r.kind)}</td>'
            f"<td>{e(r.reference)}</td>"
            f"<td>{e(r.metric)}</td><td class=\"num\">{e(format_value(r.value))}</td>"
            f"<td class=\"num\">{e(format_value(r.tolerance))}</td><td>{e(r.unit)}</td>"
            f'<td class="{cls}">{e(r.status)}</td></tr>')
    out.append("</tbody></table>")
    for r in results:
        cls = _STATUS_CLASS.get(r.status, "")
        out.append(f'<section class="check" id="{e(r.name)}"><h2>{e(r.name)}</h2>')
        out.append(
            f'<p class="meta">kind: {e(r.kind)}<br>reference: {e(r.reference)}<br>'
            f"metric: {e(r.metric)} = "
            f"<b>{e(format_value(r.value))}</b> {e(r.unit)} (tolerance "
            f"{e(format_value(r.tolerance))}) &rarr; <span class=\"{cls}\">{e(r.status)}</span>"
            + (f"<br>run time: {r.seconds:.2f} s" if finite_or_none(r.seconds) is not None else "")
            + "</p>")
        if r.figure_path and Path(r.figure_path).is_file():
            out.append(f'<figure><img src="{_png_data_uri(Path(r.figure_path))}" '
                       f'alt="{e(r.name)} figure"></figure>')
        for para in r.paragraph.split("\n\n"):
            out.append(f"<p>{e(para)}</p>")
        if r.known_deviation:
            out.append(f'<p><span class="known">Why a deviation is expected:</span> '
                       f"{e(r.known_deviation)}</p>")
        out.append("</section>")
    for app in _appendix_list(appendix):
        out.append(f'<section class="check" id="{e(app.key)}"><h2>{e(app.title)}</h2>')
        out.append(f'<p class="meta">from {e(app.source)}, run of {e(app.date)}; not a check: '
                   "no pass or fail.</p>")
        out.append(f'<figure><img src="{_png_data_uri(app.figure)}" '
                   f'alt="{e(app.title)}"></figure>')
        out.append(f"<p>{e(app.intro)}</p><ul>")
        out += [f"<li>{e(ln)}</li>" for ln in app.lines]
        out.append("</ul></section>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"


def _md_cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def render_markdown(results: Sequence[CheckResult],
                    appendix: Appendix | Sequence[Appendix] | None = None) -> str:
    """The report in Markdown (same content as the HTML page)."""
    lines = ["# marineopt validation report", ""]
    lines += [" · ".join(f"{k}: {v}" for k, v in _header_facts(results)), ""]
    lines += ["Kinds: a *validation* compares with independent data or a solver nobody here "
              "wrote; an *identity* is a property that must hold whatever the model; a "
              "*regression* compares the library with a second copy of its own formula. Only "
              "validations count as validations.", ""]
    lines += ["Every metric is an error; a check passes when value <= tolerance. A *known "
              "deviation* compares one of the paper's simplifications with independent data it "
              "is known not to reproduce; its failure is the finding.", ""]
    lines += ["| kind | checks | " + " | ".join(_KIND_TABLE_OUTCOMES) + " |",
              "|---|" + "---:|" * (1 + len(_KIND_TABLE_OUTCOMES))]
    lines += ["| " + " | ".join(row) + " |" for row in kind_table_rows(results)]
    lines += [""]
    lines += ["| check | kind | reference | metric | value | tolerance | unit | outcome |",
              "|---|---|---|---|---:|---:|---|---|"]
    for r in results:
        lines.append(
            f"| [{r.name}](#{r.name.replace('_', '-')}) | {r.kind} | {_md_cell(r.reference)} | "
            f"{_md_cell(r.metric)} | {format_value(r.value)} | {format_value(r.tolerance)} | "
            f"{_md_cell(r.unit)} | {r.status} |")
    for r in results:
        lines += ["", f"## {r.name}", "",
                  f"kind: {r.kind}  ", f"reference: {r.reference}  ",
                  f"metric: {r.metric} = **{format_value(r.value)}** {r.unit} "
                  f"(tolerance {format_value(r.tolerance)}) → **{r.status}**", ""]
        if r.figure_path:
            lines += [f"![{r.name}]({Path(r.figure_path).name})", ""]
        lines += [p.replace("\n", " ") + "\n" for p in r.paragraph.split("\n\n")]
        if r.known_deviation:
            lines += [f"*Why a deviation is expected:* {r.known_deviation}", ""]
    for app in _appendix_list(appendix):
        lines += ["", f"## {app.title}", "",
                  f"From `{app.source}`, run of {app.date}; not a check. {app.intro}", "",
                  f"![{app.title}]({app.figure_name})", ""]
        lines += [f"- {ln}" for ln in app.lines]
    return "\n".join(lines).rstrip() + "\n"


def _appendix_list(appendix: Appendix | Sequence[Appendix] | None) -> list[Appendix]:
    if appendix is None:
        return []
    return [appendix] if isinstance(appendix, Appendix) else list(appendix)


def planned_files(names: Iterable[str]) -> list[str]:
    """File names a report of these checks writes (figures, then the report files)."""
    return [f"{n}.png" for n in names] + list(REPORT_FILES)


def run_validation(out_dir: str | os.PathLike, *, only: Iterable[str] | None = None,
                   overwrite: bool = False, registry: Registry | None = None,
                   progress: Callable[[Iterable], Iterable] | None = None,
                   include_benchmarks: bool | None = None,
                   run_checks: Callable[[list, Path], Iterable[CheckResult]] | None = None
                   ) -> ValidationReport:
    """Run the checks and write the report into ``out_dir``.

    Parameters
    ----------
    out_dir : path
        Report directory (created if needed).
    only : iterable of str, optional
        Names of the checks to run (default: all). Unknown names raise ValueError.
    overwrite : bool
        Replace an existing report's files. Without it, :class:`OutputExistsError`
        is raised before any check runs if one of the files exists.
    registry : Registry, optional
        The checks to draw from (default: the project's, :func:`load_checks`).
    progress : callable, optional
        Wraps the iterable of checks (e.g. ``tqdm``) to show progress.
    include_benchmarks : bool, optional
        Append the recorded benchmarks (:func:`benchmark_appendices`: the accuracy-versus-
        time study, the Monte Carlo comparison) that the checkout has; default: only for the
        project's own checks, all of them.
    run_checks : callable, optional
        ``run_checks(checks, staging_dir)`` yields the checks' results in any order, their
        figures written into the staging directory (e.g. checks as tasks on a Dask cluster,
        :func:`marineopt.distributed.checks_on`); default: each in turn, here.
    """
    reg = load_checks() if registry is None else registry
    checks = reg.select(only)
    out = Path(out_dir)
    if out.exists() and not out.is_dir():
        raise OutputExistsError(f"{out} exists and is not a directory")
    if include_benchmarks is None:
        include_benchmarks = reg is CHECKS and not only
    appendices = benchmark_appendices() if include_benchmarks else []
    targets = planned_files(c.name for c in checks)
    for k, app in enumerate(appendices):
        targets.insert(len(checks) + k, app.figure_name)
    if not overwrite:
        for f in targets:
            if (out / f).exists():
                raise OutputExistsError(
                    f"{out / f} exists; pass overwrite=True (--overwrite) to replace the report")
    out.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.staging-", dir=out))
    written: list[Path] = []
    try:
        if run_checks is None:
            iterable = progress(checks) if progress is not None else checks
            results = [c.run(staging) for c in iterable]
        else:
            stream = run_checks(checks, staging)
            got = {r.name: r for r in (progress(stream) if progress is not None else stream)}
            results = [got[c.name] for c in checks]
        write_text_atomic(staging / "summary.json",
                          json.dumps(summary_document(results), indent=2, allow_nan=False)
                          + "\n")
        for app in appendices:
            write_bytes_atomic(staging / app.figure_name, Path(app.figure).read_bytes())
        write_text_atomic(staging / "report.md", render_markdown(results, appendices))
        write_text_atomic(staging / "report.html", render_html(results, appendices))
        final = []
        for f in targets:
            src = staging / f
            if not src.exists():
                continue  # a check that errored before drawing has no figure
            dst = out / f
            if not overwrite and dst.exists():
                raise OutputExistsError(
                    f"{dst} appeared while the report was written; not replaced")
            os.replace(src, dst)
            written.append(dst)
        for r in results:
            final.append(r._replace(figure_path=out / Path(r.figure_path).name)
                         if r.figure_path else r)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return ValidationReport(results=final, out_dir=out, files=written)


__all__ = [
    "ACCURACY_FIGURE",
    "Appendix",
    "FAILING_STATUSES",
    "accuracy_appendix",
    "benchmark_appendices",
    "monte_carlo_appendix",
    "REPORT_FILES",
    "ValidationReport",
    "format_value",
    "kind_counts",
    "kind_table_rows",
    "kinds_sentence",
    "planned_files",
    "render_html",
    "render_markdown",
    "run_validation",
    "summary_document",
    "summary_records",
]
