r"""Reference solution of the radiative transfer equation (RTE) in a plane-parallel water body.

The RTE is solved by CDISORT 2.1.3 [1]_ through the ``nanodisort`` bindings (GPL-3.0, the
optional extra ``reference``: ``pip install -e '.[reference]'``). ``nanodisort`` is imported
inside :func:`solve_rte` only; the renderer never imports this module.

DISORT has no refracting boundary, so the flat air-water surface is handled outside it by the
standard scheme of Mobley (1994) [2]_ (ch. 4) and of the coupled atmosphere-ocean DISORT of
Jin & Stamnes (1994) [3]_, with the library's own Fresnel coefficients
(:func:`marineopt.optics.fresnel.fresnel_dielectric`):

- **Sun.** The direct beam is refracted to :math:`\mu_w` (Snell) and enters DISORT as its
  beam with ``fbeam`` :math:`= E_\perp\,T(\mu_s)\,\mu_s/\mu_w`, so that its downward plane
  irradiance just below the surface is :math:`E_\perp \mu_s T(\mu_s)`.
- **Sky.** A sky of radiance :math:`L_{sky}(\theta_a)` (azimuthally averaged) is transmitted as
  :math:`L_{sky}\,T\,n^2` inside Snell's cone (:math:`\mu_w > \mu_c = \cos\theta_c`,
  :math:`\sin\theta_c = 1/n`), and nothing outside it (the n^2 law,
  :func:`~marineopt.optics.fresnel.radiance_crossing_factor`).
- **Internal reflection.** Upwelling radiance reaching the underside of the surface at
  :math:`\mu` is reflected back down with the water-to-air Fresnel reflectance
  :math:`R(\mu)`, which is 1 (total internal reflection) for :math:`\mu < \mu_c`.
- **Water-leaving radiance.** :math:`L_w(\theta_a) = L_u(0^-, \theta_w)\,(1 - R(\theta_w))/n^2`.

How the coupled boundary is solved (see :func:`solve_rte`): the downward diffuse radiance just
below the surface (transmitted sky plus reflected upwelling light) is represented by
pseudo-beams at Gauss-Legendre nodes of :math:`[0, \mu_c]` and of :math:`s \in [0, 1]` with
:math:`\mu = \mu_c + (1 - \mu_c)s^2` (the split puts the discontinuity of :math:`R` at the
critical angle between nodes; the square makes the :math:`\sqrt{\mu - \mu_c}` behaviour of
:math:`T` and :math:`R` inside the cone smooth: with K = 8 the n^2-law and TIR tests of
``tests/test_rte.py`` hold to 1e-8 and 3e-7), times M equal azimuth steps. A diffuse radiance
:math:`f(\mu, \phi)` over a node of weight :math:`w_j` and an azimuth step
:math:`\Delta\phi` is a beam of ``fbeam`` :math:`= w_j\,\Delta\phi\,f` (same downward
flux). DISORT is run once for the sun and once per polar node with unit ``fbeam`` (a beam at
azimuth :math:`\phi_m` is the same solution turned by :math:`\phi_m`); by linearity the
upwelling radiance :math:`u` at the nodes solves the linear system

.. math:: (I - G\,D\,R)\,u = u_{sun} + G\,D\,s

(:math:`G` the upwelling radiance at node :math:`(\mu_i, \phi_k)` for a unit beam at
:math:`(\mu_j, \phi_m)`, :math:`D = \mathrm{diag}(w_j\Delta\phi)`, :math:`s` the transmitted
sky radiance), i.e. all orders of internal reflection at once, not an iteration; every output
is then the sun's plus the pseudo-beams' responses. The sky is taken azimuthally uniform.

References
----------
.. [1] T. E. Dowling, K. Stamnes et al., CDISORT 2.1.3; K. Stamnes, S.-C. Tsay, W. Wiscombe,
   K. Jayaweera, "Numerically stable algorithm for discrete-ordinate-method radiative transfer
   in multiple scattering and emitting layered media," Appl. Opt. 27, 2502-2509 (1988),
   :doi:`10.1364/AO.27.002502`; R. Buras, T. Dowling, C. Emde, "New secondary-scattering
   correction in DISORT with increased efficiency for forward scattering," JQSRT 112,
   2028-2034 (2011), :doi:`10.1016/j.jqsrt.2011.03.019`.
.. [2] C. D. Mobley, *Light and Water: Radiative Transfer in Natural Waters*, Academic Press
   (1994), ch. 4 (the level air-water surface; the n^2 law).
.. [3] Z. Jin and K. Stamnes, "Radiative transfer in nonuniformly refracting layered media:
   atmosphere-ocean system," Appl. Opt. 33, 431-442 (1994), :doi:`10.1364/AO.33.000431`.
.. [4] C. D. Mobley, B. Gentili, H. R. Gordon, Z. Jin, G. W. Kattawar, A. Morel,
   P. Reinersman, K. Stamnes, R. H. Stavn, "Comparison of numerical models for computing
   underwater light fields," Appl. Opt. 32, 7484-7504 (1993), :doi:`10.1364/AO.32.007484`.
.. [5] A. Morel, "Optical properties of pure water and pure sea water," in *Optical Aspects of
   Oceanography*, N. G. Jerlov and E. Steemann Nielsen, eds., Academic Press (1974), pp. 1-24.
"""

