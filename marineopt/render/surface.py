"""The surface a scene renders: one function shared by ``render`` and ``mesh``.

:func:`surface_for_scene` builds the FFT wave field of a scene (JONSWAP or
Pierson-Moskowitz with the scene's spreading, wind direction, patch, seed; TMA
with finite-depth dispersion in water shallower than half the peak wavelength),
samples it at the scene's time with the planned choppiness, and places foam
(Monahan's coverage, paper eq. 2, on the cells where the surface breaks).
``marineopt mesh SCENE`` exports exactly this sample, so other tools can render
the same geometry. :func:`periodic_surface` turns it into the ray caster's
:class:`~marineopt.render.intersect.PeriodicSurface`.
"""

from __future__ import annotations

import math
import warnings
from typing import NamedTuple

import numpy as np

from marineopt.render.intersect import PeriodicSurface, bilinear_periodic
from marineopt.waves.sea import is_calm_wind

__all__ = ["SceneSurface", "surface_for_scene", "build_cascades", "combined_sample",
           "periodic_surface", "build_wave_field", "scene_sea", "shallow_water_note",
           "foam_intensity", "foam_intensity_reflected", "foam_albedo_texture", "foam_schedule", "foam_note", "foam_texture", "FOAM_UPSAMPLE",
           "FoamSchedule", "foam_coverage", "subgrid_slope_variance", "zoom_periodic_cubic"]


class SceneSurface(NamedTuple):
    """What :func:`surface_for_scene` returns.

    Attributes
    ----------
    wave_field : marineopt.waves.synthesis.WaveField
    sample : marineopt.waves.synthesis.SurfaceSample
        The surface at ``scene.surface.time_s`` with the planned choppiness.
    foam : (N, N) float ndarray
        Foam cover of each cell of the undisplaced grid in [0, 1], its mean Monahan's
        coverage (all 0 when the plan skips foam).
    """

    wave_field: object
    sample: object
    foam: np.ndarray
    #: The finer cascades (:mod:`marineopt.waves.cascades`) as ``(WaveField,
    #: SurfaceSample)`` pairs, empty when the plan uses one cascade.
    detail: tuple = ()
    #: Foam intensity on the undisplaced grid (:func:`foam_intensity`), None without foam.
    foam_intensity: np.ndarray | None = None
    #: The intensity times the reflectance of the foam by its age
    #: (:func:`foam_intensity_reflected`), None without foam. [unitless]
    foam_reflected: np.ndarray | None = None
    #: The intensity on the foam texture (:func:`_foam_grid_to_texture`) and its cover
    #: (:func:`foam_texture`), None without foam or when not yet built. [unitless]
    foam_texture_intensity: np.ndarray | None = None
    foam_texture_cover: np.ndarray | None = None


def build_wave_field(scene, *, waves: bool = True):
    """The scene's :class:`~marineopt.waves.synthesis.WaveField` (flat in a calm or ``waves=False``)."""
    from marineopt.waves.synthesis import GridResolutionWarning, WaveField

    s = scene.surface
    u = scene.wind.speed_m_s
    if not waves or is_calm_wind(u):
        return WaveField.flat(s.size_m, s.resolution)
    sea = scene_sea(scene)
    with warnings.catch_warnings():
        if sea.depth_limited:
            # Very shallow water shortens the peak wavelength (c = sqrt(g d)) below what
            # the scene's grid resolves; the waves are then capped at 0.78 d and their
            # unresolved slopes are carried by the sub-grid slope variance (Cox & Munk's
            # total less the resolved part), and --explain says so (shallow_water_note).
            warnings.simplefilter("ignore", GridResolutionWarning)
        return WaveField.from_spectrum(sea.omega_spectrum, sea.spreading, size_m=s.size_m,
                                       resolution=s.resolution, seed=s.seed,
                                       depth_m=sea.depth_m)


def build_cascades(scene, cascades: int):
    """The scene's :class:`~marineopt.waves.cascades.CascadeSet` of ``cascades`` cascades
    (at a wind above zero; 1 is :func:`build_wave_field`'s field)."""
    from marineopt.waves.cascades import CascadeSet
    from marineopt.waves.synthesis import GridResolutionWarning

    s = scene.surface
    sea = scene_sea(scene)
    with warnings.catch_warnings():
        if sea.depth_limited:  # as in build_wave_field
            warnings.simplefilter("ignore", GridResolutionWarning)
        return CascadeSet.from_spectrum(sea.omega_spectrum, sea.spreading, size_m=s.size_m,
                                        resolution=s.resolution, seed=s.seed,
                                        cascades=cascades,
                                        cascade_resolution=s.cascade_resolution,
                                        depth_m=sea.depth_m)


