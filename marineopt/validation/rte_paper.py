"""The paper's in-water model (eqs. 6-7) and Gordon et al. (1988) against the reference RTE solver.

The reference is :func:`marineopt.water.rte.solve_rte` (CDISORT, validated against Mobley et
al. 1993 in ``validation/rte.py``), given the same water as the closed forms: the library's
a, b and bb of each Jerlov type (:func:`marineopt.water.iops.water_iops`), with a phase
function that has exactly that bb/b (Petzold's average particle of Mobley et al. 1993 Table 2
mixed with Morel's pure-water phase function, see :func:`rte_phase_for`). Both sides see the
same flat surface (n = 4/3), the same sun (black sky) and the same Ed(0-) convention as the
renderer (the sun's beam through the surface, ``render/shade.py``), so the comparison measures
the transport approximations alone. Water-leaving radiance on both sides is
Lw = Lu(0-) T / n^2 along the refracted view ray.

Grid (coarse, so that ``make validate`` stays within its budget): the ten Jerlov types x
seven wavelengths x four sun zeniths, each solve giving every view zenith and azimuth at once.
The solves are made once per run (:func:`rte_grid`, cached in the process) and shared by the
four checks of this module. These are validations (an established solver nobody here wrote)
of simplifications known not to reproduce it: known deviations, with the numbers in the
paragraphs.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np

from marineopt.validation._registry import register

WAVELENGTHS_NM = (400.0, 450.0, 500.0, 550.0, 600.0, 650.0, 700.0)
SUN_ZENITHS_DEG = (0.0, 25.0, 50.0, 70.0)
#: View zenith angles in the air (0: looking straight down); refracted to 0-45 deg in water,
#: the whole cone of water-leaving light a viewer above the surface can see up to 80 deg.
VIEW_ZENITHS_AIR_DEG = (0.0, 20.0, 40.0, 60.0, 80.0)
#: Relative azimuth of the leaving light's travel direction to the sun's rays (0: the viewer
#: faces the sun).
RELATIVE_AZIMUTHS_DEG = (0.0, 45.0, 90.0, 135.0, 180.0)
#: Bottom for eq. 6: a Lambertian bottom of this albedo at this depth (a tropical scene).
BOTTOM_DEPTH_M = 5.0
BOTTOM_ALBEDO = 0.3
#: Solver settings. Measured on a type-II-like water (albedo 0.6, sun 30 deg, views 0-80
#: deg): Lw with (streams 64, pseudo-beam streams 16, 4 interface nodes, 12 azimuth steps)
#: agrees with solve_rte's defaults (64, 32, 8, 24) to 1e-4 relative, at a quarter of the
#: time; 64 -> 128 streams moves the nadir Lu by 0.8 % (tests/test_rte.py).
SOLVER = dict(streams=64, diffuse_streams=16, interface_nodes=4, azimuth_steps=12)
#: The reference's own accuracy: stream truncation (0.8 %) plus the agreement with the
#: seven-model average of Mobley et al. 1993 (within s/x, a few per cent for Lu, in 40 of 42
#: cells; validation/rte.py). A model
#: within this of the RTE everywhere would be as good as the reference can tell. [relative]
REFERENCE_ACCURACY = 0.03


class RTEGrid(NamedTuple):
    """Reference solutions and the inputs both sides share (axes: type, wl, sun, view, az)."""

    water_types: tuple
    wavelength_nm: np.ndarray
    sun_zenith_deg: np.ndarray
    view_zenith_air_deg: np.ndarray
    relative_azimuth_deg: np.ndarray
    #: a, b, bb, kd, c of the water given to both sides, shape (type, wl). [m^-1]
    a: np.ndarray
    b: np.ndarray
    bb: np.ndarray
    kd: np.ndarray
    #: Ed(0-) of the renderer's convention for E_perp = 1: mu_s T(mu_s), shape (sun,).
    ed0: np.ndarray
    #: Cosine of the refracted view ray in the water and the factor T/n^2 out, shape (view,).
    mu_view_water: np.ndarray
    t_out: np.ndarray
    #: Water-leaving radiance of the RTE for E_perp = 1, shape (type, wl, sun, view, az).
    lw: np.ndarray


def _petzold_normalised(angle_deg):
    """The Table 2 phase function divided by its normalisation integral (1.0019)."""
    from marineopt.water import rte

    return rte.phase_petzold_mobley1993(angle_deg) / _petzold_norm()


@functools.lru_cache(maxsize=1)
def _petzold_norm() -> float:
    from marineopt.water import rte

    ang, _ = rte._petzold_table()
    return float(rte.legendre_moments(rte.phase_petzold_mobley1993, 0, breakpoints_deg=ang)[0])


@functools.lru_cache(maxsize=1)
def _petzold_backscatter_fraction() -> float:
    """bb/b of the normalised Table 2 phase function, by quadrature over 90-180 deg."""
    from scipy.integrate import trapezoid

    psi = np.linspace(90.0, 180.0, 4001)
    back = trapezoid(2.0 * np.pi * _petzold_normalised(psi) * np.sin(np.radians(psi)),
                     np.radians(psi))
    return float(back)


def rte_phase_for(b: float, bb: float, b_water: float | None = None):
    """The phase-function mixture given to the RTE, and its scattering split (b_w, b_p).

    With ``b_water`` None: the split that reproduces the given bb exactly,
    b_w = (bb - B_p b)/(1/2 - B_p) (Morel's water phase function backscatters 1/2, Petzold's
    particles B_p = 0.0183), clipped to [0, b]. With ``b_water`` given: water b_w and
    particles b - b_w (their own bb follows).
    """
    from marineopt.water import rte

    bp_frac = _petzold_backscatter_fraction()
    if b_water is None:
        b_w = float(np.clip((bb - bp_frac * b) / (0.5 - bp_frac), 0.0, b))
    else:
        b_w = float(b_water)
    return rte.phase_mixture(b_w, b - b_w, particle=_petzold_normalised), b_w


@functools.lru_cache(maxsize=None)
def rte_grid(variant: str = "paper", bottom: bool = False) -> RTEGrid:
    """Solve the RTE over the module's grid, once per run (cached in the process).

    ``variant="paper"``: the library's default water (``water_iops``), phase matched to its
    bb. ``variant="water"``: the same particles plus pure sea water's own scattering
    (Morel 1988 bw, ``pure_water_scattering=True``), each with its own phase function.
    ``bottom``: a Lambertian bottom of :data:`BOTTOM_ALBEDO` at :data:`BOTTOM_DEPTH_M`.
    """
    from marineopt.constants import N_AIR, N_WATER
    from marineopt.optics.fresnel import fresnel_dielectric, radiance_crossing_factor
    from marineopt.water import rte
    from marineopt.water.iops import pure_water_scattering_morel1988, water_iops
    from marineopt.water.jerlov import WATER_TYPES

    wl = np.array(WAVELENGTHS_NM)
    suns = np.array(SUN_ZENITHS_DEG)
    views = np.array(VIEW_ZENITHS_AIR_DEG)
    azs = np.array(RELATIVE_AZIMUTHS_DEG)
    with_water = variant == "water"
    ang, _ = rte._petzold_table()
    shape = (len(WATER_TYPES), len(wl))
    a, b, bb, kd = (np.empty(shape) for _ in range(4))
    lw = np.empty(shape + (len(suns), len(views), len(azs)))
    bw = pure_water_scattering_morel1988(wl)
    for i, wt in enumerate(WATER_TYPES):
        iop = water_iops(wl, water_type=wt, pure_water_scattering=with_water)
        a[i], b[i], bb[i], kd[i] = iop.a, iop.b, iop.bb, iop.kd
        for j in range(len(wl)):
            beta, _ = rte_phase_for(b[i, j], bb[i, j], bw[j] if with_water else None)
            phase = rte.prepare_phase(beta, SOLVER["streams"], breakpoints_deg=ang)
            c = a[i, j] + b[i, j]
            extra = (dict(bottom_optical_depth=c * BOTTOM_DEPTH_M, bottom_albedo=BOTTOM_ALBEDO)
                     if bottom else {})
            for k, sz in enumerate(suns):
                res = rte.solve_rte([0.0], b[i, j] / c, phase, float(sz), n_water=N_WATER,
                                    n_air=N_AIR, view_zenith_air_deg=views,
                                    relative_azimuth_deg=azs, **SOLVER, **extra)
                lw[i, j, k] = res.lw
    mu_s = np.cos(np.radians(suns))
    ed0 = mu_s * fresnel_dielectric(mu_s, N_AIR, N_WATER).t
    fr = fresnel_dielectric(np.cos(np.radians(views)), N_AIR, N_WATER)
    mu_w = np.asarray(fr.cos_theta_t, dtype=float)
    t_out = (fresnel_dielectric(mu_w, N_WATER, N_AIR).t
             * float(radiance_crossing_factor(N_WATER, N_AIR)))
    return RTEGrid(tuple(WATER_TYPES), wl, suns, views, azs, a, b, bb, kd, ed0, mu_w,
                   np.asarray(t_out), lw)


def _broadcast_model(g: RTEGrid, lu_over_ed: np.ndarray) -> np.ndarray:
    """Lw of a model for every grid cell, from Lu(0-)/Ed(0-) of shape (type, wl[, view])."""
    lu = lu_over_ed if lu_over_ed.ndim == 3 else lu_over_ed[:, :, None]
    out = lu[:, :, None, :] * g.ed0[None, None, :, None] * g.t_out[None, None, None, :]
    return np.broadcast_to(out[..., None], g.lw.shape)


def eq7_lw(g: RTEGrid, bb: np.ndarray | None = None) -> np.ndarray:
    """The paper's eq. 7 (deep water) on the grid, as the renderer evaluates it."""
    from marineopt.water.transport import diffuse_radiance_premoze2000

    return _broadcast_model(g, diffuse_radiance_premoze2000(g.bb if bb is None else bb, g.a,
                                                            1.0))