from __future__ import annotations

import functools
from typing import Callable, NamedTuple

import numpy as np

from marineopt import _reference
from marineopt._typing import ArrayLike, FloatArray
from marineopt.optics.fresnel import fresnel_dielectric, radiance_crossing_factor

__all__ = [
    "DisortPhase",
    "RTEResult",
    "critical_cosine",
    "legendre_moments",
    "phase_mixture",
    "phase_petzold_mobley1993",
    "phase_rayleigh",
    "phase_water_morel1974",
    "prepare_phase",
    "solve_rte",
]

#: Refractive index of sea water in the canonical problems of Mobley et al. (1993) [4]_, p. 7490.
N_WATER_MOBLEY1993 = 1.340

#: Depolarisation ratio of pure water used by Morel (1974) [5]_ for its phase function.
DEPOLARISATION_WATER_MOREL1974 = 0.09

#: Power law of the Table 2 phase function below 0.12589 deg (Mobley et al. 1993, p. 7491).
_PETZOLD_SLOPE = 1.346
_PETZOLD_PSI0_DEG = 0.12589

_EXTRA_HINT = ("the reference RTE solver needs the optional extra 'reference' "
               "(nanodisort, GPL-3.0): pip install -e '.[reference]'")


# --------------------------------------------------------------------------- phase functions
def phase_rayleigh(angle_deg: ArrayLike) -> FloatArray:
    r"""
    Rayleigh phase function, eq. (3) of Mobley et al. (1993) [4]_ (problem 1).

    Parameters
    ----------
    angle_deg : array_like
        Scattering angle. [deg]

    Returns
    -------
    beta : ndarray
        :math:`\tilde\beta(\psi) = \frac{3}{16\pi}(1 + \cos^2\psi)`. [sr⁻¹]
    """
    c = np.cos(np.radians(np.asarray(angle_deg, dtype=float)))
    return 3.0 / (16.0 * np.pi) * (1.0 + c * c)  # Eq. (3) of [4]


def phase_water_morel1974(angle_deg: ArrayLike, *,
                          depolarisation: float = DEPOLARISATION_WATER_MOREL1974) -> FloatArray:
    r"""
    Phase function of pure (sea) water, Morel (1974) [5]_.

    Parameters
    ----------
    angle_deg : array_like
        Scattering angle. [deg]
    depolarisation : float, optional
        Depolarisation ratio :math:`\delta` of water; Morel's 0.09.

    Returns
    -------
    beta : ndarray
        Normalised phase function. [sr⁻¹]

    Notes
    -----
    Molecular (Rayleigh-Cabannes) scattering by anisotropic molecules:
    :math:`\beta(\psi) \propto 1 + p\cos^2\psi` with :math:`p = (1-\delta)/(1+\delta)`
    (0.835 for Morel's δ = 0.09 [5]_), normalised here so that
    :math:`2\pi\int\tilde\beta\sin\psi\,d\psi = 1`:
    :math:`\tilde\beta = (1 + p\cos^2\psi) / (4\pi(1 + p/3))`.
    """
    p = (1.0 - depolarisation) / (1.0 + depolarisation)
    c = np.cos(np.radians(np.asarray(angle_deg, dtype=float)))
    return (1.0 + p * c * c) / (4.0 * np.pi * (1.0 + p / 3.0))


@functools.lru_cache(maxsize=1)
def _petzold_table() -> tuple[FloatArray, FloatArray]:
    t = _reference.load("water/mobley1993_table2_petzold_particle_phase_function").data
    return (t["scattering_angle_deg"].to_numpy(float), t["phase_function_per_sr"].to_numpy(float))


