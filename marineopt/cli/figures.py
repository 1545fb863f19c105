"""``marineopt figures``: the paper's figure set as captioned contact sheets (thin front end)."""

from __future__ import annotations

import sys

import click

from marineopt.cli._common import (BadValue, echo_json, format_table, library_errors,
                                   progress_enabled)


def _figure_names() -> dict[str, str]:
    from marineopt.figures.definitions import FIGURES

    return FIGURES


def _split_names(values) -> list[str]:
    names: list[str] = []
    for v in values or ():
        names += [n.strip() for n in str(v).split(",") if n.strip()]
    return names


@click.command("figures")
@click.option("--out", "out_dir", type=click.Path(file_okay=False, dir_okay=True), default=None,
              help="Directory for the sheets (FIGURE.png each); created if needed.")
@click.option("--only", "only", multiple=True, metavar="FIGURE",
              help="Make only this figure (repeatable, or comma-separated). See --list.")
@click.option("--width", type=click.IntRange(1, 4096),
              help="Panel width [pixels] (default 480; alone, the height keeps 16:9).")
@click.option("--height", type=click.IntRange(1, 4096),
              help="Panel height [pixels] (default 270; alone, the width keeps 16:9).")
@click.option("--quality", type=click.Choice(["draft", "balanced", "reference"]),
              help="Accuracy preset of every panel (default: each scene's own).")
@click.option("--overwrite", is_flag=True, help="Replace existing sheets.")
@click.option("--json", "as_json", is_flag=True,
              help="One JSON document on stdout: each sheet's path and its panels' parameters.")
@click.option("--list", "list_only", is_flag=True, help="List the figures and exit.")
@click.option("--dump-scene", "dump_scene", metavar="FIGURE/PANEL",
              help="Print one panel's full scene as TOML and exit (`marineopt render` reads it).")
@click.option("--quiet", is_flag=True, help="No progress bar.")
@library_errors
def figures(out_dir, only, width, height, quality, overwrite, as_json, list_only, dump_scene,
            quiet):
    """Render the paper's figures (or --only some) to contact sheets in --out DIR.

    Each figure is a set of named scenes (a preset plus field overrides, in
    marineopt/figures/*.toml), captioned with the parameters of the rendered scenes.
    Existing sheets are never replaced without --overwrite.
    """
    names_all = _figure_names()
    if list_only:
        from marineopt.figures.definitions import load_figure

        listing = {name: [p.name for p in load_figure(name).panels] for name in names_all}
        if as_json:
            echo_json({"figures": [{"name": n, "panels": panels, "description": names_all[n]}
                                   for n, panels in listing.items()]})
        else:
            click.echo(format_table(["figure", "panels", "names", "description"],
                                    [[n, len(panels), ", ".join(panels), names_all[n]]
                                     for n, panels in listing.items()]))
        return
    if dump_scene is not None:
        from marineopt.figures.definitions import load_figure
        from marineopt.render.scene import scene_to_toml

        name, _, panel = dump_scene.partition("/")
        if name not in names_all:
            raise BadValue("--dump-scene", dump_scene, f"{name!r} is not a figure",
                           "FIGURE/PANEL with FIGURE one of " + ", ".join(names_all))
        fig = load_figure(name, width=width, height=height, quality=quality)
        panels = {p.name: p for p in fig.panels}
        if panel not in panels:
            raise BadValue("--dump-scene", dump_scene, f"{panel!r} is not a panel of {name}",
                           "one of " + ", ".join(f"{name}/{p}" for p in panels))
        click.echo(scene_to_toml(panels[panel].scene), nl=False)
        return
    if out_dir is None:
        raise click.UsageError("Missing option '--out' (the directory for the sheets).")
    names = _split_names(only)
    if only and not names:
        raise BadValue("--only", " ".join(only), "names no figure",
                       "one of " + ", ".join(names_all))
    unknown = [n for n in names if n not in names_all]
    if unknown:
        raise BadValue("--only", unknown[0], "not a figure", "one of " + ", ".join(names_all))
    from marineopt.figures.definitions import load_figure
    from marineopt.figures.sheet import write_figures

    selected = names or list(names_all)
    bar = None
    if progress_enabled(quiet):
        from tqdm import tqdm

        total = sum(len(load_figure(n).panels) for n in selected)
        bar = tqdm(total=total, unit="panel", desc="figures", file=sys.stderr)
    try:
        def progress(panel):
            if bar is not None:
                bar.set_postfix_str(panel.scene.name)
                bar.update(1)

        results = write_figures(out_dir, only=selected, width=width, height=height,
                                quality=quality, overwrite=overwrite, progress=progress)
    finally:
        if bar is not None:
            bar.close()
    if as_json:
        echo_json({"out_dir": out_dir, "figures": [r.as_dict() for r in results]})
    else:
        for r in results:
            n = len(r.panels)
            click.echo(f"wrote {r.path} ({n} panel{'s' if n != 1 else ''}, {r.figure.title})",
                       err=True)