def gordon_lw(g: RTEGrid, bb: np.ndarray | None = None) -> np.ndarray:
    """Gordon et al. (1988) on the grid."""
    from marineopt.water.transport import upwelling_radiance_gordon1988

    return _broadcast_model(g, upwelling_radiance_gordon1988(g.bb if bb is None else bb, g.a,
                                                             1.0))


def eq6_lw(g: RTEGrid) -> np.ndarray:
    """The paper's eq. 6 with the bottom of the grid, along each refracted view ray."""
    from marineopt.water.transport import radiance_below_surface

    lu = radiance_below_surface(g.mu_view_water[None, None, :], depth_m=BOTTOM_DEPTH_M,
                                a=g.a[:, :, None], b=g.b[:, :, None], bb=g.bb[:, :, None],
                                kd=g.kd[:, :, None], ed0=1.0, bottom_albedo=BOTTOM_ALBEDO)
    return _broadcast_model(g, lu)


class Errors(NamedTuple):
    """|model / RTE - 1| summarised per type (over wavelength, sun, view, azimuth)."""

    ratio: np.ndarray  #: model / RTE, grid shape
    median: np.ndarray  #: per type
    worst: np.ndarray  #: per type (largest |ratio - 1|)
    median_all: float
    worst_all: float


def errors(model: np.ndarray, ref: np.ndarray) -> Errors:
    ratio = model / ref
    err = np.abs(ratio - 1.0).reshape(ratio.shape[0], -1)
    return Errors(ratio, np.median(err, axis=1), np.max(err, axis=1), float(np.median(err)),
                  float(np.max(err)))