def phase_petzold_mobley1993(angle_deg: ArrayLike) -> FloatArray:
    r"""
    The particle phase function of Mobley et al. (1993) [4]_ Table 2 (Petzold's "average particle").

    Parameters
    ----------
    angle_deg : array_like
        Scattering angle in [0, 180]. [deg]

    Returns
    -------
    beta : ndarray
        Phase function. [sr⁻¹]; ``inf`` at exactly 0 deg.

    Notes
    -----
    The Table 2 values of [4]_
    (``reference_data/water/mobley1993_table2_petzold_particle_phase_function.csv``), the mean
    of three Petzold (1972) San Diego harbour VSFs with pure sea water removed, and
    :math:`\tilde\beta(\psi) = \tilde\beta(0.12589°)(0.12589°/\psi)^{1.346}` below
    0.12589 deg, as defined there (p. 7491).

    Deviation from the source: the paper says "linear interpolation" between the tabulated
    values and that the result is exactly normalised, having normalised the table with the
    trapezoidal rule on :math:`2\pi\tilde\beta\sin\psi`. The two statements disagree:
    interpolating :math:`\tilde\beta` linearly gives
    :math:`2\pi\int\tilde\beta\sin\psi\,d\psi = 1.0199` (too much light in the forward
    peak, where the nodes are a factor 1.26 apart and the function is convex), while
    interpolating :math:`\tilde\beta\sin\psi` linearly -- the interpolant the trapezoidal
    rule integrates exactly -- gives 1.0019 (log-log interpolation: 0.9929). This function
    interpolates :math:`\tilde\beta\sin\psi` linearly, the reading consistent with the
    paper's normalisation; :func:`prepare_phase` removes the remaining 0.19 %. Tested in
    ``tests/test_rte.py``.
    """
    ang, val = _petzold_table()
    psi = np.asarray(angle_deg, dtype=float)
    # linear in beta sin(psi) between the nodes: the interpolant whose integral is the
    # paper's trapezoidal normalisation (see Notes)
    s_nodes = np.sin(np.radians(ang))
    s_psi = np.sin(np.radians(psi))
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.interp(psi, ang, val * s_nodes) / s_psi
    out = np.where(psi >= 180.0, val[-1], out)
    small = psi < _PETZOLD_PSI0_DEG
    if np.any(small):
        b0 = float(np.interp(_PETZOLD_PSI0_DEG, ang, val))
        with np.errstate(divide="ignore"):
            out = np.where(small, b0 * (_PETZOLD_PSI0_DEG / psi) ** _PETZOLD_SLOPE, out)
    return out


def phase_mixture(b_water: float, b_particle: float, *,
                  water: Callable[[ArrayLike], FloatArray] = phase_water_morel1974,
                  particle: Callable[[ArrayLike], FloatArray] = phase_petzold_mobley1993,
                  ) -> Callable[[ArrayLike], FloatArray]:
    r"""
    Phase function of water plus particles, weighted by their scattering coefficients.

    Parameters
    ----------
    b_water, b_particle : float
        Scattering coefficients of pure water and of particles, >= 0, not both 0. [m⁻¹]
    water, particle : callable, optional
        Their phase functions of the scattering angle in degrees [sr⁻¹]; Morel (1974) and the
        Petzold particle phase function of Mobley et al. (1993).

    Returns
    -------
    beta : callable
        :math:`\tilde\beta = (b_w\tilde\beta_w + b_p\tilde\beta_p)/(b_w + b_p)`, eq. (5) of
        [4]_. [sr⁻¹]
    """
    b = b_water + b_particle
    if not (b_water >= 0.0 and b_particle >= 0.0 and b > 0.0):
        raise ValueError(f"scattering coefficients must be >= 0 and not both 0, got "
                         f"b_water = {b_water}, b_particle = {b_particle}")

    def beta(angle_deg: ArrayLike) -> FloatArray:
        return (b_water * water(angle_deg) + b_particle * particle(angle_deg)) / b  # Eq. (5)

    return beta


