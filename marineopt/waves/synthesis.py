r"""FFT synthesis of a wind-driven ocean surface (paper eq. 1).

The height field is a sum of linear waves on an ``N x N`` periodic grid over an
``L x L`` patch,

.. math:: \eta(\mathbf{x}, t) = \sum_{\mathbf{k}} \hat\eta(\mathbf{k}, t)\,
          e^{i \mathbf{k}\cdot\mathbf{x}} \quad (1)

(Premoze & Ashikhmin [1]_ eq. 1, after Mastin et al. [2]_ and Tessendorf [3]_),
with Fourier amplitudes drawn from the directional wave spectrum and evolved in
time through the dispersion relation.

Grid layout: arrays are indexed ``[iy, ix]``; cell ``(iy, ix)`` sits at
``(x_m[ix], y_m[iy]) = (ix, iy) * L / N`` (x east, y north). Wave numbers follow
``scipy.fft.fftfreq``; a wave vector ``(kx, ky)`` travels towards the azimuth
``atan2(kx, ky)`` (clockwise from north), as in ``docs/api.md``.

References
----------
.. [1] S. Premoze and M. Ashikhmin, "Rendering natural waters," Computer Graphics
   Forum, vol. 20, no. 4, pp. 189-200, 2001, :doi:`10.1111/1467-8659.00548`.
.. [2] G. A. Mastin, P. A. Watterberg and J. F. Mareda, "Fourier synthesis of ocean
   scenes," IEEE Computer Graphics and Applications, vol. 7, no. 3, pp. 16-23, 1987,
   :doi:`10.1109/MCG.1987.276961`.
.. [3] J. Tessendorf, "Simulating ocean water," SIGGRAPH 2001 course notes
   (Simulating Nature: Realistic and Interactive Techniques), 2001. Equation
   numbers differ between the printings of these notes; sections are cited by
   title, except eq. (29), the displacement sum, numbered so in the 2001-2002 notes.
.. [4] A. Fournier and W. T. Reeves, "A simple model of ocean waves," Computer
   Graphics (SIGGRAPH '86), vol. 20, no. 4, pp. 75-84, 1986,
   :doi:`10.1145/15886.15894`.
"""

from __future__ import annotations

import math
import os
import threading
import warnings
from typing import Callable, NamedTuple

import numpy as np
import scipy.fft

from marineopt.waves.dispersion import angular_frequency, group_velocity, wavenumber

__all__ = [
    "GridResolutionWarning",
    "GridChoice",
    "SurfaceSample",
    "WaveField",
    "choose_grid",
    "fft_backend",
    "foam_indicator",
    "place_foam",
    "MAX_AUTO_RESOLUTION",
    "AUTO_PATCH_PEAK_WAVELENGTHS",
]

#: ``auto`` patch size, in peak wavelengths. A design choice, not a published
#: value: with ``L = 8 lambda_p`` the grid spacing in k is ``k_p / 8``, so the
#: spectral peak falls between well-separated cells and the patch holds several
#: wave groups; the resolved fraction of m0 reported by the field says how well
#: it worked for a given spectrum.
AUTO_PATCH_PEAK_WAVELENGTHS = 8.0

#: Largest resolution the ``auto`` choice picks (memory: one complex64 frame of
#: 2048^2 cells is ~17 MB per field).
MAX_AUTO_RESOLUTION = 2048

#: Smallest resolution the ``auto`` choice picks.
MIN_AUTO_RESOLUTION = 16


_UNSET = object()
_BACKEND = _UNSET


def fft_backend():
    """The ``scipy.fft`` backend the synthesis uses: pyFFTW's when installed, else None.

    ``pip install marineopt[fftw]`` installs pyFFTW; it is then picked up through
    scipy.fft's backend mechanism (``scipy.fft.set_backend``, falling back to
    scipy's own pocketfft for anything it does not implement) with pyFFTW's plan
    cache on. Set the environment variable ``MARINEOPT_FFT=scipy`` to keep
    pocketfft. None means scipy's default (or a backend the user registered
    globally with ``scipy.fft.set_global_backend``).
    """
    global _BACKEND
    if _BACKEND is _UNSET:
        _BACKEND = None
        if os.environ.get("MARINEOPT_FFT", "").strip().lower() != "scipy":
            try:
                import pyfftw.interfaces.cache
                import pyfftw.interfaces.scipy_fft as backend
            except ImportError:
                pass
            else:
                pyfftw.interfaces.cache.enable()
                _BACKEND = backend
    return _BACKEND


def _irfft2(buf: np.ndarray, n: int, workers: int | None) -> np.ndarray:
    """Batched real inverse 2-D FFT over the last two axes (default 1/N^2 normalisation)."""
    backend = fft_backend()
    if backend is None:
        return scipy.fft.irfft2(buf, s=(n, n), axes=(-2, -1), workers=workers,
                                overwrite_x=True)
    with scipy.fft.set_backend(backend, only=False):
        return scipy.fft.irfft2(buf, s=(n, n), axes=(-2, -1), workers=workers,
                                overwrite_x=True)


class GridResolutionWarning(UserWarning):
    """The patch or the grid resolves the spectrum poorly (results still finite)."""


class GridChoice(NamedTuple):
    """Patch size and resolution chosen by :func:`choose_grid`."""

    #: Patch side L. [m]
    size_m: float
    #: Cells per side N (even). [unitless]
    resolution: int
    #: Peak wavelength of the spectrum. [m]
    peak_wavelength_m: float