def _per_type_text(types, e: Errors) -> str:
    return "; ".join(f"{t} {100 * m:.0f} % / {100 * w:.0f} %"
                     for t, m, w in zip(types, e.median, e.worst))


def _map_figure(ctx, g: RTEGrid, models: list[tuple[str, Errors]], title: str):
    """Per type: log2 of model/RTE over wavelength (x) and sun x view zenith (y), at 90 deg
    azimuth; below, median and worst |ratio - 1| per type for every model."""
    from matplotlib.colors import Normalize

    fig, _ = ctx.figure(width=13.0, height=8.6)
    fig.clear()
    types = list(g.water_types)
    mosaic = [types[:5], types[5:], ["summary"] * 5]
    axd = fig.subplot_mosaic(mosaic, height_ratios=[1, 1, 0.9])
    e0 = models[0][1]
    i_az = list(g.relative_azimuth_deg).index(90.0)
    norm = Normalize(-1.0, 1.0)
    ns, nv = len(g.sun_zenith_deg), len(g.view_zenith_air_deg)
    im = None
    for i, t in enumerate(types):
        ax = axd[t]
        r = e0.ratio[i, :, :, :, i_az]  # (wl, sun, view)
        img = np.log2(r.reshape(len(g.wavelength_nm), ns * nv).T)
        im = ax.imshow(img, aspect="auto", cmap="RdBu_r", norm=norm, origin="lower",
                       extent=(g.wavelength_nm[0] - 25, g.wavelength_nm[-1] + 25, 0, ns * nv))
        ax.set_yticks(np.arange(ns) * nv + nv / 2,
                      [f"sun {s:g}°" for s in g.sun_zenith_deg], fontsize=6)
        for k in range(1, ns):
            ax.axhline(k * nv, color="k", lw=0.5)
        ax.set_title(f"type {t}", fontsize=9)
        ax.tick_params(labelsize=6)
        if i >= 5:
            ax.set_xlabel("wavelength [nm]", fontsize=7)
    cb = fig.colorbar(im, ax=[axd[t] for t in types], shrink=0.8)
    ticks = np.array([0.5, 0.7, 1.0, 1.4, 2.0])
    cb.set_ticks(np.log2(ticks), labels=[f"{v:g}" for v in ticks])
    cb.set_label(f"{models[0][0]} / RTE (log scale); rows: view 0-80° in each sun band",
                 fontsize=7)
    ax = axd["summary"]
    x = np.arange(len(types))
    wbar = 0.8 / len(models)
    for k, (name, e) in enumerate(models):
        off = (k - (len(models) - 1) / 2) * wbar
        ax.bar(x + off, 100 * e.median, wbar, color=f"C{k}", label=f"{name}: median")
        ax.scatter(x + off, 100 * e.worst, color=f"C{k}", marker="v", zorder=3,
                   label=f"{name}: worst")
    ax.axhline(100 * REFERENCE_ACCURACY, color="k", ls=":", lw=0.8,
               label="reference accuracy (tolerance)")
    from matplotlib.ticker import ScalarFormatter

    ax.set_yscale("log")
    ax.yaxis.set_major_formatter(ScalarFormatter())
    ax.set_xticks(x, types)
    ax.set_xlim(-0.6, len(types) + 1.9)  # room on the right for the legend
    ax.set_ylabel("|model / RTE - 1| [%]")
    ax.legend(fontsize=7, loc="center right")
    fig.suptitle(title, fontsize=10)
    return fig