def legendre_moments(beta: Callable[[ArrayLike], FloatArray], nmom: int, *,
                     breakpoints_deg: ArrayLike = (), nodes: int = 48) -> FloatArray:
    r"""
    Legendre moments of a phase function, by quadrature.

    Parameters
    ----------
    beta : callable
        Phase function of the scattering angle in degrees. [sr⁻¹]
    nmom : int
        Highest moment returned.
    breakpoints_deg : array_like, optional
        Angles where ``beta`` has kinks (a table's nodes); the quadrature is split there.
    nodes : int, optional
        Gauss-Legendre nodes per interval.

    Returns
    -------
    moments : ndarray, shape (nmom + 1,)
        :math:`g_l = 2\pi\int_0^\pi \tilde\beta(\psi) P_l(\cos\psi)\sin\psi\,d\psi`, so that
        :math:`4\pi\tilde\beta = \sum_l (2l+1) g_l P_l(\cos\psi)` (DISORT's ``pmom``); not
        renormalised (``moments[0]`` is the normalisation integral).

    Notes
    -----
    Gauss-Legendre in :math:`\psi` on each interval between breakpoints (at most 5 deg wide);
    the first interval :math:`[0, \psi_1]` is mapped by :math:`\psi = \psi_1 t^3`, which makes
    an integrable forward singularity such as the :math:`\psi^{-1.346}` of
    :func:`phase_petzold_mobley1993` smooth in :math:`t`.
    """
    edges = np.unique(np.concatenate([[0.0, 180.0], np.asarray(breakpoints_deg, float),
                                      np.linspace(0.0, 180.0, 37)]))
    edges = edges[(edges >= 0.0) & (edges <= 180.0)]
    x, w = np.polynomial.legendre.leggauss(nodes)
    t = 0.5 * (x + 1.0)
    wt = 0.5 * w
    psis, weights = [], []
    # first interval: psi = psi1 t^3, dpsi = 3 psi1 t^2 dt
    psi1 = edges[1]
    psis.append(psi1 * t**3)
    weights.append(wt * 3.0 * psi1 * t**2)
    for a, b in zip(edges[1:-1], edges[2:]):
        psis.append(a + (b - a) * t)
        weights.append(wt * (b - a))
    psi = np.concatenate(psis)
    wdeg = np.concatenate(weights)
    rad = np.radians(psi)
    integrand = 2.0 * np.pi * beta(psi) * np.sin(rad) * np.radians(wdeg)
    vander = np.polynomial.legendre.legvander(np.cos(rad), nmom)  # P_l(cos psi)
    return integrand @ vander


class DisortPhase(NamedTuple):
    """A phase function as DISORT takes it (normalised)."""

    #: Legendre moments g_0..g_nmom, g_0 = 1 (``pmom``).
    moments: FloatArray
    #: Ascending cosines of the scattering angle, -1 to 1 (``mu_phase``). [unitless]
    mu: FloatArray
    #: 4 pi beta at ``mu``, so that (1/2) int p dmu = 1 (``phase``, for the Buras-Emde
    #: intensity correction). [unitless]
    p: FloatArray
    #: The normalisation integral 2 pi int beta sin psi dpsi before renormalising. [unitless]
    norm: float


def prepare_phase(beta: Callable[[ArrayLike], FloatArray], nmom: int, *,
                  breakpoints_deg: ArrayLike = (), subdivide: int = 8) -> DisortPhase:
    r"""
    Legendre moments and a tabulation of a phase function for :func:`solve_rte`.

    Parameters
    ----------
    beta : callable
        Phase function of the scattering angle in degrees. [sr⁻¹]
    nmom : int
        Highest Legendre moment (>= the number of streams).
    breakpoints_deg : array_like, optional
        Kinks of ``beta`` (table nodes), for :func:`legendre_moments` and the tabulation.
    subdivide : int, optional
        Tabulation points per interval between breakpoints (and every 5 deg).

    Returns
    -------
    DisortPhase
        Moments and tabulation, both divided by the normalisation integral ``norm`` (which is
        returned so that a caller can check it).

    Notes
    -----
    cdisort interpolates the tabulation linearly in the cosine; the grid is the breakpoints
    subdivided ``subdivide`` times, geometrically in the first interval. At exactly 0 deg
    (an infinite forward peak) the value at the smallest positive grid angle is used; only
    the radiance in the direction of a beam itself reads it.
    """
    bp = np.asarray(breakpoints_deg, dtype=float)
    g = legendre_moments(beta, nmom, breakpoints_deg=bp)
    norm = float(g[0])
    edges = np.unique(np.concatenate([[0.0, 180.0], bp, np.linspace(0.0, 180.0, 37)]))
    pts = [edges[1] * np.geomspace(1e-3, 1.0, 4 * subdivide)]
    for a, b in zip(edges[1:-1], edges[2:]):
        pts.append(np.linspace(a, b, subdivide + 1)[1:])
    psi = np.concatenate(pts)
    vals = 4.0 * np.pi * beta(psi)
    psi = np.concatenate([[0.0], psi])
    vals = np.concatenate([[vals[0]], vals])
    mu = np.cos(np.radians(psi))[::-1]
    mu[0], mu[-1] = -1.0, 1.0
    return DisortPhase(moments=g / norm, mu=mu, p=vals[::-1] / norm, norm=norm)


