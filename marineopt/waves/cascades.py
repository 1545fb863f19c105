r"""A multi-scale surface: FFT cascades that split the spectrum by wave number.

One FFT patch of side :math:`L_0` and :math:`N_0` cells resolves waves down to
:math:`2 L_0 / N_0` (its Nyquist wave number :math:`\pi N_0 / L_0`); shorter waves
exist only as a slope statistic. Production ocean renderers add *cascades*:
further patches, each smaller by a ratio, each carrying the next band of wave
numbers (Tessendorf [1]_ sums several FFT layers; the cascade form with radial
band limits is the one of e.g. the Unity HDRP and Crest ocean systems). Cascade
:math:`c` keeps the cells of its grid with

.. math:: k_{c-1} \le |\mathbf{k}| < k_c, \qquad k_c = \pi N_c / L_c,

with :math:`k_{-1} = 0`: the disc each square grid resolves in every direction
(its corners beyond the disc, which the next cascade carries, are dropped), so
no wave number is counted twice and the bands tile :math:`[0, k_{C-1})`. The
amplitudes of each cascade are Tessendorf's seeded Gaussian draws from the same
directional spectrum (:meth:`~marineopt.waves.synthesis.WaveField.from_spectrum`
with ``band_rad_m``), cascade 0 with the scene's seed (so it is the single patch's
field less its corners) and cascade :math:`c` with ``[seed, c]``. The bands are
independent, so the variances and mean-square slopes of the sum are the sums of
the cascades' (:attr:`CascadeSet.variance_expected_m2`,
:attr:`CascadeSet.mss_expected`); what lies beyond :math:`k_{C-1}` is left to Cox
& Munk's statistics (the renderer's sub-grid slope variance is Cox & Munk's total
less :attr:`CascadeSet.mss_expected`).

Patch sizes: :math:`L_c = L_0 / r^c` with :data:`CASCADE_PATCH_RATIO`
:math:`r = e^2 \approx 7.389`. An irrational ratio makes the periods
incommensurate: the sum never repeats, and each cascade's own repetition is
masked by the others' (``tests/test_cascades.py`` measures the correlation of the
summed slopes at every cascade's period: it is that cascade's share of the slope
variance, under one half). The band edge :math:`k_{c-1}` then lies
:math:`N_{c-1} / (2 r)` grid steps of cascade :math:`c` from its origin (17 rings
at :math:`N = 256`), so each band is sampled by many rings of wave vectors. The
value is a design choice, not a published one.

References
----------
.. [1] J. Tessendorf, "Simulating ocean water," SIGGRAPH 2001 course notes
   (Simulating Nature: Realistic and Interactive Techniques), 2001.
"""

from __future__ import annotations

import math
import warnings
from typing import Callable

import numpy as np

from marineopt.waves.synthesis import (GridResolutionWarning, WaveField, _continuous_moments,
                                       _peak_omega)

__all__ = ["CASCADE_PATCH_RATIO", "MAX_CASCADES", "CascadeSet", "cascade_sizes"]

#: Ratio of successive cascade patch sizes, L_c = L_{c-1} / r: e^2, irrational so that
#: no two cascades' periods are commensurate (a design choice; see the module notes).
CASCADE_PATCH_RATIO = math.e ** 2

#: Most cascades a surface may have (the coarse patch and two finer ones reach
#: centimetre waves from a 200 m patch of 256 cells: 2 L_2 / N_2 = 2.9 cm).
MAX_CASCADES = 3


def cascade_sizes(size_m: float, cascades: int) -> list[float]:
    """Patch sides ``L_c = L_0 / r^c`` of ``cascades`` cascades. [m]"""
    return [float(size_m) / CASCADE_PATCH_RATIO ** c for c in range(int(cascades))]


