"""``marineopt validate``: check the physics against published tables; write a report."""

from __future__ import annotations

import os
import sys

import click

from marineopt.cli._common import BadValue, echo_json, format_table, library_errors, progress_enabled
from marineopt.cli._scheduler import scheduler_client, scheduler_option


def _split_names(values) -> list[str]:
    names: list[str] = []
    for v in values or ():
        names += [n.strip() for n in str(v).split(",") if n.strip()]
    return names


@click.command("validate")
@click.option("--out", "out_dir", type=click.Path(file_okay=False, dir_okay=True),
              default=None, help="Report directory (report.html, report.md, summary.json, PNGs).")
@click.option("--only", "only", multiple=True, metavar="NAME",
              help="Run only this check (repeatable, or comma-separated). See --list.")
@click.option("--overwrite", is_flag=True, help="Replace an existing report's files.")
@click.option("--quiet", is_flag=True, help="No progress bar, table or path: nothing but errors.")
@click.option("--json", "as_json", is_flag=True,
              help="Print one JSON object: report (path), ok, counts_by_kind, validations "
                   "and checks (as in summary.json).")
@click.option("--list", "list_only", is_flag=True, help="List the checks and exit.")
@scheduler_option
@library_errors
def validate(out_dir, only, overwrite, quiet, as_json, list_only, scheduler):
    """Run every validation check (or --only some) and write the report to --out DIR.

    Exit status 0 when every check passes (or shows its documented known
    deviation), 1 when any check fails, errors or passes unexpectedly, 2 on
    bad usage. Existing report files are never replaced without --overwrite.
    """
    from marineopt.validation import _registry
    from marineopt.validation.report import (format_value, kind_counts, kinds_sentence,
                                             run_validation, summary_records)

    registry = _registry.load_checks()
    if list_only:
        rows = [[c.name, c.reference] for c in registry]
        if as_json:
            echo_json({"checks": [{"name": c.name, "reference": c.reference, "title": c.title}
                                  for c in registry]})
        else:
            click.echo(format_table(["check", "reference"], rows))
        return
    if out_dir is None:
        raise click.UsageError("Missing option '--out' (the report directory).")
    names = _split_names(only)
    if only and not names:
        raise BadValue("--only", " ".join(only), "names no check",
                       "one of " + ", ".join(registry.names()))
    if names:
        unknown = [n for n in names if n not in registry]
        if unknown:
            raise BadValue("--only", unknown[0], "not a check",
                           "one of " + ", ".join(registry.names()))
    progress = None
    if progress_enabled(quiet):
        from tqdm import tqdm

        def progress(items):
            bar = tqdm(items, file=sys.stderr, unit="check", desc="validate", leave=False)
            for c in bar:
                bar.set_postfix_str(c.name)
                yield c

    with scheduler_client(scheduler) as client:
        run_checks = None
        if client is not None:
            from marineopt.distributed import checks_on

            run_checks = checks_on(client)
        report = run_validation(out_dir, only=names or None, overwrite=overwrite,
                                registry=registry, progress=progress, run_checks=run_checks)
    if as_json:
        counts = kind_counts(report.results)
        echo_json({"report": str(report.out_dir / "report.html"), "ok": report.ok,
                   "counts_by_kind": counts, "validations": counts["validation"]["total"],
                   "checks": summary_records(report.results)})
    elif not quiet:
        rows = [[r.name, r.kind, r.status, r.metric, format_value(r.value),
                 format_value(r.tolerance), r.unit] for r in report.results]
        click.echo(format_table(["check", "kind", "outcome", "metric", "value", "tolerance",
                                 "unit"], rows))
        counts = ", ".join(f"{report.count(s)} {s}" for s in
                           ("pass", "known deviation", "fail", "error", "unexpected pass",
                            "skipped") if report.count(s))
        click.echo(f"{len(report.results)} checks: {counts}")
        click.echo(f"by kind: {kinds_sentence(report.results)}")
    if not (as_json or quiet):
        click.echo(f"wrote {os.path.join(out_dir, 'report.html')}", err=True)
    if not report.ok:
        bad = [r.name for r in report.results if not r.ok]
        click.echo(f"validation failed: {', '.join(bad)}", err=True)
        sys.exit(1)