# --------------------------------------------------------------------------- interface
def critical_cosine(n_water: float, n_air: float = 1.0) -> float:
    r"""
    Cosine of the critical angle in the water, :math:`\mu_c = \sqrt{1 - (n_a/n_w)^2}`.

    Parameters
    ----------
    n_water, n_air : float
        Refractive indices, n_water > n_air. [unitless]

    Returns
    -------
    mu_c : float
        Upwelling directions with :math:`\mu < \mu_c` are totally internally reflected
        (Snell's law, :math:`\sin\theta_c = n_a/n_w`; 48.27 deg for n = 1.34). [unitless]
    """
    return float(np.sqrt((1.0 - n_air / n_water) * (1.0 + n_air / n_water)))


class RTEResult(NamedTuple):
    """The light field of :func:`solve_rte` (radiometric values per unit of the inputs)."""

    #: Optical depths of the outputs, tau = c z below the surface. [unitless]
    optical_depth: FloatArray
    #: Downward plane irradiance, including the direct beam. [W m⁻² nm⁻¹ for E in W m⁻² nm⁻¹]
    ed: FloatArray
    #: Upward plane irradiance. [same]
    eu: FloatArray
    #: Downward scalar irradiance, including the direct beam. [same]
    eod: FloatArray
    #: Upward scalar irradiance. [same]
    eou: FloatArray
    #: Upwelling radiance travelling straight up (seen looking straight down). [... sr⁻¹]
    lu_nadir: FloatArray
    #: In-air view zenith angles of ``lu`` and ``lw`` (0 = looking straight down). [deg]
    view_zenith_air_deg: FloatArray
    #: Relative azimuths of ``lu`` and ``lw`` (0: the light travels away from the sun). [deg]
    relative_azimuth_deg: FloatArray
    #: Upwelling radiance in the water along the refracted view rays,
    #: shape (views, depths, azimuths). [... sr⁻¹]
    lu: FloatArray
    #: Water-leaving radiance just above the surface, shape (views, azimuths). [... sr⁻¹]
    lw: FloatArray
    #: Downward irradiance just below the surface that was internally reflected. [W m⁻² nm⁻¹]
    ed_reflected: float


def _interface_reflectance(mu_water: FloatArray, n_water: float, n_air: float) -> FloatArray:
    """Water-to-air Fresnel reflectance for upwelling light at cosine mu_water (1 under TIR)."""
    return fresnel_dielectric(mu_water, n_water, n_air).r


