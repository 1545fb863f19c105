"""``marineopt mesh``: export the ocean surface as a mesh file, or a numbered sequence.

The surface comes from one of two sources:

- the scene options shared with ``marineopt surface`` (``--wind-speed``,
  ``--fetch``, ``--size``, ``--resolution``, ``--seed``, ``--choppiness``, ...), or
- a scene: ``marineopt mesh SCENE.toml`` or ``marineopt mesh --preset NAME``, through
  :func:`marineopt.render.surface.surface_for_scene`, so the mesh is exactly the
  surface ``marineopt render`` draws (same patch, seed, time, choppiness, foam).
"""

from __future__ import annotations

import click
import numpy as np

from marineopt.cli._common import (
    NameChoice,
    echo_json,
    finite_float,
    float_list_option,
    library_errors,
    preset_names,
)
from marineopt.cli._common import progress_enabled, resolution_warnings_to_stderr
from marineopt.cli.surface import SCENE_OPTION_NAMES, field_from_options, surface_options

#: Latest surface time [s] (the scene's surface.time_s range).
_TIME_MAX_S = 1e6


class _Source:
    """Yields (sample, foam) per time for either source; one wave field for all frames."""

    def __init__(self, field, choppiness, coverage, default_time, first=None, detail=(),
                 foam_at=None):
        self.field = field
        self.foam_at = foam_at  # a scene's foam cover at a time (persistent foam)
        self.detail = tuple(detail)  # finer cascades' wave fields (added to every frame)
        self.choppiness = choppiness
        self.coverage = coverage
        self.default_time = default_time
        self._first = first  # (time, sample, foam) already computed by surface_for_scene

    def at(self, time_s, with_foam):
        from marineopt.render.surface import combined_sample
        from marineopt.waves.synthesis import place_foam

        if self._first is not None and self._first[0] == time_s:
            _, sample, foam = self._first
            return sample, (foam if with_foam else None)
        sample = self.field.sample(time_s, choppiness=self.choppiness)
        if not with_foam:
            foam = None
        elif self.foam_at is not None:
            foam = self.foam_at(time_s)
        else:
            foam = place_foam(sample, self.coverage)
        detail = [f.sample(time_s) for f in self.detail]
        return combined_sample(sample, detail), foam


def _scene_source(ctx, scene_file, preset_name, time_s):
    from marineopt.render.scene import load_scene, preset
    from marineopt.render.surface import combined_sample, foam_coverage, surface_for_scene

    given = [p.opts[0] for p in ctx.command.params
             if p.name in SCENE_OPTION_NAMES
             and ctx.get_parameter_source(p.name) != click.core.ParameterSource.DEFAULT]
    if given:
        opts = ", ".join(given)
        raise click.UsageError(
            f"{opts} cannot be combined with a scene file or --preset; change the scene instead")
    if scene_file is not None and preset_name is not None:
        raise click.UsageError("give a SCENE file or --preset, not both")
    scene = load_scene(scene_file) if scene_file is not None else preset(preset_name)
    if time_s is not None:
        scene = scene.replace(surface={"time_s": time_s})
    surf = surface_for_scene(scene)
    any_foam = bool(np.any(surf.foam))
    coverage = foam_coverage(scene) if any_foam else 0.0
    t0 = scene.surface.time_s
    # the render's surface: cascade 0 plus the finer cascades the plan uses for this view
    first = combined_sample(surf.sample, [ds for _, ds in surf.detail])

    def foam_at(t):
        from marineopt.foam import foam_opacity
        from marineopt.render.surface import foam_intensity

        if coverage <= 0.0:
            return np.zeros(surf.foam.shape)
        at_t = scene.replace(surface={"time_s": t})
        return foam_opacity(foam_intensity(at_t, surf.wave_field, surf.sample.choppiness),
                            coverage)

    return _Source(surf.wave_field, surf.sample.choppiness, coverage, t0,
                   first=(t0, first, surf.foam),
                   detail=[f for f, _ in surf.detail], foam_at=foam_at), scene.name


@click.command("mesh")
@click.argument("scene_file", required=False, type=click.Path(dir_okay=False))
@click.option("--out", "-o", "--output", "output", required=True,
              type=click.Path(dir_okay=False),
              help="Output mesh (-o and --output are accepted too); the format follows the "
                   "suffix: .vtk .vts .vtp (PyVista), .ply .obj .stl .glb (trimesh).")