class SurfaceSample(NamedTuple):
    """The surface at one time, on the grid (arrays indexed ``[iy, ix]``).

    ``slope_x, slope_y`` are the height gradient with respect to the grid
    (undisplaced) coordinates, ``d eta / d x0``; ``disp_x, disp_y`` the horizontal
    "choppy" displacement (already scaled by the choppiness) [m]; ``jacobian`` the
    determinant of the map ``x0 -> x0 + D`` (1 without choppiness, negative where
    the surface folds). ``disp_gradient`` holds ``(dDx/dx, dDy/dy, dDx/dy)`` when
    the surface is choppy (used by :meth:`normals`), else ``None``.
    """

    size_m: float
    resolution: int
    time_s: float
    choppiness: float
    x_m: np.ndarray
    y_m: np.ndarray
    height: np.ndarray
    slope_x: np.ndarray
    slope_y: np.ndarray
    disp_x: np.ndarray
    disp_y: np.ndarray
    jacobian: np.ndarray
    disp_gradient: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def normals(self) -> np.ndarray:
        r"""Unit surface normals, shape ``(N, N, 3)`` (x east, y north, z up).

        Without choppiness ``n = (-s_x, -s_y, 1) / |.|``. With choppiness the
        surface is the parametric sheet ``(x0 + D_x, y0 + D_y, eta)`` and the
        normal is the cross product of its tangents
        ``(1 + D_{x,x}, D_{y,x}, eta_x) x (D_{x,y}, 1 + D_{y,y}, eta_y)``;
        its z component is the Jacobian, so folded cells get downward normals.
        """
        sx, sy = self.slope_x, self.slope_y
        if self.disp_gradient is None:
            n = np.stack([-sx, -sy, np.ones_like(sx)], axis=-1)
        else:
            dxx, dyy, dxy = self.disp_gradient
            a, b, c = 1.0 + dxx, 1.0 + dyy, dxy
            n = np.stack([c * sy - b * sx, c * sx - a * sy, a * b - c * c], axis=-1)
        norm = np.sqrt(np.sum(n * n, axis=-1, keepdims=True))
        # |n| >= 1 without choppiness; a choppy cell can have |n| = 0 only on an
        # exact fold line: leave it vertical there rather than divide by zero.
        bad = norm[..., 0] == 0
        if np.any(bad):
            n[bad] = (0.0, 0.0, 1.0)
            norm[bad] = 1.0
        return n / norm

    @property
    def positions(self) -> np.ndarray:
        """Displaced surface points ``(N, N, 3)`` [m]."""
        xx = self.x_m[None, :] + self.disp_x
        yy = self.y_m[:, None] + self.disp_y
        return np.stack([xx, yy, self.height], axis=-1)


def _check_grid(size_m, resolution) -> tuple[float, int]:
    try:
        size = float(size_m)
    except (TypeError, ValueError):
        raise ValueError(
            f"size_m must be a positive length in m or 'auto' (got {size_m!r})") from None
    if not (math.isfinite(size) and size > 0):
        raise ValueError(f"size_m must be a finite length > 0 m (got {size_m!r})")
    if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)):
        raise ValueError(f"resolution must be an even integer >= 4 or 'auto' (got {resolution!r})")
    n = int(resolution)
    if n < 4 or n % 2:
        raise ValueError(
            f"resolution must be an even integer >= 4 (got {n}); the Nyquist row and column "
            "are left empty so a real field needs at least 4 cells per side"
        )
    return size, n