def solve_rte(optical_depth: ArrayLike, albedo_single_scattering: float, phase: DisortPhase,
              sun_zenith_deg: float, *, irradiance_normal: float = 1.0,
              sky_radiance: float | Callable[[FloatArray], FloatArray] = 0.0,
              n_water: float = N_WATER_MOBLEY1993, n_air: float = 1.0,
              bottom_optical_depth: float = np.inf, bottom_albedo: float = 0.0,
              view_zenith_air_deg: ArrayLike = (), relative_azimuth_deg: ArrayLike = (0.0,),
              streams: int = 64, diffuse_streams: int = 32, interface_nodes: int = 8,
              internal_reflection: bool = True,
              azimuth_steps: int = 24, response_cache: dict | None = None) -> RTEResult:
    r"""
    Light field in a homogeneous water body below a flat surface, by CDISORT.

    Parameters
    ----------
    optical_depth : array_like
        Optical depths :math:`\tau = c z` of the outputs, >= 0 (and <= the bottom's). [unitless]
    albedo_single_scattering : float
        :math:`\omega_0 = b/c`, in [0, 1]. [unitless]
    phase : DisortPhase
        From :func:`prepare_phase`, with at least ``streams`` moments.
    sun_zenith_deg : float
        Sun zenith angle in the air, in [0, 90). [deg]
    irradiance_normal : float, optional
        Solar irradiance just above the surface on a plane normal to the rays, :math:`E_\perp`
        (1 in [4]_). [W m⁻² nm⁻¹]
    sky_radiance : float or callable, optional
        Sky radiance (azimuthally averaged), a constant or a function of the in-air zenith
        angle in degrees; 0 is the black sky of [4]_. [W m⁻² sr⁻¹ nm⁻¹]
    n_water, n_air : float, optional
        Refractive indices (1.34 and 1 in [4]_). [unitless]
    bottom_optical_depth : float, optional
        Optical depth of an opaque Lambertian bottom; ``inf`` for optically deep water.
    bottom_albedo : float, optional
        Its irradiance reflectance Eu/Ed, in [0, 1]. [unitless]
    view_zenith_air_deg : array_like, optional
        In-air zenith angles of the rays that leave the water towards a viewer, in [0, 90)
        (0: the viewer looks straight down). ``lu`` is evaluated along their refracted rays.
    relative_azimuth_deg : array_like, optional
        Azimuths of those rays' travel direction relative to the sun's rays (0: the light
        leaves the water travelling away from the sun, i.e. the viewer faces the sun). [deg]
    streams : int, optional
        DISORT streams (even, >= 4) for the sun's beam. Measured for problem 2 of [4]_:
        irradiances converge to 1e-5 by 32 streams; the nadir radiance Lu moves by 2.6 %
        from 32 to 64 streams and by 0.8 % from 64 to 128 (``tests/test_rte.py``).
    diffuse_streams : int, optional
        Streams for the pseudo-beams of the surface (capped at ``streams``); they carry the
        internally reflected and sky light, a few per cent of Lu, so 32 suffice.
    interface_nodes : int, optional
        Gauss nodes K per interval ([0, mu_c] and [mu_c, 1]) for the downward diffuse light
        at the surface (the pseudo-beams of the module docstring).
    internal_reflection : bool, optional
        Feed the internally reflected light back (the default); False leaves it out.
    azimuth_steps : int, optional
        Equal azimuth steps M of the pseudo-beams round the circle.
    response_cache : dict, optional
        A dict the caller keeps between calls: the pseudo-beams' DISORT responses (which
        depend on the water, the bottom and the output grid, not on the sun or the sky) are
        kept there and reused by the next call with the same water, bottom and grid, so a
        series of sun angles costs one set of pseudo-beam runs (the RTE tables' generator).
        The results are the same as without it (``tests/test_rte.py``).

    Returns
    -------
    RTEResult

    Raises
    ------
    ImportError
        If the optional extra ``reference`` (nanodisort) is not installed.
    ValueError
        For inputs out of range.

    Notes
    -----
    DISORT [1]_ is run with one homogeneous layer (optical thickness ``bottom_optical_depth``,
    or :math:`\max(10^3, 10\tau_{max})` for deep water, below which a black boundary returns
    nothing measurable), delta-M scaling and the Buras-Emde intensity correction with the
    tabulated phase function. Irradiances come from DISORT's fluxes and mean intensities
    (:math:`E_{ou} = 4\pi\,\bar u_{up}`), radiances from its corrected intensities. The
    surface boundary is the module docstring's scheme, after Mobley [2]_ and Jin & Stamnes
    [3]_. The pseudo-beams cost one DISORT run per polar node (``2 * interface_nodes``),
    whatever ``azimuth_steps`` is.
    """
    try:
        import nanodisort as nd
    except ImportError as exc:
        raise ImportError(_EXTRA_HINT) from exc

    tau_out = np.atleast_1d(np.asarray(optical_depth, dtype=float))
    views_air = np.atleast_1d(np.asarray(view_zenith_air_deg, dtype=float))
    phis = np.atleast_1d(np.asarray(relative_azimuth_deg, dtype=float))
    w0 = float(albedo_single_scattering)
    if not 0.0 <= w0 <= 1.0:
        raise ValueError(f"albedo_single_scattering = {w0} is outside [0, 1]")
    if not 0.0 <= sun_zenith_deg < 90.0:
        raise ValueError(f"sun_zenith_deg = {sun_zenith_deg} is outside [0, 90)")
    for name, ns in (("streams", streams), ("diffuse_streams", diffuse_streams)):
        if ns < 4 or ns % 2:
            raise ValueError(f"{name} = {ns} must be even and >= 4")
    if len(phase.moments) < streams + 1:
        raise ValueError(f"phase has {len(phase.moments) - 1} moments, needs >= {streams}")
    if not 0.0 <= bottom_albedo <= 1.0:
        raise ValueError(f"bottom_albedo = {bottom_albedo} is outside [0, 1]")
    if not n_water > n_air > 0.0:
        raise ValueError(f"need n_water > n_air > 0, got {n_water}, {n_air}")
    if np.any(views_air < 0.0) or np.any(views_air >= 90.0):
        raise ValueError("view_zenith_air_deg must lie in [0, 90)")
    deep = not np.isfinite(bottom_optical_depth)
    tau_max = float(np.max(tau_out)) if tau_out.size else 0.0
    tau_bottom = max(1e3, 10.0 * tau_max) if deep else float(bottom_optical_depth)
    if np.any(tau_out < 0.0) or tau_max > tau_bottom:
        raise ValueError(f"optical depths must lie in [0, {tau_bottom}]")
    albedo = 0.0 if deep else float(bottom_albedo)

    # ---- the surface: refracted sun, critical angle, pseudo-beam nodes
    mu_s = float(np.cos(np.radians(sun_zenith_deg)))
    fr_sun = fresnel_dielectric(mu_s, n_air, n_water)
    mu_sun_w = float(fr_sun.cos_theta_t)
    fbeam_sun = irradiance_normal * float(fr_sun.t) * mu_s / mu_sun_w
    mu_c = critical_cosine(n_water, n_air)
    x, wq = np.polynomial.legendre.leggauss(interface_nodes)
    t, wt = 0.5 * (x + 1.0), 0.5 * wq
    # inside the cone mu = mu_c + (1 - mu_c) s^2: T and R vary like sqrt(mu - mu_c) at the
    # critical angle, which is smooth in s
    mu_nodes = np.concatenate([mu_c * t, mu_c + (1.0 - mu_c) * t**2])
    w_nodes = np.concatenate([mu_c * wt, 2.0 * (1.0 - mu_c) * t * wt])
    refl = (_interface_reflectance(mu_nodes, n_water, n_air) if internal_reflection
            else np.zeros_like(mu_nodes))
    # transmitted sky radiance L T n^2 inside Snell's cone (nodes above mu_c), 0 outside
    sky = np.zeros_like(mu_nodes)
    inside = mu_nodes > mu_c
    fr_in = fresnel_dielectric(mu_nodes[inside], n_water, n_air)  # reciprocal T = 1 - R
    theta_air = np.degrees(np.arccos(np.clip(fr_in.cos_theta_t, 0.0, 1.0)))
    l_sky = sky_radiance(theta_air) if callable(sky_radiance) else np.full_like(theta_air,
                                                                                sky_radiance)
    sky[inside] = l_sky * fr_in.t * radiance_crossing_factor(n_air, n_water)

    # ---- the views: refracted into the water
    fr_view = fresnel_dielectric(np.cos(np.radians(views_air)), n_air, n_water)
    mu_view = np.asarray(fr_view.cos_theta_t, dtype=float)
    t_view = fresnel_dielectric(mu_view, n_water, n_air).t
    umu = np.unique(np.concatenate([mu_nodes, mu_view, [1.0]]))
    i_nodes = np.searchsorted(umu, mu_nodes)
    i_view = np.searchsorted(umu, mu_view)
    i_nadir = len(umu) - 1
    utau = np.unique(np.concatenate([[0.0], tau_out]))
    i_tau = np.searchsorted(utau, tau_out)
    # azimuth grid for the surface's pseudo-beams: M equal steps round the circle (the
    # trapezoidal rule, spectrally accurate for periodic functions); a beam at azimuth
    # phi_m seen at phi is DISORT's beam at 0 seen at phi - phi_m, so DISORT is asked for
    # the grid and for every output azimuth minus every grid azimuth
    m_az = int(azimuth_steps)
    phi_grid = np.arange(m_az) * (360.0 / m_az)
    phi_out = np.mod(phis[:, None] - phi_grid[None, :], 360.0)  # (n_out, M)
    # DISORT solves once per distinct azimuth; uu[..., j_phi] gives the requested order
    phi_req = np.round(np.concatenate([phi_grid, phis % 360.0, phi_out.ravel()]), 9) % 360.0
    phi_all, j_phi = np.unique(phi_req, return_inverse=True)
    n_out = len(phis)
    k_idx, m_idx = np.meshgrid(np.arange(m_az), np.arange(m_az), indexing="ij")
    circ = (k_idx - m_idx) % m_az  # grid index of phi_k - phi_m

    def make_state(nstr: int):
        ds = nd.DisortState()
        ds.nstr = nstr
        ds.nlyr = 1
        ds.nmom = nstr
        ds.ntau = len(utau)
        ds.numu = len(umu)
        ds.nphi = len(phi_all)
        ds.nphase = len(phase.mu)
        ds.usrtau = True
        ds.usrang = True
        ds.lamber = True
        ds.onlyfl = False
        ds.quiet = True
        ds.planck = False
        ds.intensity_correction = True
        ds.old_intensity_correction = False  # Buras-Emde, with the tabulated phase function
        ds.allocate()
        ds.accur = 0.0  # every azimuthal mode
        ds.dtauc = np.array([tau_bottom])
        ds.ssalb = np.array([w0])
        ds.pmom = phase.moments[: nstr + 1].reshape(-1, 1)
        ds.mu_phase = phase.mu
        ds.phase = phase.p.reshape(1, -1)
        ds.utau = utau
        ds.umu = umu
        ds.phi = phi_all
        ds.albedo = albedo
        ds.fisot = 0.0
        ds.phi0 = 0.0
        return ds

    def run(ds, mu0: float, fbeam: float):
        ds.umu0 = mu0
        ds.fbeam = fbeam
        ds.solve()
        uu = np.array(ds.uu)[:, :, j_phi]  # (numu, ntau, requested azimuths)
        return (np.array(ds.rfldir) + np.array(ds.rfldn), np.array(ds.flup),
                4.0 * np.pi * (np.array(ds.uavgdn) + np.array(ds.uavgso)),
                4.0 * np.pi * np.array(ds.uavgup), uu)

    # the sun
    if fbeam_sun > 0.0:
        sun = run(make_state(streams), mu_sun_w, fbeam_sun)
    else:
        z = np.zeros(len(utau))
        sun = (z, z, z, z, np.zeros((len(umu), len(utau), len(phi_req))))
    ed, eu, eod, eou, uu_sun = sun
    # DISORT's azimuth is that of the direction of travel relative to the beam's; the
    # upwelling radiance is evaluated for directions mu > 0 (upward).
    lu = uu_sun[:, :, m_az:m_az + n_out].copy()
    lu_nadir = uu_sun[i_nadir, :, 0].copy()

    need_diffuse = np.any(refl > 0.0) or np.any(sky > 0.0)
    ed_reflected = 0.0
    if need_diffuse:
        key = (tau_bottom, w0, albedo, min(diffuse_streams, streams), phase.moments.tobytes(),
               phase.p.tobytes(), phase.mu.tobytes(), utau.tobytes(), umu.tobytes(),
               phi_all.tobytes(), j_phi.tobytes(), mu_nodes.tobytes())
        if response_cache is not None and response_cache.get("key") == key:
            responses = response_cache["responses"]
        else:
            ds_diffuse = make_state(min(diffuse_streams, streams))
            responses = [run(ds_diffuse, float(m), 1.0) for m in mu_nodes]
            if response_cache is not None:
                response_cache.clear()
                response_cache.update(key=key, responses=responses)
        nb = len(mu_nodes)
        # g[i, k, j, m]: upwelling radiance at the top at (mu_i, phi_k) per unit fbeam of
        # pseudo-beam (mu_j, phi_m)
        g = np.stack([r[4][i_nodes, 0, :m_az][:, circ] for r in responses], axis=2)
        # a diffuse radiance f over (w_j dmu, dphi) is a beam of fbeam = w_j dphi f (same flux)
        d = w_nodes * np.radians(360.0 / m_az)  # (nb,)
        u_sun_top = uu_sun[i_nodes, 0, :m_az]  # (nb, M)
        # u = u_sun + G D (R u + s)  ->  (I - G D R) u = u_sun + G D s
        gmat = g.reshape(nb * m_az, nb * m_az)
        dr = np.repeat(d * refl, m_az)
        ds_ = np.repeat(d * sky, m_az)
        lhs = np.eye(nb * m_az) - gmat * dr[None, :]
        u_top = np.linalg.solve(lhs, u_sun_top.ravel() + gmat @ ds_)
        x_beam = (dr * u_top + ds_).reshape(nb, m_az)  # fbeam of each pseudo-beam
        x_sum = x_beam.sum(axis=1)  # fluxes and the nadir do not depend on azimuth
        # internally reflected downward flux: each reflected pseudo-beam's fbeam times mu_j
        ed_reflected = float(np.sum(dr.reshape(nb, m_az) * u_top.reshape(nb, m_az)
                                    * mu_nodes[:, None]))
        for xs, xb, r in zip(x_sum, x_beam, responses):
            ed = ed + xs * r[0]
            eu = eu + xs * r[1]
            eod = eod + xs * r[2]
            eou = eou + xs * r[3]
            lu_nadir = lu_nadir + xs * r[4][i_nadir, :, 0]
            # output azimuth o from beam m: DISORT azimuth phi_o - phi_m
            uo = r[4][:, :, m_az + n_out:].reshape(len(umu), len(utau), n_out, m_az)
            lu = lu + np.einsum("utom,m->uto", uo, xb)

    lu_views = lu[i_view][:, i_tau, :]
    lw = lu[i_view][:, 0, :] * t_view[:, None] * radiance_crossing_factor(n_water, n_air)
    return RTEResult(optical_depth=tau_out, ed=ed[i_tau], eu=eu[i_tau], eod=eod[i_tau],
                     eou=eou[i_tau], lu_nadir=np.asarray(lu_nadir)[i_tau],
                     view_zenith_air_deg=views_air, relative_azimuth_deg=phis, lu=lu_views,
                     lw=lw, ed_reflected=ed_reflected)