@click.option("--preset", "preset_name", type=NameChoice(preset_names), default=None,
              help="Take the surface from a built-in scene preset (see `marineopt presets`).")
@surface_options
@click.option("--time", "time_s", type=float, default=None,
              callback=finite_float("--time", min_value=0.0, max_value=_TIME_MAX_S),
              help=f"Time of the surface [s], in [0, {_TIME_MAX_S:g}] (default 0, or the "
                   "scene's).")
@float_list_option("--frames",
              help=f"Write a numbered sequence at these times [s], in [0, {_TIME_MAX_S:g}]: "
                   "START:STOP:STEP (stop included when on the grid) or t1,t2,...; "
                   "--out surf.vtk becomes surf_0000.vtk, ...")
@click.option("--foam/--no-foam", "with_foam", default=True, show_default=True,
              help="Store the foam mask (whitecap coverage on the breaking cells) where the "
                   "format allows.")
@click.option("--overwrite", is_flag=True, help="Replace existing output files.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object listing the files.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
@click.pass_context
@library_errors
@resolution_warnings_to_stderr()
def mesh(ctx, scene_file, output, preset_name, time_s, frames, with_foam, overwrite, as_json,
         quiet, choppiness, **options):
    """Write the ocean surface at time t as a mesh (vertices = displaced grid points).

    Point data: height [m], slope, unit normal and foam (0/1, or a scene's foam cover
    in [0, 1]) in the VTK formats;
    height, slope_x, slope_y, foam and normals in PLY; normals in OBJ and GLB;
    geometry only in STL. Existing files are never replaced without --overwrite,
    and every file is written atomically.

    \b
    Examples:
      marineopt mesh --out surf.vts --wind-speed 10 --fetch 100km
      marineopt mesh --preset storm --out storm.ply
      marineopt mesh scene.toml --out scene.vtp --time 12
      marineopt mesh --out f.vtk --wind-speed 8 --fetch 50km --loop-period 20 --frames 0:19.5:0.5
    """
    from marineopt._io import check_writable
    from marineopt.export.mesh import mesh_format, numbered_paths, write_surface_mesh

    mesh_format(output)  # reject an unknown suffix before any work
    if frames is not None and time_s is not None:
        raise click.UsageError("give --time or --frames, not both")
    bad = [t for t in (frames if frames is not None else ()) if not 0.0 <= t <= _TIME_MAX_S]
    if bad:
        raise click.BadParameter(f"{bad[0]:g} s is outside the allowed range "
                                 f"[0, {_TIME_MAX_S:g}] s", param_hint="'--frames'")

    notes = []
    if scene_file is not None or preset_name is not None:
        source, label = _scene_source(ctx, scene_file, preset_name, time_s)
    else:
        spec = field_from_options(**options)
        notes = spec.notes
        source = _Source(spec.field, choppiness, spec.foam_coverage_target, 0.0)
        label = spec.description
    times = ([source.default_time if time_s is None else time_s] if frames is None
             else [float(t) for t in frames])
    paths = [output] if frames is None else numbered_paths(output, len(times))
    for p in paths:  # all or nothing: refuse before writing the first frame
        check_writable(p, overwrite=overwrite, parents=frames is not None)

    iterator = zip(times, paths)
    if len(paths) > 1 and progress_enabled(quiet or as_json):
        from tqdm import tqdm

        iterator = tqdm(list(iterator), desc="mesh frames", unit="frame", file=None)
    written = []
    for t, p in iterator:
        sample, foam = source.at(t, with_foam)
        write_surface_mesh(sample, p, foam=foam, overwrite=overwrite,
                           parents=frames is not None)  # a sequence makes its directory
        written.append(str(p))
    n = source.field.resolution
    if as_json:
        echo_json({"files": written, "times_s": times, "vertices": n * n,
                   "resolution": n, "size_m": source.field.size_m,
                   "format": mesh_format(output).lstrip("."), "source": label})
    for note in notes:
        click.echo(note, err=True)
    for p in written:
        click.echo(f"wrote {p}", err=True)
    click.echo(f"{len(written)} mesh file(s), {n * n} vertices each ({label})", err=True)
