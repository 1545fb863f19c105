r"""A procedural cloud layer placed by a turbulence function (paper sec. 4).

The paper [1]_ models its clouds "procedurally using an approach similar to [2] -
instead of points we use a turbulence function to control the placement of the
clouds". Here:

**Placement.** Perlin's turbulence [3]_, :math:`T(\mathbf x) = \sum_{i=0}^{n-1}
|N(2^i \mathbf x)| / 2^i`, of his improved gradient noise :math:`N` [4]_ (quintic fade
:math:`6t^5 - 15t^4 + 10t^3`, a seeded permutation of 256 lattice hashes, 16 gradient
directions), over horizontal position divided by the feature size. A column at
(x, y) holds cloud from the base up to ``base + thickness * m(x, y)`` with
:math:`m = \mathrm{clip}((T - T_c)/(T_{99} - T_c), 0, 1)`: the threshold :math:`T_c`
is the turbulence's (1 - coverage) quantile on a seeded sample of the field, so the
fraction of sky area (seen from straight below) covered is the scene's coverage, the way
foam's threshold is set to Monahan's coverage; :math:`T_{99}` is its 99th percentile.
Flat bases and heaped tops, as cumulus have.

**Geometry.** The layer is a spherical shell over an Earth of mean radius
:data:`EARTH_RADIUS_M` (so the path to the layer stays finite at the horizon: 138 km to
a 1.5 km base), marched in ``steps`` equal steps between the shell's base and top along
each ray: the column is sampled at the steps' ends and taken as linear between them, so
the part of each step inside the cloud is exact for that piecewise-linear field and the
result varies continuously from ray to ray (no bands, no noise); the layer drifts with
the wind (``offset``).

**Radiance** (grey: droplets much larger than the wavelength scatter the visible alike).
Along a view ray with cloud optical depth :math:`\tau_v` (the march) the sky behind is
seen with transmittance :math:`e^{-\tau_v}`, and the cloud adds

- *single scattering of the sun*, :math:`\int \sigma\,e^{-\tau_v(s)}\,
  p_{HG}(\cos\gamma)\,E_\odot\,e^{-\tau_\odot(s)}\,ds` (integrated exactly over each
  step for the piecewise-linear depth) with the Henyey-Greenstein phase
  function [5]_ of asymmetry :data:`CLOUD_ASYMMETRY_G` = 0.85 (cloud droplets "typically
  have asymmetry factors ~0.85 for visible radiation" [6]_), :math:`E_\odot` the sun's normal irradiance (the disk's
  radiance times its solid angle), :math:`\tau_\odot` the optical depth from the sample to
  the column's top towards the sun (the local column stands in for its neighbours);
- *multiple scattering* as a Lambertian cloud base of radiance
  :math:`(1 - e^{-\tau_v})\,[T_d(\tau_c, \mu_\odot) E_{dir} + T(\tau_c, 2/3) E_{sky}]/\pi`,
  :math:`\tau_c` the optical depth of the cloud above the points the light seen comes
  from (the depth below the column's top averaged with each march step's share of the
  opacity: a cloud's tops and edges are brighter than its base),
  :math:`E_{dir}, E_{sky}` the clear sky's direct and diffuse horizontal irradiance, and
  :math:`T, T_d` the delta-Eddington [7]_ total and diffuse transmittances of a
  conservatively scattering slab (:func:`slab_reflectance_delta_eddington`). The single
  scattering is counted in both terms at first order in the optical depth, a stated
  approximation (the diffuse term has no angular peak; the HG term carries the silver
  lining around the sun).

**Optical thickness.** A column of full height has the scene's ``optical_thickness``
(default :data:`CLOUD_OPTICAL_THICKNESS`: :math:`\tau = \tfrac32\,\mathrm{LWP}/(\rho_w
r_e)` [8]_ for a liquid water path of 100 g m^-2, "a typical value for cloudy media" [9]_,
and an effective radius of 10 um, the water cloud of the IPRT intercomparison case D5 [10]_:
1.5 x 100 / 10 = 15).

References
----------
.. [1] A. Premoze and M. Ashikhmin, "Rendering natural waters," Computer Graphics Forum
   20(4), 189-200, 2001, :doi:`10.1111/1467-8659.00548`.
.. [2] The paper's ref. [2] (its placement of clouds by points).
.. [3] K. Perlin, "An image synthesizer," Proc. SIGGRAPH 85, Computer Graphics 19(3),
   287-296, 1985, :doi:`10.1145/325165.325247` (the turbulence function).
.. [4] K. Perlin, "Improving noise," ACM Trans. Graph. 21(3), 681-682, 2002,
   :doi:`10.1145/566654.566636`.
.. [5] L. G. Henyey and J. L. Greenstein, "Diffuse radiation in the galaxy," Astrophys. J.
   93, 70-83, 1941, :doi:`10.1086/144246`.
.. [6] American Meteorological Society, Glossary of Meteorology, "Asymmetry factor",
   https://glossary.ametsoc.org/wiki/Asymmetry_factor.
.. [7] J. H. Joseph, W. J. Wiscombe and J. A. Weinman, "The delta-Eddington approximation
   for radiative flux transfer," J. Atmos. Sci. 33(12), 2452-2459, 1976,
   :doi:`10.1175/1520-0469(1976)033<2452:TDEAFR>2.0.CO;2`.
.. [8] libRadtran user area, "Converting cloud water path to cloud optical depth"
   (geometric optics limit, tau = 3/2 CWP / r_eff),
   http://libradtran.org/doku.php?id=user_area:converting_cloud_water_path_to_cloud_optical_depth.
.. [9] A. A. Kokhanovsky, "Cloud Optics," Springer, 2006 (w = 100 g m^-2, "a typical value
   for cloudy media").
.. [10] IPRT intercomparison, case D5 "Liquid water cloud layer" (effective radius 10 um),
   https://www.meteo.physik.uni-muenchen.de/~iprt/.
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

import numpy as np

from marineopt._typing import ArrayLike, FloatArray

__all__ = [
    "CLOUD_ASYMMETRY_G",
    "CLOUD_MARCH_STEPS",
    "CLOUD_OPTICAL_THICKNESS",
    "EARTH_RADIUS_M",
    "TURBULENCE_OCTAVES",
    "CloudLayer",
    "CloudShading",
    "cloud_drift_speed_hsu1994",
    "henyey_greenstein",
    "perlin_noise2",
    "slab_reflectance_delta_eddington",
    "turbulence_perlin1985",
]

#: Henyey-Greenstein asymmetry of cloud droplets in the visible ("~0.85", AMS Glossary of
#: Meteorology, "Asymmetry factor"). [unitless]
CLOUD_ASYMMETRY_G = 0.85
#: Optical thickness of a full column: 3/2 LWP/(rho_w r_e), LWP 100 g m^-2, r_e 10 um. [unitless]
CLOUD_OPTICAL_THICKNESS = 1.5 * 100.0 / (1.0e6 * 10.0e-6)
#: Mean radius of the Earth (IUGG, Moritz 2000, "Geodetic Reference System 1980", R1). [m]
EARTH_RADIUS_M = 6_371_008.8
#: Octaves of the turbulence sum (the finest is the feature size / 2^3). [unitless]
TURBULENCE_OCTAVES = 4
#: Ray-march steps through the layer by default (an accuracy knob:
#: benchmarks/accuracy_cost.py, knob ``cloud_march_steps``).
CLOUD_MARCH_STEPS = 16
#: Wind-profile power-law exponent over the sea, near-neutral (Hsu, Meindl & Gilhousen 1994).
WIND_PROFILE_EXPONENT_SEA = 0.11


def cloud_drift_speed_hsu1994(wind_speed_10m: ArrayLike, height_m: ArrayLike) -> FloatArray:
    r"""Wind speed at the cloud base from U10 by the power law over the sea.

    :math:`U(z) = U_{10}\,(z / 10\,\mathrm m)^{0.11}`, the near-neutral exponent at sea of
    S. A. Hsu, E. A. Meindl and D. B. Gilhousen, "Determining the power-law wind-profile
    exponent under near-neutral stability conditions at sea," J. Appl. Meteor. 33(6),
    757-765, 1994, :doi:`10.1175/1520-0450(1994)033<0757:DTPLWP>2.0.CO;2`. Their fit is for
    the surface layer; carried up to the cloud base it is an extrapolation, used only for
    the clouds' drift. [m s^-1]
    """
    z = np.maximum(np.asarray(height_m, dtype=float), 10.0)
    return np.asarray(wind_speed_10m, dtype=float) * (z / 10.0) ** WIND_PROFILE_EXPONENT_SEA


def henyey_greenstein(cos_theta: ArrayLike, g: float = CLOUD_ASYMMETRY_G) -> FloatArray:
    r"""Henyey-Greenstein phase function [5]_,
    :math:`p = \frac{1 - g^2}{4\pi (1 + g^2 - 2 g \cos\theta)^{3/2}}`, normalised over the
    sphere. [sr^-1]"""
    c = np.asarray(cos_theta, dtype=float)
    return (1.0 - g * g) / (4.0 * math.pi * (1.0 + g * g - 2.0 * g * c) ** 1.5)


def slab_reflectance_delta_eddington(tau: ArrayLike, mu0: ArrayLike,
                                     g: float = CLOUD_ASYMMETRY_G) -> tuple[FloatArray, FloatArray]:
    r"""Reflectance and direct (delta-scaled) transmittance of a conservative slab.

    Delta-Eddington [7]_: the forward peak of the phase function is folded into the direct
    beam, :math:`f = g^2`, :math:`\tau' = (1 - f)\tau`, :math:`g' = g/(1 + g)`; then the
    Eddington solution for conservative scattering over a black surface,

    .. math:: R = \frac{(1 - g')\tau' + (2/3 - \mu_0)(1 - e^{-\tau'/\mu_0})}
                       {4/3 + (1 - g')\tau'},

    total transmittance :math:`T = 1 - R` (no absorption) of which :math:`e^{-\tau'/\mu_0}`
    is direct (including the forward peak). Clipped to [0, 1].

    Parameters
    ----------
    tau : array_like
        Optical thickness. [unitless]
    mu0 : array_like
        Cosine of the incidence angle, in (0, 1]. [unitless]

    Returns
    -------
    (R, T_direct) : ndarrays. [unitless]
    """
    f = g * g
    tp = (1.0 - f) * np.asarray(tau, dtype=float)
    gp = g / (1.0 + g)
    mu = np.maximum(np.asarray(mu0, dtype=float), 1e-3)
    direct = np.exp(-tp / mu)
    r = ((1.0 - gp) * tp + (2.0 / 3.0 - mu) * (1.0 - direct)) / (4.0 / 3.0 + (1.0 - gp) * tp)
    r = np.clip(r, 0.0, 1.0 - direct)
    return r, direct


# --------------------------------------------------------------------------- noise
@functools.lru_cache(maxsize=64)
def _gradients(seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The lattice's gradient (x, y) components, flat over 256 x 256 points: Perlin's hash
    ``perm[perm[i] + j] & 15`` of a seeded permutation, tabulated once per seed."""
    p = np.random.default_rng([int(seed), 0x636C6F7564]).permutation(256)
    perm = np.concatenate([p, p]).astype(np.int64)
    i, j = np.meshgrid(np.arange(256), np.arange(256), indexing="ij")
    h = (perm[perm[i] + j] & 15).ravel()
    ang = h * (2.0 * math.pi / 16.0)
    gx, gy = np.cos(ang).astype(np.float32), np.sin(ang).astype(np.float32)
    gx.flags.writeable = gy.flags.writeable = False
    return gx, gy


def perlin_noise2(x: ArrayLike, y: ArrayLike, seed: int) -> FloatArray:
    """Perlin's improved gradient noise [4]_ in 2-D, periodic over 256 lattice cells.

    Values in about [-1, 1], 0 at the lattice points; the seed permutes the lattice hashes
    (16 gradient directions). Computed in float32 (2.3x faster than float64, within 5e-5 of
    it for coordinates up to 300 cells: far below the clouds' visible detail).
    """
    gx, gy = _gradients(int(seed))
    f = np.float32
    x = np.asarray(x, dtype=np.float32)
    y = np.asarray(y, dtype=np.float32)
    xf0, yf0 = np.floor(x), np.floor(y)
    xi = xf0.astype(np.int32) & 255
    yi = yf0.astype(np.int32) & 255
    xf, yf = x - xf0, y - yf0
    u = xf * xf * xf * (xf * (xf * f(6.0) - f(15.0)) + f(10.0))
    v = yf * yf * yf * (yf * (yf * f(6.0) - f(15.0)) + f(10.0))
    r0 = xi << 8
    r1 = ((xi + 1) & 255) << 8
    y1 = (yi + 1) & 255
    xm, ym = xf - f(1.0), yf - f(1.0)

    def corner(k, dx, dy):
        return gx.take(k) * dx + gy.take(k) * dy

    n00 = corner(r0 + yi, xf, yf)
    n10 = corner(r1 + yi, xm, yf)
    n01 = corner(r0 + y1, xf, ym)
    n11 = corner(r1 + y1, xm, ym)
    a = n00 + u * (n10 - n00)
    b = n01 + u * (n11 - n01)
    # the 2-D gradient noise peaks at sqrt(2)/2 for unit gradients: scaled to about [-1, 1]
    return f(math.sqrt(2.0)) * (a + v * (b - a))


def turbulence_perlin1985(x: ArrayLike, y: ArrayLike, seed: int, *,
                          octaves: int = TURBULENCE_OCTAVES,
                          filter_width: ArrayLike | None = None) -> FloatArray:
    r"""Perlin's (1985) turbulence [3]_, :math:`\sum_{i<n} |N(2^i x, 2^i y)| / 2^i`, of
    :func:`perlin_noise2` (each octave with its own seed, so octaves do not align).

    ``filter_width`` (lattice cells, broadcast with x): the length over which a sample
    stands for the field (a ray-march step's horizontal length). An octave whose period
    :math:`2^{-i}` is under twice that width fades to its mean :math:`E|N|`
    (:func:`_mean_abs_noise`; the weight falls linearly from 1 at a width of half a period
    to 0 at a whole one), the clamping antialiasing of Perlin's image synthesiser [3]_:
    far, grazing views see the clouds' mean instead of aliased noise.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    out = np.zeros(np.broadcast(x, y).shape)
    mean_abs = _mean_abs_noise() if filter_width is not None else 0.0
    for i in range(int(octaves)):
        s = float(1 << i)
        n = np.abs(perlin_noise2(x * s, y * s, seed + 7919 * i))
        if filter_width is not None:
            f = np.clip(2.0 - 2.0 * np.asarray(filter_width, dtype=float) * s, 0.0, 1.0)
            n = f * n + (1.0 - f) * mean_abs
        out += n / s
    return out


@functools.lru_cache(maxsize=1)
def _mean_abs_noise() -> float:
    """E|N| of :func:`perlin_noise2`, from 2^20 seeded samples over 64 x 64 cells (its value
    does not depend on the seed: every seed permutes the same gradients)."""
    xy = np.random.default_rng(0x6D65616E).random((2, 1 << 20)) * 64.0
    return float(np.mean(np.abs(perlin_noise2(xy[0], xy[1], 0))))


@functools.lru_cache(maxsize=32)
def _thresholds(seed: int, coverage: float, octaves: int) -> tuple[float, float, float]:
    """(T_c, T_99, mean column) of the turbulence from a seeded sample of 256 x 256 points
    over 16 x 16 lattice cells (16 samples per cell)."""
    g = (np.arange(256) + 0.5) / 16.0
    xx, yy = np.meshgrid(g, g)
    t = turbulence_perlin1985(xx, yy, seed, octaves=octaves).ravel()
    hi = float(np.quantile(t, 0.99))
    if coverage >= 1.0:
        lo = float(t.min()) - 1e-6
    else:
        lo = float(np.quantile(t, 1.0 - coverage))
    hi = max(hi, lo + 1e-6)
    return lo, hi, float(np.mean(np.clip((t - lo) / (hi - lo), 0.0, 1.0)))


class CloudShading(NamedTuple):
    """Per-ray cloud terms (M,): transmittance of the sky behind, and the weights of the
    three basis radiances (:attr:`CloudLayer.basis`): direct-sun diffuse, sky diffuse and
    single-scattered sun. [unitless]"""

    transmittance: FloatArray
    w_direct: FloatArray
    w_sky: FloatArray
    w_single: FloatArray


class CloudLayer:
    """One procedural cloud layer over the scene (see the module notes).

    Parameters
    ----------
    coverage : float
        Fraction of the sky covered, seen from below, in [0, 1]. [unitless]
    base_m, thickness_m : float
        Height of the cloud base above the sea and the tallest column. [m]
    seed : int
    feature_size_m : float
        Size of one turbulence lattice cell (the largest cloud features). [m]
    offset_m : (2,) sequence
        Horizontal drift of the field (wind times time). [m]
    optical_thickness : float
        Optical thickness of a full-height column. [unitless]
    sun_direction : (3,) array_like
        Unit vector towards the sun. [unitless]
    steps : int
        Ray-march steps through the layer.
    pixel_angle_rad : float
        The view's pixel angle: the field is filtered over each ray's footprint. [rad]
    """

    def __init__(self, coverage: float, base_m: float, thickness_m: float, seed: int, *,
                 feature_size_m: float, offset_m=(0.0, 0.0),
                 optical_thickness: float = CLOUD_OPTICAL_THICKNESS,
                 sun_direction=(0.0, 0.0, 1.0), steps: int = CLOUD_MARCH_STEPS,
                 g: float = CLOUD_ASYMMETRY_G, pixel_angle_rad: float = 0.0) -> None:
        self.coverage = float(coverage)
        self.base_m = float(base_m)
        self.thickness_m = float(thickness_m)
        self.seed = int(seed)
        self.feature_size_m = float(feature_size_m)
        self.offset_m = (float(offset_m[0]), float(offset_m[1]))
        self.optical_thickness = float(optical_thickness)
        self.sigma = self.optical_thickness / self.thickness_m  # extinction [m^-1]
        self.sun_direction = np.asarray(sun_direction, dtype=float)
        self.steps = int(steps)
        self.g = float(g)
        self.pixel_angle_rad = float(pixel_angle_rad)
        self._lo, self._hi, self._mean_column = _thresholds(self.seed, self.coverage,
                                                            TURBULENCE_OCTAVES)
        self._shift = tuple(np.random.default_rng([self.seed, 1]).random(2) * 256.0)
        mu_sun = max(float(self.sun_direction[2]), 1e-3)
        self._mu_sun = mu_sun

    def column(self, x: ArrayLike, y: ArrayLike, width_m: ArrayLike | None = None) -> FloatArray:
        """Relative column height m(x, y) in [0, 1] at horizontal positions [m], filtered
        over ``width_m`` [m] (see :func:`turbulence_perlin1985`). [unitless]"""
        # a seeded shift of the lattice: the scene's origin is not on a lattice line (where
        # gradient noise is small, so that a sun ray from the origin would stay clear)
        fx = (np.asarray(x, dtype=float) - self.offset_m[0]) / self.feature_size_m + self._shift[0]
        fy = (np.asarray(y, dtype=float) - self.offset_m[1]) / self.feature_size_m + self._shift[1]
        w = None if width_m is None else np.asarray(width_m, dtype=float) / self.feature_size_m
        t = turbulence_perlin1985(fx, fy, self.seed, filter_width=w)
        m = np.clip((t - self._lo) / (self._hi - self._lo), 0.0, 1.0)
        if w is None:
            return m
        # The clip does not commute with the filter (a faded field's mean turbulence may lie
        # below the threshold: the clouds would vanish towards the horizon): the share q of
        # the turbulence's amplitude that was faded goes to the mean column instead.
        amp = sum(1.0 / (1 << i) for i in range(TURBULENCE_OCTAVES))
        q = sum(np.clip(2.0 * w * (1 << i) - 1.0, 0.0, 1.0) / (1 << i)
                for i in range(TURBULENCE_OCTAVES)) / amp
        return (1.0 - q) * m + q * self._mean_column

    def _shell_distance(self, oz: FloatArray, dz: FloatArray, h: float) -> FloatArray:
        """Distance along rays from heights ``oz`` with vertical cosine ``dz`` to the shell
        at height ``h`` above the sea (inf where the ray starts above it). [m]"""
        r = EARTH_RADIUS_M
        hh = h - oz
        s = r * dz
        with np.errstate(invalid="ignore"):
            t = np.sqrt(s * s + 2.0 * r * hh + hh * hh) - s
        return np.where(hh > 0.0, t, 0.0)

    def _march(self, origin: FloatArray, d: FloatArray, want_single: bool):
        """Optical depth along rays, first column met, and the single-scatter integral."""
        m = d.shape[0]
        o = np.broadcast_to(np.asarray(origin, dtype=float), (m, 3))
        dz = np.clip(d[:, 2], 0.0, 1.0)
        up = dz > 0.0
        t0 = self._shell_distance(o[:, 2], dz, self.base_m)
        t1 = self._shell_distance(o[:, 2], dz, self.base_m + self.thickness_m)
        ds = np.where(up, (t1 - t0) / self.steps, 0.0)
        tau = np.zeros(m)
        col_first = np.zeros(m)
        single = np.zeros(m)
        r = EARTH_RADIUS_M
        idx = np.nonzero(up)[0]
        if idx.size == 0:
            return tau, col_first, single
        oi, di, dsi, t0i = o[idx], d[idx], ds[idx], t0[idx]
        # The field is filtered over a quarter of a step's horizontal length: the column is
        # interpolated linearly between the nodes, which hides the finer octaves' aliasing;
        # against 128 steps (a cloudy ocean view at 240 x 135) the p99 CIEDE2000 of 16 steps
        # was 13.2 filtering over a whole step, 12.2 over half, 10.2 over a quarter
        width = 0.25 * dsi * np.sqrt(np.maximum(1.0 - di[:, 2] ** 2, 0.0))
        # and at least over the pixel's footprint on the layer (the pixel angle times the
        # distance, stretched by 1/sin(elevation) along the view): no aliasing far out
        foot_per_m = self.pixel_angle_rad / np.maximum(di[:, 2], 0.05)

        def depth_at(j):
            """Depth below the column's top at node j (negative: above the cloud). [m]"""
            sj = t0i + j * dsi
            x = oi[:, 0] + di[:, 0] * sj
            y = oi[:, 1] + di[:, 1] * sj
            # height above the sea along the straight ray over the spherical Earth
            h = np.sqrt(r * r + sj * sj + 2.0 * r * sj * di[:, 2]) - r + oi[:, 2]
            w = np.maximum(width, sj * foot_per_m)
            return self.thickness_m * self.column(x, y, w) - (h - self.base_m)

        taui = np.zeros(idx.size)
        first = np.zeros(idx.size)
        wsum = np.zeros(idx.size)
        ss = np.zeros(idx.size)
        d0 = depth_at(0)
        for k in range(self.steps):
            # The column's top and the ray's height are linear between the nodes: the part
            # of the step inside the cloud (depth >= 0) and its mean depth are exact for
            # that piecewise-linear field, so the result varies continuously with the ray.
            d1 = depth_at(k + 1)
            lo, hi = np.minimum(d0, d1), np.maximum(d0, d1)
            span = np.where(hi > lo, hi - lo, 1.0)
            frac = np.where(lo >= 0.0, 1.0, np.where(hi <= 0.0, 0.0, hi / span))
            depth = np.where(lo >= 0.0, 0.5 * (d0 + d1), 0.5 * np.maximum(hi, 0.0))
            dtau = self.sigma * dsi * frac
            if want_single:
                # Single scattering over the inside part, exactly for the linear depth: from
                # depth A at its start to B at its end (length L), with the sun's optical
                # depth sigma depth / mu_sun, int_0^L sigma e^{-sigma u} e^{-sigma (A + (B - A)
                # u / L) / mu} du = sigma e^{-sigma A / mu} (1 - e^{-a L}) / a,
                # a = sigma (1 + (B - A) / (mu L)).
                dep_a = np.where(d0 >= 0.0, d0, 0.0)
                dep_b = np.where(d1 >= 0.0, d1, 0.0)
                length = dsi * frac
                al = self.sigma * (length + (dep_b - dep_a) / self._mu_sun)  # a L
                small = np.abs(al) < 1e-6
                # sigma e^{-sigma A/mu} (1 - e^{-a L}) / a written as sigma L (e^{-sigma A/mu}
                # - e^{-sigma (L + B/mu)}) / (a L): both exponents are <= 0, so a low sun
                # (a L large and negative) cannot overflow
                ea = np.exp(-self.sigma * dep_a / self._mu_sun)
                eb = np.exp(-self.sigma * (length + dep_b / self._mu_sun))
                part = np.where(small, ea, (ea - eb) / np.where(small, 1.0, al))
                ss += np.exp(-taui) * self.sigma * length * part
            # the depth below the top where the light seen is scattered, weighted by
            # each step's share of the opacity
            wk = np.exp(-taui) * -np.expm1(-dtau)
            first += wk * depth
            wsum += wk
            taui += dtau
            d0 = d1
        first = np.where(wsum > 0.0, first / np.where(wsum > 0.0, wsum, 1.0), 0.0)
        tau[idx], col_first[idx], single[idx] = taui, first / self.thickness_m, ss
        return tau, col_first, single

    def transmittance(self, origin: ArrayLike, d: ArrayLike) -> FloatArray:
        """Beer-Lambert transmittance of the layer along rays (M,). [unitless]"""
        d = np.asarray(d, dtype=float).reshape(-1, 3)
        tau, _, _ = self._march(np.asarray(origin, dtype=float), d, False)
        return np.exp(-tau)

    def shading(self, origin: ArrayLike, d: ArrayLike) -> CloudShading:
        """The cloud terms of rays ``d`` (M, 3) from ``origin`` ((3,) or (M, 3)) [m]."""
        d = np.asarray(d, dtype=float).reshape(-1, 3)
        tau, col, single = self._march(np.asarray(origin, dtype=float), d, True)
        trans = np.exp(-tau)
        opacity = 1.0 - trans
        tau_c = self.optical_thickness * col
        r_sun, direct_sun = slab_reflectance_delta_eddington(tau_c, self._mu_sun, self.g)
        t_diff_sun = np.clip(1.0 - r_sun - direct_sun, 0.0, 1.0)
        r_sky, _ = slab_reflectance_delta_eddington(tau_c, 2.0 / 3.0, self.g)
        phase = henyey_greenstein(d @ self.sun_direction, self.g)
        return CloudShading(trans, opacity * t_diff_sun / math.pi,
                            opacity * (1.0 - r_sky) / math.pi, single * phase)