_SETUP = (
    "Reference: CDISORT (marineopt.water.rte, validated against Mobley et al. 1993 in the "
    "rte_mobley1993_* checks) given the same a, b, bb as the closed form (water_iops of each "
    "Jerlov type; phase function: Petzold's particles of Mobley et al. Table 2 mixed with "
    "Morel's water so that bb/b is the library's), flat surface n = 4/3, black sky, "
    f"E_perp = 1; grid: 10 types x {len(WAVELENGTHS_NM)} wavelengths 400-700 nm x sun zenith "
    f"{', '.join(f'{s:g}' for s in SUN_ZENITHS_DEG)} deg x view zenith (air) "
    f"{', '.join(f'{v:g}' for v in VIEW_ZENITHS_AIR_DEG)} deg x relative azimuth "
    f"{', '.join(f'{v:g}' for v in RELATIVE_AZIMUTHS_DEG)} deg. Ed(0-) of the closed forms: "
    "the sun's beam through the surface, as the renderer uses it. Lw = Lu(0-) T/n^2 on both "
    "sides. Metric: the median over the grid of |Lw_model / Lw_RTE - 1|; tolerance: the "
    f"reference's own accuracy ({100 * REFERENCE_ACCURACY:g} %)."
)


@register(
    "rte_vs_eq7_deep",
    reference="CDISORT (nanodisort) with the air-water surface; Premoze & Ashikhmin eq. 7",
    title="The paper's eq. 7 (deep water) against the RTE, all Jerlov types",
    requires=("nanodisort", "marineopt.water.rte"),
    kind="validation",
    known_deviation=(
        "eq. 7 makes the upwelling light isotropic with one coefficient (Eu/Ed = 0.33 bb/a, "
        "Lu = Eu/pi), whereas the RTE's Lu depends on the sun and view angles and on the "
        "water's scattering albedo; the closed form also leaves out the light internally "
        "reflected at the surface."
    ),
)
def rte_vs_eq7_deep(ctx):
    g = rte_grid("paper")
    e7 = errors(eq7_lw(g), g.lw)
    eg = errors(gordon_lw(g), g.lw)
    fig = _map_figure(ctx, g, [("eq. 7", e7), ("Gordon 1988", eg)],
                      "Deep water: the paper's eq. 7 / RTE (maps at 90° azimuth), and the "
                      "error per type")
    bias = float(np.median(e7.ratio))
    paragraph = (
        _SETUP + "\n\n"
        f"Measured, eq. 7: median {100 * e7.median_all:.1f} %, worst {100 * e7.worst_all:.0f} "
        f"% (median ratio eq. 7 / RTE = {bias:.2f}). Per type, median / worst: "
        f"{_per_type_text(g.water_types, e7)}. Eq. 7 is close for the clearest water with the "
        f"sun overhead and a nadir view (type I: ratio {float(e7.ratio[0, 3, 0, 0, 0]):.2f} at "
        "550 nm) and too bright by 15-25 % in scattering water; the worst cells are at grazing "
        "views towards a low sun, where the RTE's upwelling radiance is strongly anisotropic "
        f"(type III, 450 nm, sun 70 deg, view 80 deg facing the sun: "
        f"{float(e7.ratio[4, 1, 3, 4, 0]):.2f})."
    )
    return ctx.result(metric="median |Lw eq. 7 / Lw RTE - 1| over the grid", value=e7.median_all,
                      tolerance=REFERENCE_ACCURACY, paragraph=paragraph, figure=fig,
                      unit="relative")