def scene_sea(scene):
    """The scene's :class:`~marineopt.waves.sea.WindSea` (at a wind above zero).

    Where the water is shallower than half the peak wavelength the waves feel the
    bottom: finite-depth dispersion, the TMA form of the spectrum (Bouws et al.
    1985) and McCowan's depth-limited breaking cap (``WindSea.depth_limited``,
    ``.breaking_limited``); deeper water keeps the deep-water spectrum and
    dispersion, and the depth then shapes only the light (the optical bottom).
    """
    from marineopt.waves.sea import wind_sea

    s = scene.surface
    return wind_sea(scene.wind.speed_m_s, fetch_m=scene.wind.fetch_m, spectrum=s.spectrum,
                    spreading=s.spreading, waves_towards_deg=scene.wind.waves_towards_deg,
                    depth_m=scene.water.depth_m, shallow_water_form=True)


def shallow_water_note(scene) -> str:
    """``""`` in deep water; else what the bottom does to the scene's waves (for ``--explain``)."""
    if is_calm_wind(scene.wind.speed_m_s):
        return ""
    sea = scene_sea(scene)
    if not sea.depth_limited:
        return ""
    note = (f"; {scene.water.depth_m:g} m deep, under half the peak wavelength: "
            f"{sea.spectrum.upper()} spectrum (Kitaigorodskii depth function), finite-depth "
            f"dispersion, Hs {sea.hs_m:.3g} m")
    if sea.breaking_limited:
        note += " (depth-limited breaking: capped at 0.78 of the depth)"
    from marineopt.waves.dispersion import wavenumber

    wavelength = 2.0 * math.pi / float(wavenumber(sea.omega_p_rad_s, sea.depth_m))
    cell = scene.surface.size_m / scene.surface.resolution
    if cell > wavelength / 2.0:
        note += (f"; the peak wavelength there, {wavelength:.3g} m, is shorter than the "
                 f"{cell:.3g} m grid resolves: its slopes are sub-grid")
    return note


def foam_coverage(scene) -> float:
    """Monahan's whitecap fraction for the scene's wind and temperatures (paper eq. 2). [unitless]"""
    from marineopt.foam import whitecap_coverage

    return float(whitecap_coverage(scene.wind.speed_m_s, scene.temperatures.water_c,
                                   scene.temperatures.air_c))


def surface_for_scene(scene, *, plan=None) -> SceneSurface:
    """The surface ``render`` uses for ``scene`` (same patch, seed, time, choppiness, foam).

    Parameters
    ----------
    scene : marineopt.render.scene.Scene
    plan : marineopt.render.plan.RenderPlan, optional
        The effect plan (default: :func:`marineopt.render.plan.plan_scene`); its
        ``waves``, ``choppy`` and ``foam`` decisions shape the surface.

    Returns
    -------
    SceneSurface
    """
    if plan is None:
        from marineopt.render.plan import plan_scene

        plan = plan_scene(scene)
    n_cascades = int(getattr(plan, "cascades", 1))
    detail: tuple = ()
    if (n_cascades > 1 and plan.enabled("waves")
            and not is_calm_wind(scene.wind.speed_m_s)):
        cs = build_cascades(scene, n_cascades)
        field = cs.fields[0]
        detail = tuple((f, f.sample(scene.surface.time_s)) for f in cs.fields[1:])
    else:
        field = build_wave_field(scene, waves=plan.enabled("waves"))
    chop = scene.surface.choppiness if plan.enabled("choppy") else 0.0
    sample = field.sample(scene.surface.time_s, choppiness=chop)
    n = scene.surface.resolution
    intensity = reflected = tex = tex_cover = None
    foam = np.zeros((n, n))
    if plan.enabled("foam"):
        cov = foam_coverage(scene)
        if cov > 0.0 and not getattr(field, "is_flat", False):
            from marineopt.foam import foam_opacity

            intensity, reflected, tex, tex_cover = _foam_grids(scene, field, chop, sample)
            foam = foam_opacity(intensity, cov)
    return SceneSurface(field, sample, foam, detail, intensity, reflected, tex, tex_cover)


