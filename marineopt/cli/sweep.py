"""``marineopt sweep``: a base scene over axes of scene fields; a table, plots, thumbnails."""

from __future__ import annotations

import click

from marineopt.cli._common import echo_json, format_table, library_errors, progress_enabled
from marineopt.cli._scheduler import scheduler_client, scheduler_option


@click.command("sweep")
@click.argument("sweep_file", required=False, type=click.Path(dir_okay=False))
@click.option("--out", "out_dir", type=click.Path(file_okay=False),
              help="Output directory: sweep.csv, sweep.parquet, plots.png, contact_sheet.png "
                   "(with images), points/ (finished points, reused by a re-run).")
@scheduler_option
@click.option("--json", "as_json", is_flag=True, help="One JSON document on stdout (the rows).")
@click.option("--quiet", is_flag=True, help="No progress bar and no table.")
@click.option("--example", is_flag=True, help="Print a small example sweep file and exit.")
@library_errors
def sweep(sweep_file, out_dir, scheduler, as_json, quiet, example):
    """Evaluate a base scene at every point of SWEEP_FILE (TOML) and write one table.

    \b
    The file: base = "ocean" (a preset or a scene file), an [axes] table of
    "section.field" = [values] (their cartesian product) or [[points]] tables,
    and optionally wavelengths_nm, images, width_px, height_px. Per point: Hs, Tp,
    foam coverage, remote-sensing reflectance at the wavelengths, mean image colour
    and luminance. Points already finished in --out are reused.
    """
    from marineopt.sweep import EXAMPLE, load_sweep, number_columns, run_sweep

    if example:
        click.echo(EXAMPLE, nl=False)
        return
    if sweep_file is None or out_dir is None:
        raise click.UsageError("give a SWEEP_FILE and --out DIR (--example prints a sweep file)")
    sw = load_sweep(sweep_file)
    bar = None
    if progress_enabled(quiet or as_json):
        from tqdm import tqdm

        bar = tqdm(total=len(sw.points), unit="point", desc="sweep",
                   file=click.get_text_stream("stderr"))
    try:
        with scheduler_client(scheduler) as client:
            run = run_sweep(sw, out_dir, client=client,
                            on_point=(lambda i: bar.update(1)) if bar else None)
    finally:
        if bar is not None:
            bar.close()
    if as_json:
        echo_json({"sweep": sweep_file, "out": out_dir, "points": len(run.rows),
                   "computed": run.computed, "reused": run.reused, "files": run.files,
                   "rows": run.rows})
        return
    if not quiet:
        cols = ["point", *sw.keys, *number_columns(sw.wavelengths_nm)]
        click.echo(format_table(cols, [[r.get(c) if r.get(c) is not None else "-"
                                        for c in cols] for r in run.rows], floatfmt="{:.4g}"))
    click.echo(f"wrote {run.files['csv']} ({len(run.rows)} points: {run.computed} computed, "
               f"{run.reused} reused)", err=True)