@register(
    "rte_vs_gordon1988_deep",
    reference="CDISORT (nanodisort) with the air-water surface; Gordon et al. 1988 "
              "(Lu/Ed = 0.0949 u + 0.0794 u^2, u = bb/(a+bb))",
    title="Gordon et al. 1988 (deep water) against the RTE, all Jerlov types",
    requires=("nanodisort", "marineopt.water.rte"),
    kind="validation",
    known_deviation=(
        "Gordon et al.'s fit has no dependence on the sun or view angles, so away from the "
        "geometry it was fitted for the RTE's radiance differs by a bidirectional factor "
        "the fit does not carry."
    ),
)
def rte_vs_gordon1988_deep(ctx):
    g = rte_grid("paper")
    eg = errors(gordon_lw(g), g.lw)
    e7 = errors(eq7_lw(g), g.lw)
    eq = errors(gordon_lw(g) / np.pi, g.lw)  # the reading as an irradiance ratio with Q = pi
    fig = _map_figure(ctx, g, [("Gordon 1988", eg), ("eq. 7", e7)],
                      "Deep water: Gordon et al. 1988 / RTE (maps at 90° azimuth), and the "
                      "error per type")
    i_s0 = list(g.sun_zenith_deg).index(0.0)
    nadir = errors(gordon_lw(g)[:, :, i_s0, 0, :1], g.lw[:, :, i_s0, 0, :1])
    paragraph = (
        _SETUP + "\n\n"
        f"Measured, Gordon et al. 1988 read as Lu(0-)/Ed(0-) per steradian: median "
        f"{100 * eg.median_all:.1f} %, worst {100 * eg.worst_all:.0f} % (median ratio "
        f"{float(np.median(eg.ratio)):.2f}); sun at the zenith and nadir view, the fit's own "
        f"geometry: median {100 * nadir.median_all:.1f} %, worst {100 * nadir.worst_all:.0f} %. "
        f"Per type, median / worst: {_per_type_text(g.water_types, eg)}. Read instead as the "
        "irradiance ratio R = Eu/Ed and converted with the isotropic Q = pi, the same "
        f"polynomial is off by a median {100 * eq.median_all:.0f} % (ratio "
        f"{float(np.median(eq.ratio)):.2f}): the coefficients are per steradian. For "
        f"comparison, eq. 7 on the same grid: median {100 * e7.median_all:.1f} %."
    )
    return ctx.result(metric="median |Lw Gordon / Lw RTE - 1| over the grid", value=eg.median_all,
                      tolerance=REFERENCE_ACCURACY, paragraph=paragraph, figure=fig,
                      unit="relative")


