"""``marineopt sky``: render the Preetham clear sky as an upper-hemisphere fisheye PNG."""

from __future__ import annotations

import click
import numpy as np

from marineopt.cli._common import (
    AliasOption,
    BadValue,
    NameChoice,
    display_name,
    echo_json,
    finite_float,
    format_table,
    library_errors,
)
from marineopt.sky._atmosphere import ATMOSPHERIC_TURBIDITY_RANGE

_T_LO, _T_HI = ATMOSPHERIC_TURBIDITY_RANGE


def tonemap_names() -> tuple[str, ...]:
    """The library's tone curves (marineopt.spectral imports colour: only when needed)."""
    from marineopt.spectral import TONEMAP_METHODS

    return TONEMAP_METHODS

#: Allowed --key [cd m^-2]: from below the eye's absolute (scotopic) threshold, ~1e-6,
#: to above the solar disk, ~1.6e9; outside, the exposure scale 1/key over- or underflows.
_KEY_MIN, _KEY_MAX = 1e-6, 1e10


def _sun_from_options(sun_elevation, sun_azimuth, time, latitude, longitude):
    """(zenith_deg, azimuth_deg, description) from either form of the sun options."""
    by_angles = sun_elevation is not None or sun_azimuth is not None
    by_time = time is not None or latitude is not None or longitude is not None
    if by_angles and by_time:
        raise click.UsageError(
            "give the sun either as --sun-elevation/--sun-azimuth or as --time/--latitude/"
            "--longitude, not both")
    if by_time:
        missing = [n for n, v in (("--time", time), ("--latitude", latitude),
                                  ("--longitude", longitude)) if v is None]
        if missing:
            raise click.UsageError(f"missing {', '.join(missing)} (needed with --time)")
        from marineopt.sky.sun import sun_position

        try:
            p = sun_position(time, latitude, longitude)
        except ValueError as exc:
            if "time" not in str(exc):  # a latitude or longitude the option's range let through
                raise
            raise BadValue("--time", time, "not a date and time",
                           "ISO 8601 such as 2026-06-21T12:00:00Z") from None
        return (p.zenith_deg, p.azimuth_deg,
                f"--time {time} --latitude {latitude:g} --longitude {longitude:g}")
    if sun_elevation is None or sun_azimuth is None:
        raise click.UsageError(
            "give the sun's position: --sun-elevation and --sun-azimuth, or --time, "
            "--latitude and --longitude")
    return 90.0 - sun_elevation, sun_azimuth, f"--sun-elevation {sun_elevation:g}"


def _refuse_pixel_size(ctx, param, value):
    """``sky --size`` was pixels; ``--size`` is metres elsewhere, so it is refused with a hint."""
    if value is not None:
        raise click.BadParameter(
            f"{value!r}: --size is a length in metres on every command; the sky image's "
            f"pixel size is --width (e.g. --width {value})", ctx=ctx, param=param)
    return value


def colour_xy(xyz):
    """CIE 1931 chromaticity (x, y) of one XYZ."""
    s = float(sum(xyz))
    return (float(xyz[0]) / s, float(xyz[1]) / s) if s > 0 else (0.0, 0.0)


def _write_png(path, image_u8, overwrite):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.image as mpimg

    from marineopt._io import atomic_path

    with atomic_path(path, overwrite=overwrite) as tmp:
        mpimg.imsave(tmp, image_u8, format="png")


@click.command("sky")
@click.option("--sun-elevation", type=float, default=None,
              callback=finite_float("--sun-elevation", min_value=-90.0, max_value=90.0),
              help="Sun elevation above the horizon [deg]; the sky needs it in [0, 90].")
@click.option("--sun-azimuth", type=float, default=None,
              callback=finite_float("--sun-azimuth", min_value=0.0, max_value=360.0),
              help="Sun azimuth, clockwise from north [deg].")
@click.option("--time", type=str, default=None,
              help="Or place the sun by UTC time, e.g. 2026-06-21T20:00:00Z "
                   "(with --latitude, --longitude).")
@click.option("--latitude", type=float, default=None,
              callback=finite_float("--latitude", min_value=-90.0, max_value=90.0),
              help="Latitude, north positive [deg].")
@click.option("--longitude", type=float, default=None,
              callback=finite_float("--longitude", min_value=-180.0, max_value=180.0),
              help="Longitude, east positive [deg].")
@click.option("--turbidity", "atmospheric_turbidity", type=float, default=None,
              callback=finite_float("--turbidity", min_value=_T_LO, max_value=_T_HI),
              help=f"ATMOSPHERIC turbidity T of the Preetham model, in [{_T_LO:g}, {_T_HI:g}] "
                   "(not the water's turbidity); default: the T whose aerosol optical depth "
                   "at 500 nm is the sun command's default, Bird & Riordan's 0.1.")