#: Foam texture cells per side of one wave-grid cell: the foam's sub-cell shape.
FOAM_UPSAMPLE = 4

#: Largest side of the foam texture (memory: 16 MB of float32 at 2048).
FOAM_MAX_TEXTURE = 2048

#: Shortest breaking waves, as a fraction of the peak wavelength: Gemmrich & Farmer
#: (1999) found breaking predominantly at wave scales between 5 % and 80 % of the
#: dominant wave scale (as summarised in J. Atmos. Oceanic Technol. 22(3), 2005,
#: introduction). The breaking indicator is the Jacobian of the waves longer than
#: this, so foam forms on the crests of breaking waves, not on the grid's shortest
#: ripples (whose Jacobian, a second derivative, would otherwise dominate).
BREAKING_MIN_WAVELENGTH_FRACTION = 0.05

#: Steps of the foam's memory of earlier breaking per peak period: the crests move a
#: sixteenth of the peak wavelength between two remembered instants, so the foam they
#: leave is a trail, not a row of copies (a design choice).
FOAM_STEPS_PER_PEAK_PERIOD = 16


class FoamSchedule(NamedTuple):
    """What the foam of a scene remembers (:func:`foam_schedule`)."""

    #: Decay time of foam area, Monahan (1971) at the water's salinity. [s]
    decay_time_s: float
    #: Step between remembered instants (peak period / FOAM_STEPS_PER_PEAK_PERIOD). [s]
    step_s: float
    #: The remembered instants, the scene's time first. [s]
    times_s: np.ndarray
    #: Largest wave number of the breaking waves (BREAKING_MIN_WAVELENGTH_FRACTION). [rad m^-1]
    k_max_rad_m: float
    #: Length of the trail one step stands for: the peak phase speed times the step. [m]
    trail_m: float


def foam_schedule(scene) -> FoamSchedule:
    """The remembered instants and scales of the scene's foam (see :func:`foam_intensity`)."""
    from marineopt.foam import foam_history_times, whitecap_decay_time_monahan1971
    from marineopt.waves.dispersion import wavenumber

    sea = scene_sea(scene)
    tau = float(whitecap_decay_time_monahan1971(scene.water.salinity_psu))
    t_p = 2.0 * math.pi / sea.omega_p_rad_s
    lam_p = 2.0 * math.pi / float(wavenumber(np.array(sea.omega_p_rad_s), sea.depth_m))
    step = t_p / FOAM_STEPS_PER_PEAK_PERIOD
    times = foam_history_times(float(scene.surface.time_s), tau, step)
    return FoamSchedule(tau, step, times,
                        2.0 * math.pi / (BREAKING_MIN_WAVELENGTH_FRACTION * lam_p),
                        lam_p / t_p * step)


def foam_note(scene, cell_m: float | None = None) -> str:
    """One line for ``--explain``: how the scene's foam is made."""
    from marineopt.foam import FRESH_FOAM_REFLECTANCE, WHITECAP_REFLECTANCE

    fs = foam_schedule(scene)
    note = (f"persistent foam: breaking of waves over {2 * math.pi / fs.k_max_rad_m:.3g} m "
            f"(Jacobian), {fs.times_s.size} instants over the last "
            f"{fs.times_s[0] - fs.times_s[-1]:.3g} s "
            f"decayed by Monahan's {fs.decay_time_s:.3g} s, trails of {fs.trail_m:.3g} m "
            f"along the waves, reflectance {FRESH_FOAM_REFLECTANCE:g} fresh fading with age "
            f"to a mean of {WHITECAP_REFLECTANCE:g}")
    if cell_m:
        note += f", foam texture {cell_m:.3g} m"
    return note


def foam_intensity(scene, field, choppiness: float) -> np.ndarray:
    """Foam intensity of the scene at its time (:func:`foam_intensity_reflected`'s first
    grid). [unitless]"""
    return foam_intensity_reflected(scene, field, choppiness)[0]


