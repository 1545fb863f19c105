r"""The sea bottom's optics and shape: measured albedo spectra and sand-ripple geometry.

Two published inputs of the renderer's textured bottom (:mod:`marineopt.render.seabed`):

* :func:`bottom_albedo_spectrum`: the irradiance reflectance (albedo) of a named substrate,
  from the measured spectra of ``reference_data/bottom/koenig2023_wasi6_bottom_albedo.csv``
  [1]_ (sand and coral measured in water, seagrass *Zostera marina* from WASI 6 [2]_).
* :func:`ripple_dimensions_soulsby_whitehouse2005`: the equilibrium wavelength and height of
  current ripples on a sand bed of a given median grain size [3]_, [4]_.

No rock spectrum with a citable source was found, so there is no "rock" substrate.

References
----------
.. [1] M. König, K. L. Hondula, E. Jamalinia, J. Dai, N. R. Vaughn and G. P. Asner,
   "WaterQuality python package," 2023, https://github.com/CMLandOcean/WaterQuality
   (file ``water_quality/data/R_b.txt``).
.. [2] P. Gege, "The Water Colour Simulator WASI. User manual for WASI version 6," DLR, 2021;
   the seagrass spectrum is from S. Schnalzger, Master thesis, University of Augsburg, 2017.
.. [3] R. L. Soulsby and R. J. S. Whitehouse, "Prediction of ripple properties in shelf
   seas. Mark 1 predictor," HR Wallingford Report TR 150, 2005.
.. [4] R. L. Soulsby, R. J. S. Whitehouse and K. V. Marten, "Prediction of time-evolving
   sand ripples in shelf seas," Continental Shelf Research 38, 47-62, 2012,
   :doi:`10.1016/j.csr.2012.02.016`.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np

from marineopt._typing import ArrayLike, FloatArray

__all__ = ["BOTTOM_TYPES", "BOTTOM_SUBSTRATES", "BOTTOM_ALBEDO_TABLE", "bottom_albedo_spectrum",
           "RippleDimensions", "ripple_dimensions_soulsby_whitehouse2005",
           "GRAIN_SIZE_RANGE_MM"]

#: Bottom types a scene may name (``water.bottom_type``): ``"uniform"`` is a grey bottom of
#: albedo ``water.bottom_albedo``. ``"sand"`` is measured sand. ``"seagrass"`` and ``"coral"``
#: are patches of that cover on sand, covering ``water.bottom_cover`` of the bottom.
BOTTOM_TYPES = ("uniform", "sand", "seagrass", "coral")

#: Substrates with a measured spectrum (columns of :data:`BOTTOM_ALBEDO_TABLE`).
BOTTOM_SUBSTRATES = ("sand", "coral", "seagrass")

#: The shipped table of measured bottom albedo spectra (``reference_data/``).
BOTTOM_ALBEDO_TABLE = "bottom/koenig2023_wasi6_bottom_albedo"

#: Median grain sizes for which Soulsby & Whitehouse's ripple predictor is defined (their
#: range 1.2 <= D* <= 16 of the dimensionless grain size, at the default relative density and
#: viscosity of :func:`ripple_dimensions_soulsby_whitehouse2005`). [mm]
GRAIN_SIZE_RANGE_MM = (0.048, 0.632)


@functools.lru_cache(maxsize=None)
def _albedo_table() -> tuple[FloatArray, dict[str, FloatArray]]:
    from marineopt import _reference

    t = _reference.load(BOTTOM_ALBEDO_TABLE).data
    wl = t["wavelength_nm"].to_numpy(float)
    cols = {}
    for name in BOTTOM_SUBSTRATES:
        col = t[name].to_numpy(float)
        col.flags.writeable = False
        cols[name] = col
    wl.flags.writeable = False
    return wl, cols


def bottom_albedo_spectrum(wavelength_nm: ArrayLike, substrate: str) -> FloatArray:
    """
    Measured irradiance reflectance (albedo) of a bottom substrate.

    Parameters
    ----------
    wavelength_nm : array_like
        Wavelengths. [nm]
    substrate : str
        One of :data:`BOTTOM_SUBSTRATES`.

    Returns
    -------
    albedo : ndarray
        The albedo, linearly interpolated in the 1-nm table, held at the end values beyond
        325-1025 nm and clipped to [0, 1]. [unitless]

    Notes
    -----
    The spectra of [1]_ (see the module docstring). Sand and coral were measured in water
    against a Spectralon panel under a lamp about 10 cm away. That is the bottom's own
    reflectance as a diver sees it: the 10 cm water path explains the sand spectrum's dip at
    660-690 nm. Seagrass (*Zostera marina*) was measured in air [2]_. The renderer uses each
    one as a Lambertian albedo, as WASI does.

    Examples
    --------
    >>> float(bottom_albedo_spectrum(550.0, "sand"))  # doctest: +ELLIPSIS
    0.268...
    """
    if substrate not in BOTTOM_SUBSTRATES:
        raise ValueError(f"substrate {substrate!r} is not one of {', '.join(BOTTOM_SUBSTRATES)}")
    wl_tab, cols = _albedo_table()
    wl = np.asarray(wavelength_nm, dtype=float)
    return np.clip(np.interp(wl, wl_tab, cols[substrate]), 0.0, 1.0)


class RippleDimensions(NamedTuple):
    """Equilibrium current ripples (see :func:`ripple_dimensions_soulsby_whitehouse2005`)."""

    #: Ripple wavelength (crest to crest). [m]
    wavelength_m: float
    #: Ripple height (trough to crest). [m]
    height_m: float
    #: Dimensionless grain size D*. [unitless]
    d_star: float


def ripple_dimensions_soulsby_whitehouse2005(d50_m: float, *, relative_density: float = 2.65,
                                             kinematic_viscosity_m2_s: float = 1.0e-6,
                                             gravity_m_s2: float = 9.81) -> RippleDimensions:
    r"""
    Wavelength and height of equilibrium current ripples on sand, Soulsby & Whitehouse (2005).

    Parameters
    ----------
    d50_m : float
        Median grain diameter. [m]
    relative_density : float, optional
        Grain density over water density, s. Quartz is 2.65. [unitless]
    kinematic_viscosity_m2_s : float, optional
        Kinematic viscosity of the water, nu. 1.0e-6 is water at about 20 C. [m^2 s^-1]
    gravity_m_s2 : float, optional
        [m s^-2]

    Returns
    -------
    RippleDimensions

    Raises
    ------
    ValueError
        Outside the predictor's range 1.2 <= D* <= 16 (about 0.05-0.63 mm at the defaults;
        :data:`GRAIN_SIZE_RANGE_MM`).

    Notes
    -----
    The Mark 1 predictor of [3]_ (also [4]_). It is written here as D. Lichtman's
    ``rippleEqSW.m`` writes it; that repository could not be identified.

    .. math:: D_* = d_{50}\,\bigl[g (s - 1)/\nu^2\bigr]^{1/3},\qquad
              \lambda_r = d_{50}\,(500 + 1881\,D_*^{-1.5}),\qquad
              \eta_r = d_{50}\,202\,D_*^{-0.554}

    A worked example: d50 = 0.25 mm gives D* = 6.32, a wavelength of 0.155 m and a height of
    0.018 m (steepness 0.12).

    Examples
    --------
    >>> r = ripple_dimensions_soulsby_whitehouse2005(0.25e-3)
    >>> round(r.wavelength_m, 3), round(r.height_m, 4)
    (0.155, 0.0182)
    """
    d = float(d50_m)
    scale = gravity_m_s2 * (relative_density - 1.0) / kinematic_viscosity_m2_s ** 2
    d_star = d * scale ** (1 / 3)
    if not 1.2 <= d_star <= 16.0:
        raise ValueError(f"d50 = {d * 1e3:g} mm gives D* = {d_star:.3g}, outside the ripple "
                         "predictor's range [1.2, 16]")
    wavelength = d * (500.0 + 1881.0 * d_star ** -1.5)  # Soulsby & Whitehouse (2005)
    height = d * 202.0 * d_star ** -0.554
    return RippleDimensions(float(wavelength), float(height), float(d_star))