def _wavenumbers(size_m: float, n: int):
    """Full-grid and half-grid (rfft layout) wave numbers [rad m^-1]."""
    dk = 2.0 * np.pi / size_m
    k1 = scipy.fft.fftfreq(n, d=1.0 / n) * dk  # integer multiples of dk
    kx_half = k1[: n // 2 + 1].copy()
    kx_half[-1] = -kx_half[-1] if kx_half[-1] < 0 else kx_half[-1]  # Nyquist (zeroed anyway)
    return dk, k1, kx_half


def _spectral_density_omega(omega_spectrum, omega) -> np.ndarray:
    s = np.asarray(omega_spectrum(omega), dtype=float)
    if s.shape != omega.shape:
        s = np.broadcast_to(s, omega.shape).astype(float)
    if not np.all(np.isfinite(s)) or np.any(s < 0):
        raise ValueError("omega_spectrum returned a negative or non-finite density")
    return s


def _peak_omega(omega_spectrum) -> float:
    """Angular frequency of the spectral maximum, searched on a log grid [rad s^-1]."""
    omega = np.geomspace(1e-4, 1e5, 9001)
    with np.errstate(over="ignore", under="ignore", divide="ignore", invalid="ignore"):
        s = np.asarray(omega_spectrum(omega), dtype=float)
    s = np.where(np.isfinite(s), s, 0.0)
    if not np.any(s > 0):
        raise ValueError("the spectrum is zero everywhere: use WaveField.flat for a calm surface")
    return float(omega[int(np.argmax(s))])


def _continuous_moments(omega_spectrum, omega_p: float, depth_m: float,
                        k_cut: float) -> tuple[float, float]:
    """m0 = int S d omega and mss = int k^2 S d omega for k <= k_cut (trapezoid, log grid)."""
    omega_cut_mss = float(angular_frequency(np.array(k_cut), depth_m))
    omega = np.geomspace(omega_p / 100.0, omega_p * 1000.0, 40001)
    with np.errstate(over="ignore", under="ignore"):
        s = _spectral_density_omega(omega_spectrum, omega)
    m0 = float(np.trapezoid(s, omega))
    k = wavenumber(omega, depth_m)
    use = (omega <= omega_cut_mss) & (s > 0)
    with np.errstate(over="ignore", invalid="ignore"):
        mss = float(np.trapezoid(np.where(use, k * k * s, 0.0), omega))
    if not math.isfinite(mss):
        raise ValueError(f"depth_m = {depth_m:g} m: the mean-square slope k^2 S overflows "
                         "float64 (shallow-water k = omega / sqrt(g d)); allowed: a depth at "
                         "which it is finite")
    return m0, mss


def choose_grid(omega_spectrum: Callable, *, size_m="auto", resolution="auto",
                depth_m: float = np.inf, shortest_wavelength_m: float | None = None,
                spreading: Callable | None = None, m0_fraction: float = 0.99) -> GridChoice:
    r"""Choose the patch size and resolution for a spectrum (the ``auto`` option).

    Parameters
    ----------
    omega_spectrum : callable
        ``S(omega)`` [m^2 s rad^-1].
    size_m : float or "auto"
        Patch side; ``auto`` gives ``AUTO_PATCH_PEAK_WAVELENGTHS`` peak wavelengths. [m]
    resolution : int or "auto"
        Cells per side; ``auto`` resolves the shortest wave the scene needs
        (``N >= 2 L / shortest_wavelength_m``, the Nyquist condition) or, without
        ``shortest_wavelength_m``, the smallest power of two whose grid holds
        ``m0_fraction`` of the spectrum's m0 (needs ``spreading``). Clipped to
        [16, 2048] with a :class:`GridResolutionWarning` when clipped above.
    depth_m : float
        Water depth. [m]
    shortest_wavelength_m : float, optional
        Shortest wavelength the scene needs (e.g. from the pixel footprint). [m]
    spreading : callable, optional
        ``D(theta_deg, omega)`` [rad^-1], needed for the m0 criterion.
    m0_fraction : float
        Target resolved fraction of m0 for the m0 criterion. [unitless]

    Returns
    -------
    GridChoice
    """
    omega_p = _peak_omega(omega_spectrum)
    k_p = float(wavenumber(np.array(omega_p), depth_m))
    lam_p = 2.0 * np.pi / k_p
    size = AUTO_PATCH_PEAK_WAVELENGTHS * lam_p if isinstance(size_m, str) else float(size_m)
    if not isinstance(resolution, str):
        return GridChoice(size, int(resolution), lam_p)
    if shortest_wavelength_m is not None:
        if not (shortest_wavelength_m > 0 and math.isfinite(shortest_wavelength_m)):
            raise ValueError(
                f"shortest_wavelength_m must be finite and > 0 m (got {shortest_wavelength_m!r})")
        need = 2.0 * size / shortest_wavelength_m
        n = MIN_AUTO_RESOLUTION
        while n < need and n < MAX_AUTO_RESOLUTION:
            n *= 2
        if n < need:
            warnings.warn(
                f"resolving {shortest_wavelength_m:g} m waves over a {size:g} m patch needs "
                f"N >= {need:.0f}; using N = {n}", GridResolutionWarning, stacklevel=2)
        return GridChoice(size, n, lam_p)
    if spreading is None:
        raise ValueError("resolution='auto' without shortest_wavelength_m needs spreading")
    m0, _ = _continuous_moments(omega_spectrum, omega_p, depth_m, k_p)
    n = MIN_AUTO_RESOLUTION
    while True:
        phi, _, _, _ = _phi_grid(omega_spectrum, spreading, size, n, depth_m)
        dk = 2.0 * np.pi / size
        if np.sum(phi) * dk * dk >= m0_fraction * m0 or n >= MAX_AUTO_RESOLUTION:
            break
        n *= 2
    if np.sum(phi) * dk * dk < m0_fraction * m0:
        warnings.warn(f"N = {n} resolves less than {m0_fraction:g} of m0", GridResolutionWarning,
                      stacklevel=2)
    return GridChoice(size, n, lam_p)


def _phi_grid(omega_spectrum, spreading, size_m, n, depth_m):
    r"""Directional wavenumber spectrum on the full grid, with DC and Nyquist lines zero.

    Phi(kx, ky) = S(omega(k)) D(theta; omega) (d omega / d k) / k  [m^4 rad^-2]:
    dkx dky = k dk dtheta = k (dk / domega) domega dtheta, so
    Phi dkx dky = S D domega dtheta requires Phi = S D (domega / dk) / k.
    """
    dk, k1, _ = _wavenumbers(size_m, n)
    ky, kx = np.meshgrid(k1, k1, indexing="ij")
    k = np.hypot(kx, ky)
    use = k > 0
    use[n // 2, :] = False  # Nyquist row and column: a real field cannot carry them
    use[:, n // 2] = False
    kk = k[use]
    omega = angular_frequency(kk, depth_m)
    theta_deg = np.degrees(np.arctan2(kx[use], ky[use]))  # towards-azimuth of k
    s = _spectral_density_omega(omega_spectrum, omega)
    d = np.asarray(spreading(theta_deg, omega), dtype=float)
    if not np.all(np.isfinite(d)) or np.any(d < 0):
        raise ValueError("spreading returned a negative or non-finite value")
    phi = np.zeros_like(k)
    phi[use] = s * d * group_velocity(kk, depth_m) / kk
    return phi, kx, ky, k


class WaveField:
    r"""Fourier amplitudes of a periodic ocean surface, ready to sample at any time.

    Build with :meth:`from_spectrum` (seeded random amplitudes from a directional
    spectrum), :meth:`from_amplitudes` (given amplitudes, e.g. a single wave) or
    :meth:`flat` (calm water). Then call :meth:`sample`.

    Attributes
    ----------
    size_m : float
        Patch side L. [m]
    resolution : int
        Cells per side N.
    depth_m : float
        Water depth (``inf`` = deep water). [m]
    variance_expected_m2 : float
        Expected variance of the discrete field, exactly ``sum Phi dk^2`` over the
        cells the grid carries. [m^2]
    mss_expected, mss_expected_x, mss_expected_y : float
        Expected mean-square slope ``sum |k|^2 Phi dk^2`` and its x / y parts. [unitless]
    m0_spectrum_m2 : float
        m0 of the continuous spectrum (``nan`` without one). [m^2]
    mss_spectrum : float
        Mean-square slope of the continuous spectrum for ``k <= mss_reference_k``. [unitless]
    resolved_fraction_m0, resolved_fraction_mss : float
        ``variance_expected_m2 / m0_spectrum_m2`` and ``mss_expected / mss_spectrum``.
    """

    def __init__(self, *, size_m: float, resolution: int, depth_m: float, h0: np.ndarray | None,
                 dtype=np.float64, loop_period_s: float | None = None):
        size, n = _check_grid(size_m, resolution)
        if not (depth_m > 0):
            raise ValueError(f"depth_m must be > 0 m or inf (got {depth_m!r})")
        dtype = np.dtype(dtype)
        if dtype not in (np.dtype(np.float32), np.dtype(np.float64)):
            raise ValueError(f"dtype must be float32 or float64 (got {dtype})")
        if loop_period_s is not None and not (math.isfinite(loop_period_s) and loop_period_s > 0):
            raise ValueError(f"loop_period_s must be finite and > 0 s (got {loop_period_s!r})")
        self.size_m = size
        self.resolution = n
        self.depth_m = float(depth_m)
        self.dtype = dtype
        self.complex_dtype = np.dtype(np.complex64 if dtype == np.float32 else np.complex128)
        self.loop_period_s = None if loop_period_s is None else float(loop_period_s)
        dx = size / n
        self.x_m = (np.arange(n) * dx).astype(dtype)
        self.y_m = self.x_m.copy()
        self.m0_spectrum_m2 = float("nan")
        self.mss_spectrum = float("nan")
        self.mss_reference_k = float("nan")
        self.peak_wavelength_m = float("nan")
        self.is_flat = h0 is None
        if h0 is None:
            self.variance_expected_m2 = 0.0
            self.mss_expected = self.mss_expected_x = self.mss_expected_y = 0.0
            return

        h0 = np.asarray(h0, dtype=np.complex128)
        if h0.shape != (n, n):
            raise ValueError(f"h0 must have shape ({n}, {n}) (got {h0.shape})")
        h0 = h0.copy()
        h0[0, 0] = 0.0
        h0[n // 2, :] = 0.0
        h0[:, n // 2] = 0.0
        m = n // 2 + 1
        dk, k1, kx_half = _wavenumbers(size, n)
        # h0(-k) on the grid: index (-iy mod n, -ix mod n).
        h0_neg = np.roll(h0[::-1, ::-1], 1, axis=(0, 1))
        a = h0[:, :m]                     # h0(k)
        b = np.conj(h0_neg[:, :m])        # conj(h0(-k))
        kx = kx_half[None, :]
        ky = k1[:, None]
        k = np.hypot(kx, ky)
        # omega depends on |k|^2 = dk^2 (ix^2 + iy^2) only: evaluate it (and, per frame,
        # cos/sin of omega t) once per distinct integer ix^2 + iy^2 (about 5x fewer values
        # than cells at N = 2048) and gather.
        iy_int = np.rint(ky / dk).astype(np.int64)
        ix_int = np.rint(kx / dk).astype(np.int64)
        key = iy_int * iy_int + ix_int * ix_int
        key_u, idx = np.unique(key, return_inverse=True)
        omega_u = angular_frequency(dk * np.sqrt(key_u.astype(float)), self.depth_m)
        if self.loop_period_s is not None:
            omega0 = 2.0 * np.pi / self.loop_period_s
            omega_u = np.floor(omega_u / omega0) * omega0  # Tessendorf [3], "looping in time"
        self._omega_u = omega_u.astype(dtype)
        self._omega_idx = idx.reshape(key.shape).astype(np.int32 if idx.size < 2**31
                                                         else np.intp)
        # h(k, t) = h0(k) e^{-i w t} + conj(h0(-k)) e^{+i w t} = P cos(wt) + Q sin(wt)
        # (waves travel along +k; Tessendorf writes e^{+iwt} on h0(k), moving them along -k).
        # Stored times N^2 so that the unnormalised sum of eq. (1) is the default
        # ("backward", 1/N^2) inverse transform of every FFT backend (exact for N = 2^m).
        self._p = ((a + b) * (n * n)).astype(self.complex_dtype)
        self._q = ((-1j * (a - b)) * (n * n)).astype(self.complex_dtype)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv_k = np.where(k > 0, 1.0 / np.where(k > 0, k, 1.0), 0.0)
        self._kx = kx.astype(dtype)
        self._ky = ky.astype(dtype)
        # i k multipliers as complex arrays: one multiply per derivative spectrum
        self._ikx = (1j * kx).astype(self.complex_dtype)
        self._iky = (1j * ky).astype(self.complex_dtype)
        self._inv_k = inv_k.astype(dtype)  # displacement = slope spectrum * lambda / k
        # E|h(k)|^2 on the half grid for the given amplitudes: |h0(k)|^2 + |h0(-k)|^2
        # (the cross term averages out over time/phase). For the random field built
        # by from_spectrum the expectation is set there from Phi.
        self._power_half = (np.abs(a) ** 2 + np.abs(b) ** 2)
        self._set_expectations(self._power_half, kx, ky)

    def _set_expectations(self, power_half: np.ndarray, kx: np.ndarray, ky: np.ndarray) -> None:
        """Sums over the full grid from half-grid values (Hermitian weights)."""
        n = self.resolution
        w = np.full(power_half.shape[1], 2.0)
        w[0] = 1.0
        w[-1] = 1.0 if n % 2 == 0 else 2.0
        total = lambda q: float(np.sum(q * w[None, :]))  # noqa: E731
        self._power_half = power_half
        self.variance_expected_m2 = total(power_half)
        self.mss_expected_x = total(power_half * kx * kx)
        self.mss_expected_y = total(power_half * ky * ky)
        self.mss_expected = self.mss_expected_x + self.mss_expected_y

    # ------------------------------------------------------------------ builders
    @classmethod
    def flat(cls, size_m: float, resolution: int, *, dtype=np.float64) -> "WaveField":
        """A calm surface (zero wind): every sample is flat and costs no FFT.

        Parameters
        ----------
        size_m : float
            Patch side. [m]
        resolution : int
            Cells per side (even, >= 4).
        """
        return cls(size_m=size_m, resolution=resolution, depth_m=np.inf, h0=None, dtype=dtype)

    @classmethod
    def from_amplitudes(cls, h0: np.ndarray, *, size_m: float, depth_m: float = np.inf,
                        dtype=np.float64, loop_period_s: float | None = None) -> "WaveField":
        r"""A field from given amplitudes ``h0(k)`` on the full ``N x N`` grid (fftfreq order).

        ``h(k, t) = h0(k) e^{-i w t} + conj(h0(-k)) e^{i w t}``; e.g. ``h0[0, 1] = a / 2``
        alone gives ``eta = a cos(k x - w t)`` with ``k = 2 pi / L``, a wave travelling
        east (the conjugate partner at ``-k`` supplies the other half). The DC cell and
        the Nyquist row and column are set to zero.
        """
        h0 = np.asarray(h0)
        return cls(size_m=size_m, resolution=h0.shape[0], depth_m=depth_m, h0=h0, dtype=dtype,
                   loop_period_s=loop_period_s)

    @classmethod
    def from_spectrum(cls, omega_spectrum: Callable, spreading: Callable, *, size_m, resolution,
                      seed, depth_m: float = np.inf, dtype=np.float64,
                      loop_period_s: float | None = None,
                      shortest_wavelength_m: float | None = None,
                      band_rad_m: tuple[float, float] | None = None) -> "WaveField":
        r"""A seeded random surface from a directional spectrum (after Tessendorf [3]_).

        Parameters
        ----------
        omega_spectrum : callable
            ``S(omega)``, omnidirectional spectrum per angular frequency
            [m^2 s rad^-1] (e.g. ``functools.partial(jonswap_hasselmann1973, ...)``).
        spreading : callable
            ``D(theta_deg, omega)``, directional spreading of the wave *travel*
            direction (towards-azimuth, degrees clockwise from north), integrating to
            1 over theta in radians. [rad^-1]
        size_m : float or "auto"
            Patch side L. [m]
        resolution : int or "auto"
            Cells per side N, even and >= 4 (see :func:`choose_grid`).
        seed : int or numpy.random.Generator
            Seed of the amplitudes; the same seed gives the same bytes.
        depth_m : float
            Water depth; finite depth uses ``w^2 = g k tanh(k d)``. [m]
        dtype : numpy.float32 or numpy.float64
            Precision of the samples (complex64 / complex128 spectra).
        loop_period_s : float, optional
            Quantise frequencies to multiples of ``2 pi / T`` so that the animation
            repeats exactly with period T (Tessendorf [3]_, "looping in
            time"). [s]
        shortest_wavelength_m : float, optional
            For ``resolution="auto"``; also the cut-off of the reference
            mean-square slope (default: the grid's largest wave number). [m]
        band_rad_m : (float, float), optional
            Keep only the wave numbers ``k_lo <= |k| < k_hi`` (one cascade of a
            multi-scale surface, :mod:`marineopt.waves.cascades`); the amplitudes
            drawn for the other cells are discarded, so a band of a seed's field is
            exactly that field with the rest of its spectrum removed; the reference
            mean-square slope is then cut at ``k_hi``. [rad m^-1]

        Returns
        -------
        WaveField

        Notes
        -----
        The directional wavenumber spectrum is

        .. math:: \Phi(k_x, k_y) = S(\omega(k))\, D(\theta; \omega)\,
                  \frac{d\omega/dk}{k}

        (the Jacobian of ``(omega, theta) -> (kx, ky)``), so ``sum Phi dk^2 -> m0``
        as the grid resolves the spectrum. Amplitudes are circular complex Gaussian
        with ``E|h0(k)|^2 = Phi(k) dk^2 / 2``; then ``E|h(k)|^2 = (Phi(k) + Phi(-k))
        dk^2 / 2`` and the expected variance of the field is exactly
        ``sum Phi dk^2`` (Parseval), which is ``variance_expected_m2``. The DC cell and
        the Nyquist row/column are left empty: a real field cannot carry a
        non-zero derivative there.

        The continuous mean-square slope ``int k^2 S d omega`` of an ``omega^-5``
        tail grows like ``ln k`` without bound, so a resolved fraction of it exists
        only against a cut-off ``k_c``: ``2 pi / shortest_wavelength_m`` if given
        (the fraction may then exceed 1: the square grid's corners reach beyond
        the disc ``|k| <= k_c``), else the grid's largest wave number, its corner
        ``sqrt(2) pi N / L`` (the fraction then measures what the square grid and
        its discreteness miss inside that disc, and is <= 1).

        Warns :class:`GridResolutionWarning` when the patch is shorter than a peak
        wavelength or the grid's Nyquist wave number is below the peak wave number.
        """
        omega_p = _peak_omega(omega_spectrum)
        if isinstance(size_m, str) or isinstance(resolution, str):
            for name, val in (("size_m", size_m), ("resolution", resolution)):
                if isinstance(val, str) and val != "auto":
                    raise ValueError(f"{name} must be a number or 'auto' (got {val!r})")
            choice = choose_grid(omega_spectrum, size_m=size_m, resolution=resolution,
                                 depth_m=depth_m, shortest_wavelength_m=shortest_wavelength_m,
                                 spreading=spreading)
            size_m, resolution = choice.size_m, choice.resolution
        size, n = _check_grid(size_m, resolution)
        if not (depth_m > 0):
            raise ValueError(f"depth_m must be > 0 m or inf (got {depth_m!r})")
        k_p = float(wavenumber(np.array(omega_p), depth_m))
        lam_p = 2.0 * np.pi / k_p
        if size < lam_p:
            warnings.warn(
                f"patch {size:g} m is shorter than the peak wavelength {lam_p:.3g} m: the "
                "energetic waves are not represented", GridResolutionWarning, stacklevel=2)
        if np.pi * n / size < k_p:
            warnings.warn(
                f"grid spacing {size / n:.3g} m is coarser than half the peak wavelength "
                f"{lam_p:.3g} m: the spectral peak is not resolved", GridResolutionWarning,
                stacklevel=2)
        if shortest_wavelength_m and np.pi * n / size < 2.0 * np.pi / shortest_wavelength_m:
            warnings.warn(
                f"grid spacing {size / n:.3g} m does not resolve the shortest wavelength "
                f"{shortest_wavelength_m:g} m (needs N >= {2 * size / shortest_wavelength_m:.0f})",
                GridResolutionWarning, stacklevel=2)
        phi, _, _, k_grid = _phi_grid(omega_spectrum, spreading, size, n, depth_m)
        if band_rad_m is not None:
            k_lo, k_hi = (float(v) for v in band_rad_m)
            if not (0.0 <= k_lo < k_hi):
                raise ValueError(f"band_rad_m must be 0 <= k_lo < k_hi (got {band_rad_m!r})")
            phi = np.where((k_grid >= k_lo) & (k_grid < k_hi), phi, 0.0)
        dk = 2.0 * np.pi / size
        rng = np.random.default_rng(seed)
        xi = rng.standard_normal((2, n, n))
        h0 = np.sqrt(phi * dk * dk / 2.0) * (xi[0] + 1j * xi[1]) / np.sqrt(2.0)
        field = cls(size_m=size, resolution=n, depth_m=depth_m, h0=h0, dtype=dtype,
                    loop_period_s=loop_period_s)
        # Expected power from Phi, not from the drawn amplitudes.
        m = n // 2 + 1
        phi_neg = np.roll(phi[::-1, ::-1], 1, axis=(0, 1))
        power = (phi[:, :m] + phi_neg[:, :m]) * dk * dk / 2.0
        _, k1, kx_half = _wavenumbers(size, n)
        field._set_expectations(power, kx_half[None, :], k1[:, None])
        k_cut = (2.0 * np.pi / shortest_wavelength_m if shortest_wavelength_m
                 else np.sqrt(2.0) * np.pi * n / size)
        if band_rad_m is not None:
            k_cut = min(k_cut, float(band_rad_m[1]))
        field.m0_spectrum_m2, field.mss_spectrum = _continuous_moments(
            omega_spectrum, omega_p, depth_m, k_cut)
        field.mss_reference_k = float(k_cut)
        field.peak_wavelength_m = lam_p
        return field

    # ------------------------------------------------------------------ results
    @property
    def resolved_fraction_m0(self) -> float:
        """``variance_expected_m2 / m0_spectrum_m2``; 1 for a flat (calm) field, which has no
        variance to miss; nan for a field from a spectrum without one."""
        if self.is_flat:
            return 1.0
        if not self.m0_spectrum_m2 > 0:
            return float("nan")
        return self.variance_expected_m2 / self.m0_spectrum_m2

    @property
    def resolved_fraction_mss(self) -> float:
        """``mss_expected / mss_spectrum``; 1 for a flat (calm) field; nan without a spectrum."""
        if self.is_flat:
            return 1.0
        if not self.mss_spectrum > 0:
            return float("nan")
        return self.mss_expected / self.mss_spectrum

    def expected_autocovariance(self, quantity: str = "height") -> np.ndarray:
        """Expected autocovariance on the grid lags ``[iy, ix]`` of height or a slope.

        ``C(r) = sum_k E|q(k)|^2 e^{i k.r}`` (Wiener-Khinchin on the torus);
        ``C[0, 0]`` is the expected variance. [m^2] or [unitless]
        """
        n = self.resolution
        if self.is_flat:
            return np.zeros((n, n))
        factor = {"height": 1.0, "slope_x": self._kx.astype(float) ** 2,
                  "slope_y": self._ky.astype(float) ** 2}
        if quantity not in factor:
            raise ValueError(f"quantity must be one of {sorted(factor)} (got {quantity!r})")
        return scipy.fft.irfft2(self._power_half * factor[quantity], s=(n, n), norm="forward")

    @property
    def _omega(self) -> np.ndarray:
        """Angular frequency of every half-grid cell (after loop quantisation). [rad s^-1]"""
        return self._omega_u[self._omega_idx]

    def _constant(self, value: float) -> np.ndarray:
        """A cached read-only N x N array of ``value`` (shared by samples; never written)."""
        cache = self.__dict__.setdefault("_constants", {})
        if value not in cache:
            a = np.full((self.resolution, self.resolution), value, dtype=self.dtype)
            a.flags.writeable = False
            cache[value] = a
        return cache[value]

    def _flat_sample(self, time_s: float, choppiness: float) -> SurfaceSample:
        n = self.resolution
        z = self._constant(0.0)
        return SurfaceSample(self.size_m, n, float(time_s), float(choppiness), self.x_m, self.y_m,
                             z, z, z, z, z, self._constant(1.0), None)

    def _workspace(self, n_fields: int):
        """Per-thread scratch: cos, sin (real) and i h plus the FFT input (complex).

        Reusing it avoids page-faulting ~100 MB of fresh memory per 2048^2 frame; it is
        thread-local so concurrent ``sample`` calls from several threads stay safe.
        """
        local = self.__dict__.setdefault("_local", threading.local())
        ws = getattr(local, "ws", None)
        shape = self._p.shape
        if ws is None:
            ws = local.ws = {
                "cos": np.empty(shape, self.dtype),
                "sin": np.empty(shape, self.dtype),
                "ih": np.empty(shape, self.complex_dtype),
                "buf": np.empty((0,) + shape, self.complex_dtype),
            }
        if ws["buf"].shape[0] < n_fields:
            ws["buf"] = np.empty((n_fields,) + shape, self.complex_dtype)
        return ws

    def _scaled(self, name: str, factor: float) -> np.ndarray:
        """``factor * self.<name>`` cached for the last factor (choppiness is usually fixed)."""
        cache = self.__dict__.setdefault("_scaled_cache", {})
        hit = cache.get(name)
        if hit is None or hit[0] != factor:
            hit = cache[name] = (factor, getattr(self, name) * self.dtype.type(factor))
        return hit[1]

    def _trig(self, time_s: float):
        """``cos, sin`` of ``omega t`` per distinct |k| (None at t = 0, or a loop multiple)."""
        t = float(time_s)
        if self.loop_period_s is not None:
            t = math.fmod(t, self.loop_period_s)
        if t == 0.0:
            return None
        phase = self._omega_u * self.dtype.type(t)
        return np.cos(phase), np.sin(phase)

    def _fill(self, time_s: float, buf: np.ndarray, ws, steps) -> None:
        """h(k, t) into ``buf[0]``, then ``buf[j] = buf[src] * coef`` for ``(j, src, coef)``.

        All in place. One thread: the work is memory-bound, and splitting it over
        threads measured no gain on the 2-core benchmark machine (benchmarks/RESULTS.md).
        """
        trig = self._trig(time_s)
        h = buf[0]
        if trig is None:
            np.copyto(h, self._p)
        else:
            # omega(kx, ky) = omega(kx, -ky): gather rows 0..N/2, mirror rows N/2+1..N-1
            m = self.resolution // 2
            for name, values in zip(("cos", "sin"), trig):
                arr = ws[name]
                np.take(values, self._omega_idx[: m + 1], out=arr[: m + 1])
                arr[m + 1:] = arr[m - 1: 0: -1]
            # h = P cos(w t) + Q sin(w t)
            np.multiply(self._p, ws["cos"], out=h)
            np.multiply(self._q, ws["sin"], out=ws["ih"])
            np.add(h, ws["ih"], out=h)
        for j, src, coef in steps:
            np.multiply(buf[src], coef, out=buf[j])

    def _steps(self, choppiness: float, jacobian: bool) -> list:
        """The derivative spectra of a frame as ``(j, src, coef)`` multiplies of earlier ones."""
        steps = [(1, 0, self._ikx), (2, 0, self._iky)]  # slopes <-> i kx h, i ky h
        if choppiness > 0:
            # x = x0 - lambda D with D = -i k/k h: displacement <-> lambda i (k/k) h
            #   = (slope spectrum) * lambda / k
            lam_inv_k = self._scaled("_inv_k", choppiness)
            steps += [(3, 1, lam_inv_k), (4, 2, lam_inv_k)]
            if jacobian:
                # dDx/dx <-> i kx (disp_x), dDy/dy <-> i ky (disp_y), dDx/dy <-> i ky (disp_x)
                steps += [(5, 3, self._ikx), (6, 4, self._iky), (7, 3, self._iky)]
        return steps

    def breaking_indicator(self, time_s: float, choppiness: float, *,
                           k_max_rad_m: float = math.inf,
                           workers: int | None = -1) -> np.ndarray:
        r"""Where the surface breaks at time t, with the fewest transforms (``(N, N)``).

        Minus the Jacobian of the choppy map (three inverse FFTs: ``D_{x,x}``,
        ``D_{y,y}``, ``D_{x,y}`` from ``-lambda k_i k_j / k h``), as
        :func:`foam_indicator` of :meth:`sample` gives it, or the slope magnitude
        without choppiness (two FFTs), of the waves with ``|k| <= k_max_rad_m``
        (default all). On the undisplaced grid. [unitless]
        """
        n = self.resolution
        if self.is_flat:
            return np.zeros((n, n), dtype=self.dtype)
        ws = self._workspace(4)
        buf = ws["buf"][:4]
        kx, ky = self._kx, self._ky
        keep = (np.hypot(kx, ky) <= k_max_rad_m) if math.isfinite(k_max_rad_m) else 1.0
        if choppiness > 0:
            lam = self._scaled("_inv_k", choppiness) * keep
            steps = [(1, 0, -(kx * kx) * lam), (2, 0, -(ky * ky) * lam),
                     (3, 0, -(kx * ky) * lam)]
            self._fill(time_s, buf, ws, steps)
            dxx, dyy, dxy = _irfft2(buf[1:4], n, workers)
            return -((1.0 + dxx) * (1.0 + dyy) - dxy * dxy)
        self._fill(time_s, buf, ws, [(1, 0, self._ikx * keep), (2, 0, self._iky * keep)])
        sx, sy = _irfft2(buf[1:3], n, workers)
        return np.hypot(sx, sy)

    def stokes_drift_m_s(self) -> tuple[float, float]:
        r"""Surface Stokes drift of the field's waves, (east, north). [m s^-1]

        Linear theory: a wave of amplitude a carries the surface water along its
        direction at :math:`\omega k a^2 \cosh(2kd) / (2 \sinh^2 kd)` (deep water:
        :math:`\omega k a^2`; Kenyon 1969 for a spectrum). The wave travelling along
        k has amplitude :math:`2 |h_0(k)|`, so the drift is
        :math:`\sum_k 4 \omega |h_0(k)|^2 \mathbf{k}\,F(kd)` over the drawn amplitudes.
        """
        if self.is_flat:
            return 0.0, 0.0
        n2 = float(self.resolution) ** 2
        p = self._p.astype(np.complex128) / n2
        q = self._q.astype(np.complex128) / n2
        a2 = np.abs(0.5 * (p + 1j * q)) ** 2   # |h0(k)|^2
        b2 = np.abs(0.5 * (p - 1j * q)) ** 2   # |h0(-k)|^2
        kx = np.broadcast_to(self._kx.astype(float), a2.shape)
        ky = np.broadcast_to(self._ky.astype(float), a2.shape)
        k = np.hypot(kx, ky)
        w = np.ones(a2.shape[1])
        w[0] = 0.5  # the kx = 0 column holds k and -k both
        with np.errstate(all="ignore"):
            if math.isfinite(self.depth_m):
                kd = np.minimum(k * self.depth_m, 20.0)
                depth_f = np.where(kd > 0, np.cosh(2 * kd) / (2 * np.sinh(kd) ** 2), 0.0)
            else:
                depth_f = 1.0
            c = 4.0 * self._omega.astype(float) * (a2 - b2) * depth_f * w[None, :]
            # water far shallower than any wavelength: the linear drift has no meaning
            # (it diverges as 1 / (kd)^2); such components carry none
            c = np.where(np.isfinite(c), c, 0.0)
            ux, uy = float(np.sum(c * kx)), float(np.sum(c * ky))
        if not (math.isfinite(ux) and math.isfinite(uy)):
            return 0.0, 0.0
        return ux, uy

    def spectra(self, time_s: float = 0.0) -> np.ndarray:
        """Half-grid Fourier amplitudes ``h(k, t)`` (rfft layout, ``(N, N/2 + 1)``)."""
        if self.is_flat:
            return np.zeros((self.resolution, self.resolution // 2 + 1), self.complex_dtype)
        buf = np.empty((1,) + self._p.shape, self.complex_dtype)
        self._fill(time_s, buf, self._workspace(0), [])  # h only
        out = buf[0]
        out /= self.resolution**2
        return out

    def sample(self, time_s: float = 0.0, *, choppiness: float = 0.0, jacobian: bool = True,
               workers: int | None = -1) -> SurfaceSample:
        r"""The surface at time t: height, slopes, displacement, Jacobian.

        Parameters
        ----------
        time_s : float
            Time. [s]
        choppiness : float
            Strength lambda of the horizontal displacement (0 = none). [unitless]
        jacobian : bool
            Compute the Jacobian and displacement gradients when choppy (three
            more inverse FFTs); without it ``jacobian`` is all ones.
        workers : int, optional
            Threads for ``scipy.fft`` (default -1: all CPUs).

        Returns
        -------
        SurfaceSample
            Arrays of the field's dtype. Constant fields (zero displacement, unit
            Jacobian) are shared read-only arrays.

        Notes
        -----
        Slopes by spectral derivative, ``d eta / dx <-> i k_x h``. The choppy
        displacement follows Tessendorf [3]_ eq. (29), ``D = sum -i (k/k) h e^{ikx}``,
        applied as ``x = x0 - lambda D``: with eq. (1) written as
        ``sum h e^{+ikx}`` the printed ``x0 + lambda D`` moves points *away* from the
        crests for lambda > 0; the sign here makes lambda > 0 sharpen crests and fold
        them first, as a Gerstner (trochoidal) wave does (Fournier & Reeves [4]_).
        The Jacobian is ``(1 + D_{x,x})(1 + D_{y,y}) - D_{x,y}^2`` of that map
        (Tessendorf [3]_, "choppy waves"), negative where the surface folds.

        All spectra of a frame go through one batched ``scipy.fft.irfft2``, through
        pyFFTW when it is installed (:func:`fft_backend`).
        """
        if not math.isfinite(time_s):
            raise ValueError(f"time_s must be finite (got {time_s!r})")
        if not math.isfinite(choppiness) or choppiness < 0:
            raise ValueError(f"choppiness must be finite and >= 0 (got {choppiness!r})")
        if self.is_flat:
            return self._flat_sample(time_s, choppiness)
        n = self.resolution
        choppy = choppiness > 0
        n_fields = 3 + (2 if choppy else 0) + (3 if choppy and jacobian else 0)
        ws = self._workspace(n_fields)
        buf = ws["buf"][:n_fields]
        self._fill(time_s, buf, ws, self._steps(choppiness, jacobian))
        out = _irfft2(buf, n, workers)
        height, sx, sy = out[0], out[1], out[2]
        grad = None
        if choppy:
            dx, dy = out[3], out[4]
            if jacobian:
                dxx, dyy, dxy = out[5], out[6], out[7]
                jac = (1.0 + dxx) * (1.0 + dyy) - dxy * dxy
                grad = (dxx, dyy, dxy)
            else:
                jac = self._constant(1.0)
        else:
            dx = dy = self._constant(0.0)
            jac = self._constant(1.0)
        return SurfaceSample(self.size_m, n, float(time_s), float(choppiness), self.x_m,
                             self.y_m, height, sx, sy, dx, dy, jac, grad)


def foam_indicator(sample: SurfaceSample) -> np.ndarray:
    """Where the surface breaks: ``-jacobian`` when choppy, else the slope magnitude.

    Larger values mean "more likely breaking"; :func:`place_foam` covers the cells
    with the largest values (DESIGN.md, "Foam").
    """
    if sample.choppiness > 0 and sample.disp_gradient is not None:
        return -np.asarray(sample.jacobian, dtype=float)
    return np.hypot(sample.slope_x, sample.slope_y).astype(float)


def place_foam(sample: SurfaceSample, coverage: float) -> np.ndarray:
    """Boolean foam mask covering ``coverage`` of the cells where the surface breaks.

    Parameters
    ----------
    sample : SurfaceSample
    coverage : float
        Fraction of the area covered, e.g. ``foam.whitecap_coverage(...)``. [unitless]

    Returns
    -------
    mask : ndarray of bool, ``(N, N)``
    """
    from marineopt.foam import foam_mask

    if coverage <= 0:
        return np.zeros(sample.height.shape, dtype=bool)
    return np.asarray(foam_mask(foam_indicator(sample), coverage), dtype=bool)
