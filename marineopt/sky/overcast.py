r"""A fully overcast sky: the CIE standard overcast sky, lit by the clear sky it replaces.

Luminance distribution (CIE standard overcast sky, CIE S 011/E:2003 [1]_ after Moon &
Spencer 1942 [2]_), independent of azimuth and of the sun's position:

.. math:: L(\theta) = L_z\,\frac{1 + 2\cos\theta}{3}

with :math:`\theta` the view zenith angle. Its horizontal illuminance is
:math:`E_v = \int_{2\pi} L \cos\theta\,d\omega = 2\pi L_z \int_0^1 \frac{(1 + 2\mu)\mu}{3}
d\mu = \tfrac{7\pi}{9} L_z`, so :math:`L_z = 9 E_v / (7\pi)`.

**How its luminance is set.** The overcast sky's global horizontal irradiance is the clear
sky's (the sun's direct horizontal irradiance plus the Preetham sky's diffuse irradiance, at
the scene's sun and atmospheric turbidity) times the overcast transmittance of Kasten &
Czeplak (1980) [3]_, :math:`G/G_{clear} = 1 - 0.75\,(N/8)^{3.4}`, which is 0.25 at full cover
(N = 8 oktas). Cloud droplets are much larger than visible wavelengths and scatter them alike
(their extinction efficiency is near 2 across the visible), so the spectrum is the clear
global spectrum's shape; the spectral radiance is then
:math:`L(\lambda, \theta) = 0.25\,G_{clear}(\lambda)\,\frac{9}{7\pi}\frac{1 + 2\cos\theta}{3}`.
There is no sun disk: at 8 oktas the direct beam is taken as fully scattered.

References
----------
.. [1] CIE S 011/E:2003 (ISO 15469:2004), "Spatial distribution of daylight - CIE standard
   general sky", Commission Internationale de l'Eclairage, 2003 (sky type 1, the CIE
   standard overcast sky).
.. [2] P. Moon and D. E. Spencer, "Illumination from a non-uniform sky," Illuminating
   Engineering 37, 707-726, 1942.
.. [3] F. Kasten and G. Czeplak, "Solar and terrestrial radiation dependent on the amount
   and type of cloud," Solar Energy 24(2), 177-189, 1980,
   :doi:`10.1016/0038-092X(80)90391-6`.
"""

from __future__ import annotations

import math

import numpy as np

from marineopt._typing import ArrayLike, FloatArray

__all__ = [
    "OVERCAST_OKTAS",
    "OvercastSky",
    "cloud_transmittance_kasten_czeplak1980",
    "overcast_luminance_cie2003",
    "overcast_zenith_luminance_cie2003",
]

#: Cloud cover of the overcast sky: 8 oktas (the whole sky), Kasten & Czeplak's N. [oktas]
OVERCAST_OKTAS = 8.0


def cloud_transmittance_kasten_czeplak1980(cloud_oktas: ArrayLike) -> FloatArray:
    r"""Global horizontal irradiance under cloud relative to the clear sky's [3]_.

    :math:`G/G_{clear} = 1 - 0.75\,(N/8)^{3.4}` (Kasten & Czeplak 1980, fitted to hourly
    observations at Hamburg).

    Parameters
    ----------
    cloud_oktas : array_like
        Total cloud amount N in [0, 8]. [oktas]

    Returns
    -------
    ndarray
        [unitless]; 0.25 at N = 8.
    """
    n = np.asarray(cloud_oktas, dtype=float)
    return 1.0 - 0.75 * (n / 8.0) ** 3.4


def overcast_luminance_cie2003(zenith_luminance: ArrayLike, cos_zenith: ArrayLike) -> FloatArray:
    r"""CIE standard overcast sky: :math:`L = L_z (1 + 2\cos\theta) / 3` [1]_ [2]_.

    Parameters
    ----------
    zenith_luminance : array_like
        Zenith luminance (or spectral radiance: the relation is linear). [cd m^-2]
    cos_zenith : array_like
        Cosine of the view zenith angle, clipped to [0, 1] (below the horizon: the horizon's
        value). [unitless]
    """
    mu = np.clip(np.asarray(cos_zenith, dtype=float), 0.0, 1.0)
    return np.asarray(zenith_luminance, dtype=float) * (1.0 + 2.0 * mu) / 3.0


def overcast_zenith_luminance_cie2003(horizontal_illuminance: ArrayLike) -> FloatArray:
    r"""Zenith luminance of the CIE overcast sky of a given horizontal illuminance:
    :math:`L_z = 9 E_v / (7\pi)` (the integral in the module notes). [cd m^-2 per lx, or
    spectrally W m^-2 sr^-1 nm^-1 per W m^-2 nm^-1]"""
    return np.asarray(horizontal_illuminance, dtype=float) * 9.0 / (7.0 * math.pi)


class OvercastSky:
    """The CIE standard overcast sky with the spectrum and level of a transmitted clear sky.

    Parameters
    ----------
    clear_global_irradiance : (n_wl,) array_like
        The clear sky's global horizontal spectral irradiance (sun plus sky) on
        ``wavelength_nm``. [W m^-2 nm^-1]
    wavelength_nm : (n_wl,) array_like
        [nm]
    cloud_oktas : float
        Cloud amount for Kasten & Czeplak's transmittance (default 8: overcast). [oktas]

    Has the ``spectral_radiance(d, wl)`` signature of the other skies
    (:class:`~marineopt.sky.irradiance.SkyModel`); it is tabulated on the grid it was made
    on, and asked for another grid it interpolates linearly.
    """

    def __init__(self, clear_global_irradiance: ArrayLike, wavelength_nm: ArrayLike, *,
                 cloud_oktas: float = OVERCAST_OKTAS) -> None:
        self.wavelength_nm = np.asarray(wavelength_nm, dtype=float).copy()
        self.transmittance = float(cloud_transmittance_kasten_czeplak1980(cloud_oktas))
        g = np.asarray(clear_global_irradiance, dtype=float) * self.transmittance
        #: Horizontal spectral irradiance under the overcast. [W m^-2 nm^-1]
        self.global_irradiance = g
        #: Zenith spectral radiance. [W m^-2 sr^-1 nm^-1]
        self.zenith_radiance = overcast_zenith_luminance_cie2003(g)

    def __repr__(self) -> str:
        return f"OvercastSky(transmittance={self.transmittance:g})"

    def spectral_radiance(self, directions: ArrayLike, wavelength_nm: ArrayLike) -> FloatArray:
        """Radiance along unit directions (M, 3) -> (M, n_wl). [W m^-2 sr^-1 nm^-1]"""
        d = np.asarray(directions, dtype=float).reshape(-1, 3)
        wl = np.asarray(wavelength_nm, dtype=float)
        lz = (self.zenith_radiance if wl.shape == self.wavelength_nm.shape
              and np.array_equal(wl, self.wavelength_nm)
              else np.interp(wl, self.wavelength_nm, self.zenith_radiance))
        return overcast_luminance_cie2003(lz[None, :], d[:, 2:3])