@click.option("--out", "out", type=click.Path(dir_okay=False), default=None,
              help="PNG to write (fisheye of the upper hemisphere: zenith at the centre, "
                   "north up, east left). Omit to print the numbers only.")
@click.option("--width", type=click.IntRange(16, 4096), default=None,
              help="Image width [px] (default 512); the fisheye is square.")
@click.option("--height", type=click.IntRange(16, 4096), default=None,
              help="Image height [px], the same as --width if both are given.")
@click.option("--wavelengths", "--samples", "wavelengths", cls=AliasOption,
              type=click.IntRange(3, 401), default=41, show_default=True,
              help="Number of wavelengths over 380-780 nm used for the spectra.")
@click.option("--size", "old_size", type=str, default=None, hidden=True,
              callback=_refuse_pixel_size)
@click.option("--ev100", type=float, default=None,
              callback=finite_float("--ev100", min_value=-64, max_value=64),
              help="Exposure value at ISO 100 (default: automatic, log-average to middle grey).")
@click.option("--key", type=float, default=None,
              callback=finite_float("--key", min_value=_KEY_MIN, max_value=_KEY_MAX),
              help=f"Luminance shown as white [cd/m^2], in [{_KEY_MIN:g}, {_KEY_MAX:g}] "
                   "(alternative to --ev100).")
@click.option("--tonemap", "tonemap_method",
              type=NameChoice(tonemap_names), default="reinhard-luminance", show_default=True,
              help="Tone curve.")
@click.option("--overcast", is_flag=True,
              help="The CIE standard overcast sky instead (its level: the clear sky's global "
                   "irradiance times Kasten & Czeplak's 0.25; no clouds with it).")
@click.option("--cloud-coverage", type=float, default=0.0, show_default=True,
              callback=finite_float("--cloud-coverage", min_value=0.0, max_value=1.0),
              help="Fraction of the sky under the procedural cloud layer, in [0, 1] "
                   "(scene field clouds.coverage).")
@click.option("--cloud-base", "cloud_base_m", type=float, default=None,
              callback=finite_float("--cloud-base", min_value=50.0, max_value=18000.0),
              help="Cloud base above the sea [m], in [50, 18000] (default: the scene's 1500).")
@click.option("--cloud-thickness", "cloud_thickness_m", type=float, default=None,
              callback=finite_float("--cloud-thickness", min_value=10.0, max_value=18000.0),
              help="Depth of the tallest clouds [m], in [10, 18000] (default: the scene's 1000).")
@click.option("--cloud-seed", type=click.IntRange(0, 2**31 - 1), default=None,
              help="Seed of the cloud field (default: the scene's 1).")