@register(
    "rte_vs_eq6_bottom",
    reference="CDISORT (nanodisort) with a Lambertian bottom; Premoze & Ashikhmin eq. 6",
    title=f"The paper's eq. 6 with a bottom ({BOTTOM_DEPTH_M:g} m, albedo {BOTTOM_ALBEDO:g}) "
          "against the RTE",
    requires=("nanodisort", "marineopt.water.rte"),
    kind="validation",
    known_deviation=(
        "eq. 6 attenuates the bottom's light with c along the view ray, so no forward-scattered "
        "light reaches the viewer (too dark where b is large), and lights the bottom with "
        "Ed(0) exp(-Kd z) whatever the sun's angle (too bright at a low sun where absorption "
        "dominates, the beam's slant path being longer than z); the water column is eq. 7's."
    ),
)
def rte_vs_eq6_bottom(ctx):
    g = rte_grid("paper", bottom=True)
    e6 = errors(eq6_lw(g), g.lw)
    fig = _map_figure(ctx, g, [("eq. 6", e6)],
                      f"Bottom at {BOTTOM_DEPTH_M:g} m, albedo {BOTTOM_ALBEDO:g}: the paper's "
                      "eq. 6 / RTE (maps at 90° azimuth), and the error per type")
    paragraph = (
        _SETUP.replace("black sky,", f"black sky, Lambertian bottom of albedo "
                       f"{BOTTOM_ALBEDO:g} at {BOTTOM_DEPTH_M:g} m (optical depth c z),")
        + "\n\n"
        f"Measured, eq. 6: median {100 * e6.median_all:.1f} %, worst {100 * e6.worst_all:.0f} "
        f"% (median ratio {float(np.median(e6.ratio)):.2f}). Per type, median / worst: "
        f"{_per_type_text(g.water_types, e6)}. Both failure modes show: type II at 550 nm "
        f"(b = {g.b[3, 3]:.2f} m^-1) comes out at {float(np.median(e6.ratio[3, 3])):.2f} of "
        "the RTE (the forward-scattered bottom light that c-attenuation removes), type I at "
        f"700 nm with the sun at 70 deg at {float(e6.ratio[0, 6, 3, 0, 0]):.1f} times it "
        "(Ed(0) exp(-Kd z) ignores the slant path of the refracted beam). In the turbid "
        "coastal types the bottom is invisible at this depth and eq. 6 reduces to eq. 7."
    )
    return ctx.result(metric="median |Lw eq. 6 / Lw RTE - 1| over the grid", value=e6.median_all,
                      tolerance=REFERENCE_ACCURACY, paragraph=paragraph, figure=fig,
                      unit="relative")