def foam_intensity_reflected(scene, field, choppiness: float,
                             sample=None) -> tuple[np.ndarray, np.ndarray]:
    r"""Foam intensity of the scene at its time, in the water's (undisplaced) coordinates,
    and that intensity times the reflectance of the foam by its age.

    :func:`marineopt.foam.persistent_foam` of the breaking indicator
    (:meth:`~marineopt.waves.synthesis.WaveField.breaking_indicator`: minus the
    Jacobian of the choppy surface, or the slope without choppiness) of the waves
    longer than :data:`BREAKING_MIN_WAVELENGTH_FRACTION` of the peak wavelength, at
    the instants :func:`foam_schedule` gives: a fixed window of three decay times
    (Monahan 1971 at the water's salinity) before ``surface.time_s``, one step per
    :data:`FOAM_STEPS_PER_PEAK_PERIOD` of the peak period. Foam made at an earlier
    time stays with its water, which the waves' Stokes drift
    (:meth:`~marineopt.waves.synthesis.WaveField.stokes_drift_m_s`, along the waves)
    has carried on by its age; each instant stands for the step around it, over which
    the breaking crests ran on at the peak phase speed, so its foam is a trail of that
    length along the waves (:func:`_trail`). A pure function of the scene and its
    time: no state passes between frames.

    The foam remembered from each instant has the reflectance of its age
    (:func:`marineopt.foam.foam_population_reflectances`: 0.55 when fresh, Whitlock et
    al. 1982, fading so that the area-weighted mean of the remembered instants is
    Koepke's effective 0.22); the second grid carries intensity x reflectance through
    the same trails, so the reflectance of a cell's foam is their ratio.

    The ages' shares are the cover each shows: with ``sample`` (the surface sample the
    foam texture is built on), the cover of the texture the renderer looks up
    (:func:`foam_texture`: moved with the sheet, upsampled, its own opacity threshold),
    taken back to the grid through the transpose of that linear map
    (:func:`_foam_texture_to_grid_adjoint`), so that the rendered cover-weighted
    reflectance is Koepke's 0.22 (to the upsampling's clipping, tested); without it, the
    cover of the wave grid's own opacity.
    """
    return _foam_grids(scene, field, choppiness, sample)[:2]


def _foam_grids(scene, field, choppiness: float, sample=None):
    """:func:`foam_intensity_reflected`'s two grids, and with ``sample`` the texture's
    intensity and cover it took the shares on (:func:`foam_texture`'s; else None, None),
    for :func:`periodic_surface` to use rather than build them again."""
    from scipy import ndimage

    from marineopt.foam import (foam_opacity, foam_population_reflectances,
                                persistent_foam_terms)

    fs = foam_schedule(scene)
    t = float(scene.surface.time_s)
    ux, uy = field.stokes_drift_m_s()
    cell = field.size_m / field.resolution
    breaking = []
    for tj in fs.times_s:
        b = np.asarray(field.breaking_indicator(tj, choppiness, k_max_rad_m=fs.k_max_rad_m),
                       dtype=float)
        age = t - tj
        if age > 0.0 and (ux or uy):
            b = ndimage.shift(b, (uy * age / cell, ux * age / cell), order=1, mode="grid-wrap")
        breaking.append(b)
    ages = t - fs.times_s
    cov = foam_coverage(scene)
    towards = sea_direction_deg(scene)
    terms = np.stack([_trail(term, cell, fs.trail_m, towards) for term in
                      persistent_foam_terms(breaking, ages, cov, decay_time_s=fs.decay_time_s)])
    f = terms.sum(axis=0)
    # the share of each age in the cover the render shows (the opacity-weighted foam, whose
    # faintest, oldest part the opacity threshold leaves out): its reflectances are set so
    # that this population's mean is Koepke's 0.22
    f_tex = cover_tex = None
    if sample is None:
        share = _cover_share(f, foam_opacity(f, cov))
    else:
        f_tex = _foam_grid_to_texture(f, sample)
        cover_tex = foam_opacity(f_tex, cov)
        share = _foam_texture_to_grid_adjoint(_cover_share(f_tex, cover_tex), sample)
    # (on the texture an age's share can come out a little below 0 where the cubic
    # upsampling of its faint foam undershoots beside another age's: none of the cover is
    # its, so 0)
    weights = np.maximum(np.einsum("jyx,yx->j", terms, share), 0.0)
    if not weights.sum() > 0.0:
        weights = None
    refl = foam_population_reflectances(ages, fs.decay_time_s, weights)
    return f, np.einsum("j,jyx->yx", refl, terms), f_tex, cover_tex