class CascadeSet:
    """The cascades of one surface (build with :meth:`from_spectrum`).

    Attributes
    ----------
    fields : tuple of WaveField
        Cascade 0 (the scene's patch) first.
    bands_rad_m : tuple of (float, float)
        ``(k_lo, k_hi)`` of each cascade. [rad m^-1]
    k_top_rad_m : float
        Largest resolved wave number, ``pi N_{C-1} / L_{C-1}`` (the last cascade's
        square grid corner without cascades). [rad m^-1]
    variance_expected_m2, mss_expected, mss_expected_x, mss_expected_y : float
        Sums over the cascades of their expected variance and mean-square slopes.
    m0_spectrum_m2, mss_spectrum : float
        m0 of the continuous spectrum, and its mean-square slope for ``k <= k_top``.
    """

    def __init__(self, fields, bands, k_top, m0_spectrum, mss_spectrum):
        self.fields = tuple(fields)
        self.bands_rad_m = tuple(bands)
        self.k_top_rad_m = float(k_top)
        self.m0_spectrum_m2 = float(m0_spectrum)
        self.mss_spectrum = float(mss_spectrum)
        self.variance_expected_m2 = sum(f.variance_expected_m2 for f in self.fields)
        self.mss_expected_x = sum(f.mss_expected_x for f in self.fields)
        self.mss_expected_y = sum(f.mss_expected_y for f in self.fields)
        self.mss_expected = self.mss_expected_x + self.mss_expected_y

    def __len__(self) -> int:
        return len(self.fields)

    @property
    def slope_variance_shares(self) -> list[float]:
        """Each cascade's fraction of the summed expected mean-square slope. [unitless]"""
        total = self.mss_expected
        return [f.mss_expected / total if total > 0 else 0.0 for f in self.fields]

    @classmethod
    def from_spectrum(cls, omega_spectrum: Callable, spreading: Callable, *, size_m: float,
                      resolution: int, seed: int, cascades: int, cascade_resolution: int,
                      depth_m: float = np.inf, dtype=np.float64) -> "CascadeSet":
        """Cascades of a directional spectrum (see the module notes).

        Parameters
        ----------
        omega_spectrum, spreading : callable
            As for :meth:`WaveField.from_spectrum`.
        size_m : float
            Side of cascade 0, the scene's patch. [m]
        resolution : int
            Cells per side of cascade 0.
        seed : int
            Cascade 0 draws with ``seed``, cascade c with ``[seed, c]``.
        cascades : int
            1 (the single patch, all its cells, exactly as without cascades) to
            :data:`MAX_CASCADES`.
        cascade_resolution : int
            Cells per side of cascades 1, 2. [unitless]
        depth_m : float
            Water depth. [m]
        """
        c_count = int(cascades)
        if not 1 <= c_count <= MAX_CASCADES:
            raise ValueError(f"cascades must be 1 to {MAX_CASCADES} (got {cascades!r})")
        sizes = cascade_sizes(size_m, c_count)
        res = [int(resolution)] + [int(cascade_resolution)] * (c_count - 1)
        if c_count == 1:
            f = WaveField.from_spectrum(omega_spectrum, spreading, size_m=size_m,
                                        resolution=resolution, seed=seed, depth_m=depth_m,
                                        dtype=dtype)
            k_top = math.sqrt(2.0) * math.pi * resolution / size_m
            return cls([f], [(0.0, math.inf)], k_top, f.m0_spectrum_m2, f.mss_spectrum)
        edges = [0.0] + [math.pi * n / s for n, s in zip(res, sizes)]
        fields = []
        for c in range(c_count):
            with warnings.catch_warnings():
                if c > 0:  # a fine patch is shorter than the peak wavelength by design
                    warnings.simplefilter("ignore", GridResolutionWarning)
                fields.append(WaveField.from_spectrum(
                    omega_spectrum, spreading, size_m=sizes[c], resolution=res[c],
                    seed=seed if c == 0 else [int(seed), c], depth_m=depth_m, dtype=dtype,
                    band_rad_m=(edges[c], edges[c + 1])))
        k_top = edges[-1]
        omega_p = _peak_omega(omega_spectrum)
        m0, mss = _continuous_moments(omega_spectrum, omega_p, depth_m, k_top)
        return cls(fields, list(zip(edges[:-1], edges[1:])), k_top, m0, mss)