@register(
    "rte_pure_water_scattering",
    reference="CDISORT with particles (Petzold) plus sea water (Morel 1988 bw, bbw = bw/2); "
              "eq. 7 with the paper's bb and with bb + bbw",
    title="Pure-water scattering: the paper's bb against bb + bw/2, measured by the RTE",
    requires=("nanodisort", "marineopt.water.rte"),
    kind="validation",
    known_deviation=(
        "with or without the water's own backscattering, eq. 7 keeps its angular and "
        "bb/a-linearity errors (rte_vs_eq7_deep), so neither variant reaches the reference's "
        "accuracy; what the check decides is which bb is closer to the RTE per type."
    ),
)
def rte_pure_water_scattering(ctx):
    from marineopt.water.iops import pure_water_scattering_morel1988

    g = rte_grid("water")
    bbw = 0.5 * pure_water_scattering_morel1988(g.wavelength_nm)[None, :]
    with_w = errors(eq7_lw(g), g.lw)  # g.bb already includes bw/2
    without = errors(eq7_lw(g, bb=g.bb - bbw), g.lw)
    gordon_w = errors(gordon_lw(g), g.lw)
    fig = _map_figure(ctx, g, [("eq. 7, bb + bw/2", with_w), ("eq. 7, paper's bb", without),
                               ("Gordon 1988, bb + bw/2", gordon_w)],
                      "Water with its own scattering (RTE): eq. 7 with bb + bw/2 / RTE (maps), "
                      "and each variant's error per type")
    better = [t for t, a, b in zip(g.water_types, with_w.median, without.median) if a < b]
    med_ratio_without = np.median(without.ratio.reshape(len(g.water_types), -1), axis=1)
    paragraph = (
        "Reference: CDISORT as in rte_vs_eq7_deep, but the water now scatters as water does: "
        "the library's particles (b, Petzold's phase function) plus sea water's own "
        "scattering bw (Morel 1988 table, Morel's phase function, backscattering bw/2), "
        "i.e. water_iops(..., pure_water_scattering=True). The closed form is eq. 7 with "
        "the paper's bb = 0.01829 b + 0.00006, or with bb + bw/2. Same grid, metric and "
        "tolerance as rte_vs_eq7_deep; the metric is that of bb + bw/2.\n\n"
        f"Measured, median / worst per type. Paper's bb: {_per_type_text(g.water_types, without)}"
        f" (median ratio to the RTE per type: "
        + ", ".join(f"{t} {r:.2f}" for t, r in zip(g.water_types, med_ratio_without))
        + f"). bb + bw/2: {_per_type_text(g.water_types, with_w)}. Over the grid: paper's bb "
        f"median {100 * without.median_all:.0f} %, bb + bw/2 median "
        f"{100 * with_w.median_all:.0f} %; Gordon 1988 with bb + bw/2 median "
        f"{100 * gordon_w.median_all:.0f} %. bb + bw/2 is closer for "
        f"{len(better)} of 10 types ({', '.join(better) or 'none'})."
        + (" The measurement supports adding the water's own scattering by default: without "
           "it the clearest types lose most of their water-leaving light (their b is nearly "
           "all water, which backscatters half of it, not 1.8 %), while in the types where "
           "particles dominate bw/2 moves Lw by only a few per cent on top of eq. 7's own "
           "error." if with_w.median_all < without.median_all else
           " The measurement does not support adding bw/2 by default on this grid.")
    )
    return ctx.result(metric="median |Lw eq. 7 (bb + bw/2) / Lw RTE - 1| over the grid",
                      value=with_w.median_all, tolerance=REFERENCE_ACCURACY,
                      paragraph=paragraph, figure=fig, unit="relative")