def _cover_share(f: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """Opacity per unit intensity, ``alpha / f`` (0 where ``f`` is 0; ``alpha`` the cover
    :func:`marineopt.foam.foam_opacity` makes of ``f``): the share of a point's cover that
    each term of its intensity makes. [unitless]"""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(f > 0.0, alpha / np.where(f > 0.0, f, 1.0), 0.0)


def sea_direction_deg(scene) -> float:
    """Direction the scene's waves travel towards, clockwise from north. [deg]"""
    return float(scene.wind.waves_towards_deg)


def _trail(f: np.ndarray, cell_m: float, length_m: float, towards_deg: float) -> np.ndarray:
    """``f`` averaged over a segment of ``length_m`` [m] along ``towards_deg`` (a box filter
    in Fourier space, periodic): each remembered instant stands for the interval around it,
    during which the breaking crests ran on at the peak phase speed (c_p dt = lambda_p dt /
    T_p, deep water) and left their foam behind them."""
    n = f.shape[0]
    k = np.fft.fftfreq(n, d=cell_m) * 2.0 * math.pi
    kx = np.fft.rfftfreq(n, d=cell_m) * 2.0 * math.pi
    th = math.radians(towards_deg)
    ex, ey = math.sin(th), math.cos(th)
    kpar = kx[None, :] * ex + k[:, None] * ey
    kernel = np.sinc(kpar * length_m / (2.0 * math.pi))  # np.sinc(x) = sin(pi x)/(pi x)
    return np.maximum(np.fft.irfft2(np.fft.rfft2(f) * kernel, s=f.shape), 0.0)


def foam_texture(scene, intensity: np.ndarray, sample) -> np.ndarray:
    """The render's foam cover: ``intensity`` moved with the choppy sheet onto the regular
    grid, upsampled :data:`FOAM_UPSAMPLE` times (cubic spline, periodic; at most
    :data:`FOAM_MAX_TEXTURE` texels a side) and calibrated by
    :func:`marineopt.foam.foam_opacity` so that its mean is Monahan's coverage. [unitless]
    """
    from marineopt.foam import foam_opacity

    return foam_opacity(_foam_grid_to_texture(intensity, sample), foam_coverage(scene))


def _foam_grid_to_texture(grid: np.ndarray, sample) -> np.ndarray:
    """A foam grid moved with the choppy sheet and upsampled as :func:`foam_texture` does."""
    f = np.asarray(grid, dtype=float)
    if getattr(sample, "choppiness", 0.0) > 0.0:
        f = _resample_with_sheet(f, sample)
    n = f.shape[0]
    r = max(1, min(FOAM_UPSAMPLE, FOAM_MAX_TEXTURE // n))
    if r > 1:
        f = np.maximum(zoom_periodic_cubic(f, r), 0.0)
    return f


def _cubic_bspline(x: np.ndarray) -> np.ndarray:
    """The centred cubic B-spline beta^3(x) (Unser 1999, "Splines: a perfect fit for signal
    and image processing", IEEE Signal Process. Mag. 16(6), 22-38): 2/3 - x^2 + |x|^3/2
    for |x| < 1, (2 - |x|)^3/6 for 1 <= |x| < 2, else 0. [unitless]"""
    a = np.abs(x)
    return np.where(a < 1.0, 2.0 / 3.0 - a * a + 0.5 * a ** 3,
                    np.where(a < 2.0, (2.0 - a) ** 3 / 6.0, 0.0))


def zoom_periodic_cubic(grid: np.ndarray, r: int) -> np.ndarray:
    """A periodic N x N grid upsampled ``r`` times (an integer) by cubic-spline
    interpolation: ``scipy.ndimage.zoom(grid, r, order=3, mode="grid-wrap",
    grid_mode=True)``, computed as that zoom's r phases per axis. The spline coefficients
    are scipy's (``spline_filter``, periodic); output texel ``r i + k`` lies at input
    coordinate ``i + (k + 1/2)/r - 1/2``, whose value is a fixed 5-tap filter of the
    coefficients (weights beta^3(d - m), m = -2..2, :func:`_cubic_bspline`), applied with
    ``scipy.ndimage.correlate1d``: the same values to rounding (tested against the zoom),
    about 7x faster than the zoom's general coordinate mapping at 256 -> 1024."""
    from scipy import ndimage

    c = ndimage.spline_filter(np.asarray(grid, dtype=float), order=3, mode="grid-wrap")
    taps = np.arange(-2, 3)
    for axis in (0, 1):
        shape = list(c.shape)
        shape[axis] *= r
        out = np.empty(shape)
        for k in range(r):
            d = (k + 0.5) / r - 0.5
            phase = [slice(None), slice(None)]
            phase[axis] = slice(k, None, r)
            ndimage.correlate1d(c, _cubic_bspline(d - taps), axis=axis, mode="wrap",
                                output=out[tuple(phase)])
        c = out
    return c


def zoom_periodic_cubic_adjoint(texture: np.ndarray, r: int) -> np.ndarray:
    """The adjoint (transpose) of :func:`zoom_periodic_cubic`: the N x N grid ``g`` with
    ``sum(zoom(a) * texture) == sum(a * g)`` for every grid ``a`` (tested).

    The zoom is the r-phase filter per axis after scipy's periodic spline prefilter; its
    transpose is each phase's filter transposed (``correlate1d`` with the taps reversed),
    summed over the phases, axis 1 then axis 0, then the prefilter, which is its own
    transpose (the inverse of a symmetric circulant, the B-spline's samples 1/6, 4/6,
    1/6). Used to take a sum over the texture back onto the wave grid in one pass.
    """
    from scipy import ndimage

    g = np.asarray(texture, dtype=float)
    taps = np.arange(-2, 3)
    for axis in (1, 0):
        shape = list(g.shape)
        shape[axis] //= r
        out = np.zeros(shape)
        for k in range(r):
            d = (k + 0.5) / r - 0.5
            phase = [slice(None), slice(None)]
            phase[axis] = slice(k, None, r)
            out += ndimage.correlate1d(g[tuple(phase)], _cubic_bspline(d - taps)[::-1],
                                       axis=axis, mode="wrap")
        g = out
    return ndimage.spline_filter(g, order=3, mode="grid-wrap")


def foam_albedo_texture(scene, intensity: np.ndarray, reflected: np.ndarray, sample,
                        opacity: np.ndarray) -> np.ndarray:
    """Foam cover times the reflectance of its foam (premultiplied, like the cover it
    filters with): ``opacity`` x ``reflected / intensity`` on the texture of
    :func:`foam_texture` (Koepke's 0.22 where the intensity is 0, where the cover is 0 too).
    The reflectance is clipped to [0, 0.55] (the cubic upsampling can overshoot). [unitless]
    """
    return _albedo_on_texture(_foam_grid_to_texture(intensity, sample),
                              _foam_grid_to_texture(reflected, sample), opacity)


def _albedo_on_texture(f: np.ndarray, fr: np.ndarray, opacity: np.ndarray) -> np.ndarray:
    """:func:`foam_albedo_texture` from the intensity ``f`` and reflected intensity ``fr``
    already on the texture."""
    from marineopt.foam import FRESH_FOAM_REFLECTANCE, WHITECAP_REFLECTANCE

    with np.errstate(divide="ignore", invalid="ignore"):
        refl = np.where(f > 0.0, fr / np.where(f > 0.0, f, 1.0), WHITECAP_REFLECTANCE)
    return np.asarray(opacity, float) * np.clip(refl, 0.0, FRESH_FOAM_REFLECTANCE)


def _sheet_coordinates(sample) -> tuple[np.ndarray, np.ndarray]:
    """The undisplaced grid coordinates [cells] that the choppy sheet carries to each
    node of the regular grid (the displacement inverted by fixed-point iteration)."""
    n = sample.resolution
    dx_m = sample.size_m / n
    jj, ii = np.mgrid[0:n, 0:n].astype(float)
    disp = np.stack([np.asarray(sample.disp_x, float), np.asarray(sample.disp_y, float)],
                    -1) / dx_m
    u, v = ii.copy(), jj.copy()
    for _ in range(6):
        dd = bilinear_periodic(disp, u, v)
        u, v = ii - dd[..., 0], jj - dd[..., 1]
    return u, v


def _resample_with_sheet(grid: np.ndarray, sample) -> np.ndarray:
    """A field on the undisplaced grid, moved with the choppy sheet onto the regular grid."""
    return bilinear_periodic(grid, *_sheet_coordinates(sample))


def _resample_with_sheet_adjoint(field: np.ndarray, sample) -> np.ndarray:
    """The transpose of :func:`_resample_with_sheet` (a linear map of the grid): each
    regular node's value spread back onto the four undisplaced nodes its bilinear lookup
    read, with the same weights (tested: ``sum(S(a) * b) == sum(a * S^T(b))``)."""
    u, v = _sheet_coordinates(sample)
    n = sample.resolution
    fu0, fv0 = np.floor(u), np.floor(v)
    fu, fv = (u - fu0).ravel(), (v - fv0).ravel()
    i0 = fu0.astype(np.int64).ravel() % n
    j0 = fv0.astype(np.int64).ravel() % n
    i1, j1 = (i0 + 1) % n, (j0 + 1) % n
    b = np.asarray(field, dtype=float).ravel()
    out = np.zeros(n * n)
    for jj, ii, w in ((j0, i0, (1 - fu) * (1 - fv)), (j0, i1, fu * (1 - fv)),
                      (j1, i0, (1 - fu) * fv), (j1, i1, fu * fv)):
        out += np.bincount(jj * n + ii, weights=w * b, minlength=n * n)
    return out.reshape(n, n)


def _foam_texture_to_grid_adjoint(texture: np.ndarray, sample) -> np.ndarray:
    """The transpose of :func:`_foam_grid_to_texture`'s linear part (the sheet's
    resampling, then the upsampling): sums over the texture taken back to the grid."""
    g = np.asarray(texture, dtype=float)
    r = g.shape[0] // sample.resolution
    if r > 1:
        g = zoom_periodic_cubic_adjoint(g, r)
    if getattr(sample, "choppiness", 0.0) > 0.0:
        g = _resample_with_sheet_adjoint(g, sample)
    return g


def combined_sample(sample, detail_samples=()):
    """The whole multi-scale surface at the vertices of cascade 0's grid.

    ``sample`` (cascade 0, with its choppy displacement) with the heights and slopes of
    the finer cascades' samples ``detail_samples`` added at each vertex's displaced
    position, by the bilinear lookup the renderer uses for them
    (:class:`~marineopt.render.intersect.SlopeLayer`). A vertex grid of cascade 0
    samples the finer waves, shorter than its cells, only at its vertices: it is the
    same surface, as coarse as the mesh. ``sample`` itself when there are no finer
    cascades.
    """
    if not detail_samples:
        return sample
    pos = np.asarray(sample.positions, dtype=float)
    x, y = pos[..., 0], pos[..., 1]
    h = np.asarray(sample.height, dtype=float).copy()
    sx = np.asarray(sample.slope_x, dtype=float).copy()
    sy = np.asarray(sample.slope_y, dtype=float).copy()
    for ds in detail_samples:
        cell = ds.size_m / ds.resolution
        grids = np.stack([np.asarray(a, dtype=float) for a in (ds.height, ds.slope_x,
                                                                ds.slope_y)], axis=-1)
        v = bilinear_periodic(grids, x / cell, y / cell)
        h += v[..., 0]
        sx += v[..., 1]
        sy += v[..., 2]
    return sample._replace(height=h, slope_x=sx, slope_y=sy)


def subgrid_slope_variance(scene, wave_field, detail_fields=()) -> float:
    r"""Slope variance per axis of the waves shorter than the grid resolves. [unitless]

    Cox & Munk's (1954) clean-surface total mean-square slope
    (:func:`marineopt.waves.statistics.mean_square_slope_cox_munk1954`) minus
    the grid's resolved expected mean-square slope, and minus that of the finer
    cascades ``detail_fields`` (so no slope is counted twice: what the cascades
    resolve leaves the statistical remainder), split evenly between the axes (an
    isotropic remainder: the capillary and short gravity waves are much less
    directional than the peak). 0 at zero wind.
    """
    if getattr(wave_field, "is_flat", False) or is_calm_wind(scene.wind.speed_m_s):
        return 0.0
    total = _cox_munk_mss(scene.wind.speed_m_s)
    resolved = float(wave_field.mss_expected) + sum(float(f.mss_expected)
                                                    for f in detail_fields)
    return max(total - resolved, 0.0) / 2.0


def _cox_munk_mss(wind_speed_10m: float) -> float:
    """Cox & Munk's clean-surface total mean-square slope for the scene's wind. [unitless]

    Cox & Munk's wind is at 12.5 m; the scene's U10 is used as is (the
    logarithmic profile makes U12.5 about 2 % larger over the sea, well inside
    the fit's quoted +-0.004 uncertainty).
    """
    from marineopt.waves.statistics import mean_square_slope_cox_munk1954

    return float(mean_square_slope_cox_munk1954(wind_speed_10m))


def _unchop(sample) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Height and slopes of a choppy sheet resampled onto the regular grid.

    The sheet is ``(x0 + D(x0), eta(x0))``; for each grid node ``x`` we solve
    ``x0 + D(x0) = x`` by fixed-point iteration ``x0 <- x - D(x0)`` (a few
    steps; exact where the map does not fold), then take ``eta(x0)`` and the
    slopes by central differences of the resampled height.
    """
    n = sample.resolution
    dx_m = sample.size_m / n
    jj, ii = np.mgrid[0:n, 0:n].astype(float)
    u, v = ii.copy(), jj.copy()
    disp = np.stack([np.asarray(sample.disp_x, float), np.asarray(sample.disp_y, float)], -1) / dx_m
    for _ in range(6):
        dd = bilinear_periodic(disp, u, v)
        u = ii - dd[..., 0]
        v = jj - dd[..., 1]
    h = bilinear_periodic(np.asarray(sample.height, float), u, v)
    sx = (np.roll(h, -1, axis=1) - np.roll(h, 1, axis=1)) / (2.0 * dx_m)
    sy = (np.roll(h, -1, axis=0) - np.roll(h, 1, axis=0)) / (2.0 * dx_m)
    return h, sx, sy


def _longest_wave_m(field) -> float:
    """Longest wave a band-limited cascade carries (its band's lower edge). [m]"""
    k = np.hypot(field._kx, field._ky)
    carried = field._power_half > 0
    return float(2.0 * math.pi / k[carried].min()) if np.any(carried) else math.inf


def periodic_surface(scene, surf: SceneSurface) -> PeriodicSurface:
    """The ray caster's view of the scene surface (heights, slope pyramid, foam)."""
    from marineopt.foam import foam_opacity

    sample = surf.sample
    foam = np.asarray(surf.foam, dtype=float)
    texture = albedo = None
    if surf.foam_intensity is not None:
        # foam_texture and foam_albedo_texture, the intensity upsampled once for both
        # (by surface_for_scene, which took the ages' shares on it)
        f, texture = surf.foam_texture_intensity, surf.foam_texture_cover
        if texture is None:
            f = _foam_grid_to_texture(surf.foam_intensity, sample)
            texture = foam_opacity(f, foam_coverage(scene))
        if surf.foam_reflected is not None:
            albedo = _albedo_on_texture(f, _foam_grid_to_texture(surf.foam_reflected, sample),
                                        texture)
    if getattr(sample, "choppiness", 0.0) > 0.0:
        h, sx, sy = _unchop(sample)
        if foam.any() and texture is None:
            # foam moves with the sheet: resample it like the height
            foam = np.clip(_resample_with_sheet(foam, sample), 0.0, 1.0)
    else:
        h = np.asarray(sample.height, float)
        sx = np.asarray(sample.slope_x, float)
        sy = np.asarray(sample.slope_y, float)
    x0 = float(sample.x_m[0])
    y0 = float(sample.y_m[0])
    from marineopt.render.intersect import SlopeLayer

    layers = tuple(SlopeLayer.from_grids(ds.height, ds.slope_x, ds.slope_y, size_m=ds.size_m,
                                         longest_m=_longest_wave_m(f))
                   for f, ds in surf.detail)
    return PeriodicSurface.from_grids(h, sx, sy, size_m=sample.size_m, x0_m=x0, y0_m=y0,
                                      foam=foam,
                                      subgrid_slope_variance=subgrid_slope_variance(
                                          scene, surf.wave_field,
                                          [f for f, _ in surf.detail]),
                                      detail=layers, foam_texture=texture,
                                      foam_albedo_texture=albedo)