@click.option("--overwrite", is_flag=True, help="Replace an existing --out file.")
@click.option("--json", "as_json", is_flag=True, help="Print one JSON document instead of a table.")
@library_errors
def sky(sun_elevation, sun_azimuth, time, latitude, longitude, atmospheric_turbidity, out, width,
        height, wavelengths, old_size, ev100, key, tonemap_method, overcast, cloud_coverage,
        cloud_base_m, cloud_thickness_m, cloud_seed, overwrite, as_json):
    """Render the Preetham et al. (1999) clear sky and report its zenith values.

    The image is spectral: each pixel's CIE daylight spectrum (--wavelengths
    of them) goes through the same XYZ -> sRGB pipeline as the renderer.
    Only the sky is drawn; the 0.53-degree sun disk is not. With --cloud-coverage
    the procedural cloud layer (the renderer's, seen from the sea) is drawn over it;
    --overcast draws the CIE standard overcast sky.
    """
    from marineopt import spectral
    from marineopt.sky.fisheye import fisheye_directions
    from marineopt.sky.preetham import PreethamSky

    if ev100 is not None and key is not None:
        raise click.UsageError("give at most one of --ev100 and --key")
    if width is not None and height is not None and width != height:
        raise click.UsageError(f"--width {width} and --height {height} differ; the fisheye "
                               "image is square")
    size = width or height or 512
    zenith, azimuth, where = _sun_from_options(sun_elevation, sun_azimuth, time, latitude,
                                               longitude)
    if zenith > 90.0:
        raise click.UsageError(
            f"{where} puts the sun below the horizon (elevation {90.0 - zenith:.3f} deg); "
            "the Preetham sky needs a sun elevation in [0, 90] deg")
    if out is not None and not overwrite:
        from marineopt._io import check_writable

        check_writable(out)  # fail before any work
    cloud_opts = {k: v for k, v in (("base_m", cloud_base_m), ("thickness_m", cloud_thickness_m),
                                    ("seed", cloud_seed)) if v is not None}
    if overcast and cloud_coverage > 0.0:
        raise click.UsageError("--overcast and --cloud-coverage above 0 exclude each other: the "
                               "overcast sky is fully clouded already")
    if cloud_opts and cloud_coverage <= 0.0:
        raise click.UsageError(f"--{next(iter(cloud_opts)).replace('_m', '').replace('_', '-')}"
                               " needs --cloud-coverage above 0")
    if atmospheric_turbidity is None:
        from marineopt.sky.sun import DEFAULT_ATMOSPHERIC_TURBIDITY as atmospheric_turbidity
    model = PreethamSky(atmospheric_turbidity, zenith, azimuth)
    lighting = None
    if overcast or cloud_coverage > 0.0:
        from marineopt.render.scene import parse_scene
        from marineopt.render.shade import build_lighting

        scene = parse_scene({
            "sky": {"model": "overcast" if overcast else "preetham",
                    "atmospheric_turbidity": atmospheric_turbidity,
                    "sun_elevation_deg": 90.0 - zenith, "sun_azimuth_deg": azimuth % 360.0},
            "clouds": {"coverage": cloud_coverage, **cloud_opts}})
        lighting = build_lighting(scene, spectral.wavelength_grid(wavelengths), sky_table=False)
    wl = spectral.wavelength_grid(wavelengths)
    conv = spectral.SpectralToXYZ(wl)
    irradiance = model.downwelling_irradiance(wl)
    record = {
        "atmospheric_turbidity": model.atmospheric_turbidity,
        "sun_zenith_deg": model.sun_zenith_deg,
        "sun_elevation_deg": 90.0 - model.sun_zenith_deg,
        "sun_azimuth_deg": model.sun_azimuth_deg,
        "zenith_luminance_cd_m2": model.zenith_luminance_cd_m2,
        "zenith_chromaticity_xy": list(model.zenith_chromaticity),
        "horizontal_sky_illuminance_lux": float(conv.luminance(irradiance)),
    }
    if lighting is not None:
        # the sky's horizontal illuminance under the overcast or through the clouds (which
        # move part of the sun's light into the sky)
        from marineopt.sky.sun import SUN_SOLID_ANGLE_SR

        direct = lighting.sun_radiance * SUN_SOLID_ANGLE_SR * max(
            float(lighting.sun_direction[2]), 0.0) * lighting.sun_transmittance
        record["horizontal_sky_illuminance_lux"] = float(conv.luminance(
            lighting.ed_above - direct))
        record["sky_model"] = "CIE standard overcast" if overcast else "Preetham"
        record["cloud_coverage"] = cloud_coverage
        record["sun_transmittance_through_clouds"] = (
            0.0 if overcast else float(lighting.sun_transmittance))
        if overcast:
            record["zenith_luminance_cd_m2"] = float(conv.luminance(lighting.sky.zenith_radiance))
            record["zenith_chromaticity_xy"] = [float(v) for v in colour_xy(
                conv.xyz(lighting.sky.zenith_radiance))]
    if out is not None:
        directions, inside = fisheye_directions(size)
        if lighting is None:
            xyz = conv.xyz(model.spectral_radiance(directions, wl))
        else:
            from marineopt.render.shade import sky_radiance

            xyz = sky_radiance(lighting, directions.reshape(-1, 3), xyz=True,
                               origin=np.zeros(3)).reshape(directions.shape)
        xyz[~inside] = 0.0
        if ev100 is None and key is None:
            key = spectral.auto_key(xyz[inside][:, 1])
        srgb = spectral.xyz_to_display_srgb(xyz, ev100=ev100, key=key,
                                            tonemap_method=tonemap_method)
        _write_png(out, spectral.quantize(srgb, 8), overwrite)
        record.update({
            "out": str(out),
            "width_px": size,
            "height_px": size,
            "n_wavelengths": int(wl.size),
            "projection": "equidistant fisheye, zenith centre, north up, east left",
            "tonemap": display_name(tonemap_method),
            "ev100": ev100,
            "key_cd_m2": key,
        })
    if as_json:
        echo_json(record)
        return
    rows = [[k, v if not isinstance(v, list) else ", ".join(f"{x:.5f}" for x in v)]
            for k, v in record.items() if v is not None]
    click.echo(format_table(["quantity", "value"], rows))
    if out is not None:
        click.echo(f"wrote {out}", err=True)
